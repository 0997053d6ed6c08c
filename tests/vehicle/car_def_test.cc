#include "brakelab/vehicle/car_def.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "brakelab/common/config_error.h"
#include "brakelab/vehicle/driver.h"
#include "brakelab/vehicle/steering.h"

namespace brakelab {
namespace {

TEST(CarMassProperties, KeepTheWholeCarsCgWhereTheDefSaysWithTheWheelsAtTheAxles) {
  const CarDef d;
  const CarMassProperties p = DeriveMassProperties(d);
  // Σ m_i x_i = 0 and Σ m_i z_i = 0 about the whole car's CG.
  double mx = p.chassis_mass_kg * p.chassis_cg_x_m, mz = p.chassis_mass_kg * p.chassis_cg_z_m;
  for (int i = 0; i < kCarWheels; ++i) {
    mx += d.wheel_mass_kg * p.hub_x_m[i];
    mz += d.wheel_mass_kg * p.hub_z_m[i];
  }
  EXPECT_NEAR(mx, 0.0, 1e-12);
  EXPECT_NEAR(mz, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(p.hub_x_m[kFrontLeft] - p.hub_x_m[kRearLeft], d.wheelbase_m);
  EXPECT_DOUBLE_EQ(p.hub_y_m[kFrontLeft] - p.hub_y_m[kFrontRight], d.track_width_m);
  EXPECT_DOUBLE_EQ(p.hub_z_m[kRearRight] + d.cg_height_m, d.wheel_radius_m);
}

TEST(CarMassProperties, GiveStaticWheelLoadsThatSumToTheWeightSplitByTheLeverArms) {
  const CarDef d;
  const CarMassProperties p = DeriveMassProperties(d);
  const double w = d.mass_kg * d.gravity_mps2;
  double sum = 0.0;
  for (double fz : p.static_fz_n) sum += fz;
  EXPECT_NEAR(sum, w, 1e-9 * w);
  // Moments about the CG balance: front load × a = rear load × b (docs/design.md §9).
  const double front = p.static_fz_n[kFrontLeft] + p.static_fz_n[kFrontRight];
  const double rear = p.static_fz_n[kRearLeft] + p.static_fz_n[kRearRight];
  EXPECT_NEAR(front * p.a_m, rear * p.b_m, 1e-9 * w);
}

TEST(CarMassProperties, AddTheWheelsToTheChassisYawInertiaByTheParallelAxisTheorem) {
  CarDef d;
  d.wheel_mass_kg = 1e-9;  // massless wheels of negligible spin inertia leave the chassis alone
  d.wheel_inertia_kgm2 = 1e-9;
  d.cg_to_front_axle_m = 0.5 * d.wheelbase_m;
  EXPECT_NEAR(DeriveMassProperties(d).total_yaw_inertia_kgm2, d.yaw_inertia_kgm2, 1e-6);
  const CarDef real;
  const CarMassProperties p = DeriveMassProperties(real);
  EXPECT_GT(p.total_yaw_inertia_kgm2, real.yaw_inertia_kgm2 + 4 * real.wheel_mass_kg * 1.0);
}

TEST(CarDef, RefusesACgAheadOfTheFrontAxleATrackOfZeroAndAZeroStiffness) {
  CarDef d;
  d.cg_to_front_axle_m = d.wheelbase_m + 0.1;
  try {
    ValidateCarDef(d);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "vehicle.cg_to_front_axle_m");
  }
  CarDef t;
  t.track_width_m = 0.0;
  EXPECT_THROW(ValidateCarDef(t), ConfigError);
  CarDef k;
  k.suspension_stiffness_npm = 0.0;
  EXPECT_THROW(ValidateCarDef(k), ConfigError);
  CarDef h;
  h.cg_height_m = h.wheel_radius_m;  // CG at the hubs: the chassis's CG would sit below them
  EXPECT_THROW(ValidateCarDef(h), ConfigError);
}

TEST(Steering, FollowsEachProfileItsDefinitionGives) {
  SteeringDef d;
  d.angle_deg = 2.0;
  d.start_s = 1.0;
  d.ramp_time_s = 0.5;
  d.frequency_hz = 0.25;
  const double a = 2.0 * std::numbers::pi / 180.0;
  d.type = SteeringType::kNone;
  EXPECT_EQ(SteeringAngleAt(d, 3.0), 0.0);
  d.type = SteeringType::kConstant;
  EXPECT_DOUBLE_EQ(SteeringAngleAt(d, 0.0), a);
  d.type = SteeringType::kStep;
  EXPECT_EQ(SteeringAngleAt(d, 0.999), 0.0);
  EXPECT_DOUBLE_EQ(SteeringAngleAt(d, 1.0), a);
  d.type = SteeringType::kRamp;
  EXPECT_DOUBLE_EQ(SteeringAngleAt(d, 1.25), 0.5 * a);
  EXPECT_DOUBLE_EQ(SteeringAngleAt(d, 9.0), a);
  d.type = SteeringType::kSine;
  EXPECT_NEAR(SteeringAngleAt(d, 2.0), a, 1e-15);  // a quarter period after the start
  EXPECT_NEAR(SteeringAngleAt(d, 3.0), 0.0, 1e-15);
}

TEST(Steering, SineWithDwellHoldsItsSecondPeakForTheDwellThenReturnsToZero) {
  SteeringDef d;
  d.type = SteeringType::kSineWithDwell;
  d.angle_deg = 10.0;
  d.start_s = 1.0;
  d.frequency_hz = 0.7;
  d.dwell_s = 0.5;
  const double a = 10.0 * std::numbers::pi / 180.0, period = 1.0 / 0.7;
  EXPECT_EQ(SteeringAngleAt(d, 0.999), 0.0);
  EXPECT_NEAR(SteeringAngleAt(d, 1.0 + 0.25 * period), a, 1e-12);   // the first peak
  EXPECT_NEAR(SteeringAngleAt(d, 1.0 + 0.5 * period), 0.0, 1e-12);  // the reversal
  // The second peak, held through the dwell: continuous at both of its ends.
  EXPECT_NEAR(SteeringAngleAt(d, 1.0 + 0.75 * period - 1e-9), -a, 1e-9);
  EXPECT_DOUBLE_EQ(SteeringAngleAt(d, 1.0 + 0.75 * period + 0.25), -a);
  EXPECT_NEAR(SteeringAngleAt(d, 1.0 + 0.75 * period + 0.5 + 1e-9), -a, 1e-9);
  // The last quarter period back to 0, then 0: the completion of steer at 1 + T + dwell.
  EXPECT_NEAR(SteeringAngleAt(d, 1.0 + 0.875 * period + 0.5), -a * std::sqrt(0.5), 1e-12);
  EXPECT_DOUBLE_EQ(SineWithDwellEnd(d), 1.0 + period + 0.5);
  EXPECT_EQ(SteeringAngleAt(d, SineWithDwellEnd(d)), 0.0);
  EXPECT_EQ(SteeringAngleAt(d, 9.0), 0.0);
}

TEST(Steering, RefusesANegativeFrequencyAndAnAngleBeyondFullLock) {
  SteeringDef d;
  d.frequency_hz = -1.0;
  try {
    ValidateSteeringDef(d);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "steering.frequency_hz");
  }
  SteeringDef big;
  big.angle_deg = 60.0;
  EXPECT_THROW(ValidateSteeringDef(big), ConfigError);
}

}  // namespace
}  // namespace brakelab

namespace brakelab {
namespace {

CarState Drifted(double y_m, double yaw_rad, double yaw_rate_radps) {
  CarState s;
  s.y_m = y_m;
  s.yaw_rad = yaw_rad;
  s.yaw_rate_radps = yaw_rate_radps;
  return s;
}

TEST(LaneKeepDriver, SteersAgainstALeftwardHeadingAndOffsetWithinItsRateLimit) {
  DriverDef d;
  d.type = DriverType::kLaneKeep;
  Driver driver(d, {});
  const double h = 1e-3;
  const double first = driver.Steer(Drifted(0.5, 0.1, 0.2), h);
  EXPECT_LT(first, 0.0);  // turned left and left of the line: steer right
  EXPECT_NEAR(first, -d.max_steer_rate_degps * std::numbers::pi / 180.0 * h, 1e-15);
  double steer = first;
  for (int i = 0; i < 2000; ++i) steer = driver.Steer(Drifted(0.5, 0.1, 0.2), h);
  // Settled on the PD law: −(k_y y + k_ψ ψ + k_r r).
  EXPECT_NEAR(steer, -(d.lateral_gain_radpm * 0.5 + d.heading_gain * 0.1 + d.yaw_rate_gain_s * 0.2),
              1e-12);
}

TEST(LaneKeepDriver, FollowsTheSteeringInputWhenOpenLoop) {
  SteeringDef s;
  s.type = SteeringType::kConstant;
  s.angle_deg = 2.0;
  Driver driver({}, s);
  EXPECT_DOUBLE_EQ(driver.Steer(Drifted(3.0, 0.5, 0.0), 1e-3), 2.0 * std::numbers::pi / 180.0);
}

}  // namespace
}  // namespace brakelab
