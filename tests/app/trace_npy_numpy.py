#!/usr/bin/env python3
"""numpy.load reads `brakelab run`'s trace.npy (sim.trace_format = "npy") to the very doubles of
the same run's trace.csv, one named field per CSV column: the format users load without a parser.

Usage: trace_npy_numpy.py BRAKELAB_BINARY SOURCE_DIR WORK_DIR (exit 0 when every case holds)."""
import csv
import os
import subprocess
import sys

import numpy as np


def run(binary, scene, out, extra):
    subprocess.run([binary, "run", scene, "--out", out, *extra], check=True,
                   stdout=subprocess.DEVNULL)


def main():
    binary, source, work = sys.argv[1:4]
    cases = [("quarter_car", "ecu_1khz.toml", ["--plant", "analytic"]),
             ("car", "car_dry_100kmh.toml", ["--plant", "analytic"])]
    failed = False
    for name, scene, extra in cases:
        path = os.path.join(source, "scenes", scene)
        csv_dir, npy_dir = (os.path.join(work, name + s) for s in ("_csv", "_npy"))
        run(binary, path, csv_dir, extra)
        run(binary, path, npy_dir, extra + ["--set", "sim.trace_format=npy"])
        with open(os.path.join(csv_dir, "trace.csv"), newline="") as f:
            rows = list(csv.reader(f))
        expected = np.array([[float(v) for v in r] for r in rows[1:]])
        trace = np.load(os.path.join(npy_dir, "trace.npy"))
        names = list(trace.dtype.names)
        got = np.stack([trace[n] for n in names], axis=1)
        checks = {
            "column names": names == rows[0],
            "field types": all(trace.dtype[n] == np.dtype("<f8") for n in names),
            "one-dimensional": trace.ndim == 1,
            "values bit for bit": got.shape == expected.shape
            and np.array_equal(got, expected, equal_nan=True),
        }
        for what, ok in checks.items():
            print(f"{name}: {what}: {'ok' if ok else 'FAILED'}")
            failed |= not ok
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
