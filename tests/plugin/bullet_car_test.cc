// The 4-wheel Bullet car against closed forms (docs/design.md §9, "Load transfer") and the
// invariants of rigid-body mechanics. Every physics test runs in both step schemes: Bullet and
// the wheels at 1e-4 s, and Bullet at 1e-3 s with 10 wheel substeps (plugin/README.md, "The car").
#include "brakelab/plugin/bullet_car.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <numbers>
#include <string>

#include "brakelab/common/config_error.h"
#include "brakelab/controller/absmc.h"
#include "brakelab/controller/basic_controllers.h"
#include "brakelab/plugin/bullet_car_plant.h"
#include "brakelab/tests/support/braking_fixture.h"
#include "brakelab/tests/support/car_schemes.h"
#include "brakelab/tests/support/nan_tire.h"
#include "brakelab/tests/support/user_world.h"

namespace brakelab {
namespace {

using testing::kCoarse;
using testing::kFine;
using testing::Scheme;

// A user's world with the car attached, at the car's 6 solver iterations (plugin/README.md,
// "The car": at 4, the left-before-right order of the solve leaves a yaw drift of 1.2e-6 rad).
constexpr int kCarSolverIterations = 6;
struct CarWorld {
  testing::UserWorld w;
  Scheme scheme;
  std::unique_ptr<BulletCar> car;
  CarWorld(const Scheme& s, const CarDef& def = {}, Road road = testing::PresetRoad(),
           BulletCarOptions opt = {})
      : w(def.gravity_mps2), scheme(s) {
    w.world.getSolverInfo().m_numIterations = kCarSolverIterations;
    opt.wheel_substeps = s.substeps;
    car = BulletCar::Attach(w.world, def, std::move(road), opt);
  }
  void Step() { w.world.stepSimulation(scheme.step_s, 1, scheme.step_s); }
  void Run(double seconds) {
    const long n = std::lround(seconds / scheme.step_s);
    for (long i = 0; i < n; ++i) Step();
  }
  void SetAllBrakes(double torque_nm) {
    for (int i = 0; i < kCarWheels; ++i) car->SetBrakeTorque(i, torque_nm);
  }
};

double FrontLoad(const CarState& s) { return s.wheels[0].fz_n + s.wheels[1].fz_n; }
double RearLoad(const CarState& s) { return s.wheels[2].fz_n + s.wheels[3].fz_n; }
double SlidingMu() { return testing::PresetRoad().TireAt(0.0).Mu(1.0); }  // μ(1), dry: 0.760

// Mean deceleration and mean front-axle load over [t0, t1] of the run as braked so far.
struct Window {
  double decel_mps2 = 0.0, front_load_n = 0.0;
  CarState end;
};
Window MeasureWindow(CarWorld& cw, double t0, double t1) {
  cw.Run(t0);
  const CarState start = cw.car->State();
  const long n = std::lround((t1 - t0) / cw.scheme.step_s);
  double load = 0.0;
  for (long i = 0; i < n; ++i) {
    cw.Step();
    load += FrontLoad(cw.car->State());
  }
  Window w;
  w.end = cw.car->State();
  w.decel_mps2 = (start.vx_mps - w.end.vx_mps) / (w.end.t_s - start.t_s);
  w.front_load_n = load / n;
  return w;
}

class BulletCarPhysics : public ::testing::TestWithParam<Scheme> {};

TEST_P(BulletCarPhysics, StartsAtStaticEquilibriumWithoutADropTransient) {
  CarWorld cw(GetParam());
  const CarDef& d = cw.car->def();
  double worst_dz = 0.0, worst_pitch = 0.0;
  for (int i = 0; i < 5000; ++i) {
    cw.Step();
    const CarState s = cw.car->State();
    worst_dz = std::max(worst_dz, std::abs(s.cg_height_m - d.cg_height_m));
    worst_pitch = std::max(worst_pitch, std::abs(s.pitch_rad));
  }
  // Measured: the CG moves by g h² (the first substep's fall) and no more: 9.8e-8 m / 9.8e-6 m;
  // pitch 6.5e-9 / 6.5e-7 rad.
  EXPECT_LT(worst_dz, 1.5 * d.gravity_mps2 * GetParam().step_s * GetParam().step_s);
  EXPECT_LT(worst_pitch, 1e-6);
}

TEST_P(BulletCarPhysics, CarriesTheStaticAxleLoadsAfterSettling) {
  CarWorld cw(GetParam());
  cw.Run(1.0);
  const CarState s = cw.car->State();
  const CarDef& d = cw.car->def();
  const double w = d.mass_kg * d.gravity_mps2, l = d.wheelbase_m, a = d.cg_to_front_axle_m;
  // Measured: front 5915.957 N (fine) / 5915.920 N (coarse) against m g b/L = 5915.957 N.
  EXPECT_NEAR(FrontLoad(s), w * (l - a) / l, 0.005 * w * (l - a) / l);
  EXPECT_NEAR(RearLoad(s), w * a / l, 0.005 * w * a / l);
  EXPECT_NEAR(s.wheels[0].fz_n, s.wheels[1].fz_n, 1e-9 * w);  // left = right
}

TEST_P(BulletCarPhysics, TransfersLoadToTheFrontByTheDecelerationInSteadyBraking) {
  // Equal constant torques: no wheel locks (slips 0.012 front, 0.026 rear). Pitch settles in
  // ~1 s; d is measured over 2-3 s. Statics of the whole car about its CG, pitch steady:
  //   Fz_front = m g b/L + m d h/L + Σ J |ω'| / L
  // The last term is the wheels' spin angular momentum, which the ground must take away as
  // they slow (ω' ≈ −d/R each): 31 N here, 3 % of m d h/L, so it is not left out.
  CarWorld cw(GetParam());
  cw.SetAllBrakes(400.0);
  const Window win = MeasureWindow(cw, 2.0, 3.0);
  const CarDef& d = cw.car->def();
  const double m = d.mass_kg, g = d.gravity_mps2, l = d.wheelbase_m, a = d.cg_to_front_axle_m;
  const double dec = win.decel_mps2, h = d.cg_height_m;
  ASSERT_GT(dec, 3.0);
  const double spin = kCarWheels * d.wheel_inertia_kgm2 * dec / d.wheel_radius_m;
  const double transfer = win.front_load_n - m * g * (l - a) / l;
  // Measured (both schemes): 1030.9 N against m d h/L + Σ J d/(R L) = 1015.9 N (+1.5 %), with
  // d = 4.046 m/s²: the settled pitch of 1.2° moves the CG 4.5 mm forward over the axles, which
  // the rigid-geometry formula ignores (the next test closes it).
  EXPECT_NEAR(transfer, (m * dec * h + spin) / l, 0.02 * (m * dec * h + spin) / l);
  EXPECT_NEAR(win.front_load_n + RearLoad(win.end), m * g, 1e-3 * m * g);
}

TEST_P(BulletCarPhysics, BalancesTheWholeCarsPitchMomentsExactlyWithTheGeometryItHasNow) {
  // The same steady braking, checked against the statics with the geometry Bullet has at the end
  // of the window (a, b and h of the pitched car) and the measured spin-down of each wheel:
  //   a Fz_f − b Fz_r = h Σ Fx − Σ J ω'.   This closes what the rigid formula leaves open.
  CarWorld cw(GetParam());
  cw.SetAllBrakes(400.0);
  cw.Run(2.5);
  const CarState s0 = cw.car->State();
  cw.Step();
  const CarState s1 = cw.car->State();
  const CarDef& d = cw.car->def();
  const double dt = s1.t_s - s0.t_s;
  double spin_rate = 0.0, fx = 0.0, fzf = 0.0, fzr = 0.0, front_x = 0.0, rear_x = 0.0;
  const btVector3 heading(std::cos(s1.yaw_rad), std::sin(s1.yaw_rad), 0.0);
  for (int i = 0; i < kCarWheels; ++i) {
    spin_rate += d.wheel_inertia_kgm2 * (s1.wheels[i].omega_radps - s0.wheels[i].omega_radps) / dt;
    fx += s0.wheels[i].fx_n;  // the force applied between the two solved states
    const double x = cw.car->wheel(i).getCenterOfMassPosition().dot(heading);
    (IsFrontWheel(i) ? fzf : fzr) += s0.wheels[i].fz_n;
    (IsFrontWheel(i) ? front_x : rear_x) += 0.5 * x;
  }
  const double cg_x = btVector3(s1.x_m, s1.y_m, 0.0).dot(heading);
  const double a = front_x - cg_x, b = cg_x - rear_x;
  const double lhs = a * fzf - b * fzr, rhs = s1.cg_height_m * fx - spin_rate;
  // Measured: a = 1.1515 m, b = 1.4270 m, h = 0.5721 m; the sides agree to 7.4e-4 of h Σ Fx
  // (2609 N·m) in both schemes.
  EXPECT_NEAR(lhs, rhs, 0.003 * s1.cg_height_m * fx);
}

TEST_P(BulletCarPhysics, DeceleratesAsTheLoadTransferAllowsWithTheFrontAxleLocked) {
  // Front locked (μs = μ(1)), rear free: m d = μs Fz_f − 2 J d/R² (the free wheels need a
  // forward force to spin down), and Fz_f L = m g b + m d h + 2 J d/R (their spin momentum):
  //   d = g μs b / (L − μs h + (2J/(m R²)) (L − μs R)).
  // Without the inertia terms (docs/design.md §9: g μs b/(L − μs h) = 4.951) the prediction is
  // 2.5 % high.
  CarWorld cw(GetParam());
  cw.car->SetBrakeTorque(kFrontLeft, 1e5);
  cw.car->SetBrakeTorque(kFrontRight, 1e5);
  const Window win = MeasureWindow(cw, 2.0, 3.0);
  const CarDef& d = cw.car->def();
  const double m = d.mass_kg, l = d.wheelbase_m, b = l - d.cg_to_front_axle_m, h = d.cg_height_m;
  const double j = d.wheel_inertia_kgm2, r = d.wheel_radius_m, mus = SlidingMu();
  const double expected =
      d.gravity_mps2 * mus * b / (l - mus * h + 2.0 * j / (m * r * r) * (l - mus * r));
  EXPECT_NEAR(win.end.wheels[kFrontLeft].slip, 1.0, 1e-3);
  EXPECT_LT(std::abs(win.end.wheels[kRearLeft].slip), 0.01);
  // Measured: 4.8285 m/s² against 4.8140 (+0.30 %; the pitched geometry, as above).
  EXPECT_NEAR(win.decel_mps2, expected, 0.01 * expected);
}

TEST_P(BulletCarPhysics, DeceleratesAsTheLoadTransferAllowsWithTheRearAxleLocked) {
  //   d = g μs a / (L + μs h + (2J/(m R²)) (L + μs R))   (rear locked, front free).
  CarWorld cw(GetParam());
  cw.car->SetBrakeTorque(kRearLeft, 1e5);
  cw.car->SetBrakeTorque(kRearRight, 1e5);
  const Window win = MeasureWindow(cw, 2.0, 3.0);
  const CarDef& d = cw.car->def();
  const double m = d.mass_kg, l = d.wheelbase_m, a = d.cg_to_front_axle_m, h = d.cg_height_m;
  const double j = d.wheel_inertia_kgm2, r = d.wheel_radius_m, mus = SlidingMu();
  const double expected =
      d.gravity_mps2 * mus * a / (l + mus * h + 2.0 * j / (m * r * r) * (l + mus * r));
  EXPECT_NEAR(win.end.wheels[kRearRight].slip, 1.0, 1e-3);
  // Measured: 2.7832 m/s² against 2.7906 (−0.26 %).
  EXPECT_NEAR(win.decel_mps2, expected, 0.01 * expected);
}

// Distance from v0 until the CG slows to `stop_mps`, interpolated inside the last step.
double DistanceTo(CarWorld& cw, double stop_mps) {
  double x_prev = 0.0, v_prev = cw.car->State().vx_mps;
  for (int i = 0; i < 1000000; ++i) {
    cw.Step();
    const CarState s = cw.car->State();
    if (s.vx_mps <= stop_mps)
      return x_prev + (s.x_m - x_prev) * (v_prev - stop_mps) / (v_prev - s.vx_mps);
    x_prev = s.x_m;
    v_prev = s.vx_mps;
  }
  return std::numeric_limits<double>::infinity();
}

TEST_P(BulletCarPhysics, StopsWithAllFourWheelsLockedWhereTheSlidingFrictionSays) {
  // Σ Fx = μs Σ Fz = μs m g however pitch splits the load: (v0² − vs²)/(2 g μs).
  CarWorld cw(GetParam());
  cw.SetAllBrakes(1e5);  // locks the wheels in 1.4 ms, so the μ peak on the way is negligible
  const double vs = 2.0, v0 = cw.car->def().initial_speed_mps, g = cw.car->def().gravity_mps2;
  const double expected = (v0 * v0 - vs * vs) / (2.0 * g * SlidingMu());
  // Measured: 51.466 m (fine) / 51.480 m (coarse) against 51.472 m (−1.1e-4 / +1.5e-4).
  EXPECT_NEAR(DistanceTo(cw, vs), expected, 0.01 * expected);
}

TEST_P(BulletCarPhysics, ChangesItsMomentumByTheSumOfTheTireImpulses) {
  CarWorld cw(GetParam());
  const CarLedger l0 = cw.car->Ledger();
  cw.car->SetSteering(0.03);
  const double torques[kCarWheels] = {700.0, 300.0, 450.0, 0.0};
  for (int i = 0; i < kCarWheels; ++i) cw.car->SetBrakeTorque(i, torques[i]);
  cw.Run(2.0);
  const CarLedger l1 = cw.car->Ledger();
  const double px = l1.momentum_x_nsx - l0.momentum_x_nsx,
               py = l1.momentum_y_nsx - l0.momentum_y_nsx;
  const double ix = l1.tire_impulse_x_ns, iy = l1.tire_impulse_y_ns;
  ASSERT_GT(std::hypot(ix, iy), 5000.0);
  ASSERT_GT(std::abs(iy), 1000.0);
  // Measured: 5e-14 (fine) / 2e-15 (coarse) of |Σ impulses| = 14 700 N·s: joints and springs
  // act in equal and opposite pairs.
  EXPECT_LT(std::hypot(px - ix, py - iy), 1e-6 * std::hypot(ix, iy));
}

TEST_P(BulletCarPhysics, BrakesStraightOnAUniformRoadWithEqualTorques) {
  CarWorld cw(GetParam());
  cw.SetAllBrakes(700.0);
  cw.Run(3.0);
  const CarState s = cw.car->State();
  ASSERT_LT(s.vx_mps, 15.0);
  // Measured |ψ|: 3e-17 rad (fine) / 4e-17 rad (coarse) at 6 solver iterations; at 4, the
  // solver's left-before-right order breaks the symmetry: 1.2e-8 rad (fine) / 1.2e-6 (coarse).
  EXPECT_LT(std::abs(s.yaw_rad), 1e-6);
  EXPECT_LT(std::abs(s.y_m), 1e-6);
}

TEST_P(BulletCarPhysics, YawsTowardsTheHighFrictionSideOnSplitMuWithAllWheelsLocked) {
  Road road = testing::PresetRoad("ice");
  RoadPatch dry_left;
  dry_left.y_min_m = 0.0;
  dry_left.tire = testing::PresetRoad("dry_asphalt").segments()[0].tire;
  road.AddPatch(dry_left);
  CarWorld cw(GetParam(), {}, road);
  cw.SetAllBrakes(1e5);
  cw.Run(0.5);
  const CarState s = cw.car->State();
  EXPECT_GT(s.wheels[kFrontLeft].mu, 0.7);    // dry under the left wheels
  EXPECT_LT(s.wheels[kFrontRight].mu, 0.06);  // ice under the right
  // The left tires brake harder: the yaw moment t/2 (Fx_left − Fx_right) turns the car left.
  // Measured after 0.5 s: ψ = 0.167 rad, r = 0.66 rad/s (both schemes).
  EXPECT_GT(s.yaw_rate_radps, 0.05);
  EXPECT_GT(s.yaw_rad, 0.01);
}

TEST_P(BulletCarPhysics, TurnsAtTheSingleTrackYawRateAfterASmallSteerStep) {
  // Linear single track: r = v δ / (L + K v²), K = (m/L)(b/Cf − a/Cr). Here each axle's
  // cornering stiffness is μ'(0) times its static load (the combined-slip tire's Fy ≈ −Fz μ'(0) α),
  // so b/Cf = a/Cr, K = 0 (neutral steer) and r = v δ / L. Loose: load transfer and roll are
  // not in the linear model.
  CarDef def;
  def.initial_speed_mps = 20.0;
  CarWorld cw(GetParam(), def);
  const double delta = 0.01;
  cw.Run(0.2);
  cw.car->SetSteering(delta);
  cw.Run(2.5);
  const CarState s = cw.car->State();
  const double expected = s.vx_mps * delta / def.wheelbase_m;
  EXPECT_NEAR(s.wheels[kFrontLeft].steer_rad, delta, 1e-6);
  EXPECT_NEAR(s.wheels[kRearLeft].steer_rad, 0.0, 1e-6);
  // Measured: 0.07756 rad/s (fine) / 0.07751 (coarse) against v δ/L = 0.07750 (+0.08 % / +0.01 %).
  EXPECT_NEAR(s.yaw_rate_radps, expected, 0.03 * expected);
}

// Turns left at 28 m/s (δ = 0.02) for 1.5 s with one rear wheel braked, and returns what the
// car's angular momentum about its CG did beyond the tire moments, next to ∫ Σ ω × Iω dt over its
// five bodies (the gyroscopic term of Euler's equations) and the wheels' part of it along the
// car's forward axis, Σ ∫ (J/2) ω r dt.
struct GyroRun {
  btVector3 residual, gyroscopic;
  double wheels_half_forward = 0.0;
};
GyroRun TurnAndBalance(const Scheme& scheme, GyroscopicTerm gyroscopic) {
  BulletCarOptions opt;
  opt.gyroscopic = gyroscopic;
  CarWorld cw(scheme, {}, testing::PresetRoad(), opt);
  const btVector3 l0 = cw.car->AngularMomentumAboutCg();
  cw.car->SetSteering(0.02);
  cw.car->SetBrakeTorque(kRearLeft, 200.0);
  GyroRun out;
  out.gyroscopic.setZero();
  const double h = scheme.step_s, j = cw.car->def().wheel_inertia_kgm2;
  const long n = std::lround(1.5 / h);
  for (long k = 0; k < n; ++k) {
    cw.Step();
    const CarState s = cw.car->State();
    auto add = [&](const btRigidBody& b) {
      const btVector3& w = b.getAngularVelocity();
      out.gyroscopic += w.cross(b.getInvInertiaTensorWorld().inverse() * w) * h;
    };
    add(cw.car->chassis());
    for (int i = 0; i < kCarWheels; ++i) add(cw.car->wheel(i));
    for (const CarWheelState& w : s.wheels) {
      out.wheels_half_forward += 0.5 * j * w.omega_radps * s.yaw_rate_radps * h;
    }
  }
  out.residual = cw.car->AngularMomentumAboutCg() - l0 - cw.car->tire_angular_impulse_nms();
  return out;
}

TEST_P(BulletCarPhysics, BalancesItsAngularMomentumAgainstTheTireMomentsWhileTurning) {
  // The tire forces are the only external moments about the CG (gravity acts at it; joints and
  // springs act in pairs on one line), so L_cg changes by Σ (contact − cg) × P_tire.
  const GyroRun r = TurnAndBalance(GetParam(), GyroscopicTerm::kImplicitBody);
  // Measured |residual| / |∫ ω × Iω dt| (122 N·m·s): 1.1 % (fine) and 11 % (coarse: Bullet's
  // implicit gyroscopic step is first order in ω h, and a wheel's ω h is 0.08 there).
  EXPECT_LT(r.residual.length(), (GetParam().step_s < 5e-4 ? 0.02 : 0.15) * r.gyroscopic.length());
}

TEST_P(BulletCarPhysics, MissesExactlyTheGyroscopicTermWithoutBulletsGyroscopicSolve) {
  // Why the car turns BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY on. Without it Bullet integrates
  // I ω' = τ, so L' = τ + ω × Iω, and the balance above fails by exactly ∫ Σ ω × Iω dt. Its main
  // part: a wheel spinning at ω on a chassis yawing at r needs the roll moment J ω r; the joint
  // turning the wheel's ω supplies only (J/2) ω r (the transverse inertia), a missing 58 N·m
  // here, 1.6 % of the lateral load-transfer moment m a_y h. The rest: the spinning wheels'
  // steer moment J ω p while the chassis rolls in at p, and the chassis's (I_pitch − I_roll) p r.
  const GyroRun r = TurnAndBalance(GetParam(), GyroscopicTerm::kOff);
  // Measured: they differ by 0.5 % (fine) / 5 % (coarse) of |∫ ω × Iω dt| = 123 N·m·s.
  EXPECT_LT((r.residual - r.gyroscopic).length(),
            (GetParam().step_s < 5e-4 ? 0.02 : 0.1) * r.gyroscopic.length());
  // Measured: its x part is 95 of the 104 N·m·s of Σ ∫ (J/2) ω r dt (the car yaws 0.3 rad).
  EXPECT_GT(r.gyroscopic.length(), r.wheels_half_forward);
  EXPECT_LT(std::abs(r.gyroscopic.x()), 1.1 * r.wheels_half_forward);
  EXPECT_GT(std::abs(r.gyroscopic.x()), 0.85 * r.wheels_half_forward);
}

TEST_P(BulletCarPhysics, GivesBitIdenticalStatesInTwoIdenticalRuns) {
  auto run = [](const Scheme& scheme) {
    CarWorld cw(scheme);
    ControlLoopDef cd;
    cd.physics_step_s = scheme.step_s / scheme.substeps;
    cd.control_period_s = 1e-3;
    for (int i = 0; i < kCarWheels; ++i) {
      cw.car->SetControlLoop(
          i, std::make_unique<ControlLoop>(MakeRampBrake({600.0 + 100.0 * i, 4000.0}), cd));
    }
    for (int k = 0; k < 20; ++k) {
      cw.car->SetSteering(0.02 * std::sin(0.3 * k));
      cw.Run(0.05);
    }
    return cw.car->State();
  };
  const CarState a = run(GetParam()), b = run(GetParam());
  EXPECT_EQ(a.x_m, b.x_m);
  EXPECT_EQ(a.y_m, b.y_m);
  EXPECT_EQ(a.yaw_rad, b.yaw_rad);
  EXPECT_EQ(a.vx_mps, b.vx_mps);
  EXPECT_EQ(a.vy_mps, b.vy_mps);
  EXPECT_EQ(a.roll_rad, b.roll_rad);
  for (int i = 0; i < kCarWheels; ++i) {
    EXPECT_EQ(a.wheels[i].omega_radps, b.wheels[i].omega_radps);
    EXPECT_EQ(a.wheels[i].fz_n, b.wheels[i].fz_n);
    EXPECT_EQ(a.wheels[i].fy_n, b.wheels[i].fy_n);
    EXPECT_EQ(a.wheels[i].brake_torque_nm, b.wheels[i].brake_torque_nm);
  }
  EXPECT_NE(a.yaw_rad, 0.0);
}

// The ECU tuning of the adaptive backstepping sliding-mode ABS (scenes/ecu_1khz.toml: 1 kHz,
// K = k1 + k2 + ρ1 = 540), one per wheel, each with its corner's nominal quarter car (the
// static corner load over g, the car's J and R, nominal dry asphalt).
std::unique_ptr<ControlLoop> EcuAbs(const CarDef& d, double static_fz_n, double physics_step_s) {
  auto nominal = std::make_shared<BurckhardtTire>(BurckhardtDef{});
  AbsmcDef a;
  a.k1 = 300.0;
  a.k2 = 200.0;
  a.rho1 = 40.0;
  a.model.mass_kg = static_fz_n / d.gravity_mps2;
  a.model.wheel_inertia_kgm2 = d.wheel_inertia_kgm2;
  a.model.wheel_radius_m = d.wheel_radius_m;
  a.model.normal_load_n = static_fz_n;
  a.model.mu = [nominal](double s) { return nominal->Mu(s); };
  a.model.mu_slope = [nominal](double s) { return nominal->MuSlope(s); };
  ControlLoopDef cd;
  cd.physics_step_s = physics_step_s;
  cd.control_period_s = 1e-3;
  return std::make_unique<ControlLoop>(MakeAbsmc(a), cd);
}

TEST_P(BulletCarPhysics, HoldsEveryWheelAtTheReferenceSlipWithAnAbsLoopPerWheel) {
  // Each loop measures its own wheel: the fronts brake with ~1670 N·m, the rears with ~450 N·m
  // under the 3° pitch of a 10.9 m/s² stop, at the same slip.
  CarWorld cw(GetParam());
  const CarDef& d = cw.car->def();
  for (int i = 0; i < kCarWheels; ++i) {
    cw.car->SetControlLoop(i, EcuAbs(d, cw.car->mass_properties().static_fz_n[i],
                                     GetParam().step_s / GetParam().substeps));
  }
  const double slip_ref = 0.1, vs = 0.5;
  double worst = 0.0, x_prev = 0.0, v_prev = d.initial_speed_mps, distance = 0.0;
  while (distance == 0.0 && cw.car->State().t_s < 6.0) {
    cw.Step();
    const CarState s = cw.car->State();
    if (s.t_s > 0.5 && s.speed_mps > 5.0) {
      for (const CarWheelState& w : s.wheels) worst = std::max(worst, std::abs(w.slip - slip_ref));
    }
    if (s.speed_mps <= vs)
      distance = x_prev + (s.x_m - x_prev) * (v_prev - vs) / (v_prev - s.speed_mps);
    x_prev = s.x_m;
    v_prev = s.speed_mps;
  }
  // Measured: |λ − 0.1| ≤ 2e-4 on every wheel (both schemes).
  EXPECT_LT(worst, 1e-3);
  // At λ = 0.1 on every wheel, Σ Fx = μ(0.1) m g: (v0² − vs²)/(2 g μ(0.1)) = 35.36 m. Measured:
  // 35.71 m (fine) / 35.70 m (coarse), +1.0 %: the loops take 0.09 s to bring λ from 0 to λd.
  const double mu = testing::PresetRoad().TireAt(0.0).Mu(slip_ref), v0 = d.initial_speed_mps;
  const double ideal = (v0 * v0 - vs * vs) / (2.0 * d.gravity_mps2 * mu);
  EXPECT_GT(distance, ideal);
  EXPECT_LT(distance, 1.02 * ideal);
}

INSTANTIATE_TEST_SUITE_P(BulletCarSchemes, BulletCarPhysics, ::testing::Values(kFine, kCoarse),
                         [](const ::testing::TestParamInfo<Scheme>& p) {
                           return std::string(p.param.name);
                         });

TEST(BulletCar, TurnsLeftForAPositiveSteeringAngle) {
  CarWorld cw(kFine);
  cw.car->SetSteering(0.05);
  cw.Run(0.5);
  const CarState s = cw.car->State();
  EXPECT_NEAR(s.wheels[kFrontLeft].steer_rad, 0.05, 1e-6);
  EXPECT_NEAR(s.wheels[kFrontRight].steer_rad, 0.05, 1e-6);  // no Ackermann: the same angle
  EXPECT_GT(s.yaw_rate_radps, 0.1);
  EXPECT_GT(s.y_m, 0.0);
  EXPECT_GT(s.roll_rad, 0.01);  // the outside (right) goes down
}

TEST(BulletCar, RunsEachWheelsControlLoopAtItsOwnPeriodInsideTheWheelSubsteps) {
  for (const Scheme& scheme : {kFine, kCoarse}) {
    CarWorld cw(scheme);
    ControlLoopDef cd;
    cd.physics_step_s = scheme.step_s / scheme.substeps;
    cd.control_period_s = 1e-3;
    cw.car->SetControlLoop(kFrontRight,
                           std::make_unique<ControlLoop>(MakeRampBrake({1000.0, 1e4}), cd));
    cw.Run(0.05);
    const CarState s = cw.car->State();
    // Ramp 1e4·t sampled every 1 ms: at t ≈ 0.05 s the held command is ≈ 490-500 N·m.
    EXPECT_NEAR(s.wheels[kFrontRight].brake_torque_nm, 495.0, 6.0) << scheme.name;
    EXPECT_EQ(s.wheels[kFrontLeft].brake_torque_nm, 0.0) << scheme.name;
    EXPECT_GT(s.wheels[kFrontRight].slip, 0.005) << scheme.name;
  }
}

TEST(BulletCar, TakesABrakeTorqueSetBetweenTwoStepsInTheVeryNextStep) {
  // As in the analytic plant, the torque of a step acts over that step: the braked wheel's ω
  // falls in it by about Tb h / J (its tire force, still near zero slip, takes a little back),
  // and the unbraked wheel beside it does not.
  for (const Scheme& scheme : {kFine, kCoarse}) {
    CarWorld cw(scheme);
    cw.Run(0.05);
    const CarState before = cw.car->State();
    constexpr double kTorque = 1000.0;
    cw.car->SetBrakeTorque(kFrontLeft, kTorque);
    cw.Step();
    const CarState after = cw.car->State();
    const double expected = -kTorque * scheme.step_s / CarDef{}.wheel_inertia_kgm2;
    const double drop =
        after.wheels[kFrontLeft].omega_radps - before.wheels[kFrontLeft].omega_radps;
    EXPECT_LT(drop, 0.5 * expected) << scheme.name;
    EXPECT_GT(drop, 1.01 * expected) << scheme.name;
    EXPECT_NEAR(after.wheels[kFrontRight].omega_radps, before.wheels[kFrontRight].omega_radps,
                0.05 * std::abs(expected))
        << scheme.name;
    EXPECT_EQ(after.wheels[kFrontLeft].brake_torque_nm, kTorque) << scheme.name;
  }
}

TEST(BulletCar, MovesAsTheRePlanDoesWhenItsOwnerPlansEachStepOnce) {
  // BulletCarPlant defers each step's wheel plans until its torques are set (one run of the
  // wheel substeps per step); a user's world re-plans on every SetBrakeTorque. Same physics: only
  // the order in which the impulses add differs.
  CarWorld user(kCoarse);
  BulletCarWorldDef wd;
  wd.physics_step_s = kCoarse.step_s;
  wd.wheel_substeps = kCoarse.substeps;
  wd.solver_iterations = kCarSolverIterations;
  BulletCarPlant plant(CarDef{}, testing::PresetRoad(), wd);
  for (int k = 0; k < 800; ++k) {
    std::array<double, kCarWheels> tb{};
    for (int i = 0; i < kCarWheels; ++i) {
      tb[i] = 900.0 + 500.0 * std::sin(2.0 * std::numbers::pi * 25.0 * k * kCoarse.step_s + i);
      user.car->SetBrakeTorque(i, tb[i]);
    }
    user.car->SetSteering(0.01);
    user.Step();
    plant.Advance(tb, 0.01);
  }
  const CarState a = user.car->State(), b = plant.State();
  EXPECT_NEAR(b.x_m, a.x_m, 1e-9 * a.x_m);
  EXPECT_NEAR(b.y_m, a.y_m, 1e-9);
  EXPECT_NEAR(b.yaw_rad, a.yaw_rad, 1e-10);
  for (int i = 0; i < kCarWheels; ++i) {
    EXPECT_NEAR(b.wheels[i].omega_radps, a.wheels[i].omega_radps, 1e-9) << i;
    EXPECT_NEAR(b.wheels[i].slip, a.wheels[i].slip, 1e-9) << i;
  }
}

TEST(BulletCar, SaysSoWhenAStepRanWithoutTheWheelPlansItDeferred) {
  CarWorld cw(kCoarse);
  cw.car->DeferWheelPlans();
  cw.Step();
  cw.car->PlanWheels();
  cw.Step();
  EXPECT_TRUE(cw.car->fault().empty());
  cw.Step();  // no PlanWheels before it: that step had no tire forces
  cw.Step();
  EXPECT_NE(cw.car->fault().find("PlanWheels"), std::string::npos) << cw.car->fault();
}

TEST(BulletCar, GivesTheSameMotionWhetherTheWorldTakesOneOrManySubstepsPerCall) {
  CarWorld one(kFine), many(kFine);
  one.SetAllBrakes(500.0);
  many.SetAllBrakes(500.0);
  one.car->SetSteering(0.02);
  many.car->SetSteering(0.02);
  for (int i = 0; i < 1000; ++i) one.w.world.stepSimulation(1e-4, 1, 1e-4);
  for (int i = 0; i < 10; ++i) many.w.world.stepSimulation(1e-2, 100, 1e-4);
  EXPECT_EQ(one.car->State().x_m, many.car->State().x_m);
  EXPECT_EQ(one.car->State().yaw_rad, many.car->State().yaw_rad);
  EXPECT_EQ(one.car->State().wheels[3].omega_radps, many.car->State().wheels[3].omega_radps);
}

TEST(BulletCar, WheelSubstepsAgreeWithTheFineStepOnAnAbsLikeBrakeCycle) {
  // The coarse scheme against the fine one on a brake that cycles the slip (a ramp to near
  // lock, then release): the stopping behaviour of the spin loop, where substeps matter most.
  auto run = [](const Scheme& scheme) {
    CarWorld cw(scheme);
    double v = 0.0;
    for (int k = 0; k < 6; ++k) {
      cw.SetAllBrakes(k % 2 == 0 ? 1100.0 : 300.0);
      cw.Run(0.25);
    }
    v = cw.car->State().vx_mps;
    return std::make_pair(cw.car->State().x_m, v);
  };
  const auto fine = run(kFine), coarse = run(kCoarse);
  // Measured: distance 9.2e-5, speed 2.2e-4 relative.
  EXPECT_NEAR(coarse.first, fine.first, 1e-3 * fine.first);
  EXPECT_NEAR(coarse.second, fine.second, 1e-3 * fine.second);
}

TEST(BulletCar, RemovesEverythingItAddedWhenDestroyed) {
  testing::UserWorld w(CarDef{}.gravity_mps2);
  const int bodies = w.world.getNumCollisionObjects();
  {
    auto car = BulletCar::Attach(w.world, {}, testing::PresetRoad());
    EXPECT_EQ(w.world.getNumCollisionObjects(), bodies + 5);
    EXPECT_EQ(w.world.getNumConstraints(), 4);
  }
  EXPECT_EQ(w.world.getNumCollisionObjects(), bodies);
  EXPECT_EQ(w.world.getNumConstraints(), 0);
}

TEST(BulletCar, RefusesAWorldWhoseGravityDiffersFromTheCarDef) {
  testing::UserWorld w(9.8);  // CarDef's g is 9.81
  try {
    BulletCar::Attach(w.world, {}, testing::PresetRoad());
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "sim.gravity_mps2");
  }
}

TEST(BulletCar, ValidatesItsOptionsNamingTheKey) {
  testing::UserWorld w(CarDef{}.gravity_mps2);
  BulletCarOptions o;
  o.wheel_substeps = 0;
  try {
    BulletCar::Attach(w.world, {}, testing::PresetRoad(), o);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "bullet_car.wheel_substeps");
  }
  EXPECT_THROW(
      {
        auto car = BulletCar::Attach(w.world, {}, testing::PresetRoad());
        car->SetBrakeTorque(4, 10.0);
      },
      std::out_of_range);
}

TEST(BulletCar, StopsApplyingForcesAndSaysWhyWhenTheTireForceIsNotFinite) {
  CarWorld cw(kFine, {}, Road::Uniform(std::make_shared<testing::NanTire>()));
  cw.Run(0.01);
  EXPECT_NE(cw.car->fault().find("non-finite"), std::string::npos) << cw.car->fault();
  EXPECT_NE(cw.car->fault().find("wheel fl"), std::string::npos) << cw.car->fault();
}

}  // namespace
}  // namespace brakelab
