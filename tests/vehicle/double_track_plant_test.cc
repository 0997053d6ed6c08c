// The double-track reference against closed forms (docs/design.md §9; vehicle/README.md,
// "Double-track plant"). The default CarDef (CommonRoad BMW 320i) on Burckhardt surfaces, RK4 at
// the project's default step 1e-4 s. Measured figures are in each test's comment.
#include "brakelab/vehicle/double_track_plant.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "brakelab/common/config_error.h"
#include "brakelab/tests/support/step_features.h"
#include "brakelab/tire/burckhardt_tire.h"
#include "brakelab/tire/pacejka_tire.h"
#include "brakelab/vehicle/body_modes.h"

namespace brakelab {
namespace {

using Torques = std::array<double, kCarWheels>;

constexpr double kStep = 1e-4;
constexpr double kLock = 5000.0;  // N·m: far above R μmax Fz of any wheel (≈ 1.5 kN·m)
constexpr double kDeg = std::numbers::pi / 180.0;

std::shared_ptr<const TireModel> Surface(const std::string& name) {
  BurckhardtDef d;
  d.c = *BurckhardtPreset(name);
  d.label = name;
  return std::make_shared<BurckhardtTire>(d);
}

Road UniformRoad(const std::string& name = "dry_asphalt") { return Road::Uniform(Surface(name)); }

// Left half (road y ≥ 0) dry asphalt, right half (y < 0) ice.
Road SplitMuRoad() {
  Road road = UniformRoad("ice");
  RoadPatch left;
  left.y_min_m = 0.0;
  left.tire = Surface("dry_asphalt");
  road.AddPatch(left);
  return road;
}

// The quasi-static transfer, whose closed forms these tests check; the body's dynamics are
// tested below ("Body dynamics").
CarDef Car(double v0_mps) {
  CarDef c;
  c.initial_speed_mps = v0_mps;
  c.load_transfer = LoadTransfer::kQuasiStatic;
  return c;
}

double RelErr(double a, double b) { return std::abs(a - b) / std::abs(b); }

double AxleLoad(const CarState& s, bool front) {
  return front ? s.wheels[kFrontLeft].fz_n + s.wheels[kFrontRight].fz_n
               : s.wheels[kRearLeft].fz_n + s.wheels[kRearRight].fz_n;
}

// Advances until vx ≤ v_target (or t_max) and returns the crossing time, interpolated linearly.
double TimeAtSpeed(DoubleTrackPlant& p, const Torques& tb, double v_target, double t_max = 20.0) {
  CarState prev = p.State();
  while (prev.t_s < t_max) {
    p.Advance(tb, 0.0);
    const CarState s = p.State();
    if (s.vx_mps <= v_target) {
      return prev.t_s + (prev.vx_mps - v_target) / (prev.vx_mps - s.vx_mps) * p.step_s();
    }
    prev = s;
  }
  ADD_FAILURE() << "speed " << v_target << " m/s not reached by t = " << t_max << " s";
  return t_max;
}

void RunFor(DoubleTrackPlant& p, const Torques& tb, double steer_rad, double duration_s) {
  const int n = static_cast<int>(std::lround(duration_s / p.step_s()));
  for (int i = 0; i < n; ++i) p.Advance(tb, steer_rad);
}

// Steady deceleration −dvx/dt over the window [v_hi, v_lo] (constant once the wheels settle).
double WindowDeceleration(DoubleTrackPlant& p, const Torques& tb, double v_hi, double v_lo) {
  const double t_hi = TimeAtSpeed(p, tb, v_hi);
  const double t_lo = TimeAtSpeed(p, tb, v_lo);
  return (v_hi - v_lo) / (t_lo - t_hi);
}

// Axle cornering stiffness from the tire at the static load of one wheel: C = −dFy/dα at α = 0,
// by a central difference at ±1e-6 rad (Burckhardt: Fz μ'(0)).
double AxleCorneringStiffness(const TireModel& tire, double fz_wheel_n) {
  const double da = 1e-6;
  const double fy_plus = tire.Force({0.0, da, fz_wheel_n}).fy_n;
  const double fy_minus = tire.Force({0.0, -da, fz_wheel_n}).fy_n;
  return -2.0 * (fy_plus - fy_minus) / (2.0 * da);
}

// Linear single-track steady yaw rate r = v δ / (L + K v²), K = (m/L)(b/Cf − a/Cr) [rad·s²/m].
double SingleTrackYawRate(const CarDef& c, const TireModel& tire, double v_mps, double steer_rad) {
  const CarMassProperties mp = DeriveMassProperties(c);
  const double cf = AxleCorneringStiffness(tire, mp.static_fz_n[kFrontLeft]);
  const double cr = AxleCorneringStiffness(tire, mp.static_fz_n[kRearLeft]);
  const double k = c.mass_kg / c.wheelbase_m * (mp.b_m / cf - mp.a_m / cr);
  return v_mps * steer_rad / (c.wheelbase_m + k * v_mps * v_mps);
}

// A test surface whose friction falls with load, μ ∝ (1 − Fz/Fz_ref) (real tires are
// load-degressive): the cornering stiffness per newton is then lower on the heavier front axle,
// so the car understeers (K > 0), which the Burckhardt tire alone (C ∝ Fz: K = 0) cannot show.
class LoadSensitiveTire final : public TireModel {
 public:
  explicit LoadSensitiveTire(double fz_ref_n) : base_(BurckhardtDef{}), fz_ref_n_(fz_ref_n) {}
  double Mu(double slip) const override { return base_.Mu(slip); }
  double MuSlope(double slip) const override { return base_.MuSlope(slip); }
  double MuMax() const override { return base_.MuMax(); }
  double OptimalSlip() const override { return base_.OptimalSlip(); }
  double theta() const override { return base_.theta(); }
  std::string label() const override { return "load_sensitive"; }
  TireForce Force(const TireSlip& slip) const override {
    TireForce f = base_.Force(slip);
    const double scale = 1.0 - slip.fz_n / fz_ref_n_;
    f.fx_n *= scale;
    f.fy_n *= scale;
    return f;
  }

 private:
  BurckhardtTire base_;
  double fz_ref_n_;
};

TEST(DoubleTrackPlant, CarriesTheStaticAxleLoadsAtRestWithoutBrakes) {
  // Measured: front 5 915.957 N = m g b/L, rear 4 809.316 N = m g a/L, equal to 1e-6 N.
  const CarDef c = Car(0.0);
  DoubleTrackPlant p(c, UniformRoad(), kStep);
  RunFor(p, {0, 0, 0, 0}, 0.0, 0.1);
  const CarState s = p.State();
  const double w = c.mass_kg * c.gravity_mps2, l = c.wheelbase_m, a = c.cg_to_front_axle_m;
  EXPECT_LT(RelErr(AxleLoad(s, true), w * (l - a) / l), 0.005);
  EXPECT_LT(RelErr(AxleLoad(s, false), w * a / l), 0.005);
}

// Constant torques 800/800/400/400 N·m from 100 km/h: the deceleration from the velocity drop
// over [t − 0.1, t + 0.1] s and the state at t.
struct SteadyBrakingResult {
  double decel_mps2;
  CarState mid;
};
SteadyBrakingResult SteadyBraking(const CarDef& c, double t_s) {
  const Torques tb = {800, 800, 400, 400};
  DoubleTrackPlant p(c, UniformRoad(), kStep);
  RunFor(p, tb, 0.0, t_s - 0.1);
  const double v0 = p.State().vx_mps;
  RunFor(p, tb, 0.0, 0.1);
  const CarState mid = p.State();
  RunFor(p, tb, 0.0, 0.1);
  return {(v0 - p.State().vx_mps) / 0.2, mid};
}

TEST(DoubleTrackPlant, TransfersMDHOverLToTheFrontAxleInSteadyBraking) {
  // Constant torques 800/800/400/400 N·m; d from the velocity drop over [0.9, 1.1] s, the loads
  // at 1.0 s. Measured: d = 6.072 m/s², front-axle gain 1 477.97 N = m d h/L (error 9e-13), the
  // rear loses the same.
  const CarDef c = Car(100.0 / 3.6);
  const auto [d, mid] = SteadyBraking(c, 1.0);
  const double w = c.mass_kg * c.gravity_mps2, l = c.wheelbase_m, a = c.cg_to_front_axle_m;
  const double transfer = c.mass_kg * d * c.cg_height_m / l;
  EXPECT_GT(d, 5.0);
  EXPECT_LT(RelErr(AxleLoad(mid, true) - w * (l - a) / l, transfer), 0.02);
  EXPECT_LT(RelErr(w * a / l - AxleLoad(mid, false), transfer), 0.02);
}

TEST(DoubleTrackPlant, DeceleratesWithTheFrontAxleLockedAtTheLoadTransferClosedForm) {
  // d = g μs b / (L − μs h + 2 J L/(m R²)): each free rear wheel is spun down by a forward road
  // force J d/R² (docs/design.md §9). Window 25 → 5 m/s. Measured: d = 4.79886 m/s² vs closed
  // form 4.79904 (error 4e-5); without the wheel term the closed form is 3.2 % higher.
  const CarDef c = Car(100.0 / 3.6);
  DoubleTrackPlant p(c, UniformRoad(), kStep);
  const double d = WindowDeceleration(p, {kLock, kLock, 0, 0}, 25.0, 5.0);
  const double mu_s = Surface("dry_asphalt")->Mu(1.0);
  const double l = c.wheelbase_m, b = l - c.cg_to_front_axle_m, h = c.cg_height_m;
  const double r = c.wheel_radius_m;
  const double wheels = 2.0 * c.wheel_inertia_kgm2 * l / (c.mass_kg * r * r);
  const double closed = c.gravity_mps2 * mu_s * b / (l - mu_s * h + wheels);
  EXPECT_LT(RelErr(d, closed), 0.01);
}

TEST(DoubleTrackPlant, DeceleratesWithTheRearAxleLockedAtTheLoadTransferClosedForm) {
  // d = g μs a / (L + μs h + 2 J L/(m R²)), window 25 → 5 m/s. Measured: d = 2.79676 m/s² vs
  // closed form 2.79678 (error 9e-6); without the wheel term the closed form is 2.2 % higher.
  const CarDef c = Car(100.0 / 3.6);
  DoubleTrackPlant p(c, UniformRoad(), kStep);
  const double d = WindowDeceleration(p, {0, 0, kLock, kLock}, 25.0, 5.0);
  const double mu_s = Surface("dry_asphalt")->Mu(1.0);
  const double l = c.wheelbase_m, a = c.cg_to_front_axle_m, h = c.cg_height_m;
  const double r = c.wheel_radius_m;
  const double wheels = 2.0 * c.wheel_inertia_kgm2 * l / (c.mass_kg * r * r);
  const double closed = c.gravity_mps2 * mu_s * a / (l + mu_s * h + wheels);
  EXPECT_LT(RelErr(d, closed), 0.01);
}

TEST(DoubleTrackPlant, StopsWithAllWheelsLockedInTheSlidingFrictionDistance) {
  // From 100 km/h to 0.5 m/s: (v0² − vs²)/(2 g μ(1)) = 51.723 m. Measured: 51.431 m (error
  // 0.56 %: the wheels pass the μ peak, 1.17 against μ(1) = 0.76, while locking up).
  const CarDef c = Car(100.0 / 3.6);
  DoubleTrackPlant p(c, UniformRoad(), kStep);
  const Torques tb = {kLock, kLock, kLock, kLock};
  CarState prev = p.State();
  double distance = 0.0;
  while (prev.t_s < 10.0) {
    p.Advance(tb, 0.0);
    const CarState s = p.State();
    if (s.speed_mps <= 0.5) {
      distance =
          prev.x_m + (prev.speed_mps - 0.5) / (prev.speed_mps - s.speed_mps) * (s.x_m - prev.x_m);
      break;
    }
    prev = s;
  }
  const double v0 = c.initial_speed_mps, mu_s = Surface("dry_asphalt")->Mu(1.0);
  const double closed = (v0 * v0 - 0.5 * 0.5) / (2.0 * c.gravity_mps2 * mu_s);
  EXPECT_LT(RelErr(distance, closed), 0.01);
}

TEST(DoubleTrackPlant, BalancesTheTireImpulseAgainstTheMomentumChangeWhileYawing) {
  // 4° of steer and uneven torques for 2 s on dry asphalt: the car turns through ψ = 0.84 rad
  // while braking, m Δv = (−15 128, 15 776) N·s. Measured: |Σ∫F dt − m Δv| / |m Δv| = 1.1e-14.
  const CarDef c = Car(100.0 / 3.6);
  DoubleTrackPlant p(c, UniformRoad(), kStep);
  const CarLedger start = p.Ledger();
  RunFor(p, {700, 500, 400, 200}, 4.0 * kDeg, 2.0);
  const CarLedger end = p.Ledger();
  const double dpx = end.momentum_x_nsx - start.momentum_x_nsx;
  const double dpy = end.momentum_y_nsx - start.momentum_y_nsx;
  EXPECT_GT(std::abs(dpy), 0.2 * std::abs(dpx));  // the lateral ledger is exercised
  const double mismatch =
      std::hypot(end.tire_impulse_x_ns - dpx, end.tire_impulse_y_ns - dpy) / std::hypot(dpx, dpy);
  EXPECT_LT(mismatch, 1e-6);
}

TEST(DoubleTrackPlant, StaysStraightWhenBrakingASymmetricCarOnAUniformRoad) {
  // Rear locked, front rolling: the directionally unstable case, where any left/right asymmetry
  // of the bookkeeping would grow. Measured: max |ψ| = max |y| = 0 exactly over the 3.76 s stop.
  const CarDef c = Car(100.0 / 3.6);
  DoubleTrackPlant p(c, UniformRoad(), kStep);
  double max_yaw = 0.0, max_y = 0.0;
  while (p.State().speed_mps > 0.5 && p.State().t_s < 15.0) {
    p.Advance({1000, 1000, kLock, kLock}, 0.0);
    max_yaw = std::max(max_yaw, std::abs(p.State().yaw_rad));
    max_y = std::max(max_y, std::abs(p.State().y_m));
  }
  EXPECT_LE(p.State().speed_mps, 0.5);
  EXPECT_LT(max_yaw, 1e-6);
  EXPECT_LT(max_y, 1e-6);
}

TEST(DoubleTrackPlant, YawsTowardTheHighFrictionSideOnSplitMuWithAllWheelsLocked) {
  // Left wheels on dry asphalt (μ(1) = 0.76), right on ice (0.049). The left braking forces point
  // backwards at y = +track/2, so the yaw moment −y Fbx = (track/2)(Fx_left − Fx_right) > 0: the
  // car turns left (ψ > 0), toward the high-μ side. Measured after 0.5 s: ψ = 0.171 rad,
  // r = 0.66 rad/s.
  const CarDef c = Car(100.0 / 3.6);
  DoubleTrackPlant p(c, SplitMuRoad(), kStep);
  RunFor(p, {kLock, kLock, kLock, kLock}, 0.0, 0.5);
  EXPECT_GT(p.State().yaw_rad, 0.02);
  EXPECT_GT(p.State().yaw_rate_radps, 0.0);
}

TEST(DoubleTrackPlant, StartsToYawOnSplitMuAtTheFrictionDifferenceOverTheYawInertia) {
  // Just after lock-up (r still small), r' = (track/2) (μd(1) − μi(1)) (m g/2) / Iz with Iz the
  // whole car's (DeriveMassProperties); the left side carries m g/2 whatever the pitch transfer.
  // r' from r over [0.05, 0.07] s. Measured: 1.3323 vs closed form 1.3438 rad/s² (error 0.86 %).
  const CarDef c = Car(100.0 / 3.6);
  DoubleTrackPlant p(c, SplitMuRoad(), kStep);
  const Torques tb = {kLock, kLock, kLock, kLock};
  RunFor(p, tb, 0.0, 0.05);
  const double r0 = p.State().yaw_rate_radps;
  for (const auto& w : p.State().wheels) ASSERT_EQ(w.omega_radps, 0.0);
  RunFor(p, tb, 0.0, 0.02);
  const double yaw_accel = (p.State().yaw_rate_radps - r0) / 0.02;
  const double dmu = Surface("dry_asphalt")->Mu(1.0) - Surface("ice")->Mu(1.0);
  const double closed = 0.5 * c.track_width_m * dmu * 0.5 * c.mass_kg * c.gravity_mps2 /
                        DeriveMassProperties(c).total_yaw_inertia_kgm2;
  EXPECT_LT(RelErr(yaw_accel, closed), 0.02);
}

TEST(DoubleTrackPlant, SettlesAtTheSingleTrackYawRateAfterASteerStep) {
  // 1° at 15 m/s, no brakes, 4 s after the step. Burckhardt's C = Fz μ'(0) is proportional to
  // the load, so K = 0 (neutral steer): r = v δ / L. Measured: r = 0.101385 vs 0.101329 rad/s at
  // the current v (error 5.5e-4); the speed falls 0.033 m/s (the front lateral force's drag).
  const CarDef c = Car(15.0);
  DoubleTrackPlant p(c, UniformRoad(), kStep);
  RunFor(p, {0, 0, 0, 0}, 1.0 * kDeg, 4.0);
  const CarState s = p.State();
  const double closed = SingleTrackYawRate(c, *Surface("dry_asphalt"), s.vx_mps, 1.0 * kDeg);
  EXPECT_LT(RelErr(s.yaw_rate_radps, closed), 0.02);
}

TEST(DoubleTrackPlant, UndersteersAtTheSingleTrackYawRateWithALoadSensitiveTire) {
  // μ ∝ (1 − Fz/8 kN): K = 5.3e-4 rad·s²/m; 0.25° at 20 m/s. Measured: r = 0.031059 vs closed
  // form 0.031269 rad/s (error 0.67 %, the curvature of μ(s) at α ≈ 3 mrad); neutral steer
  // v δ/L is 8.2 % off.
  const CarDef c = Car(20.0);
  const auto tire = std::make_shared<LoadSensitiveTire>(8000.0);
  DoubleTrackPlant p(c, Road::Uniform(tire), kStep);
  RunFor(p, {0, 0, 0, 0}, 0.25 * kDeg, 4.0);
  const CarState s = p.State();
  const double closed = SingleTrackYawRate(c, *tire, s.vx_mps, 0.25 * kDeg);
  const double neutral = s.vx_mps * 0.25 * kDeg / c.wheelbase_m;
  EXPECT_LT(RelErr(s.yaw_rate_radps, closed), 0.02);
  EXPECT_GT(RelErr(s.yaw_rate_radps, neutral), 0.04);  // the K v² term is resolved
}

TEST(DoubleTrackPlant, TracksTheSameTrajectoryWithTheLoadsOfThePreviousStep) {
  // Braking 1200/1200/600/600 N·m with 2° of steer for 2 s: the fixed point (default) against
  // one step of lag. Measured: position 4.1e-4 m apart after 40.4 m (1.0e-5), ψ 1.25e-5 rad of
  // 0.437 (2.9e-5); wheel loads ≤ 8.8 N apart in the first 0.1 s (the slip build-up at brake
  // onset, 0.37 % of a static load), ≤ 0.44 N after.
  const CarDef c = Car(100.0 / 3.6);
  DoubleTrackPlant fixed(c, UniformRoad(), kStep, LoadTransferSolve::kFixedPoint);
  DoubleTrackPlant lagged(c, UniformRoad(), kStep, LoadTransferSolve::kPreviousStep);
  const Torques tb = {1200, 1200, 600, 600};
  double max_dfz = 0.0, onset_dfz = 0.0;
  for (int i = 0; i < 20000; ++i) {
    fixed.Advance(tb, 2.0 * kDeg);
    lagged.Advance(tb, 2.0 * kDeg);
    const CarState a = fixed.State(), b = lagged.State();
    for (int w = 0; w < kCarWheels; ++w) {
      double& m = i < 1000 ? onset_dfz : max_dfz;
      m = std::max(m, std::abs(a.wheels[w].fz_n - b.wheels[w].fz_n));
    }
  }
  const CarState a = fixed.State(), b = lagged.State();
  EXPECT_LT(std::hypot(a.x_m - b.x_m, a.y_m - b.y_m), 1e-4 * std::hypot(a.x_m, a.y_m));
  EXPECT_LT(std::abs(a.yaw_rad - b.yaw_rad), 1e-4 * std::abs(a.yaw_rad));
  const double static_fz = DeriveMassProperties(c).static_fz_n[kRearLeft];
  EXPECT_LT(onset_dfz, 0.01 * static_fz);
  EXPECT_LT(max_dfz, 1.0);
}

TEST(DoubleTrackPlant, ConvergesAtFourthOrderInTheStep) {
  // Distance in 1 s of smooth braking (800/800/400/400 N·m, 1° steer) at h = 2, 1, 0.5 ms.
  // Measured order: 4.7.
  auto x_at_1s = [](double h) {
    DoubleTrackPlant p(Car(100.0 / 3.6), UniformRoad(), h);
    RunFor(p, {800, 800, 400, 400}, 1.0 * kDeg, 1.0);
    return p.State().x_m;
  };
  const double d1 = x_at_1s(2e-3), d2 = x_at_1s(1e-3), d3 = x_at_1s(5e-4);
  EXPECT_GT(std::log2(std::abs(d1 - d2) / std::abs(d2 - d3)), 3.5);
}

TEST(DoubleTrackPlant, BrakesAPacejkaCarStraightWithItsRightTiresMirrored) {
  // The Pacejka table's ply-steer and conicity give a side force at α = 0; mirrored on the right
  // (tire_model.h MirroredForce) the two sides cancel. Unmirrored, the same stop drifted 2.8°.
  const CarDef c = Car(100.0 / 3.6);
  DoubleTrackPlant p(c, Road::Uniform(std::make_shared<PacejkaTire>()), kStep);
  double max_yaw = 0.0, max_y = 0.0;
  while (p.State().speed_mps > 0.5 && p.State().t_s < 15.0) {
    p.Advance({1200, 1200, 600, 600}, 0.0);
    max_yaw = std::max(max_yaw, std::abs(p.State().yaw_rad));
    max_y = std::max(max_y, std::abs(p.State().y_m));
  }
  EXPECT_LE(p.State().speed_mps, 0.5);
  EXPECT_LT(max_yaw, 1e-9);
  EXPECT_LT(max_y, 1e-9);
}

// ---- Lift-off and overturning (docs/design.md §9, "Lift-off and overturning") ----------------

// Σ Fz, Σ x Fz and Σ y Fz of the default car's hub rectangle.
std::array<double, 3> LoadMoments(const std::array<double, kCarWheels>& fz) {
  const CarMassProperties p = DeriveMassProperties(CarDef{});
  std::array<double, 3> m{};
  for (int i = 0; i < kCarWheels; ++i) {
    m[0] += fz[i];
    m[1] += p.hub_x_m[i] * fz[i];
    m[2] += p.hub_y_m[i] * fz[i];
  }
  return m;
}

TEST(SupportWheelLoads, KeepsTheSpringSplitWhileEveryLoadIsPositive) {
  const std::array<double, kCarWheels> fz = {3100.0, 2700.0, 2500.0, 2100.0};
  const SupportLoads s = SupportWheelLoads(fz);
  EXPECT_FALSE(s.lost);
  for (int i = 0; i < kCarWheels; ++i) EXPECT_EQ(s.fz_n[i], fz[i]);
}

TEST(SupportWheelLoads, LiftsTheUnloadedWheelAndKeepsTheWeightAndBothMomentsOnTheOtherThree) {
  // A turn to the right under braking: the inner front wheel (fl) would pull on the road.
  const std::array<double, kCarWheels> fz = {-400.0, 6200.0, 1300.0, 3600.0};
  const SupportLoads s = SupportWheelLoads(fz);
  EXPECT_FALSE(s.lost);
  EXPECT_EQ(s.fz_n[kFrontLeft], 0.0);
  for (double f : s.fz_n) EXPECT_GE(f, 0.0);
  const auto before = LoadMoments(fz), after = LoadMoments(s.fz_n);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(after[k], before[k], 1e-9 * 1e4) << k;
}

TEST(SupportWheelLoads, LosesTheSupportWhenBothRearWheelsWouldPullOnTheRoad) {
  // The centre of pressure ahead of the front axle: no loads ≥ 0 can carry the pitch moment.
  const SupportLoads s = SupportWheelLoads({5600.0, 5600.0, -240.0, -240.0});
  EXPECT_TRUE(s.lost);
  EXPECT_EQ(s.fz_n[kRearLeft], 0.0);
  EXPECT_EQ(s.fz_n[kRearRight], 0.0);
}

// Every wheel locked on dry asphalt: decelerates at μ(1) g, so the rear lifts once μ(1) h > a.
bool LosesSupportInALockedStop(double cg_height_m, double* max_decel_mps2) {
  CarDef c = Car(100.0 / 3.6);
  c.cg_height_m = cg_height_m;
  DoubleTrackPlant p(c, UniformRoad(), kStep);
  double v_prev = p.State().vx_mps;
  *max_decel_mps2 = 0.0;
  while (p.State().speed_mps > 1.0 && p.State().t_s < 10.0) {
    p.Advance({kLock, kLock, kLock, kLock}, 0.0);
    const CarState s = p.State();
    if (s.support_lost) return true;
    double total = 0.0;
    for (const auto& w : s.wheels) total += w.fz_n;
    EXPECT_NEAR(total, c.mass_kg * c.gravity_mps2, 1e-6);
    *max_decel_mps2 = std::max(*max_decel_mps2, (v_prev - s.vx_mps) / kStep);
    v_prev = s.vx_mps;
  }
  return false;
}

TEST(DoubleTrackPlant, KeepsItsRearWheelsDownInALockedStopJustBelowMuHEqualsA) {
  // h = 0.97 a/μmax = 0.96 m: the wheels pass the μ peak (1.17) while locking up, then slide at
  // μ(1) = 0.76; the rear keeps at least 3 % of its share and the deceleration stays below g a/h.
  const double mu_peak = Surface("dry_asphalt")->MuMax();
  const double a = CarDef{}.cg_to_front_axle_m, h = 0.97 * a / mu_peak;
  double decel = 0.0;
  EXPECT_FALSE(LosesSupportInALockedStop(h, &decel));
  EXPECT_LE(decel, 9.81 * a / h * (1.0 + 1e-6));
}

TEST(DoubleTrackPlant, LosesItsSupportInALockedStopJustAboveMuHEqualsA) {
  // h = 1.03 a/μ(1) = 1.57 m: even the sliding wheels need the centre of pressure ahead of the
  // front axle.
  const double mu_s = Surface("dry_asphalt")->Mu(1.0);
  double decel = 0.0;
  EXPECT_TRUE(LosesSupportInALockedStop(1.03 * CarDef{}.cg_to_front_axle_m / mu_s, &decel));
}

// A steady turn at 20 m/s with 6° of steer, no brake: the lateral acceleration saturates near
// μ g; the inner wheels lift once a_y h > g t/2 (the static stability factor t/(2h)).
bool RollsOverInATurn(double track_m, double* max_ay_mps2) {
  CarDef c = Car(20.0);
  c.track_width_m = track_m;
  DoubleTrackPlant p(c, UniformRoad(), kStep);
  *max_ay_mps2 = 0.0;
  CarState prev = p.State();
  while (p.State().t_s < 3.0) {
    p.Advance({0, 0, 0, 0}, 6.0 * kDeg);
    const CarState s = p.State();
    if (s.support_lost) return true;
    // a_y = v_y' + r v_x in the body frame.
    const double ay = (s.vy_mps - prev.vy_mps) / kStep + s.yaw_rate_radps * s.vx_mps;
    *max_ay_mps2 = std::max(*max_ay_mps2, std::abs(ay));
    prev = s;
  }
  return false;
}

TEST(DoubleTrackPlant, RollsOverInATurnExactlyWhenTheStaticStabilityFactorIsBelowTheGrip) {
  // With the default h = 0.574 m: a track of 1.387 m (SSF 1.21) stays on its wheels at the
  // measured a_y; 0.9 m (SSF 0.78 < μ) rolls over. On its wheels a_y h ≤ g t/2 always holds.
  double ay = 0.0;
  const double h = CarDef{}.cg_height_m;
  EXPECT_FALSE(RollsOverInATurn(1.387, &ay));
  EXPECT_LE(ay * h, 9.81 * 1.387 / 2.0);
  EXPECT_GT(ay, 0.5 * 9.81);  // the turn is a hard one
  EXPECT_TRUE(RollsOverInATurn(0.9, &ay));
  EXPECT_LE(ay * h, 9.81 * 0.9 / 2.0 * (1.0 + 1e-3));
}

TEST(DoubleTrackPlant, BrakesWithTheDisturbanceTorqueAloneAtItsClosedForm) {
  // No commanded torque, a bias of 300 N·m on each brake (brake_disturbance.h): d = 4 T/(R m_eff)
  // with m_eff = m + 4 J/R² (the rolling wheels' inertia). Window 25 → 15 m/s.
  CarDef c = Car(100.0 / 3.6);
  c.disturbance.bias_nm = 300.0;
  DoubleTrackPlant p(c, UniformRoad(), kStep);
  const double d = WindowDeceleration(p, {0, 0, 0, 0}, 25.0, 15.0);
  const double r = c.wheel_radius_m;
  const double closed = 4.0 * 300.0 / r / (c.mass_kg + 4.0 * c.wheel_inertia_kgm2 / (r * r));
  EXPECT_LT(RelErr(d, closed), 0.01);
}

// ---- Body dynamics (LoadTransfer::kDynamic; docs/design.md §9) -------------------------------

CarDef DynamicCar(double v0_mps) {
  CarDef c = Car(v0_mps);
  c.load_transfer = LoadTransfer::kDynamic;
  return c;
}

TEST(DoubleTrackPlantBody, StartsAtRestInItsStaticEquilibrium) {
  // The springs carry the static loads less the wheels' weight, the tires the static loads: after
  // 1 s nothing has moved. Measured: |pitch|, |roll| = 0, axle loads equal to 1e-9 N.
  const CarDef c = DynamicCar(0.0);
  DoubleTrackPlant p(c, UniformRoad(), kStep);
  RunFor(p, {0, 0, 0, 0}, 0.0, 1.0);
  const CarState s = p.State();
  const CarMassProperties mp = DeriveMassProperties(c);
  EXPECT_NEAR(s.pitch_rad, 0.0, 1e-12);
  EXPECT_NEAR(s.roll_rad, 0.0, 1e-12);
  EXPECT_NEAR(s.cg_height_m, c.cg_height_m, 1e-12);
  for (int i = 0; i < kCarWheels; ++i) EXPECT_NEAR(s.wheels[i].fz_n, mp.static_fz_n[i], 1e-6);
}

TEST(DoubleTrackPlantBody, SettlesAtTheStaticLoadTransferMDHOverLInSteadyBraking) {
  // Constant torques 800/800/400/400 N·m: once the pitch motion has died out (ζ ≈ 0.37 at
  // 1.5 Hz: e^(−ζ ω t) < 1e-2 after 1.3 s), the axle loads are the statics of the whole car:
  // m d h/L, plus the sprung CG's shift over the hubs m_s g (h_s − R) θ/L (the body leans
  // forward by θ on its springs). d from the velocity drop over [1.4, 1.6] s, the loads at 1.5 s.
  const CarDef c = DynamicCar(100.0 / 3.6);
  const auto [d, mid] = SteadyBraking(c, 1.5);
  const double w = c.mass_kg * c.gravity_mps2, l = c.wheelbase_m, a = c.cg_to_front_axle_m;
  const CarMassProperties mp = DeriveMassProperties(c);
  const double lean = mp.chassis_mass_kg * c.gravity_mps2 *
                      (c.cg_height_m + mp.chassis_cg_z_m - c.wheel_radius_m) * mid.pitch_rad;
  const double transfer = (c.mass_kg * d * c.cg_height_m + lean) / l;
  // Measured: 0.55 % (the wheels' spin-down J ω' passes through the brakes, not the road).
  EXPECT_LT(RelErr(AxleLoad(mid, true) - w * (l - a) / l, transfer), 0.01);
  EXPECT_GT(mid.pitch_rad, 1.0 * kDeg);  // nose down
}

TEST(DoubleTrackPlantBody, SettlesAtTheStaticLateralTransferMAHOverTInASteadyTurn) {
  // 2° at 20 m/s, no brakes, 3 s: the car rolls to the outside (right side down in a left turn:
  // roll > 0), and the total left/right transfer is (m a_y h + m_s g (h_s − R) φ)/t, the second
  // term the sprung CG's shift over the hubs (12 % of the first here: the roll is 18°/g).
  const CarDef c = DynamicCar(20.0);
  DoubleTrackPlant p(c, UniformRoad(), kStep);
  RunFor(p, {0, 0, 0, 0}, 2.0 * kDeg, 3.0);
  const CarState s0 = p.State();
  RunFor(p, {0, 0, 0, 0}, 2.0 * kDeg, 1e-3);
  const CarState s1 = p.State();
  const double ay = (s1.vy_mps - s0.vy_mps) / 1e-3 + s1.yaw_rate_radps * s1.vx_mps;
  const double right = s1.wheels[kFrontRight].fz_n + s1.wheels[kRearRight].fz_n;
  const double left = s1.wheels[kFrontLeft].fz_n + s1.wheels[kRearLeft].fz_n;
  const CarMassProperties mp = DeriveMassProperties(c);
  const double lean = mp.chassis_mass_kg * c.gravity_mps2 *
                      (c.cg_height_m + mp.chassis_cg_z_m - c.wheel_radius_m) * s1.roll_rad;
  EXPECT_GT(ay, 3.0);
  EXPECT_LT(RelErr(0.5 * (right - left), (c.mass_kg * ay * c.cg_height_m + lean) / c.track_width_m),
            0.005);
  EXPECT_GT(s1.roll_rad, 1.0 * kDeg);
}

// The braking step of tests/plugin/bullet_car_body_test.cc on the analytic body: 400 N·m on
// every wheel from t = 0 (no lock), the pitch sampled every 1 ms for 3 s, read as the Bullet car's
// is and held to the same closed forms (vehicle/body_modes.h).
struct AnalyticPitchStep {
  testing::StepFeatures plant, closed_form;
};
AnalyticPitchStep RunAnalyticBrakingStep(double step_s = kStep,
                                         CarStepScheme scheme = CarStepScheme::kFixed) {
  const CarDef c = DynamicCar(100.0 / 3.6);
  const BodyModes modes = ComputeBodyModes(c);
  DoubleTrackPlant p(c, UniformRoad(), step_s, LoadTransferSolve::kFixedPoint, scheme);
  std::vector<double> t, x, cx;
  double v_half = 0.0, v_end = 0.0, steady = 0.0;
  int n_steady = 0;
  for (int k = 1; k <= 3000; ++k) {
    RunFor(p, {400, 400, 400, 400}, 0.0, 1e-3);
    const CarState s = p.State();
    t.push_back(s.t_s);
    x.push_back(s.pitch_rad);
    if (k == 500) v_half = s.vx_mps;
    if (k == 2500) v_end = s.vx_mps;
    if (k >= 2000) {
      steady += s.pitch_rad;
      ++n_steady;
    }
  }
  const double d = (v_half - v_end) / 2.0;
  for (double ti : t) cx.push_back(PitchStepResponseRad(modes, d, ti));
  return {testing::Features(t, x, steady / n_steady),
          testing::Features(t, cx, d * modes.pitch_per_decel_radpmps2)};
}

TEST(DoubleTrackPlantBody,
     PitchesAtTheClosedFormsSteadyValueFrequencyAndOvershootAfterABrakingStep) {
  // The tolerances of the Bullet car's test (bullet_car_body_test.cc says why each); the analytic
  // body has the massless-wheel corner's gap too (its wheels are masses on the tire springs).
  const AnalyticPitchStep r = RunAnalyticBrakingStep();
  ASSERT_GT(r.closed_form.steady, 0.01);
  EXPECT_NEAR(r.plant.steady, r.closed_form.steady, 0.015 * r.closed_form.steady);
  const auto natural = [](const testing::StepFeatures& f) {
    return f.damped_frequency_hz / std::sqrt(1.0 - f.damping_ratio * f.damping_ratio);
  };
  EXPECT_NEAR(natural(r.plant), natural(r.closed_form), 0.02 * natural(r.closed_form));
  EXPECT_NEAR(r.plant.damping_ratio, r.closed_form.damping_ratio, 0.03);
  EXPECT_NEAR(r.plant.overshoot, r.closed_form.overshoot, 0.04);
}

TEST(DoubleTrackPlantBody, PitchesAsTheFineReferenceDoesUnderTheAdaptiveStepAtOneMillisecond) {
  // The same braking step at 1 ms adaptive (docs/design.md §9, "Step control in the analytic
  // car"): steady pitch, frequency, damping and overshoot within 1e-5 of the reference's.
  const AnalyticPitchStep fine = RunAnalyticBrakingStep();
  const AnalyticPitchStep fast = RunAnalyticBrakingStep(1e-3, CarStepScheme::kAdaptive);
  EXPECT_NEAR(fast.plant.steady, fine.plant.steady, 1e-5 * fine.plant.steady);
  EXPECT_NEAR(fast.plant.damped_frequency_hz, fine.plant.damped_frequency_hz,
              1e-5 * fine.plant.damped_frequency_hz);
  EXPECT_NEAR(fast.plant.damping_ratio, fine.plant.damping_ratio, 1e-5);
  EXPECT_NEAR(fast.plant.overshoot, fine.plant.overshoot, 1e-5);
}

TEST(DoubleTrackPlantBody, LiftsTheRearWheelsOfAHighCarOnTheDynamicOvershootAlone) {
  // h = 0.8 m: quasi-statically the rear keeps 8 % of the weight in an ABS stop at μ ≈ 1.1, but
  // the pitch overshoot (≈ 28 % at ζ ≈ 0.37) takes it past: Fz = 0 for a while, then back down.
  CarDef c = DynamicCar(100.0 / 3.6);
  c.cg_height_m = 0.8;
  DoubleTrackPlant p(c, UniformRoad(), kStep);
  double air = 0.0;
  bool landed = false;
  while (p.State().t_s < 1.5) {
    p.Advance({2000, 2000, 900, 900}, 0.0);
    const double fz = p.State().wheels[kRearLeft].fz_n;
    if (fz == 0.0) air += kStep;
    if (air > 0.0 && fz > 0.0) landed = true;
    EXPECT_FALSE(p.State().support_lost);
  }
  EXPECT_GT(air, 0.01);
  EXPECT_TRUE(landed);
}

// Step control (docs/design.md §9, "Step control in the analytic car"): each 1 ms period in
// ceil(h |λ|max / kAdaptiveStepBound) equal RK4 steps, |λ|max the wheel spin's
// Fz μ'(0) R² / (J max(v, v_floor)) at the stiffest wheel, or the corner's hop if larger.
int ClosedFormParts(const CarDef& c, double period_s, double speed_mps) {
  const CarMassProperties mp = DeriveMassProperties(c);
  const double fz = *std::max_element(mp.static_fz_n.begin(), mp.static_fz_n.end());
  const double slope = Surface("dry_asphalt")->MuSlope(0.0);
  const double spin = fz * slope * c.wheel_radius_m * c.wheel_radius_m /
                      (c.wheel_inertia_kgm2 * std::max(speed_mps, c.slip_speed_floor_mps));
  return static_cast<int>(std::ceil(period_s * spin / kAdaptiveStepBound));
}

TEST(DoubleTrackPlantStepControl, TakesOneStepPerPeriodWhileTheWheelSpinIsSlow) {
  // 30 m/s rolling freely: |λ| = 4.2e3 N · 30.2 · 0.31² / (1.0 · 30) ≈ 0.4e3 1/s, h|λ| ≈ 0.4.
  const CarDef c = Car(30.0);
  ASSERT_EQ(ClosedFormParts(c, 1e-3, 30.0), 1);
  DoubleTrackPlant p(c, UniformRoad(), 1e-3, LoadTransferSolve::kFixedPoint,
                     CarStepScheme::kAdaptive);
  RunFor(p, {0, 0, 0, 0}, 0.0, 0.1);
  EXPECT_EQ(p.steps(), 100);
}

TEST(DoubleTrackPlantStepControl, DividesEachPeriodAsTheWheelSpinStiffensAtLowSpeed) {
  // 2 m/s: the rate grows as 1/v, so each period takes the closed form's parts.
  const CarDef c = Car(2.0);
  const int parts = ClosedFormParts(c, 1e-3, 2.0);
  ASSERT_GE(parts, 2);
  DoubleTrackPlant p(c, UniformRoad(), 1e-3, LoadTransferSolve::kFixedPoint,
                     CarStepScheme::kAdaptive);
  p.Advance({0, 0, 0, 0}, 0.0);
  EXPECT_EQ(p.steps(), parts);
}

TEST(DoubleTrackPlantStepControl, DeceleratesALockedFrontAxleAsTheFineReferenceDoes) {
  // Locked front axle from 25 m/s on dry asphalt: the quasi-static closed-form deceleration
  // window as above, at 1 ms adaptive against the reference's 1e-4 s fixed step. Measured:
  // the two window decelerations agree to 1.4e-12 of their value.
  const Torques tb{kLock, kLock, 0.0, 0.0};
  DoubleTrackPlant fine(Car(25.0), UniformRoad(), kStep);
  DoubleTrackPlant fast(Car(25.0), UniformRoad(), 1e-3, LoadTransferSolve::kFixedPoint,
                        CarStepScheme::kAdaptive);
  const double d_fine = WindowDeceleration(fine, tb, 20.0, 10.0);
  const double d_fast = WindowDeceleration(fast, tb, 20.0, 10.0);
  EXPECT_LT(RelErr(d_fast, d_fine), 1e-9);
}

// The exponential scheme (docs/design.md §9, "Step control in the analytic car"): ETD2RK, exact
// on each wheel spin's linear part, Heun's on the rest.
DoubleTrackPlant ExponentialPlant(const CarDef& c, double step_s) {
  return DoubleTrackPlant(c, UniformRoad(), step_s, LoadTransferSolve::kFixedPoint,
                          CarStepScheme::kExponential);
}

TEST(DoubleTrackPlantExponential, TakesOneStepPerPeriodAtWalkingPaceWhereRk4NeedsSeveral) {
  // 2 m/s: the spin's rate makes the adaptive RK4 divide each period; the exponential step's
  // linear part is exact at any rate, and only the body's modes bound it.
  const CarDef c = Car(2.0);
  ASSERT_GE(ClosedFormParts(c, 1e-3, 2.0), 2);
  DoubleTrackPlant p = ExponentialPlant(c, 1e-3);
  RunFor(p, {300, 300, 150, 150}, 0.0, 0.1);
  EXPECT_EQ(p.steps(), 100);
}

TEST(DoubleTrackPlantExponential, ConvergesAtSecondOrderInTheStep) {
  // The distance in 1 s of smooth braking as in the RK4 test above, at h = 2, 1, 0.5 ms.
  // Measured order: 1.91.
  auto x_at_1s = [](double h) {
    DoubleTrackPlant p = ExponentialPlant(Car(100.0 / 3.6), h);
    RunFor(p, {800, 800, 400, 400}, 1.0 * kDeg, 1.0);
    return p.State().x_m;
  };
  const double d1 = x_at_1s(2e-3), d2 = x_at_1s(1e-3), d3 = x_at_1s(5e-4);
  const double order = std::log2(std::abs(d1 - d2) / std::abs(d2 - d3));
  std::cout << "exponential scheme: order " << order << "\n";
  EXPECT_GT(order, 1.7);
}

TEST(DoubleTrackPlantExponential, DeceleratesALockedFrontAxleAsTheFineReferenceDoes) {
  // The RK4 test's window above. Measured: 8.2e-5 of the deceleration (4.8e-4 without the
  // spin's coupling into the body; RK4 at 1 ms: 1.4e-12). Second order on a body whose loads
  // follow the free rear wheels' slip.
  const Torques tb{kLock, kLock, 0.0, 0.0};
  DoubleTrackPlant fine(Car(25.0), UniformRoad(), kStep);
  DoubleTrackPlant fast = ExponentialPlant(Car(25.0), 1e-3);
  const double d_fine = WindowDeceleration(fine, tb, 20.0, 10.0);
  const double d_fast = WindowDeceleration(fast, tb, 20.0, 10.0);
  std::cout << "exponential scheme: locked-axle deceleration gap " << RelErr(d_fast, d_fine)
            << "\n";
  EXPECT_LT(RelErr(d_fast, d_fine), 3e-4);
}

TEST(DoubleTrackPlantExponential, PitchesAsTheFineReferenceDoesAtOneMillisecond) {
  // The braking step of the RK4 test above. Measured: steady pitch −2.4e-4 of itself, frequency
  // 1e-13, damping ratio +3.8e-4, overshoot +1.7e-4 (Heun's method on the body's modes).
  const AnalyticPitchStep fine = RunAnalyticBrakingStep();
  const AnalyticPitchStep fast = RunAnalyticBrakingStep(1e-3, CarStepScheme::kExponential);
  std::cout << "exponential scheme: pitch steady " << fast.plant.steady / fine.plant.steady - 1
            << ", frequency " << fast.plant.damped_frequency_hz / fine.plant.damped_frequency_hz - 1
            << ", damping " << fast.plant.damping_ratio - fine.plant.damping_ratio << ", overshoot "
            << fast.plant.overshoot - fine.plant.overshoot << "\n";
  EXPECT_NEAR(fast.plant.steady, fine.plant.steady, 1e-3 * fine.plant.steady);
  EXPECT_NEAR(fast.plant.damped_frequency_hz, fine.plant.damped_frequency_hz,
              1e-3 * fine.plant.damped_frequency_hz);
  EXPECT_NEAR(fast.plant.damping_ratio, fine.plant.damping_ratio, 1e-3);
  EXPECT_NEAR(fast.plant.overshoot, fine.plant.overshoot, 1e-3);
}

TEST(DoubleTrackPlant, RejectsANonPositiveStepNamingTheSceneKey) {
  try {
    DoubleTrackPlant p(CarDef{}, UniformRoad(), 0.0);
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "sim.physics_step_s");
  }
}

TEST(DoubleTrackPlant, RejectsAnInvalidCarNamingTheSceneKey) {
  CarDef c;
  c.cg_height_m = 0.2;  // below the wheel centres
  try {
    DoubleTrackPlant p(c, UniformRoad(), kStep);
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "vehicle.cg_height_m");
  }
}

}  // namespace
}  // namespace brakelab
