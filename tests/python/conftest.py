"""Shared helpers for the Python module's tests (python/README.md).

ctest sets PYTHONPATH to the built module, BRAKELAB_SOURCE_DIR to the source tree and
BRAKELAB_BINARY to the built `brakelab` CLI, which every bit-for-bit comparison runs.
"""
import csv
import importlib.util
import json
import math
import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(
    os.environ.get("BRAKELAB_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
BINARY = os.environ.get("BRAKELAB_BINARY", str(SOURCE_DIR / "build" / "brakelab"))

# Scenes of the tests: the quarter car's 1 kHz ECU tuning (20 m/s, 1e-4 s physics) and the car
# from 100 km/h.
QUARTER = str(SOURCE_DIR / "scenes" / "ecu_1khz.toml")
CAR = str(SOURCE_DIR / "scenes" / "car_dry_100kmh.toml")


def cli(*args, check=True):
    """Runs the `brakelab` CLI; returns the CompletedProcess."""
    p = subprocess.run([BINARY, *map(str, args)], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"brakelab {' '.join(map(str, args))} exited {p.returncode}:\n"
                             f"{p.stdout}{p.stderr}")
    return p


def cli_run(scene, out_dir, plant=None, sets=()):
    """`brakelab run`: returns (summary.json as a dict, trace.csv as {column: [float]})."""
    args = ["run", scene, "--out", out_dir]
    if plant:
        args += ["--plant", plant]
    for s in sets:
        args += ["--set", s]
    cli(*args)
    out = pathlib.Path(out_dir)
    summary = json.loads((out / "summary.json").read_text())
    return summary, read_csv_floats(out / "trace.csv")


def read_csv_floats(path):
    """A CSV of numbers as {column: [float]} in file order ("nan" and "inf" included)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {name: [float(r[j]) for r in body] for j, name in enumerate(header)}


def same_value(ours, theirs):
    """Exact equality of a summary value and its summary.json value (JSON's null stands for a
    non-finite number; a bool must be a bool on both sides)."""
    if isinstance(ours, float) and not math.isfinite(ours):
        return theirs is None
    if isinstance(ours, bool) or isinstance(theirs, bool):
        return ours is theirs
    return ours == theirs


def slip_pid_class():
    """examples/python/slip_pid.py's SlipPid: the Python twin of controller.type = "pid"."""
    path = SOURCE_DIR / "examples" / "python" / "slip_pid.py"
    spec = importlib.util.spec_from_file_location("slip_pid", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.SlipPid


@pytest.fixture(scope="session")
def brakelab():
    import brakelab as module  # noqa: PLC0415: from PYTHONPATH, after the fixtures' imports
    return module
