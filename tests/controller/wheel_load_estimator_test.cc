// The ECU's wheel-load estimate (controller/wheel_load_estimator.h): the steady transfer, the
// pitch mode's step response, the floor, and the total load it keeps.
#include "brakelab/controller/wheel_load_estimator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "brakelab/common/config_error.h"

namespace brakelab {
namespace {

constexpr double kPeriodS = 1e-3;
const std::vector<double> kStatic{3000.0, 3000.0, 2400.0, 2400.0};

WheelLoadDef Car(double pitch_hz, double zeta) {
  WheelLoadDef d;
  d.transfer_n_per_mps2 = {130.0, 130.0, -130.0, -130.0};
  d.mass_kg = 2.0 * (3000.0 + 2400.0) / 9.81;
  d.pitch_frequency_hz = pitch_hz;
  d.pitch_damping_ratio = zeta;
  return d;
}

// Brakes at a constant deceleration for `time_s`; returns the estimator.
WheelLoadEstimator Brake(const WheelLoadDef& def, double decel_mps2, double time_s) {
  WheelLoadEstimator e(def, kStatic);
  for (int k = 0; k < static_cast<int>(std::lround(time_s / kPeriodS)); ++k) {
    e.Advance(def.mass_kg * decel_mps2, kPeriodS);
  }
  return e;
}

TEST(WheelLoadEstimator, SettlesOnTheSteadyTransferOfTheDeceleration) {
  const WheelLoadEstimator e = Brake(Car(1.5, 0.3), 8.0, 10.0);
  EXPECT_NEAR(e.load_n(0), 3000.0 + 130.0 * 8.0, 1e-6);
  EXPECT_NEAR(e.load_n(3), 2400.0 - 130.0 * 8.0, 1e-6);
}

TEST(WheelLoadEstimator, KeepsTheTotalLoadWhileTheTransferSwings) {
  const WheelLoadEstimator e = Brake(Car(1.5, 0.3), 8.0, 0.2);
  double total = 0.0;
  for (int i = 0; i < 4; ++i) total += e.load_n(i);
  EXPECT_NEAR(total, 2.0 * (3000.0 + 2400.0), 1e-6);
}

TEST(WheelLoadEstimator, OvershootsAStepAsTheSecondOrderPitchModeDoes) {
  // Peak at π/ωd with overshoot exp(−π ζ/√(1 − ζ²)) (the step response of ωp²/(s² + 2ζωp s + ωp²)).
  const double hz = 1.5, zeta = 0.3, wp = 2.0 * std::numbers::pi * hz;
  const double peak_s = std::numbers::pi / (wp * std::sqrt(1.0 - zeta * zeta));
  const double overshoot = std::exp(-std::numbers::pi * zeta / std::sqrt(1.0 - zeta * zeta));
  const WheelLoadEstimator e = Brake(Car(hz, zeta), 5.0, peak_s);
  EXPECT_NEAR((e.load_n(0) - 3000.0) / (130.0 * 5.0), 1.0 + overshoot, 0.01);
}

TEST(WheelLoadEstimator, AddsTheDampersShareInStepWithThePitchRate) {
  // y = x + τc x' for the step response x(t) = 1 − e^(−ζωt)(cos ωd t + ζ/√(1−ζ²) sin ωd t),
  // x'(t) = ωp/√(1−ζ²) e^(−ζωt) sin ωd t (per unit step of d).
  const double hz = 1.5, zeta = 0.3, lead = 0.064, t = 0.1;
  const double wp = 2.0 * std::numbers::pi * hz, wd = wp * std::sqrt(1.0 - zeta * zeta);
  const double decay = std::exp(-zeta * wp * t);
  const double x =
      1.0 - decay * (std::cos(wd * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t));
  const double x_rate = wp / std::sqrt(1.0 - zeta * zeta) * decay * std::sin(wd * t);
  WheelLoadDef d = Car(hz, zeta);
  d.damper_lead_s = lead;
  const WheelLoadEstimator e = Brake(d, 5.0, t);
  EXPECT_NEAR((e.load_n(0) - 3000.0) / (130.0 * 5.0), x + lead * x_rate, 0.01);
}

TEST(WheelLoadEstimator, FollowsTheDecelerationAtOnceWithoutAPitchMode) {
  const WheelLoadEstimator e = Brake(Car(0.0, 0.3), 4.0, kPeriodS);
  EXPECT_DOUBLE_EQ(e.load_n(1), 3000.0 + 130.0 * 4.0);
}

TEST(WheelLoadEstimator, NeverTakesAWheelBelowItsFloor) {
  const WheelLoadEstimator e = Brake(Car(0.0, 0.3), 30.0, kPeriodS);
  EXPECT_DOUBLE_EQ(e.load_n(2), 0.1 * 2400.0);
}

TEST(WheelLoadEstimator, KeepsTheStaticLoadsWithoutATransfer) {
  WheelLoadDef d;
  d.mass_kg = 1000.0;
  WheelLoadEstimator e(d, kStatic);
  e.Advance(9000.0, kPeriodS);
  EXPECT_DOUBLE_EQ(e.load_n(0), 3000.0);
}

TEST(WheelLoadEstimator, RefusesATransferListOfAnotherLength) {
  WheelLoadDef d = Car(1.5, 0.3);
  d.transfer_n_per_mps2.pop_back();
  EXPECT_THROW(WheelLoadEstimator(d, kStatic), ConfigError);
}

}  // namespace
}  // namespace brakelab
