"""Artimate for Python: EMA recordings, segmentations, meshes and bundles as NumPy arrays.

A thin layer over Artimate's C++ library (the extension ``artimate._artimate``): the same
readers, jobs and checks as the ``artimate`` command line, with its errors raised as
Python exceptions that carry the same file, line and byte information.

Units: EMA recordings in millimetres (as their files), meshes and bundles in metres (the
library's unit, model frame); times in seconds. See docs/python.md.
"""

from ._artimate import (  # noqa: F401
    __version__,
    Error,
    InputError,
    FormatError,
    IoError,
    OutputExistsError,
    DisplayError,
    SolverError,
    TopologyError,
    Recording,
    read_ema,
    write_ema,
    read_segmentation,
    Landmark,
    Mesh,
    read_mesh,
    write_mesh,
    mri_import,
    Trajectories,
    Bundle,
    compile,
    load_bundle,
    write_example,
)
from . import _artimate

__all__ = [
    "__version__", "Error", "InputError", "FormatError", "IoError", "OutputExistsError",
    "DisplayError", "SolverError", "TopologyError", "Recording", "read_ema", "write_ema",
    "read_segmentation", "Landmark", "Mesh", "read_mesh", "write_mesh", "mri_import",
    "Trajectories", "Bundle", "compile", "load_bundle", "write_example", "audit", "AuditTable",
]


class AuditTable(dict):
    """The volume audit's per-frame table: column name → NumPy array, one row per audited
    frame and mode (the columns of the audit's frames.csv).

    Columns: frame, time_s, mode, volume_ratio, surface_volume_ratio, j_min, j_p1, j_p5,
    j_median, j_p95, j_p99, j_max, inverted_tets, max_stretch, min_stretch,
    correction_alpha_mm (NaN for uncorrected modes), then region_<bone> (V_r/V_r0).

    Attributes: ``summary`` (per mode: ranges, inversions, correlations, regions, as in
    report.json's "volume_audit") and ``report`` (the whole report.json when the audit
    wrote a folder, else None).
    """

    def __init__(self, columns, summary, report=None):
        super().__init__(columns)
        self.summary = summary
        self.report = report

    @property
    def num_rows(self):
        return len(self["frame"]) if "frame" in self else 0

    def mode(self, name):
        """The rows of one mode, as a new AuditTable."""
        import numpy as np
        keep = self["mode"] == name
        if not keep.any():
            raise KeyError(f"mode {name!r} was not audited; audited: {sorted(set(self['mode']))}")
        return AuditTable({k: v[keep] for k, v in self.items()}, self.summary, self.report)

    def to_pandas(self):
        """The table as a pandas.DataFrame (needs pandas: Debian python3-pandas)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the installation
            raise ImportError("AuditTable.to_pandas() needs pandas (Debian: python3-pandas)") from e
        return pd.DataFrame(dict(self))

    def __repr__(self):
        modes = sorted(set(self["mode"])) if "mode" in self else []
        return f"<artimate.AuditTable {self.num_rows} rows, modes {modes}>"


def audit(bundle, modes="all", frames=None, *, out=None, replace=False, threads=0,
          plots=False, vtk=False, progress=None):
    """The tetrahedral volume audit of a bundle (``artimate audit``), as an AuditTable.

    bundle: a Bundle, a bundle folder or a configuration file (.toml, compiled in memory).
    modes: "all", "lbs", "dqs", "corrected" or mode names ("lbs-vp", "dqs-novp",
        "lbs-vp-corrected", ...), as a comma-separated str or a list.
    frames: None (every frame), an int or an iterable of frame indices.
    out: also write the audit folder there (report.json, frames.csv, VTK when vtk=True,
        plots when plots=True, which need a display); None audits in memory only.
    threads: worker threads (0: one per core). progress: callable(stage, fraction).
    Raises InputError for frames out of range or unknown modes, TopologyError for a tongue
    that is not closed, SolverError when TetGen fails.
    """
    columns, summary, report = _artimate._audit(
        bundle, modes, frames, None if out is None else out, replace, threads, plots, vtk, progress)
    import numpy as np
    columns["mode"] = np.asarray(columns["mode"], dtype=str)
    return AuditTable(columns, summary, report)
