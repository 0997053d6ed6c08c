#!/usr/bin/env python3
"""Step overhead of a controller in the loop: the car at 1 kHz, a Python PID against the C++ one.

Every variant is one whole stop of scenes/car_dry_100kmh.toml (1 ms physics and control steps,
about 2 530 control periods) with controller.type = "pid" at its default gains, timed from the
scene's load to the finished result, in this process:

  cpp_pid         brakelab.run(scene)                          the C++ PID (the baseline)
  python_pid      brakelab.run(scene, controller=SlipPid(...)) examples/python/slip_pid.py's PID
  step_pid        Simulation.step(pid(obs)) in a Python loop   the same PID, Gymnasium-style
  cpp_constant    brakelab.run(scene) with a constant torque   (step_constant's baseline)
  step_constant   Simulation.step(the same torques)            the stepping cost with no controller

The variants run interleaved, `--repeats` times each; the table gives the median wall time with
the spread (min–max), the wall time per control period, the real-time factor (simulated time /
wall time) and the ratio to cpp_pid (cpp_constant for step_constant), then the same by the
process's CPU time, which other processes on a shared machine disturb less. Both PIDs make the same run
bit for bit (tests/python/test_controller_loop.py), so the difference is the loop's overhead.

    PYTHONPATH=build/python python3 python/step_overhead.py --repeats 7
"""
import argparse
import importlib.util
import pathlib
import statistics
import time

import brakelab

ROOT = pathlib.Path(__file__).resolve().parents[1]
SCENE = str(ROOT / "scenes" / "car_dry_100kmh.toml")
PID = {"controller.type": "pid"}
FRONT_NM, REAR_NM = 900.0, 500.0
CONSTANT = {"controller.type": "constant", "controller.torque_nm": FRONT_NM,
            "controller.rear_torque_nm": REAR_NM}


def slip_pid_class():
    spec = importlib.util.spec_from_file_location(
        "slip_pid", ROOT / "examples" / "python" / "slip_pid.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.SlipPid


SlipPid = slip_pid_class()


# Each variant: set-up (untimed) returning the timed whole run, which returns the summary.
def cpp(plant, sets):
    return lambda: brakelab.run(SCENE, plant=plant, set=sets).summary


def python_pid(plant):
    pid = SlipPid(brakelab.Simulation(SCENE, plant=plant, set=PID), signals=False)
    return lambda: brakelab.run(SCENE, plant=plant, set=PID, controller=pid).summary


def step_pid(plant):
    pid = SlipPid(brakelab.Simulation(SCENE, plant=plant, set=PID), signals=False)

    def run():
        sim = brakelab.Simulation(SCENE, plant=plant, set=PID)
        obs, _ = sim.reset()
        while not sim.done:
            obs, _, _, _, _ = sim.step(pid(obs))
        return sim.summary()
    return run


def step_constant(plant):
    command = [FRONT_NM, FRONT_NM, REAR_NM, REAR_NM]

    def run():
        sim = brakelab.Simulation(SCENE, plant=plant, set=CONSTANT)
        sim.reset()
        while not sim.done:
            sim.step(command)
        return sim.summary()
    return run


VARIANTS = {
    "cpp_pid": (lambda p: cpp(p, PID), None),
    "python_pid": (python_pid, "cpp_pid"),
    "step_pid": (step_pid, "cpp_pid"),
    "cpp_constant": (lambda p: cpp(p, CONSTANT), None),
    "step_constant": (step_constant, "cpp_constant"),
}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plant", action="append", choices=["analytic", "bullet"],
                    help="repeatable; default both")
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    for plant in args.plant or ["analytic", "bullet"]:
        walls = {name: [] for name in VARIANTS}
        cpus = {name: [] for name in VARIANTS}
        summaries = {}
        for _ in range(args.repeats):
            for name, (setup, _) in VARIANTS.items():
                run = setup(plant)  # a fresh PID each time: SlipPid keeps its state
                t0, c0 = time.perf_counter(), time.process_time()
                summaries[name] = run()
                walls[name].append(time.perf_counter() - t0)
                cpus[name].append(time.process_time() - c0)
        print(f"{plant} plant, {args.repeats} repeats: median wall time [min, max] and per "
              "control period, the real-time factor by it, the ratio to the variant's baseline; "
              "the same by CPU time")
        for name, (_, baseline) in VARIANTS.items():
            s = summaries[name]
            periods = s["physics_steps"]  # the scene's control period is its physics step
            w, c = statistics.median(walls[name]), statistics.median(cpus[name])
            ratio = w / statistics.median(walls[baseline]) if baseline else 1.0
            cpu_ratio = c / statistics.median(cpus[baseline]) if baseline else 1.0
            print(f"  {name:14s} {w * 1e3:6.1f} ms [{min(walls[name]) * 1e3:5.1f}, "
                  f"{max(walls[name]) * 1e3:5.1f}] {w / periods * 1e6:5.1f} µs "
                  f"{s['stopping_time_s'] / w:5.1f} × real time {ratio:4.2f} × | "
                  f"CPU {c / periods * 1e6:5.1f} µs {s['stopping_time_s'] / c:5.1f} × {cpu_ratio:4.2f} ×")

if __name__ == "__main__":
    main()
