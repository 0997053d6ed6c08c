#include "brakelab/controller/esc.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "brakelab/common/config_error.h"

namespace brakelab {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

EscDef Enabled() {
  EscDef d;
  d.enabled = true;
  return d;
}

TEST(Esc, ReferenceIsTheBicycleModelsYawRateCappedByFriction) {
  EscDef d = Enabled();
  d.understeer_gradient_degpg = 2.0;
  const EscVehicle v;
  const Esc esc(d, v);
  const double l = v.a_m + v.b_m, k = 2.0 * kDeg / v.gravity_mps2;
  // 20 m/s, 1° of road-wheel angle: below the cap.
  EXPECT_NEAR(esc.ReferenceYawRate(20.0, 1.0 * kDeg), 20.0 * kDeg / (l + k * 400.0), 1e-12);
  // 10°: far beyond what μ = 1 carries; capped at 0.85 μ g / v, sign kept.
  EXPECT_NEAR(esc.ReferenceYawRate(20.0, -10.0 * kDeg), -0.85 * v.gravity_mps2 / 20.0, 1e-12);
}

TEST(Esc, DerivesTheUndersteerGradientFromTheAxlesCorneringStiffness) {
  EscVehicle v;
  v.front_cornering_stiffness_nprad = 1.0e5;
  v.rear_cornering_stiffness_nprad = 1.5e5;
  const double l = v.a_m + v.b_m;
  EXPECT_NEAR(UndersteerGradient(Enabled(), v), v.mass_kg / l * (v.b_m / 1.0e5 - v.a_m / 1.5e5),
              1e-15);
  // An oversteering car's own gradient is negative: the reference is neutral steer's.
  v.rear_cornering_stiffness_nprad = 0.5e5;
  EXPECT_EQ(UndersteerGradient(Enabled(), v), 0.0);
}

// Inputs of a car at 20 m/s turning left with the yaw rate `r` against a steer of 2°.
EscInputs LeftTurn(double r) {
  EscInputs in;
  in.speed_mps = 20.0;
  in.steer_rad = 2.0 * kDeg;
  in.yaw_rate_radps = r;
  in.lateral_accel_mps2 = r * 20.0;
  return in;
}

TEST(Esc, BrakesTheFrontOuterWheelWhenTheCarYawsMoreThanItsReference) {
  Esc esc(Enabled(), EscVehicle{});
  const double ref = esc.ReferenceYawRate(20.0, 2.0 * kDeg);
  const EscOutput& out = esc.Compute(LeftTurn(ref + 0.2), 1e-3);
  EXPECT_LT(out.moment_nm, 0.0);     // clockwise: against the left turn
  EXPECT_GT(out.torque_nm[1], 0.0);  // fr, the outer front
  EXPECT_EQ(out.torque_nm[0] + out.torque_nm[2] + out.torque_nm[3], 0.0);
}

TEST(Esc, BrakesTheRearInnerWheelWhenTheCarYawsLessThanItsReference) {
  Esc esc(Enabled(), EscVehicle{});
  const double ref = esc.ReferenceYawRate(20.0, 2.0 * kDeg);
  const EscOutput& out = esc.Compute(LeftTurn(ref - 0.2), 1e-3);
  EXPECT_GT(out.moment_nm, 0.0);
  EXPECT_GT(out.torque_nm[2], 0.0);  // rl, the inner rear
  EXPECT_EQ(out.torque_nm[0] + out.torque_nm[1] + out.torque_nm[3], 0.0);
}

TEST(Esc, StaysOffInsideItsDeadband) {
  Esc esc(Enabled(), EscVehicle{});
  const double ref = esc.ReferenceYawRate(20.0, 2.0 * kDeg);
  const EscOutput& out = esc.Compute(LeftTurn(ref + 1.0 * kDeg), 1e-3);  // 1°/s < 2°/s
  EXPECT_EQ(out.moment_nm, 0.0);
  EXPECT_FALSE(out.active);
}

TEST(Esc, BuildsItsTorqueAtTheRateLimitAndFadesItWithTheWheelsSlip) {
  EscDef d = Enabled();
  d.torque_rate_nmps = 1000.0;
  Esc esc(d, EscVehicle{});
  const double ref = esc.ReferenceYawRate(20.0, 2.0 * kDeg);
  EscInputs in = LeftTurn(ref + 1.0);
  EXPECT_NEAR(esc.Compute(in, 1e-3).torque_nm[1], 1.0, 1e-12);  // 1000 N·m/s for 1 ms
  for (int k = 0; k < 5000; ++k) esc.Compute(in, 1e-3);
  const double full = esc.output().torque_nm[1];
  EXPECT_NEAR(full, d.max_torque_nm, 1e-9);  // a 1 rad/s error asks for more than the cap
  in.slip[1] = 1.5 * d.max_slip;             // half way along the fade
  for (int k = 0; k < 5000; ++k) esc.Compute(in, 1e-3);
  EXPECT_NEAR(esc.output().torque_nm[1], 0.5 * full, 1e-9);
}

// A car in a left turn whose yaw rate is its reference but whose rear slides out: the kinematic
// sideslip a_y/v − r runs negative past β_max, and the sideslip term turns the car back to the
// right with the front outer wheel.
TEST(Esc, TurnsAnOutwardSlidingCarBackWithTheSideslipTerm) {
  EscDef d = Enabled();
  d.understeer_gradient_degpg = 0.0;  // neutral steer: r_ref = v δ / L
  Esc esc(d, EscVehicle{});
  const EscVehicle v;
  EscInputs in;
  in.speed_mps = 10.0;
  in.yaw_rate_radps = 0.6;
  in.steer_rad = 0.6 * (v.a_m + v.b_m) / 10.0;  // r_ref = r: no yaw-rate error
  in.lateral_accel_mps2 = 0.0;                  // the car slides sideways instead of turning
  ASSERT_NEAR(esc.ReferenceYawRate(10.0, in.steer_rad), 0.6, 1e-12);
  for (int k = 0; k < 5000; ++k) esc.Compute(in, 1e-3);
  EXPECT_LT(esc.output().sideslip_rad, -esc.max_sideslip_rad());
  EXPECT_LT(esc.output().moment_nm, 0.0);
  EXPECT_GT(esc.output().torque_nm[1], 0.0);  // fr
}

TEST(Esc, RefusesAFrictionBeyondAnyRoad) {
  EscDef d = Enabled();
  d.friction = 3.0;
  try {
    ValidateEscDef(d);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "esc.friction");
  }
}

}  // namespace
}  // namespace brakelab
