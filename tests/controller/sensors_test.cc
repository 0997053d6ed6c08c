// The ECU's sensor models, reference-speed estimator and surface identifier (docs/design.md §10).
#include "brakelab/controller/sensors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <utility>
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

// A wheel whose slip follows the identifier's λd with a first-order lag (a slip loop of 5 ms)
// while the car decelerates on μ(λ): the torque that does it, from J ω' = R Fx − Tb and
// m v' = −Fx, is what the identifier is given, with the exact ω and v.
class SyntheticWheel {
 public:
  explicit SyntheticWheel(std::function<double(double)> mu) : mu_(std::move(mu)) {}
  void set_mu(std::function<double(double)> mu) { mu_ = std::move(mu); }
  double slip() const { return slip_; }
  // One control period; returns the identifier's λd.
  double Step(SurfaceIdentifier& id) {
    const double fx = kFz * mu_(slip_);
    const double omega_before = (1.0 - slip_) * v_ / kR;
    v_ -= fx / kMass * kTs;
    slip_ += (lambda_d_ - slip_) * kTs / kLag;
    const double omega = (1.0 - slip_) * v_ / kR;
    const double tb = kR * fx - kJ * (omega - omega_before) / kTs;
    lambda_d_ = id.Update(tb, omega, v_, kTs);
    return lambda_d_;
  }

  static constexpr double kFz = 342.0 * 9.8, kMass = 342.0, kJ = 0.65, kLag = 0.005;

 private:
  std::function<double(double)> mu_;
  double v_ = 25.0, slip_ = 0.0, lambda_d_ = 0.1;
};

std::function<double(double)> Burckhardt(double c1, double c2, double c3) {
  return [=](double l) { return c1 * (1.0 - std::exp(-c2 * l)) - c3 * l; };
}

// The slip of μ's maximum, on a fine grid.
double PeakSlip(const std::function<double(double)>& mu) {
  double best = 0.0;
  for (double l = 0.0; l <= 1.0; l += 1e-4) {
    if (mu(l) > mu(best)) best = l;
  }
  return best;
}

SurfaceIdentifierDef ExactWheel() {
  SurfaceIdentifierDef def;
  def.wheel_inertia_kgm2 = SyntheticWheel::kJ;
  def.wheel_radius_m = kR;
  def.normal_load_n = {SyntheticWheel::kFz};
  return def;
}

TEST(SurfaceIdentifier, BrakesWithinOnePercentOfThePeakFrictionOfCurvesItWasNeverGiven) {
  // Two Burckhardt curves and two mixes of them (not of Burckhardt's shape), each scaled by a
  // θ: after 0.3 s the friction at the wheel's slip is within 1 % of the curve's maximum, and λd
  // is near the peak (within 30 % of λ*; μ is flat there, so that is what the data resolve).
  const auto dry = Burckhardt(1.2801, 23.99, 0.52), snow = Burckhardt(0.1946, 94.129, 0.0646);
  const auto cobble = Burckhardt(1.3713, 6.4565, 0.6691);
  const std::vector<std::function<double(double)>> curves = {
      [&](double l) { return 0.9 * dry(l); }, [&](double l) { return 0.6 * cobble(l); },
      [&](double l) { return 0.5 * dry(l) + 0.5 * snow(l); },
      [&](double l) { return 0.7 * (0.4 * cobble(l) + 0.6 * snow(l)); }};
  for (size_t i = 0; i < curves.size(); ++i) {
    const auto& mu = curves[i];
    SurfaceIdentifier id(ExactWheel(), 0, 0.1);
    SyntheticWheel wheel(mu);
    double lambda_d = 0.0;
    for (int k = 0; k * kTs < 0.3; ++k) lambda_d = wheel.Step(id);
    const double peak = PeakSlip(mu);
    EXPECT_GE(mu(wheel.slip()), 0.99 * mu(peak)) << "curve " << i;
    EXPECT_NEAR(lambda_d, peak, 0.3 * peak) << "curve " << i;
  }
}

TEST(SurfaceIdentifier, UsesNearlyThePeakFrictionOfTheNewSurface150MsAfterAMuJump) {
  // Dry asphalt → snow and snow → dry asphalt after 0.5 s. This wheel's slip does not react to
  // the jump (a braked wheel's does, and sweeps the new curve: λd within 0.02 of λ* in 0.15 s on
  // the μ-jump scenes, tests/scenes/identified_reference_test.cc), so only the dither shows the
  // new curve: 0.15 s after the jump the friction used is within 3 % of the new maximum.
  const auto dry = Burckhardt(1.2801, 23.99, 0.52), snow = Burckhardt(0.1946, 94.129, 0.0646);
  for (const auto& [from, to] : {std::pair{dry, snow}, std::pair{snow, dry}}) {
    SurfaceIdentifier id(ExactWheel(), 0, 0.1);
    SyntheticWheel wheel(from);
    for (int k = 0; k * kTs < 0.5; ++k) wheel.Step(id);
    wheel.set_mu(to);
    for (int k = 0; k * kTs < 0.15; ++k) wheel.Step(id);
    EXPECT_GE(to(wheel.slip()), 0.97 * to(PeakSlip(to)));
  }
}

TEST(SurfaceIdentifier, KeepsTheInitialSlipUntilTheWheelBrakes) {
  SurfaceIdentifier id(ExactWheel(), 0, 0.12);
  for (int k = 0; k < 100; ++k) EXPECT_EQ(id.Update(0.0, 60.0, 20.0, kTs), 0.12);
}

TEST(SurfaceIdentifier, HoldsItsReferenceBelowTheGateSpeed) {
  // Below reference.min_speed_mps the slip estimate is meaningless: λd stays where it was.
  SurfaceIdentifier id(ExactWheel(), 0, 0.12);
  for (int k = 0; k < 100; ++k) EXPECT_EQ(id.Update(500.0, 4.0, 1.5, kTs), 0.12);
}

TEST(SurfaceIdentifier, RefusesASlipRangeThatIsEmpty) {
  SurfaceIdentifierDef def = ExactWheel();
  def.slip_max = def.slip_min;
  try {
    ValidateSurfaceIdentifierDef(def);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "reference.slip_max: expected a value above reference.slip_min");
  }
}

}  // namespace
}  // namespace brakelab
