"""Controllers in the loop: a Python controller that computes what a built-in one computes gives
the CLI's run bit for bit, on both vehicles and both plants (python/README.md, "Controllers in
the loop")."""
import math

import numpy as np
import pytest

from conftest import CAR, QUARTER, SOURCE_DIR, cli_run, same_value, slip_pid_class

PLANTS = ("analytic", "bullet")
VEHICLES = {"quarter_car": QUARTER, "car": CAR}
FRONT_NM, REAR_NM = 900.0, 500.0  # the car's rear axle: controller.rear_torque_nm
PID_SETS = {"controller.type": "pid", "controller.pid.kp": 6000.0, "controller.pid.ki": 1.5e5,
            "controller.pid.kd": 2.0, "controller.pid.slip_rate_filter_s": 0.004}


def cli_sets(sets):
    """The same overrides as `--set key=value` text."""
    return [f"{k}={v!r}" if not isinstance(v, str) else f'{k}="{v}"' for k, v in sets.items()]


def constant_sets(vehicle):
    sets = {"controller.type": "constant", "controller.torque_nm": FRONT_NM}
    if vehicle == "car":
        sets["controller.rear_torque_nm"] = REAR_NM
    return sets


def constant_controller(sim):
    command = FRONT_NM if sim.wheels == 1 else [FRONT_NM, FRONT_NM, REAR_NM, REAR_NM]
    return lambda obs: command


def pid_controller(sim):
    return slip_pid_class()(sim, kp=PID_SETS["controller.pid.kp"], ki=PID_SETS["controller.pid.ki"],
                            kd=PID_SETS["controller.pid.kd"],
                            slip_rate_filter_s=PID_SETS["controller.pid.slip_rate_filter_s"])


CONTROLLERS = {"constant": (constant_sets, constant_controller),
               "pid": (lambda vehicle: PID_SETS, pid_controller)}


def expect_the_clis_run(brakelab, result, scene, plant, sets, tmp_path):
    """The result's trace equals trace.csv and its summary summary.json, every deterministic
    metric but the controller's name."""
    summary, trace = cli_run(scene, tmp_path, plant=plant, sets=cli_sets(sets))
    assert list(result.trace) == list(trace)
    assert len(trace["t_s"]) > 100
    for name, values in trace.items():
        np.testing.assert_array_equal(result.trace[name], np.array(values), err_msg=name)
    car = result.summary["vehicle"] == "car"
    names = [m["name"] for m in brakelab.metrics()
             if m["deterministic"] and m["car" if car else "quarter_car"]]
    for name in names:
        if name == "controller":
            assert result.summary[name] == "external" and summary[name] != "external"
        else:
            assert same_value(result.summary[name], summary[name]), name
    for ours, theirs in zip(result.summary.get("wheels", []), summary.get("wheels", [])):
        for k in ours:
            assert same_value(ours[k], theirs[k]), k
    assert result.summary["stopped"]


@pytest.mark.parametrize("plant", PLANTS)
@pytest.mark.parametrize("vehicle", VEHICLES)
@pytest.mark.parametrize("controller", CONTROLLERS)
def test_a_python_controller_reproducing_a_built_in_one_gives_the_clis_run_bit_for_bit(
        brakelab, tmp_path, controller, vehicle, plant):
    sets_of, make = CONTROLLERS[controller]
    sets, scene = sets_of(vehicle), VEHICLES[vehicle]
    sim = brakelab.Simulation(scene, plant=plant, set=sets)
    result = brakelab.run(scene, plant=plant, set=sets, controller=make(sim))
    expect_the_clis_run(brakelab, result, scene, plant, sets, tmp_path)


def test_the_python_pid_on_the_ecus_sensors_gives_the_clis_run_bit_for_bit(brakelab, tmp_path):
    # sensors.oracle = false: the observation is the tone-wheel sensor's ω and the estimator's v.
    scene = str(SOURCE_DIR / "scenes" / "ecu_tonewheel_dry_asphalt_20.toml")
    sim = brakelab.Simulation(scene, plant="analytic", set=PID_SETS)
    result = brakelab.run(scene, plant="analytic", set=PID_SETS, controller=pid_controller(sim))
    expect_the_clis_run(brakelab, result, scene, "analytic", PID_SETS, tmp_path)


def test_stepping_by_hand_gives_the_run_of_the_callable(brakelab):
    sim = brakelab.Simulation(CAR, plant="analytic", set=PID_SETS)
    pid = pid_controller(sim)
    obs, _ = sim.reset()
    while not sim.done:
        command, signals = pid(obs)
        obs, *_ = sim.step(command, diagnostics=signals)
    by_callable = brakelab.run(CAR, plant="analytic", set=PID_SETS, controller=pid_controller(sim))
    np.testing.assert_array_equal(sim.result().trace_block, by_callable.trace_block)
    assert sim.summary()["stopping_distance_m"] == by_callable.summary["stopping_distance_m"]


def test_a_controller_without_diagnostics_leaves_the_internal_signal_columns_nan(brakelab):
    sim = brakelab.Simulation(QUARTER, plant="analytic", set=PID_SETS)
    pid = slip_pid_class()(sim, signals=False)
    r = brakelab.run(QUARTER, plant="analytic", controller=pid)
    for column in ("slip_rate_est", "theta_hat", "d_hat", "d_actual"):
        assert np.isnan(r.trace[column]).all(), column
    assert np.isfinite(r.trace["slip"]).all()


def test_the_command_is_the_actuators_demand_so_its_lag_shapes_the_applied_torque(brakelab):
    # A first-order brake lag τ: a constant demand T reaches T (1 − e^(−t/τ)) at the wheel.
    tau = 0.02
    no_ripple = {"brake.lag_s": tau, "disturbance.brake_torque_amplitude_nm": 0.0}
    sim = brakelab.Simulation(QUARTER, plant="analytic", set=no_ripple)
    for _ in range(20):  # 20 ms
        obs, *_ = sim.step(1000.0)
    assert math.isclose(obs["brake_torque_nm"], 1000.0 * (1.0 - math.exp(-0.02 / tau)),
                        rel_tol=1e-9)
    assert math.isclose(sim.state()["brake_torque_nm"], obs["brake_torque_nm"], rel_tol=1e-12)


def test_the_tuned_python_pid_holds_slip_near_the_reference_without_locking(brakelab):
    # Physics, not bookkeeping: at λd = 0.1 the quarter car stops within 10 % of the ideal stop.
    sim = brakelab.Simulation(QUARTER, plant="analytic")
    r = brakelab.run(QUARTER, plant="analytic",
                     controller=slip_pid_class()(sim, kp=8000.0, ki=8.0e5))
    s = r.summary
    assert s["stopped"] and not s["wheel_locked"]
    assert 1.0 <= s["distance_ratio"] < 1.1
    assert s["slip_rms_error"] < 0.01
