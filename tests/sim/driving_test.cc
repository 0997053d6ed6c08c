// Driving before braking on the analytic car (docs/design.md §9, "Driving and steady state"):
// the cruise's drive torque, the coast-down under drag and rolling resistance, and the steady
// turn, each against its closed form; the speed controller's split and the steady-state test.
#include "brakelab/tests/support/driving.h"

#include <gtest/gtest.h>

#include <cmath>

#include "brakelab/common/config_error.h"
#include "brakelab/sim/car_run.h"
#include "brakelab/vehicle/body_modes.h"
#include "brakelab/vehicle/double_track_plant.h"
#include "brakelab/vehicle/powertrain.h"

namespace brakelab {
namespace {

using testing::Drive;

constexpr double kStep = 1e-3;

DoubleTrackPlant Analytic(const CarDef& car) {
  return DoubleTrackPlant(car, testing::DryAsphalt(), kStep, LoadTransferSolve::kFixedPoint,
                          CarStepScheme::kAdaptive);
}

class CruiseOnEachAxle : public ::testing::TestWithParam<DriveAxle> {};

// At constant speed the wheels' torque balance J ω' = R Fx + T_d − f_r Fz R = 0 and the body's
// m v' = −Σ Fx − ½ ρ Cd A v² = 0 give Σ T_d = R (f_r m g + ½ ρ Cd A v²): 142.3 N·m at 25 m/s.
// Measured (20 s, mean of the last second): within 5e-12 of it on each axle.
TEST_P(CruiseOnEachAxle, NeedsTheDriveTorqueOfRollingResistanceAndDragAtTheWheelRadius) {
  const double v = 25.0;
  const CarDef car = testing::ResistedCar(v);
  DoubleTrackPlant plant = Analytic(car);
  PowertrainDef pt;
  pt.drive = GetParam();
  const auto driven = Drive(plant, car, pt, {}, 20.0);
  const double closed = testing::CruiseTorqueNm(car, v);
  EXPECT_NEAR(driven.state.speed_mps, v, 1e-4);
  EXPECT_NEAR(driven.drive_torque_nm / closed, 1.0, 1e-9) << driven.drive_torque_nm;
  // Open differentials: every driven wheel the same torque, the others none.
  double driven_torque = 0.0;
  for (int i = 0; i < kCarWheels; ++i) {
    const double t = driven.state.wheels[i].drive_torque_nm;
    if (!IsDriven(pt.drive, i)) {
      EXPECT_EQ(t, 0.0) << i;
      continue;
    }
    EXPECT_GT(t, 0.0) << i;
    if (driven_torque != 0.0) {
      EXPECT_EQ(t, driven_torque) << i;
    }
    driven_torque = t;
  }
}

INSTANTIATE_TEST_SUITE_P(Analytic, CruiseOnEachAxle,
                         ::testing::Values(DriveAxle::kFront, DriveAxle::kRear, DriveAxle::kAll));

// Coasting on drag alone, m_eff v' = −½ ρ Cd A v², so v(t) = v0 / (1 + k v0 t / m_eff).
// Measured after 10 s from 30 m/s: 26.3038 m/s, 2.1e-6 below it (the tires' slip).
TEST(Coasting, SlowsUnderDragAsTheClosedFormOfTheQuadraticLaw) {
  CarDef car;
  car.initial_speed_mps = 30.0;
  car.drag_coefficient = 0.4;
  DoubleTrackPlant plant = Analytic(car);
  const auto coast = Drive(plant, car, {}, {}, 10.0);
  const double k = DragFactorKgpm(car), m = testing::EffectiveMassKg(car);
  const double closed = 30.0 / (1.0 + k * 30.0 * 10.0 / m);
  EXPECT_NEAR(coast.state.speed_mps / closed, 1.0, 2e-5) << coast.state.speed_mps;
  // Without drag and rolling resistance nothing slows the car (the tires roll free).
  CarDef free_car;
  free_car.initial_speed_mps = 30.0;
  DoubleTrackPlant free_plant = Analytic(free_car);
  EXPECT_NEAR(Drive(free_plant, free_car, {}, {}, 10.0).state.speed_mps, 30.0, 1e-9);
}

// Rolling resistance alone is a constant force f_r m g: m_eff v' = −f_r m g, linear in t.
// Measured from 20 m/s over 10 s: the drop is 3.1e-4 of its closed form short.
TEST(Coasting, SlowsLinearlyUnderRollingResistance) {
  CarDef car;
  car.initial_speed_mps = 20.0;
  car.rolling_resistance_coefficient = 0.02;
  DoubleTrackPlant plant = Analytic(car);
  const auto coast = Drive(plant, car, {}, {}, 10.0);
  const double closed = 20.0 - car.rolling_resistance_coefficient * car.mass_kg * car.gravity_mps2 *
                                   10.0 / testing::EffectiveMassKg(car);
  EXPECT_NEAR(coast.state.speed_mps, closed, 2e-3 * (20.0 - closed)) << closed;
}

// A constant drive torque: (m + 4 J/R²) v' = Σ T/R, and the body squats as a braked one dives,
// θ = −a (m h + 4 J/R)/(k_e L² − G) (vehicle/body_modes.h). 200 N·m per rear wheel from
// 10 m/s for 3 s (the pitch step has settled to 3e-4). The driven wheels' slip (κ ≈ 0.008 at
// 0.1 g) holds 2 J κ v/R of extra spin, which the closed form leaves out: measured 2.6 mm/s short
// of it; the pitch 2e-4 short of its closed form.
TEST(DriveTorque, AcceleratesTheCarAndSquatsTheBodyAsTheClosedFormsSay) {
  CarDef car;
  car.initial_speed_mps = 10.0;
  DoubleTrackPlant plant = Analytic(car);
  const CarState s = testing::DriveRearAxle(plant, 200.0, 3.0);
  const double a = 400.0 / (car.wheel_radius_m * testing::EffectiveMassKg(car));
  EXPECT_NEAR(s.speed_mps, 10.0 + a * 3.0, 0.005);
  EXPECT_NEAR(s.pitch_rad / (-a * ComputeBodyModes(car).pitch_per_decel_radpmps2), 1.0, 2e-3);
}

// The steady turn on R = 100 m at √500 m/s: on the circle a_y = v²/R = 5 m/s². The driver's
// proportional loop leaves the CG a few centimetres outside the circle (the car needs a little
// more than the kinematic angle), so a_y is v² over the radius driven.
TEST(SteadyTurn, HoldsTheCircleAtTheLateralAccelerationVSquaredOverR) {
  const double v = std::sqrt(500.0);
  CarDef car = testing::ResistedCar(v);
  DoubleTrackPlant plant = Analytic(car);
  PowertrainDef pt;
  pt.drive = DriveAxle::kRear;
  DriverDef turn;
  turn.type = DriverType::kSteadyTurn;
  turn.turn_radius_m = 100.0;
  const auto driven = Drive(plant, car, pt, turn, 15.0);
  const CarState& s = driven.state;
  const double radius = std::hypot(s.x_m, s.y_m - 100.0);
  EXPECT_NEAR(radius, 100.0, 0.2);
  EXPECT_NEAR(s.speed_mps, v, 1e-3);
  EXPECT_NEAR(driven.lateral_mps2 / (s.speed_mps * s.speed_mps / radius), 1.0, 1e-4);
  EXPECT_NEAR(driven.lateral_mps2, 5.0, 0.01 * 5.0);
  // A steady turn: the yaw rate is v/R and the heading follows the circle's tangent.
  EXPECT_NEAR(s.yaw_rate_radps * radius / s.speed_mps, 1.0, 1e-3);
}

// A right turn given by its lateral acceleration, a_y = −5 m/s² at 20 m/s: R = −80 m.
TEST(SteadyTurn, TurnsRightOnTheCircleOfANegativeLateralAcceleration) {
  CarDef car = testing::ResistedCar(20.0);
  DoubleTrackPlant plant = Analytic(car);
  PowertrainDef pt;
  pt.drive = DriveAxle::kAll;
  DriverDef turn;
  turn.type = DriverType::kSteadyTurn;
  turn.turn_lateral_acceleration_mps2 = -5.0;
  const auto driven = Drive(plant, car, pt, turn, 15.0);
  EXPECT_NEAR(driven.lateral_mps2, -5.0, 0.01 * 5.0);
  EXPECT_NEAR(std::hypot(driven.state.x_m, driven.state.y_m + 80.0), 80.0, 0.2);
  EXPECT_LT(driven.state.yaw_rate_radps, 0.0);
}

// The same circle from the lateral acceleration: R = v²/a_y, and a right turn for a_y < 0.
TEST(SteadyTurn, TakesItsRadiusFromTheLateralAccelerationAtTheTargetSpeed) {
  DriverDef turn;
  turn.type = DriverType::kSteadyTurn;
  turn.turn_lateral_acceleration_mps2 = -5.0;
  EXPECT_DOUBLE_EQ(TurnRadiusM(turn, 20.0), -80.0);
  turn.turn_radius_m = 80.0;  // both given
  EXPECT_THROW(ValidateDriverDef(turn), ConfigError);
  turn.turn_lateral_acceleration_mps2 = 0.0;
  EXPECT_NO_THROW(ValidateDriverDef(turn));
}

// Brakes on: the steady-turn driver holds its angle (ISO 7975's held steering wheel).
TEST(SteadyTurn, HoldsItsSteeringAngleFromBrakeOnset) {
  DriverDef turn;
  turn.type = DriverType::kSteadyTurn;
  turn.turn_radius_m = 50.0;
  Driver driver(turn, {}, 2.578, 20.0);
  CarState s;
  s.speed_mps = s.vx_mps = 20.0;
  double held = 0.0;
  for (int k = 0; k < 200; ++k) held = driver.Steer(s, kStep);
  driver.BrakeOnset();
  s.y_m = 3.0;  // a large offset the loop would answer
  s.yaw_rate_radps = 1.0;
  EXPECT_EQ(driver.Steer(s, kStep), held);
  EXPECT_NEAR(held,
              std::atan(2.578 / 50.0) - turn.heading_gain * 0.0 -
                  turn.yaw_rate_gain_s * (0.0 - 20.0 / 50.0),
              1e-12);
}

// The drive torque is split equally over the driven wheels (open differentials) and limited.
TEST(SpeedController, SplitsItsTorqueEquallyOverTheDrivenAxleAndHoldsItsLimit) {
  CarDef car;
  car.initial_speed_mps = 20.0;
  PowertrainDef pt;
  pt.drive = DriveAxle::kFront;
  pt.max_torque_nm = 400.0;
  SpeedController speed(pt, car);
  CarState slow;
  slow.speed_mps = 10.0;  // 10 m/s short: k_p e = 7500 N·m asked
  const auto t = speed.Torques(slow, kStep);
  EXPECT_EQ(t[kFrontLeft], 200.0);
  EXPECT_EQ(t[kFrontRight], 200.0);
  EXPECT_EQ(t[kRearLeft], 0.0);
  EXPECT_EQ(t[kRearRight], 0.0);
  PowertrainDef none;
  SpeedController undriven(none, car);
  for (double x : undriven.Torques(slow, kStep)) EXPECT_EQ(x, 0.0);
}

// The steady state holds once both bands have held for the hold time without a break.
TEST(SteadyStateMonitor, NeedsBothBandsForTheWholeHoldTime) {
  BrakeStartDef def;
  def.condition = BrakeStartCondition::kSteadyState;
  def.steady_hold_s = 0.01;
  SteadyStateMonitor m(def, 20.0, 5.0);
  for (int k = 0; k < 9; ++k) EXPECT_FALSE(m.Add(20.0, 5.09, kStep));
  EXPECT_FALSE(m.Add(20.0, 5.11, kStep));  // 2.2 % off: starts again
  for (int k = 0; k < 9; ++k) EXPECT_FALSE(m.Add(20.1, 4.95, kStep));
  EXPECT_TRUE(m.Add(20.1, 4.95, kStep));
  EXPECT_FALSE(m.Add(20.3, 5.0, kStep));  // 1.5 % slow
}

}  // namespace
}  // namespace brakelab
