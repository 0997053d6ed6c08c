#!/usr/bin/env python3
"""Tunes a slip PID written in Python on two surfaces, with the controller in the loop.

Each candidate (kp, ki) brakes the quarter car of scenes/ecu_1khz.toml (1 kHz control) once on
each surface, a brakelab.Simulation stepped with the PID's torque every control period
(python/README.md, "Controllers in the loop"); the gains with the lowest mean slip RMS error
win. It prints every candidate and the winner's stops, and plots the winner's slip against λd
on both surfaces when matplotlib is installed and --out is given.

    PYTHONPATH=build/python python3 examples/python/slip_pid.py --plant analytic --out slip.png
"""
import argparse
import itertools
import math
import pathlib

import brakelab

ROOT = pathlib.Path(__file__).resolve().parents[2]


class SlipPid:
    """The slip PID of controller/baselines.h (`controller.type = "pid"`), in Python.

    Per wheel: λ = (v − ωR)/max(|v|, v_floor), x2 the slip rate (a backward difference low-passed
    with time constant τ), e = λd − λ, Tb = clamp(kp e + I − kd x2, 0, Tmax), and I += ki e Ts
    unless the output is saturated in the direction e pushes it, I clamped to [−Tmax, 2 Tmax].
    The operations are the C++ controller's, in its order, on the same doubles, so with the
    scene's gains it reproduces `controller.type = "pid"` bit for bit (tests/python/
    test_controller_loop.py). R and v_floor are the controller's nominal model (Simulation.model),
    Tmax brake.max_torque_nm, Ts the control period.

    Called with an observation, it returns the brake torque per wheel (a float on the quarter
    car, a list of four on the car) and, with signals=True, the diagnostics the trace records
    (its slip and slip-rate estimate, the trace's slip_rate_est column).
    """

    def __init__(self, sim, kp=8000.0, ki=2.0e5, kd=0.0, slip_rate_filter_s=0.005,
                 signals=True):
        model = sim.model
        self.wheels = sim.wheels
        self.radius = self._per_wheel(model["wheel_radius_m"])
        self.floor = self._per_wheel(model["slip_speed_floor_mps"])
        self.max_nm = sim.max_torque_nm
        self.ts = sim.control_period_s
        self.kp, self.ki, self.kd = kp, ki, kd
        self.tau = slip_rate_filter_s
        self.decay = math.exp(-self.ts / self.tau) if self.tau > 0.0 else 0.0
        self.signals = signals
        self.reset()

    def _per_wheel(self, value):
        return [float(value)] if self.wheels == 1 else [float(x) for x in value]

    def reset(self):
        self.integral = [0.0] * self.wheels
        self.rate = [0.0] * self.wheels
        self.last_slip = None
        self.out, self.slips = [0.0] * self.wheels, [0.0] * self.wheels

    def __call__(self, obs):
        if self.wheels == 1:
            v, omega, ref = [obs["v_mps"]], [obs["omega_radps"]], [obs["slip_ref"]]
            held = [obs["held"]]
        else:
            v, omega = obs["v_mps"].tolist(), obs["omega_radps"].tolist()
            ref = obs["slip_ref"].tolist()
            held = obs["held"].tolist()
        first = self.last_slip is None
        if first:
            self.last_slip = [0.0] * self.wheels
        out, slips = self.out, self.slips
        for i in range(self.wheels):
            if held[i]:
                continue  # the ECU holds this brake: paused, as the C++ controllers are
            slip = (v[i] - omega[i] * self.radius[i]) / max(abs(v[i]), self.floor[i])
            if first:
                rate = 0.0
            else:
                raw = (slip - self.last_slip[i]) / self.ts
                rate = raw + (self.rate[i] - raw) * self.decay if self.tau > 0.0 else raw
            self.last_slip[i], self.rate[i], slips[i] = slip, rate, slip
            e = ref[i] - slip
            unsat = self.kp * e + self.integral[i] - self.kd * rate
            out[i] = min(max(unsat, 0.0), self.max_nm)
            high = unsat >= self.max_nm and e > 0.0
            low = unsat <= 0.0 and e < 0.0
            if not high and not low:
                self.integral[i] += self.ki * e * self.ts
            self.integral[i] = min(max(self.integral[i], -self.max_nm), 2.0 * self.max_nm)
        command = out[0] if self.wheels == 1 else list(out)
        if not self.signals:
            return command
        if self.wheels == 1:
            return command, {"slip": slips[0], "slip_rate": self.rate[0]}
        return command, {"slip": list(slips), "slip_rate": list(self.rate)}


def run_pid(scene, plant, surface, kp, ki):
    """One stop on `surface` with the Python PID in the loop, period by period: the Result."""
    sim = brakelab.Simulation(scene, plant=plant, set={"road.surface": surface})
    pid = SlipPid(sim, kp=kp, ki=ki)
    obs, _ = sim.reset()
    while not sim.done:
        command, signals = pid(obs)
        obs, _, _, _, _ = sim.step(command, diagnostics=signals)
    return sim.result()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default=str(ROOT / "scenes" / "ecu_1khz.toml"))
    ap.add_argument("--plant", default="bullet", choices=["bullet", "analytic"])
    ap.add_argument("--surfaces", default="dry_asphalt,snow",
                    help="two road.surface presets, comma-separated")
    ap.add_argument("--kp", default="2000,4000,8000,16000",
                    help="candidate kp [N·m], comma-separated")
    ap.add_argument("--ki", default="2e5,8e5,3.2e6", help="candidate ki [N·m/s], comma-separated")
    ap.add_argument("--out", help="figure file (PNG) of the winner's slip; needs matplotlib")
    args = ap.parse_args()
    surfaces = args.surfaces.split(",")
    kps = [float(x) for x in args.kp.split(",")]
    kis = [float(x) for x in args.ki.split(",")]

    print(f"{'kp':>8} {'ki':>8} " + " ".join(f"{s:>14}" for s in surfaces) + f" {'mean':>9}")
    best = None
    for kp, ki in itertools.product(kps, kis):
        rms = [run_pid(args.scene, args.plant, s, kp, ki).summary["slip_rms_error"]
               for s in surfaces]
        mean = sum(rms) / len(rms)
        print(f"{kp:8g} {ki:8g} " + " ".join(f"{r:14.5f}" for r in rms) + f" {mean:9.5f}")
        if best is None or mean < best[2]:
            best = (kp, ki, mean)
    kp, ki, mean = best
    print(f"best: kp = {kp:g} N·m, ki = {ki:g} N·m/s, mean slip RMS error {mean:.5f}")
    results = {s: run_pid(args.scene, args.plant, s, kp, ki) for s in surfaces}
    for s, r in results.items():
        m = r.summary
        print(f"  {s}: stop in {m['stopping_distance_m']:.3f} m "
              f"(ideal {m['ideal_distance_m']:.3f} m, ratio {m['distance_ratio']:.4f}), slip RMS {m['slip_rms_error']:.5f}, "
              f"locked: {'yes' if m['wheel_locked'] else 'no'}")

    if not args.out:
        return
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed (Debian: python3-matplotlib): no figure")
        return
    fig, axes = plt.subplots(len(surfaces), 1, figsize=(7, 2.6 * len(surfaces)), sharex=True)
    for ax, (s, r) in zip(axes, results.items()):
        ax.plot(r.trace["t_s"], r.trace["slip"], label="slip λ")
        ax.plot(r.trace["t_s"], r.trace["slip_ref"], "--", label="reference λd")
        ax.set_title(f"{s}: Python PID kp = {kp:g}, ki = {ki:g} ({args.plant} plant)")
        ax.set_ylabel("slip")
        ax.legend(loc="upper right")
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
