"""The README's Python example and examples/python/theta_sweep.py run as documented."""
import os
import re
import subprocess
import sys

from conftest import SOURCE_DIR


def run_python(args, cwd):
    import brakelab  # the module under test, wherever PYTHONPATH found it (maybe relative)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [os.path.dirname(os.path.abspath(brakelab.__file__)), env.get("PYTHONPATH", "")])
    return subprocess.run([sys.executable, *args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=300)


def readme_python_example():
    text = (SOURCE_DIR / "README.md").read_text()
    section = text.split("## Use from your project", 1)[1].split("\n## ", 1)[0]
    python = section.split("### Python", 1)[1]
    return re.search(r"```python\n(.*?)```", python, re.S).group(1)


def test_the_readme_python_example_runs_from_the_source_tree():
    code = readme_python_example()
    p = run_python(["-c", code], cwd=SOURCE_DIR)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    # It prints the stopping distance (about 22 m from 20 m/s at θ = 0.9) and the refusal.
    distance = float(lines[0].split()[0])
    assert 15.0 < distance < 30.0
    assert any("vehicle.mas_kg" in line for line in lines)


def test_the_theta_sweep_example_prints_distances_that_fall_as_theta_rises(tmp_path):
    script = SOURCE_DIR / "examples" / "python" / "theta_sweep.py"
    p = run_python([str(script), "--plant", "analytic", "--points", "3"], cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    rows = [line.split() for line in p.stdout.splitlines()[1:]]
    assert [float(r[0]) for r in rows] == [0.5, 0.8, 1.1]
    distances = [float(r[1]) for r in rows]
    assert distances[0] > distances[1] > distances[2]


def python_readme_loop_example():
    text = (SOURCE_DIR / "python" / "README.md").read_text()
    section = text.split("## Controllers in the loop", 1)[1].split("\n## ", 1)[0]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_the_python_readmes_loop_example_runs_from_the_source_tree():
    p = run_python(["-c", python_readme_loop_example()], cwd=SOURCE_DIR)
    assert p.returncode == 0, p.stderr
    quarter, state, car = p.stdout.splitlines()
    # The PI holds the slip near λd: a stop within 10 % of the ideal distance (20 m/s, θ = 0.9).
    assert quarter.startswith("stopped in ")
    ratio = float(re.search(r"ratio ([0-9.]+)", quarter).group(1))
    assert 1.0 <= ratio < 1.1
    assert state.endswith("trace columns: 16")
    assert 30.0 < float(car.split()[1]) < 70.0  # 900/500 N·m per wheel from 100 km/h


def test_the_slip_pid_example_picks_the_candidate_with_the_lowest_mean_slip_error(tmp_path):
    script = SOURCE_DIR / "examples" / "python" / "slip_pid.py"
    p = run_python([str(script), "--plant", "analytic", "--kp", "2000,8000", "--ki", "2e5,3.2e6"],
                   cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    rows = [[float(x) for x in line.split()] for line in lines[1:5]]
    assert [(r[0], r[1]) for r in rows] == [(2000, 2e5), (2000, 3.2e6), (8000, 2e5), (8000, 3.2e6)]
    best = min(rows, key=lambda r: r[-1])
    assert lines[5].startswith(f"best: kp = {best[0]:g} N·m, ki = {best[1]:g} N·m/s")
    # The winner brakes both surfaces without locking, within 10 % of the ideal stop.
    for line in lines[6:8]:
        assert "locked: no" in line
        assert 1.0 <= float(re.search(r"ratio ([0-9.]+)", line).group(1)) < 1.1
    assert not (tmp_path / "slip.png").exists()  # no figure without --out
