// The tone-wheel angle observer (controller/wheel_observer.h, docs/design.md §10) driven through
// EcuSensors, which hands it the sensor's edge times and the brake torque.
#include "brakelab/controller/wheel_observer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "brakelab/common/config_error.h"
#include "brakelab/controller/sensors.h"
#include "brakelab/controller/speed_estimator.h"

namespace brakelab {
namespace {

constexpr double kH = 1e-4;   // physics step
constexpr double kTs = 1e-3;  // control period
constexpr double kJ = 0.65;   // wheel inertia [kg m²]

SensorDef ObserverDef() {
  SensorDef def;
  def.oracle = false;
  def.observer = true;
  def.wheel_inertia_kgm2 = kJ;
  return def;
}

struct Sample {
  double t_s, omega_radps, observer_radps, period_reading_radps;
};

// A wheel ω(t) braked by Tb(t): the observer's ω̂ and, beside it, the period reading of an
// identical sensor without observer, at every control instant.
template <typename Omega, typename Torque>
std::vector<Sample> Drive(Omega omega, Torque tb, double t_end) {
  EcuSensors ecu(ObserverDef(), 1, 0.33);
  SensorDef plain_def = ObserverDef();
  plain_def.observer = false;
  EcuSensors plain(plain_def, 1, 0.33);
  const double w0 = omega(0.0);
  ecu.Reset(0.0, {&w0, 1});
  plain.Reset(0.0, {&w0, 1});
  std::vector<Sample> out;
  const long steps = std::lround(t_end / kH), every = std::lround(kTs / kH);
  for (long k = 0; k <= steps; ++k) {
    const double t = k * kH;
    if (k > 0) {
      const double w = omega(t), torque = tb(t - kH);  // the torque held over the step
      ecu.Observe(t, {&w, 1}, {&torque, 1});
      plain.Observe(t, {&w, 1}, {&torque, 1});
    }
    if (k % every == 0) {
      ecu.Sample(t, 0.0, 0.0, 0.0, kTs);
      plain.Sample(t, 0.0, 0.0, 0.0, kTs);
      out.push_back({t, omega(t), ecu.omega_radps(0), plain.omega_radps(0)});
    }
  }
  return out;
}

TEST(WheelObserver, TracksAConstantDecelerationWheelWithZeroLagInSteadyState) {
  // J ω' = R Fx − Tb with a constant tyre torque R Fx = 870 N·m and Tb = 1000 N·m: ω' constant.
  // The model holds a constant d = R Fx / J, so once the error poles (ωo = 300 rad/s) have
  // decayed ω̂ = ω at every control instant, where the period reading lags by about
  // |ω'| (Δ / 2ω + Ts / 2) (sensors.h).
  const double w0 = 60.0, dw = (870.0 - 1000.0) / kJ;  // rad/s, rad/s²
  const std::vector<Sample> r =
      Drive([&](double t) { return w0 + dw * t; }, [](double) { return 1000.0; }, 0.15);
  for (const Sample& s : r) {
    if (s.t_s < 0.1) continue;
    EXPECT_NEAR(s.observer_radps, s.omega_radps, 1e-6) << s.t_s;
    EXPECT_GT(s.period_reading_radps - s.omega_radps, 0.05) << s.t_s;
  }
}

TEST(WheelObserver, FollowsABrakeTorqueRampWithoutLag) {
  // Tb rising at 5 kN·m/s against a constant tyre torque: ω is quadratic in t. The observer
  // integrates the ECU's own Tb, so it needs no estimate of ω'' and still reads ω exactly.
  const double w0 = 60.0, rfx = 600.0, tb0 = 300.0, ramp = 5000.0;
  auto tb = [&](double t) { return tb0 + ramp * std::floor(t / kH + 1e-9) * kH; };
  // Exact ω for a torque held piecewise over each physics step.
  auto omega = [&](double t) {
    const long n = std::lround(t / kH);
    double w = w0;
    for (long k = 0; k < n; ++k) w += kH * (rfx - tb(k * kH)) / kJ;
    return w;
  };
  const std::vector<Sample> r = Drive(omega, tb, 0.15);
  for (const Sample& s : r) {
    if (s.t_s >= 0.1) {
      EXPECT_NEAR(s.observer_radps, s.omega_radps, 1e-6) << s.t_s;
    }
  }
}

TEST(WheelObserver, FollowsATyreTorqueThatBuildsWithoutLag) {
  // Brake onset: Tb = 1000 N·m held while the tyre's torque builds at 4 kN·m/s (its slip
  // growing), so ω is quadratic in t. The ramp model holds a ramping d = R Fx / J exactly; one
  // that held d constant would lag the build-up by about 3/ωo and read ω about 0.2 rad/s low.
  const double w0 = 80.0, rfx0 = 600.0, build = 4000.0, tb = 1000.0;
  auto omega = [&](double t) { return w0 + ((rfx0 - tb) * t + 0.5 * build * t * t) / kJ; };
  const std::vector<Sample> r = Drive(
      omega, [&](double) { return tb; }, 0.15);
  for (const Sample& s : r) {
    if (s.t_s >= 0.1) {
      EXPECT_NEAR(s.observer_radps, s.omega_radps, 1e-3) << s.t_s;
    }
  }
}

TEST(WheelObserver, ReadsNearZeroSoonAfterTheWheelLocks) {
  // The wheel stops dead at 0.1 s while the ECU still believes the brake is off (Tb = 0): no edge
  // comes, and the constraint θ < Δ pulls ω̂ down to below Δ over the silent time.
  const std::vector<Sample> r =
      Drive([](double t) { return t < 0.1 ? 30.0 : 0.0; }, [](double) { return 0.0; }, 0.6);
  EXPECT_LT(r.back().observer_radps, 2.0 * std::numbers::pi / 48 / 0.5);
  EXPECT_GE(r.back().observer_radps, 0.0);
}

TEST(WheelObserver, StartsAtTheRollingSpeed) {
  WheelObserver o(48, kJ, 300.0);
  o.Reset(0.0, 42.0);
  o.Propagate(0.001, 0.0);
  EXPECT_DOUBLE_EQ(o.omega_radps(), 42.0);
  EXPECT_DOUBLE_EQ(o.omega_rate_radps2(), 0.0);
}

TEST(SensorDef, RefusesANonPositiveObserverBandwidth) {
  SensorDef def = ObserverDef();
  def.observer_bandwidth_radps = 0.0;
  EXPECT_THROW(ValidateSensorDef(def), ConfigError);
}

}  // namespace
}  // namespace brakelab
