"""brakelab.Simulation: Gymnasium's reset/step conventions checked by hand (gymnasium itself is
not imported: Debian does not ship it), the observation and state, the rewards, and the refusals
(python/README.md, "Controllers in the loop")."""
import math

import numpy as np
import pytest

from conftest import CAR, QUARTER, SOURCE_DIR

SENSORS = str(SOURCE_DIR / "scenes" / "ecu_sensors_ice_20.toml")  # noisy ECU sensors, seed 1


def run_out(sim, command=1000.0):
    """Steps `sim` to its end with one command; returns the five values of every step."""
    steps = []
    while not sim.done:
        steps.append(sim.step(command))
    return steps


# Gymnasium's conventions ---------------------------------------------------------------------

def test_reset_returns_the_observation_and_an_info_dict(brakelab):
    sim = brakelab.Simulation(QUARTER, plant="analytic")
    out = sim.reset()
    assert isinstance(out, tuple) and len(out) == 2
    obs, info = out
    assert isinstance(obs, dict) and isinstance(info, dict)
    assert info["t_s"] == 0.0 and obs["t_s"] == 0.0


def test_step_returns_observation_reward_terminated_truncated_and_info(brakelab):
    sim = brakelab.Simulation(QUARTER, plant="analytic")
    sim.reset()
    out = sim.step(500.0)
    assert isinstance(out, tuple) and len(out) == 5
    obs, reward, terminated, truncated, info = out
    assert isinstance(obs, dict)
    assert type(reward) is float and reward == 0.0  # no reward asked for
    assert terminated is False and truncated is False
    assert isinstance(info, dict) and info["t_s"] == pytest.approx(sim.control_period_s)


def test_a_stop_terminates_on_the_last_step_and_never_truncates(brakelab):
    sim = brakelab.Simulation(QUARTER, plant="analytic")
    steps = run_out(sim)
    assert [s[2] for s in steps[:-1]] == [False] * (len(steps) - 1)
    assert steps[-1][2] is True and not any(s[3] for s in steps)
    assert steps[-1][4]["end_reason"] == "stopped"
    assert sim.state()["v_mps"] <= 0.5  # sim.stop_speed_mps


def test_the_time_limit_truncates_and_does_not_terminate(brakelab):
    sim = brakelab.Simulation(QUARTER, plant="analytic", set={"sim.max_time_s": 0.05})
    steps = run_out(sim)
    assert len(steps) == 50  # 1 ms control periods
    assert steps[-1][3] is True and steps[-1][2] is False
    assert steps[-1][4]["end_reason"] == "max_time"
    assert sim.time == pytest.approx(0.05, abs=1e-12)


def test_each_step_advances_one_control_period(brakelab):
    sim = brakelab.Simulation(CAR, plant="analytic")
    times = [sim.step([800.0] * 4)[0]["t_s"] for _ in range(5)]
    assert np.allclose(np.diff(times), sim.control_period_s, rtol=0, atol=1e-12)
    assert sim.time == times[-1]


def test_reset_starts_the_same_episode_again_bit_for_bit(brakelab):
    sim = brakelab.Simulation(QUARTER, plant="bullet")
    first = [s[0]["omega_radps"] for s in run_out(sim)]
    trace = sim.result().trace_block.copy()
    obs, _ = sim.reset()
    assert not sim.done and sim.time == 0.0 and obs["t_s"] == 0.0
    second = [s[0]["omega_radps"] for s in run_out(sim)]
    assert first == second
    np.testing.assert_array_equal(sim.result().trace_block, trace)


def test_a_seed_is_the_sensor_noises_seed(brakelab):
    sim = brakelab.Simulation(SENSORS, plant="analytic", set={"sim.max_time_s": 0.3})
    sim.reset(seed=7)
    run_out(sim, 300.0)
    seeded = sim.result().trace["v_est_mps"].copy()
    scene_key = brakelab.Simulation(SENSORS, plant="analytic",
                                    set={"sim.max_time_s": 0.3, "sensors.seed": 7})
    run_out(scene_key, 300.0)
    np.testing.assert_array_equal(seeded, scene_key.result().trace["v_est_mps"])
    sim.reset(seed=8)
    run_out(sim, 300.0)
    assert not np.array_equal(seeded, sim.result().trace["v_est_mps"])


def test_without_a_reward_every_reward_is_zero(brakelab):
    sim = brakelab.Simulation(QUARTER, plant="analytic")
    assert sim.reward is None
    assert {s[1] for s in run_out(sim)} == {0.0}


def test_the_slip_error_rewards_sum_to_the_summarys_slip_rms_error(brakelab):
    # r_k = −∫_period (λ − λd)² dt / Ts (mean over the wheels): Σ r_k = −rms² · window / Ts.
    for scene, command in ((QUARTER, 1000.0), (CAR, [900.0, 900.0, 500.0, 500.0])):
        sim = brakelab.Simulation(scene, plant="analytic", reward="slip_error")
        rewards = [s[1] for s in run_out(sim, command)]
        s = sim.summary()
        assert all(r <= 0.0 for r in rewards)
        expected = -s["slip_rms_error"] ** 2 * s["metrics_window_s"] / sim.control_period_s
        assert math.isclose(sum(rewards), expected, rel_tol=1e-9), scene


def test_the_stopping_distance_reward_comes_once_at_the_end(brakelab):
    sim = brakelab.Simulation(QUARTER, plant="analytic", reward="stopping_distance")
    rewards = [s[1] for s in run_out(sim)]
    assert set(rewards[:-1]) == {0.0}
    assert rewards[-1] == -sim.summary()["stopping_distance_m"] < 0.0


# Observation and state -----------------------------------------------------------------------

def test_the_observation_under_the_oracle_is_the_true_state(brakelab):
    sim = brakelab.Simulation(QUARTER, plant="bullet")
    for _ in range(30):
        obs, *_ = sim.step(800.0)
    s = sim.state()
    for key in ("t_s", "omega_radps", "v_mps"):
        assert obs[key] == s[key], key
    assert set(obs) == {"t_s", "omega_radps", "v_mps", "brake_torque_nm", "slip_ref",
                        "slip_ref_rate", "slip_ref_accel", "held"}
    assert obs["held"] == 0.0  # the oracle never holds a brake: it needs no re-anchoring


def test_the_observation_under_ecu_sensors_is_the_sensors_reading_not_the_truth(brakelab):
    sim = brakelab.Simulation(SENSORS, plant="analytic")
    errors = []
    for _ in range(200):
        obs, *_ = sim.step(300.0)
        s = sim.state()
        errors.append((obs["omega_radps"] - s["omega_radps"], obs["v_mps"] - s["v_mps"]))
    errors = np.array(errors)
    assert np.count_nonzero(errors) > 0  # noise, teeth and the estimator
    assert np.abs(errors[:, 1]).max() < 0.5  # v̂ tracks v to within 0.5 m/s on ice


def test_the_cars_observation_and_state_give_each_wheel_in_fl_fr_rl_rr_order(brakelab):
    # Under the oracle ECU (the scene's own sensors would read the tone wheels instead).
    sim = brakelab.Simulation(CAR, plant="analytic",
                              set={"road.right_surface": "ice", "sensors.oracle": True})
    assert sim.wheels == 4
    for _ in range(100):
        obs, *_ = sim.step([1200.0] * 4)
    assert isinstance(obs["t_s"], float)
    assert obs["omega_radps"].shape == (4,) and obs["omega_radps"].dtype == np.float64
    s = sim.state()
    np.testing.assert_array_equal(obs["omega_radps"], s["omega_radps"])
    np.testing.assert_array_equal(obs["v_mps"], s["hub_speed_mps"])
    # The right-hand wheels on ice: their slip runs away from the dry left's under one torque.
    assert s["slip"][1] > s["slip"][0] and s["slip"][3] > s["slip"][2]
    assert s["mu_max"][1] < s["mu_max"][0]


def test_the_model_is_the_built_in_controllers_nominal_model(brakelab):
    sim = brakelab.Simulation(QUARTER, plant="analytic")
    # scenes/ecu_1khz.toml: controller.model_wheel_inertia_kgm2 = 0.715, radius 0.33 m.
    assert sim.model["wheel_inertia_kgm2"] == 0.715 and sim.model["wheel_radius_m"] == 0.33
    car = brakelab.Simulation(CAR, plant="analytic")
    # Each wheel its own quarter: the front wheels carry more of the static load.
    assert car.model["normal_load_n"].shape == (4,)
    assert car.model["normal_load_n"][0] > car.model["normal_load_n"][2]


def test_the_trace_while_running_is_the_rows_so_far_and_then_the_finished_runs(brakelab):
    sim = brakelab.Simulation(QUARTER, plant="analytic")
    for _ in range(10):
        sim.step(800.0)
    partial = sim.trace
    assert len(partial["t_s"]) == 11 and partial["t_s"][-1] == pytest.approx(0.01)
    run_out(sim)
    np.testing.assert_array_equal(sim.trace["t_s"][:11], partial["t_s"])
    assert sim.trace["t_s"].base is not None  # the finished run's arrays are views, not copies


# Refusals ------------------------------------------------------------------------------------

def test_a_command_of_the_wrong_shape_is_a_value_error_naming_the_shape(brakelab):
    car = brakelab.Simulation(CAR, plant="analytic")
    with pytest.raises(ValueError, match=r"command: expected 4 brake torques .*got shape \(3,\)"):
        car.step([1.0, 2.0, 3.0])
    quarter = brakelab.Simulation(QUARTER, plant="analytic")
    with pytest.raises(ValueError, match=r"command: expected a brake torque .*got shape \(2,\)"):
        quarter.step(np.array([1.0, 2.0]))


def test_a_nan_command_is_a_value_error_naming_the_wheel(brakelab):
    car = brakelab.Simulation(CAR, plant="analytic")
    with pytest.raises(ValueError, match=r"^command\[fr\]: expected a brake torque in \[0, 3000\]"
                                         r" N·m \(brake.max_torque_nm\), got nan$"):
        car.step([100.0, math.nan, 100.0, 100.0])


def test_a_command_out_of_range_is_a_value_error_naming_the_wheel_and_steps_nothing(brakelab):
    car = brakelab.Simulation(CAR, plant="analytic")
    with pytest.raises(ValueError, match=r"^command\[rl\]: .* got -1$"):
        car.step([100.0, 100.0, -1.0, 100.0])
    with pytest.raises(ValueError, match=r"^command: .*\[0, 3000\] .* got 3001$"):
        brakelab.Simulation(QUARTER, plant="analytic").step(3001.0)
    assert car.time == 0.0


def test_a_command_that_is_not_numbers_is_a_type_error(brakelab):
    sim = brakelab.Simulation(QUARTER, plant="analytic")
    for bad in ("1000", None, True, {"fl": 1.0}):
        with pytest.raises(TypeError, match="command: expected a brake torque"):
            sim.step(bad)


def test_stepping_a_finished_simulation_raises(brakelab):
    sim = brakelab.Simulation(QUARTER, plant="analytic")
    run_out(sim)
    with pytest.raises(RuntimeError, match=r"the run has ended \(stopped at t = .*reset\(\)"):
        sim.step(1000.0)


def test_the_summary_of_an_unfinished_run_raises(brakelab):
    sim = brakelab.Simulation(QUARTER, plant="analytic")
    with pytest.raises(RuntimeError, match="the run has not ended"):
        sim.summary()


def test_unknown_rewards_diagnostics_and_seeds_are_refused(brakelab):
    with pytest.raises(ValueError, match="reward: expected None, 'slip_error' or"):
        brakelab.Simulation(QUARTER, reward="distance")
    sim = brakelab.Simulation(QUARTER, plant="analytic")
    with pytest.raises(ValueError, match="diagnostics: unknown signal 'slipp'; expected one of"):
        sim.step(100.0, diagnostics={"slipp": 0.1})
    with pytest.raises(TypeError, match="seed: expected None or an int"):
        sim.reset(seed="7")
    with pytest.raises(brakelab.SceneError):
        sim.reset(seed=-1)


def test_run_refuses_a_controller_that_is_not_callable(brakelab):
    with pytest.raises(TypeError, match="controller: expected a callable"):
        brakelab.run(QUARTER, controller=1000.0)


def test_an_exception_in_the_controller_reaches_the_caller_unchanged(brakelab):
    class Stop(Exception):
        pass

    def controller(obs):
        if obs["t_s"] > 0.01:
            raise Stop("enough")
        return 500.0

    with pytest.raises(Stop, match="enough"):
        brakelab.run(QUARTER, plant="analytic", controller=controller)


def test_reset_takes_gymnasiums_options_only_empty(brakelab):
    sim = brakelab.Simulation(QUARTER, plant="analytic")
    obs, info = sim.reset(seed=None, options={})
    assert obs["t_s"] == 0.0
    with pytest.raises(ValueError, match="options: expected None or an empty dict"):
        sim.reset(options={"noise": 0.1})


def test_a_refused_seed_leaves_the_simulation_as_it_was(brakelab):
    sim = brakelab.Simulation(SENSORS, plant="analytic", set={"sim.max_time_s": 0.2})
    sim.reset(seed=3)
    run_out(sim, 300.0)
    three = sim.result().trace_block.copy()
    with pytest.raises(brakelab.SceneError):
        sim.reset(seed=-1)
    sim.reset()  # still seed 3
    run_out(sim, 300.0)
    np.testing.assert_array_equal(sim.result().trace_block, three)
