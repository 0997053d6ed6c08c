"""The GIL is released while a run steps."""
import os
import subprocess
import sys
import threading

import numpy as np
import pytest

from conftest import CAR, QUARTER


def test_two_runs_in_two_threads_both_finish_with_the_sequential_results(brakelab):
    thetas = (0.7, 0.9)
    alone = [brakelab.run(QUARTER, plant="analytic", set={"tire.theta": t}) for t in thetas]
    results = [None, None]

    def work(i):
        results[i] = brakelab.run(QUARTER, plant="analytic", set={"tire.theta": thetas[i]})

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(alone, results):
        assert b is not None
        assert a.summary["stopping_distance_m"] == b.summary["stopping_distance_m"]
        np.testing.assert_array_equal(a.trace_block, b.trace_block)


def test_two_bullet_runs_in_two_threads_both_finish_with_the_sequential_results(brakelab):
    alone = brakelab.run(QUARTER, plant="bullet")
    results = [None, None]

    def work(i):
        results[i] = brakelab.run(QUARTER, plant="bullet")

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in results:
        np.testing.assert_array_equal(alone.trace_block, r.trace_block)


def ticks_during(call):
    """Runs call() while another thread counts; returns (call's value, the count meanwhile).

    With a 2 s switch interval (the call takes a fraction of it), a thread that holds the GIL
    keeps it for the whole call: had the call held it, the counting thread could not count once.
    """
    ticks = [0]
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            ticks[0] += 1

    old = sys.getswitchinterval()
    sys.setswitchinterval(2.0)
    t = threading.Thread(target=spin)
    t.start()
    try:
        before = ticks[0]
        value = call()
        after = ticks[0]
    finally:
        stop.set()
        t.join()
        sys.setswitchinterval(old)
    return value, after - before


def test_a_python_thread_makes_progress_while_a_run_steps(brakelab):
    r, ticks = ticks_during(lambda: brakelab.run(QUARTER, plant="bullet"))
    assert r.summary["stopped"]
    assert ticks > 0


# Each thread's first call in a fresh interpreter: numpy is not imported yet, so the module's
# lazy initialisations (NumPy's C API among them) all happen while several threads race for them.
FRESH_THREADS = """
import sys, threading
import brakelab
scenes = sys.argv[1:3]
results = {}
def work(name, scene, plant):
    results[name] = brakelab.run(scene, plant=plant).summary["stopped"]
threads = [threading.Thread(target=work, args=(f"{plant}{i}", scenes[i % 2], plant))
           for plant in ("analytic", "bullet") for i in range(2)]
for t in threads:
    t.start()
for t in threads:
    t.join()
print(sorted(results.items()))
"""


def test_four_threads_at_once_on_both_plants_in_a_fresh_interpreter_all_finish():
    env = dict(os.environ)
    p = subprocess.run([sys.executable, "-c", FRESH_THREADS, QUARTER, CAR], env=env,
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == str(sorted(
        (f"{plant}{i}", True) for plant in ("analytic", "bullet") for i in range(2))), p.stdout


# Simulations stepped from Python (python/README.md, "Controllers in the loop").

def step_to_the_end(brakelab, scene, plant, command):
    sim = brakelab.Simulation(scene, plant=plant)
    while not sim.done:
        sim.step(command)
    return sim.result().trace_block


def test_simulations_stepped_in_four_threads_at_once_give_their_results_alone(brakelab):
    cases = [(QUARTER, "bullet", 900.0), (QUARTER, "analytic", 1100.0),
             (CAR, "bullet", [900.0, 900.0, 500.0, 500.0]),
             (CAR, "analytic", [800.0, 800.0, 400.0, 400.0])]
    alone = [step_to_the_end(brakelab, *c) for c in cases]
    results = [None] * len(cases)

    def work(i):
        results[i] = step_to_the_end(brakelab, *cases[i])

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(cases))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(alone, results):
        assert b is not None
        np.testing.assert_array_equal(a, b)


def test_a_python_thread_makes_progress_while_a_simulation_steps(brakelab):
    # One step of 1 s (10 000 Bullet steps), long enough for the counting thread to wake.
    sim = brakelab.Simulation(QUARTER, plant="bullet",
                              set={"sim.control_period_s": 1.0, "sim.output_period_s": 1.0})
    (obs, *_), ticks = ticks_during(lambda: sim.step(500.0))
    assert obs["t_s"] == pytest.approx(1.0)
    assert ticks > 0


def test_a_second_call_on_a_simulation_in_use_raises_instead_of_racing_it(brakelab):
    # The command's conversion runs inside step: a call it makes on the same simulation meets the
    # guard a second thread's call would meet.
    sim = brakelab.Simulation(QUARTER, plant="analytic")
    raised = []

    class Command:
        def __array__(self, dtype=None):
            try:
                sim.state()
            except RuntimeError as e:
                raised.append(str(e))
            return np.array(500.0)

    sim.step(Command())
    assert raised and "another thread is using this Simulation" in raised[0]
    assert sim.time > 0.0  # the step itself went on
