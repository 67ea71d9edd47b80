"""Shared fixtures: the package under test, the CLI and the shared data folder."""
import os
import subprocess
from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def shared_data():
    """The third-party data folder (../shared/data); tests that need it skip without it."""
    folder = Path(os.environ.get("ARTIMATE_SHARED_DATA", Path(__file__).parents[3] / "shared" / "data"))
    if not folder.is_dir():
        pytest.skip(f"shared data not found at {folder} (set ARTIMATE_SHARED_DATA)")
    return folder


@pytest.fixture(scope="session")
def cli():
    """Runs the artimate command line; returns the CompletedProcess."""
    exe = os.environ.get("ARTIMATE_CLI")
    if not exe or not Path(exe).exists():
        pytest.skip("ARTIMATE_CLI is not set to the artimate executable")

    def run(*args, check=True):
        r = subprocess.run([exe, *map(str, args)], capture_output=True, text=True)
        if check and r.returncode != 0:
            raise AssertionError(f"artimate {' '.join(map(str, args))} failed: {r.stderr}")
        return r

    return run
