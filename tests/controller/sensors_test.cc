// The ECU's sensor models, reference-speed estimator and surface identifier (docs/design.md §10).
#include "brakelab/controller/sensors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "brakelab/controller/speed_estimator.h"
#include "brakelab/controller/surface_identifier.h"
#include "brakelab/controller/validate.h"

namespace brakelab {
namespace {

constexpr double kH = 1e-4;   // physics step
constexpr double kTs = 1e-3;  // control period
constexpr double kR = 0.33;

// Feeds a wheel-speed profile ω(t) at the physics step and reads it at the control period.
template <typename Omega>
std::vector<double> Readings(WheelSpeedSensor& s, Omega omega, double t_end) {
  s.Reset(0.0, omega(0.0));
  std::vector<double> out;
  const long steps = std::lround(t_end / kH), every = std::lround(kTs / kH);
  for (long k = 0; k <= steps; ++k) {
    const double t = k * kH;
    if (k > 0) s.Observe(t, omega(t));
    if (k % every == 0) out.push_back(s.Read(t));
  }
  return out;
}

TEST(WheelSpeedSensor, ReportsAConstantSpeedExactly) {
  WheelSpeedSensor s(SensorDef{}, 0);
  for (double w : Readings(
           s, [](double) { return 37.3; }, 0.5))
    EXPECT_NEAR(w, 37.3, 1e-6);
}

TEST(WheelSpeedSensor, LagsADeceleratingWheelByAtMostOneAndAHalfEdgeIntervalsAndAPeriod) {
  // Period measurement reports a mean over edge intervals: the mean belongs to the window's
  // midpoint, at most 1.5 edge intervals Δ/ω plus one control period old, so
  // 0 ≤ ω_read − ω(t) ≤ |ω'| (1.5 Δ/ω + Ts) on a decelerating wheel.
  SensorDef def;
  WheelSpeedSensor s(def, 0);
  const double w0 = 60.0, dw = -30.0;  // rad/s, rad/s²
  auto omega = [&](double t) { return w0 + dw * t; };
  const std::vector<double> r = Readings(s, omega, 1.5);
  const double delta = 2.0 * std::numbers::pi / def.wheel_teeth;
  for (size_t k = 0; k < r.size(); ++k) {
    const double t = k * kTs, w = omega(t);
    EXPECT_GE(r[k], w - 1e-9) << t;  // decelerating: the older mean is never below ω(t)
    EXPECT_LE(r[k], w + std::abs(dw) * (1.5 * delta / w + kTs) + 1e-9) << t;
  }
}

TEST(WheelSpeedSensor, ReadsZeroSoonAfterTheWheelLocks) {
  WheelSpeedSensor s(SensorDef{}, 0);
  const std::vector<double> r = Readings(
      s, [](double t) { return t < 0.1 ? 30.0 : 0.0; }, 1.1);
  // A second without an edge: below Δ / 1 s.
  EXPECT_LE(r.back(), 2.0 * std::numbers::pi / 48 / 1.0 + 1e-12);
}

TEST(WheelSpeedSensor, QuantisesItsReading) {
  SensorDef def;
  def.wheel_resolution_radps = 0.5;
  WheelSpeedSensor s(def, 0);
  for (double w : Readings(
           s, [](double) { return 37.3; }, 0.1))
    EXPECT_DOUBLE_EQ(w, 37.5);
}

TEST(Accelerometer, AddsItsBiasAndRepeatsItsNoiseForTheSameSeed) {
  SensorDef def;
  def.accel_bias_mps2 = 0.2;
  def.accel_noise_mps2 = 0.1;
  Accelerometer a(def, 4), b(def, 4);
  double sum = 0.0;
  const int n = 10000;
  for (int i = 0; i < n; ++i) {
    const double x = a.Read(-5.0);
    EXPECT_EQ(x, b.Read(-5.0));
    sum += x;
  }
  // The mean is a_true + bias within 4 standard errors.
  EXPECT_NEAR(sum / n, -4.8, 4.0 * 0.1 / std::sqrt(n));
  a.Reset();
  b.Reset();
  EXPECT_EQ(a.Read(0.0), b.Read(0.0));
}

TEST(SpeedEstimator, FollowsTheFastestWheel) {
  SensorDef def;
  SpeedEstimator e(def);
  const double wheels[] = {10.0, 10.2, 9.9, 10.1};
  EXPECT_DOUBLE_EQ(e.Update(wheels, std::nullopt, kTs), 10.2);
  const double slower[] = {10.19, 10.195, 9.9, 10.1};
  EXPECT_DOUBLE_EQ(e.Update(slower, std::nullopt, kTs), 10.195);
}

// A straight stop at constant deceleration a with every wheel at slip λ; returns the worst
// violation of the closed-form band v − (δ + |b|) t ≤ v̂ ≤ v (≤ 0 when inside).
struct BandResult {
  double worst_below = 0.0, worst_above = 0.0, final_v_hat = 0.0, final_v = 0.0;
};
BandResult StopWithSlippingWheels(const SensorDef& def, double decel_mps2, double slip,
                                  double t_end_s) {
  SpeedEstimator e(def);
  Accelerometer acc(def, 0);
  BandResult r;
  const double v0 = 20.0;
  for (int k = 0; k * kTs <= t_end_s; ++k) {
    const double t = k * kTs, v = v0 - decel_mps2 * t;
    const double rim = (1.0 - slip) * v;  // every wheel slips alike
    const double wheels[] = {rim, rim, rim, rim};
    // The first sample is a free-rolling wheel (brake onset).
    const double w0[] = {v, v, v, v};
    std::optional<double> a;
    if (def.accelerometer) a = acc.Read(-decel_mps2);
    const double v_hat = e.Update(k == 0 ? w0 : wheels, a, kTs);
    const double lower = v - (def.accel_margin_mps2 + std::abs(def.accel_bias_mps2)) * t;
    r.worst_below = std::max(r.worst_below, lower - v_hat);
    r.worst_above = std::max(r.worst_above, v_hat - v);
    r.final_v_hat = v_hat;
    r.final_v = v;
  }
  return r;
}

SensorDef WithAccelerometer(double bias) {
  SensorDef def;
  def.accelerometer = true;
  def.accel_bias_mps2 = bias;
  def.accel_margin_mps2 = 0.1;
  return def;
}

TEST(SpeedEstimator, StaysInItsClosedFormBandOnDry) {
  // Dry asphalt: 9 m/s² at λ = 0.1 for 2 s, a_x bias ±0.05 m/s² inside the margin 0.1.
  for (double bias : {-0.05, 0.0, 0.05}) {
    const BandResult r = StopWithSlippingWheels(WithAccelerometer(bias), 9.0, 0.1, 2.0);
    EXPECT_LE(r.worst_below, 1e-9) << bias;
    EXPECT_LE(r.worst_above, 1e-9) << bias;
  }
}

TEST(SpeedEstimator, HoldsTheCarOnIceWhenEveryWheelSlips) {
  // Ice: 0.44 m/s² for 30 s with every wheel at λ = 0.5, a_x bias ±0.05 m/s². The estimate lags
  // by at most (δ + |b|) t = 4.5 m/s, so at t = 30 s (v = 6.8 m/s) it still reads more than
  // 2.3 m/s, and more than the wheels' 3.4 m/s when the slower drift δ − b applies.
  for (double bias : {-0.05, 0.05}) {
    const BandResult r = StopWithSlippingWheels(WithAccelerometer(bias), 0.44, 0.5, 30.0);
    EXPECT_LE(r.worst_below, 1e-9) << bias;
    EXPECT_LE(r.worst_above, 1e-9) << bias;
    EXPECT_GT(r.final_v_hat, 2.3) << bias;
  }
  const BandResult r = StopWithSlippingWheels(WithAccelerometer(0.05), 0.44, 0.5, 30.0);
  EXPECT_GE(r.final_v_hat, r.final_v - (0.1 - 0.05) * 30.0 - 1e-9);
}

TEST(SpeedEstimator, WithoutAnAccelerometerFallsAtTheMaximumDecelerationOnIce) {
  // The reason for the accelerometer: without it the estimate drops at a_dec (12 m/s²) until it
  // meets the slipping wheels, and believes the car as slow as they are.
  SensorDef def;
  const BandResult r = StopWithSlippingWheels(def, 0.44, 0.5, 5.0);
  EXPECT_NEAR(r.final_v_hat, 0.5 * r.final_v, 1e-9);
}

TEST(SpeedEstimator, NeverGoesNegative) {
  SensorDef def;
  SpeedEstimator e(def);
  const double one[] = {0.001};
  const double zero[] = {0.0};
  e.Update(one, std::nullopt, kTs);
  EXPECT_EQ(e.Update(zero, -50.0, kTs), 0.0);
}

TEST(SensorDef, RefusesTooFewTeeth) {
  SensorDef def;
  def.wheel_teeth = 2;
  try {
    ValidateSensorDef(def);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "sensors.wheel_teeth: expected an integer in [4, 1000]");
  }
}

// Two candidate curves μ = c1 (1 − e^(−c2 λ)) − c3 λ with their λ* = ln(c1 c2 / c3) / c2.
SurfaceIdentifierDef TwoSurfaces() {
  SurfaceIdentifierDef def;
  auto burckhardt = [](double c1, double c2, double c3) {
    return [=](double l) { return c1 * (1.0 - std::exp(-c2 * l)) - c3 * l; };
  };
  def.candidates.push_back(
      {"high", burckhardt(1.2801, 23.99, 0.52), std::log(1.2801 * 23.99 / 0.52) / 23.99});
  def.candidates.push_back(
      {"low", burckhardt(0.1946, 94.129, 0.0646), std::log(0.1946 * 94.129 / 0.0646) / 94.129});
  def.normal_load_n = {342.0 * 9.8};
  return def;
}

// A wheel held at slip λ on surface `mu` while the car decelerates: the torque that holds it
// (J ω' = R Fx − Tb with ω' = (1 − λ) v'/R, v' = −Fx/m).
double Identify(SurfaceIdentifier& id, const std::function<double(double)>& mu, double slip,
                double v0, double seconds, double& v) {
  const SurfaceIdentifierDef def = TwoSurfaces();
  const double fz = def.normal_load_n[0], m = 342.0, J = 0.65;
  v = v0;
  double out = 0.0;
  for (int k = 0; k * kTs < seconds; ++k) {
    const double fx = fz * mu(slip), vdot = -fx / m;
    const double omega = (1.0 - slip) * v / kR, omega_dot = (1.0 - slip) * vdot / kR;
    out = id.Update(kR * fx - J * omega_dot, omega, v, kTs);
    v += vdot * kTs;
  }
  return out;
}

TEST(SurfaceIdentifier, FindsEachSurfaceAndItsOptimalSlip) {
  const SurfaceIdentifierDef def = TwoSurfaces();
  for (size_t p = 0; p < def.candidates.size(); ++p) {
    SurfaceIdentifier id(def, 0, 0.1);
    double v;
    EXPECT_DOUBLE_EQ(Identify(id, def.candidates[p].mu, 0.1, 20.0, 0.3, v),
                     def.candidates[p].optimal_slip);
    EXPECT_EQ(id.best(), static_cast<int>(p));
  }
}

TEST(SurfaceIdentifier, ConvergesWithinAFewMemoryTimesAfterAMuJump) {
  // High μ, then a jump to low μ: the filtered μ̂ reaches the new level within a few τ, and the
  // low curve wins once the old data's weight ρ^n has fallen below switch_ratio's margin: under
  // τ + 3 T_mem (0.11 s at the defaults).
  const SurfaceIdentifierDef def = TwoSurfaces();
  SurfaceIdentifier id(def, 0, 0.1);
  double v;
  Identify(id, def.candidates[0].mu, 0.1, 20.0, 0.5, v);
  ASSERT_EQ(id.best(), 0);
  const double fz = def.normal_load_n[0];
  double t_switch = -1.0;
  for (int k = 0; k < 1000; ++k) {
    const double fx = fz * def.candidates[1].mu(0.1);
    const double vdot = -fx / 342.0, omega = 0.9 * v / kR;
    id.Update(kR * fx - 0.65 * 0.9 * vdot / kR, omega, v, kTs);
    v += vdot * kTs;
    if (id.best() == 1) {
      t_switch = (k + 1) * kTs;
      break;
    }
  }
  ASSERT_GT(t_switch, 0.0);
  EXPECT_LT(t_switch, def.filter_s + 3.0 * def.memory_s);
}

TEST(SurfaceIdentifier, KeepsTheInitialSlipUntilTheWheelBrakes) {
  const SurfaceIdentifierDef def = TwoSurfaces();
  SurfaceIdentifier id(def, 0, 0.12);
  for (int k = 0; k < 100; ++k) EXPECT_EQ(id.Update(0.0, 60.0, 20.0, kTs), 0.12);
  EXPECT_EQ(id.best(), -1);
}

}  // namespace
}  // namespace brakelab
