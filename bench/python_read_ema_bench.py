#!/usr/bin/env python3
"""Python API cost of reading EMA: artimate.read_ema(path).positions against the C++ reader
alone (artimate.read_ema without touching an array), on a 60 s AG501 file (16 coils, 250 Hz).

    PYTHONPATH=build/python /usr/bin/python3 bench/python_read_ema_bench.py
"""
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import artimate


def best(f, n=15):
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def main():
    frames, coils = 60 * 250, 16
    rng = np.random.default_rng(1)
    rec = artimate.Recording([f"S{i}" for i in range(coils)], rng.normal(0, 30, size=(frames, coils, 3)), 250.0)
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "long.pos"
        artimate.write_ema(rec, path)
        artimate.read_ema(path)
        cpp = best(lambda: artimate.read_ema(path))
        py = best(lambda: artimate.read_ema(path).positions)
        size = path.stat().st_size
    print(f"60 s AG501 ({size} bytes): C++ read {cpp * 1e3:.2f} ms, "
          f"read_ema + positions {py * 1e3:.2f} ms, ratio {py / cpp:.2f} (goal <= 1.5)")
    return 0 if py <= 1.5 * cpp else 1


if __name__ == "__main__":
    sys.exit(main())
