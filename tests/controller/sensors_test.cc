// The ECU's sensor models, reference-speed estimator and surface identifier (docs/design.md §10).
#include "brakelab/controller/sensors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <utility>
#include <vector>

#include "brakelab/common/config_error.h"
#include "brakelab/controller/speed_estimator.h"
#include "brakelab/controller/surface_identifier.h"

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

// A synthetic straight stop for the speed estimator (speed_estimator.h): the car decelerates at
// `decel_mps2` with every braked wheel at slip λ, its brake impulse and tyre forces consistent
// with a true mass `mass_scale` times the ECU's nominal one. A wheel the estimator releases rolls
// free (at the ground speed, unbraked, no tyre force) from the next period until it is re-applied.
struct StopResult {
  double worst_error_mps = 0.0;  // max |v̂ − v|
  double worst_excess = 0.0;  // max (|v̂ − v| − the estimator's drift bound B), ≤ 0 inside
  long releases = 0;
  double final_bias_mps2 = 0.0;
  std::vector<int> released;  // the wheels released, in order
};
StopResult SimulateStop(SensorDef def, int wheels, double decel_mps2, double slip,
                        double mass_scale, double t_end_s, double v0 = 25.0) {
  def.normal_load_n.assign(wheels, def.mass_kg * 9.8 / wheels);
  def.wheel_x_m.assign(wheels, 0.0);
  def.wheel_y_m.assign(wheels, 0.0);
  SpeedEstimator e(def, wheels);
  Accelerometer acc(def, 0);
  StopResult r;
  std::vector<EstimatorWheel> in(wheels);
  std::vector<bool> braked(wheels, false);  // over the period just ended (none before onset)
  // The tyres carry the true mass's deceleration; the ECU divides by its nominal mass.
  const double force = mass_scale * def.mass_kg * decel_mps2 / wheels;
  double v = v0, last_decel = 0.0;
  int prev_released = -1;
  for (int k = 0; k * kTs <= t_end_s && v > 1.0; ++k) {
    // What the ECU sees at t_k is the past period's impulse and the wheels' state now: a wheel
    // that rolled unbraked over it has spun up to the ground speed.
    for (int i = 0; i < wheels; ++i) {
      in[i].force_n = braked[i] ? force : 0.0;
      in[i].brake_torque_nm = braked[i] ? force * def.wheel_radius_m : 0.0;
      in[i].ground_speed_mps = in[i].reading_speed_mps = braked[i] ? (1.0 - slip) * v : v;
      in[i].normal_load_n = def.normal_load_n[i];
    }
    std::optional<double> a;
    if (def.accelerometer) a = acc.Read(-last_decel);
    const double v_hat = e.Update(k * kTs, in, a, kTs);
    r.worst_error_mps = std::max(r.worst_error_mps, std::abs(v_hat - v));
    r.worst_excess = std::max(r.worst_excess, std::abs(v_hat - v) - e.drift_bound_mps());
    const int released = e.released_wheel();
    if (released >= 0 && released != prev_released) r.released.push_back(released);
    prev_released = released;
    double braking_n = 0.0;
    for (int i = 0; i < wheels; ++i) {
      braked[i] = i != released;
      if (braked[i]) braking_n += force;
    }
    last_decel = braking_n / (mass_scale * def.mass_kg);
    v -= kTs * last_decel;
  }
  r.releases = e.releases();
  r.final_bias_mps2 = e.bias_estimate_mps2();
  return r;
}

TEST(SpeedEstimator, StartsAtTheFastestWheel) {
  SensorDef def;
  def.normal_load_n.assign(2, 1000.0);
  def.wheel_x_m.assign(2, 0.0);
  def.wheel_y_m.assign(2, 0.0);
  SpeedEstimator e(def, 2);
  std::vector<EstimatorWheel> w(2);
  w[0].reading_speed_mps = 10.0;
  w[1].reading_speed_mps = 10.2;
  EXPECT_DOUBLE_EQ(e.Update(0.0, w, std::nullopt, kTs), 10.2);
}

TEST(SpeedEstimator, CarriesTheSpeedExactlyOnTheBrakeImpulseWhenTheNominalMassIsRight) {
  // Dry: 9 m/s² at λ = 0.15 from 25 m/s. The momentum balance m v' = −Σ Fx is exact, so v̂ = v
  // to rounding through the stop, the release the bound calls for included.
  SensorDef def;
  const StopResult r = SimulateStop(def, 1, 9.0, 0.15, 1.0, 3.0);
  EXPECT_LT(r.worst_error_mps, 1e-9);
}

TEST(SpeedEstimator, KeepsAWrongNominalMassInsideItsDriftBound) {
  // The car's deceleration differs from the ECU's model by up to u = 5 % (a true mass 4 % above
  // or below the nominal one): v̂ drifts by that share of the deceleration, never beyond the
  // bound B, which grows at u |â| + δ.
  for (double scale : {0.96, 1.04}) {
    const StopResult r = SimulateStop(SensorDef{}, 1, 9.0, 0.15, scale, 2.5);
    EXPECT_LE(r.worst_excess, 1e-9) << scale;
    EXPECT_GT(r.worst_error_mps, 0.1) << scale;  // it did drift
  }
}

TEST(SpeedEstimator, ReleasesAWheelOnceTheBoundReachesTheSlipErrorItAccepts) {
  // B reaches ε v̂ (5 %) from 25 m/s at 9 m/s² after about 1.3 s, at 13 m/s: one release, which
  // re-anchors v̂ on the free wheel; with the scale learnt, the next one would come below 8 m/s.
  SensorDef def;
  const StopResult r = SimulateStop(def, 1, 9.0, 0.15, 1.05, 2.5);
  EXPECT_EQ(r.releases, 1);
  EXPECT_LE(r.worst_error_mps, def.release_error * 25.0);
}

TEST(SpeedEstimator, ReleasesTheRearWheelsFirstAndInTurn) {
  // A 15 % heavier car than its nominal mass at u = 15 %: the bound grows fast, so it releases
  // several times; the car's rear wheels (rl = 2, rr = 3) take turns.
  SensorDef def;
  def.decel_uncertainty = 0.15;
  def.release_min_speed_mps = 0.0;
  const StopResult r = SimulateStop(def, 4, 9.0, 0.15, 1.15, 2.6);
  ASSERT_GE(r.released.size(), 2u);
  for (size_t k = 0; k < r.released.size(); ++k) EXPECT_EQ(r.released[k], k % 2 == 0 ? 2 : 3);
}

TEST(SpeedEstimator, LearnsAnAccelerometerBiasAtItsFirstReAnchoring) {
  // A 0.5 m/s² offset (the bound β) with the model in agreement: the clamp to the model band
  // keeps the drift inside B; the first anchor measures most of the offset.
  for (double bias : {-0.5, 0.5}) {
    SensorDef def;
    def.accelerometer = true;
    def.accel_bias_mps2 = bias;
    def.decel_uncertainty = 0.15;  // a wide band, so that the offset passes through it
    const StopResult r = SimulateStop(def, 1, 9.0, 0.15, 1.0, 2.5);
    EXPECT_LE(r.worst_excess, 1e-9) << bias;
    ASSERT_GE(r.releases, 1) << bias;
    EXPECT_NEAR(r.final_bias_mps2, bias, 0.15) << bias;
  }
}

// Four wheels at the CG of a car of the nominal mass, v̂ primed at `v_mps` by all four reading
// it; no tyre force and no brake until a test sets them.
struct PrimedFourWheels {
  static SensorDef Def() {
    SensorDef def;
    def.normal_load_n.assign(4, def.mass_kg * 9.8 / 4);
    def.wheel_x_m.assign(4, 0.0);
    def.wheel_y_m.assign(4, 0.0);
    return def;
  }
  explicit PrimedFourWheels(double v_mps) : e(Def(), 4), w(4) {
    for (EstimatorWheel& x : w) {
      x.reading_speed_mps = x.ground_speed_mps = v_mps;
      x.normal_load_n = Def().normal_load_n[0];
    }
    e.Update(0.0, w, std::nullopt, kTs);
  }
  SpeedEstimator e;
  std::vector<EstimatorWheel> w;
};

// Four unbraked wheels with no tyre force (a car coasting) reading `slow_mps` while v̂ starts at
// 10 m/s; wheels 1–3 instead read `others_mps` under a light brake when it is positive. Returns
// the lowest v̂ over `t_end_s`.
double LowestEstimateWithAFreeWheelBelowIt(double slow_mps, double others_mps, double t_end_s) {
  PrimedFourWheels car(10.0);
  SpeedEstimator& e = car.e;
  std::vector<EstimatorWheel>& w = car.w;
  for (int i = 0; i < 4; ++i) {
    const bool braked = i > 0 && others_mps > 0.0;
    w[i].reading_speed_mps = w[i].ground_speed_mps = braked ? others_mps : slow_mps;
    w[i].brake_torque_nm = braked ? 100.0 : 0.0;
  }
  double lowest = 10.0;
  for (int k = 1; k * kTs <= t_end_s; ++k) {
    lowest = std::min(lowest, e.Update(k * kTs, w, std::nullopt, kTs));
  }
  return lowest;
}

TEST(SpeedEstimator, TakesAWheelUnbrakedLongerThanAnyRoadLetsItStaySlowForTheGroundSpeed) {
  // v̂ 43 % above wheels that roll free and never rose since their brakes let go (v̂ ran high,
  // or the car yawed and its longitudinal speed fell faster than the tyre forces explain). The
  // drift bound alone would take 15 s to admit them; τ = J v / (R² μ'min Fz) ≈ 36 ms says no road
  // keeps an unbraked wheel that slow for ln 50 τ ≈ 0.14 s.
  EXPECT_NEAR(LowestEstimateWithAFreeWheelBelowIt(7.0, 0.0, 0.5), 7.0, 1e-9);
}

TEST(SpeedEstimator, DoesNotTakeAFreeWheelBelowABrakedOneForTheGroundSpeed) {
  // A braked wheel turns slower than the ground, so an unbraked one below it is not at the ground
  // speed (a wheel in the air, which nothing spins up): v̂ stays with the braked wheels.
  EXPECT_GT(LowestEstimateWithAFreeWheelBelowIt(7.0, 9.8, 1.0), 9.8);
}

TEST(SpeedEstimator, DoesNotTakeAWheelThatStopsRisingHalfwayForTheGroundSpeed) {
  // On ice a released wheel spins back up at a few m/s² at the rim: one at half the car's speed
  // rises for 0.1 s and then reads flat (its controller's brake back on, the reading's steps). Its
  // rise alone does not make it the ground speed: it is far below what v̂'s drift bound allows,
  // and not unbraked long enough for the time test, so v̂ stays with the braked wheels at 18 m/s.
  PrimedFourWheels car(20.0);
  SpeedEstimator& e = car.e;
  std::vector<EstimatorWheel>& w = car.w;
  for (int i = 1; i < 4; ++i) {
    w[i].reading_speed_mps = w[i].ground_speed_mps = 18.0;
    w[i].brake_torque_nm = 100.0;
  }
  double lowest = 20.0;
  for (int k = 1; k <= 140; ++k) {
    const double reading = 10.0 + 4.0 * std::min(k, 100) * kTs;
    w[0].reading_speed_mps = w[0].ground_speed_mps = reading;
    lowest = std::min(lowest, e.Update(k * kTs, w, std::nullopt, kTs));
  }
  EXPECT_GT(lowest, 19.0);
}

TEST(SpeedEstimator, GivesAReleasedBrakeTheTimeItTakesToLetGoAndThenAnchors) {
  // A hydraulic caliper's outlet empties it exponentially, τ = 30 ms: from 1000 N·m it falls
  // below the free-rolling torque (1 % of Fz R, 11 N·m) after 135 ms, longer than release_max_s
  // = 80 ms. The quarter car's wheel stays at its slip while braked and rolls at the ground speed
  // once the brake is off. A release timed from its start ended with the brake still at 70 N·m,
  // anchored nothing, and came back every release_gap_s; one that waits for the brake anchors v̂
  // once, on the ground speed.
  SensorDef def;
  const double fz = def.normal_load_n[0], free_nm = 0.01 * fz * def.wheel_radius_m;
  SpeedEstimator e(def, 1);
  std::vector<EstimatorWheel> w(1);
  w[0].normal_load_n = fz;
  double v = 25.0, released_s = 0.0, after_release = 1e9;
  const double decel = 9.0, t0_nm = 1000.0;
  bool was_released = false;
  // Until the first release has ended (B reaches ε v̂ after about 1.3 s, at 13 m/s).
  for (int k = 0; k * kTs <= 2.5; ++k) {
    const bool released = e.released_wheel() == 0;
    if (was_released && !released) break;
    was_released = released;
    released_s = released ? released_s + kTs : 0.0;
    const double t_nm = released ? t0_nm * std::exp(-released_s / 0.03) : t0_nm;
    const bool braked = t_nm > free_nm;
    // The tyres carry 5 % more than the ECU's nominal mass explains: the bound grows.
    w[0].force_n = braked ? 1.05 * def.mass_kg * decel : 0.0;
    w[0].brake_torque_nm = t_nm;
    w[0].ground_speed_mps = w[0].reading_speed_mps = braked ? 0.85 * v : v;
    const double v_hat = e.Update(k * kTs, w, std::nullopt, kTs);
    if (released) after_release = std::abs(v_hat - v);
    v -= kTs * (braked ? decel : 0.0);
  }
  EXPECT_EQ(e.releases(), 1);
  EXPECT_LT(after_release, 0.05);  // the last |v̂ − v| of the release: anchored on the free wheel
}

TEST(SpeedEstimator, EndsAReleaseWhoseBrakeNeverLetsGoAfterItsLetGoTime) {
  // A brake that holds its torque through the release (an accumulator full, a valve stuck): the
  // release ends release_max_s + kMaxLetGo_s after it began, unanchored.
  SensorDef def;
  SpeedEstimator e(def, 1);
  std::vector<EstimatorWheel> w(1);
  w[0].normal_load_n = def.normal_load_n[0];
  double v = 25.0, start_s = -1.0, end_s = -1.0;
  for (int k = 0; k * kTs <= 2.5 && end_s < 0.0; ++k) {
    w[0].force_n = 1.05 * def.mass_kg * 9.0;
    w[0].brake_torque_nm = 1000.0;
    w[0].ground_speed_mps = w[0].reading_speed_mps = 0.85 * v;
    e.Update(k * kTs, w, std::nullopt, kTs);
    if (e.released_wheel() == 0 && start_s < 0.0) start_s = k * kTs;
    if (e.released_wheel() < 0 && start_s >= 0.0) end_s = k * kTs;
    v -= kTs * 9.0;
  }
  ASSERT_GE(start_s, 0.0);
  EXPECT_NEAR(end_s - start_s, def.release_max_s + SpeedEstimator::kMaxLetGo_s, 1.5 * kTs);
}

TEST(SpeedEstimator, NeverGoesNegative) {
  SensorDef def;
  SpeedEstimator e(def, 1);
  std::vector<EstimatorWheel> w(1);
  w[0].reading_speed_mps = 0.001;
  w[0].normal_load_n = 3000.0;
  e.Update(0.0, w, std::nullopt, kTs);
  w[0].reading_speed_mps = 0.0;
  w[0].force_n = 3000.0;
  w[0].brake_torque_nm = 1000.0;
  EXPECT_EQ(e.Update(kTs, w, std::nullopt, kTs), 0.0);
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
// while the car decelerates on μ(λ), integrated in kSubsteps steps per control period (the
// force moves with the slip within the period, as on a real wheel): the brake's mean torque
// over the period, from J ω' = R Fx − Tb and m v' = −Fx, is what the identifier is given, with
// the exact ω and v at the period's end.
class SyntheticWheel {
 public:
  explicit SyntheticWheel(std::function<double(double)> mu) : mu_(std::move(mu)) {}
  void set_mu(std::function<double(double)> mu) { mu_ = std::move(mu); }
  double slip() const { return slip_; }
  // One control period; returns the identifier's λd.
  double Step(SurfaceIdentifier& id) {
    const double omega_before = (1.0 - slip_) * v_ / kR;
    const double h = kTs / kSubsteps;
    double impulse = 0.0;  // ∫R Fx dt
    for (int k = 0; k < kSubsteps; ++k) {
      const double fx = kFz * mu_(slip_);
      impulse += kR * fx * h;
      v_ -= fx / kMass * h;
      slip_ += (lambda_d_ - slip_) * h / kLag;
    }
    const double omega = (1.0 - slip_) * v_ / kR;
    const double tb = impulse / kTs - kJ * (omega - omega_before) / kTs;
    lambda_d_ = id.Update(tb, omega, v_, kTs);
    return lambda_d_;
  }

  static constexpr double kFz = 342.0 * 9.8, kMass = 342.0, kJ = 0.65, kLag = 0.005;
  static constexpr int kSubsteps = 20;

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

SurfaceIdentifierDef ExactWheel(double start_slip = SurfaceIdentifierDef{}.start_slip) {
  SurfaceIdentifierDef def;
  def.start_slip = start_slip;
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
    SurfaceIdentifier id(ExactWheel(), 0);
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
  // the μ-jump scenes, tests/config/identified_reference_test.cc), so only the dither shows the
  // new curve: 0.15 s after the jump the friction used is within 3 % of the new maximum.
  const auto dry = Burckhardt(1.2801, 23.99, 0.52), snow = Burckhardt(0.1946, 94.129, 0.0646);
  for (const auto& [from, to] : {std::pair{dry, snow}, std::pair{snow, dry}}) {
    SurfaceIdentifier id(ExactWheel(), 0);
    SyntheticWheel wheel(from);
    for (int k = 0; k * kTs < 0.5; ++k) wheel.Step(id);
    wheel.set_mu(to);
    for (int k = 0; k * kTs < 0.15; ++k) wheel.Step(id);
    EXPECT_GE(to(wheel.slip()), 0.97 * to(PeakSlip(to)));
  }
}

TEST(SurfaceIdentifier, KeepsTheInitialSlipUntilTheWheelBrakes) {
  SurfaceIdentifier id(ExactWheel(0.12), 0);
  for (int k = 0; k < 100; ++k) EXPECT_EQ(id.Update(0.0, 60.0, 20.0, kTs), 0.12);
}

TEST(SurfaceIdentifier, HoldsItsReferenceBelowTheGateSpeedBeforeAnyData) {
  // Below reference.min_speed_mps the slip estimate is meaningless: λd stays where it was.
  SurfaceIdentifier id(ExactWheel(0.12), 0);
  for (int k = 0; k < 100; ++k) EXPECT_EQ(id.Update(500.0, 4.0, 1.5, kTs), 0.12);
}

TEST(SurfaceIdentifier, HoldsItsReferenceWhileTheEcuHoldsTheBrakeAndForThreeFilterSpansAfter) {
  // A release is a transient the ECU caused: data that would move λd (a free-rolling wheel, then
  // the re-apply's dive) leave it where it was until 3 τ after the hold ends.
  const auto dry = Burckhardt(1.2801, 23.99, 0.52);
  SurfaceIdentifier id(ExactWheel(), 0);
  SyntheticWheel wheel([&](double l) { return 0.9 * dry(l); });
  for (int k = 0; k * kTs < 0.2; ++k) wheel.Step(id);
  const double held = id.optimal_slip();
  for (int k = 0; k < 30; ++k) {
    EXPECT_EQ(id.Update(k % 2 ? 0.0 : 2000.0, 20.0 + k, 15.0, kTs, true), held);
  }
  const int after = static_cast<int>(3.0 * ExactWheel().filter_s / kTs);
  for (int k = 0; k < after; ++k) EXPECT_EQ(id.Update(2000.0, 20.0, 15.0, kTs), held);
}

TEST(SurfaceIdentifier, StopsWhereTheToneWheelGivesFewerThanFiveEdgesPerMemory) {
  // v_gate = 2π · 5 R / (N T_mem (1 − 0.3)) on the ECU's own sensors; oracle: min_speed_mps.
  SurfaceIdentifierDef def = ExactWheel();
  EXPECT_EQ(SurfaceIdentifier(def, 0).gate_speed_mps(), def.min_speed_mps);
  def.wheel_teeth = 48;
  const double expected = 2.0 * std::numbers::pi * 5.0 * kR / (48 * def.memory_s * 0.7);
  EXPECT_NEAR(SurfaceIdentifier(def, 0).gate_speed_mps(), expected, 1e-12);
  EXPECT_GT(expected, def.min_speed_mps);
}

TEST(SurfaceIdentifier, HoldsTheMeanOfItsRecentReferenceBelowTheGate) {
  // Once v̂ falls below the gate λd goes to its centre's recent mean and stays there.
  const auto dry = Burckhardt(1.2801, 23.99, 0.52);
  SurfaceIdentifier id(ExactWheel(), 0);
  SyntheticWheel wheel([&](double l) { return 0.9 * dry(l); });
  double centre_sum = 0.0;
  int n = 0;
  for (int k = 0; k * kTs < 0.4; ++k) {
    wheel.Step(id);
    if (k * kTs > 0.3) centre_sum += id.centre_slip(), ++n;
  }
  double below = 0.0;
  for (int k = 0; k < 200; ++k) below = id.Update(500.0, 4.0, 1.5, kTs);
  EXPECT_NEAR(below, centre_sum / n, 0.01);
  EXPECT_EQ(id.Update(500.0, 4.0, 1.5, kTs), below);
}

TEST(SurfaceIdentifier, HoldsBelowTheGateAMeanThatCarriesNoStartValue) {
  // A stop whose gate comes 0.15 s after onset, from a start of 0.5 on dry asphalt (λ* 0.17):
  // λd held below the gate is its centre's mean since the memory filled, not pulled up toward
  // the start that an exponential mean begun at it would still hold a quarter of.
  const auto dry = Burckhardt(1.2801, 23.99, 0.52);
  SurfaceIdentifier id(ExactWheel(0.5), 0);
  SyntheticWheel wheel([&](double l) { return 0.9 * dry(l); });
  for (int k = 0; k * kTs < 0.15; ++k) wheel.Step(id);
  const double last = id.centre_slip();
  double below = 0.0;
  for (int k = 0; k < 200; ++k) below = id.Update(500.0, 4.0, 1.5, kTs);
  EXPECT_LT(below, last + 0.03);
  EXPECT_LT(below, 0.25);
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
