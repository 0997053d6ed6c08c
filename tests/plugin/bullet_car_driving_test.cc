// Driving before braking on the Bullet car (docs/design.md §9, "Driving and steady state"): the
// cruise's drive torque and the coast-down under drag against their closed forms, and the steady
// turn against the analytic car's.
#include <gtest/gtest.h>

#include <cmath>

#include "brakelab/plugin/bullet_car_plant.h"
#include "brakelab/tests/support/driving.h"
#include "brakelab/vehicle/body_modes.h"
#include "brakelab/vehicle/double_track_plant.h"

namespace brakelab {
namespace {

using testing::Drive;

// Σ T_d = r (f_r m g + ½ ρ Cd A v²) with r the hubs' height above the road, which is R at rest;
// the drive moves load onto the driven axle, so r falls there by ~0.25 mm. Measured: −7.4e-4
// driven at the rear, +7.4e-4 at the front, 6e-7 on all four.
TEST(BulletCarDriving, CruisesOnTheDriveTorqueOfRollingResistanceAndDrag) {
  const double v = 25.0;
  const CarDef car = testing::ResistedCar(v);
  BulletCarPlant plant(car, testing::DryAsphalt());
  PowertrainDef pt;
  pt.drive = DriveAxle::kRear;
  const auto driven = Drive(plant, car, pt, {}, 20.0);
  const double closed = testing::CruiseTorqueNm(car, v);
  EXPECT_NEAR(driven.state.speed_mps, v, 1e-3);
  EXPECT_NEAR(driven.drive_torque_nm / closed, 1.0, 1.5e-3) << driven.drive_torque_nm;
  EXPECT_EQ(driven.state.wheels[kFrontLeft].drive_torque_nm, 0.0);
  EXPECT_GT(driven.state.wheels[kRearLeft].drive_torque_nm, 0.0);
}

// m_eff v' = −½ ρ Cd A v², m_eff = m + 4 J/R²: v(t) = v0 / (1 + k v0 t / m_eff). Measured
// after 10 s from 30 m/s: 8.4e-6 above it.
TEST(BulletCarDriving, CoastsDownUnderDragAsTheClosedFormOfTheQuadraticLaw) {
  CarDef car;
  car.initial_speed_mps = 30.0;
  car.drag_coefficient = 0.4;
  BulletCarPlant plant(car, testing::DryAsphalt());
  const auto coast = Drive(plant, car, {}, {}, 10.0);
  const double m = testing::EffectiveMassKg(car);
  const double closed = 30.0 / (1.0 + DragFactorKgpm(car) * 30.0 * 10.0 / m);
  EXPECT_NEAR(coast.state.speed_mps / closed, 1.0, 5e-5) << coast.state.speed_mps;
}

// A constant drive torque: (m + 4 J/R²) v' = Σ T/R, and the body squats by
// −a (m h + 4 J/R)/(k_e L² − G) (vehicle/body_modes.h), 200 N·m per rear wheel for 3 s.
// Measured 3.6 mm/s above the closed form: the squat loads the rear tires, so their lever (the
// hubs' height) is 0.8 mm short of R (+0.23 % force), less the driven wheels' slip (−2.6 mm/s).
// The pitch: 0.7 % short, the braking step's settled-geometry margin (1.5 %, docs/design.md §9).
TEST(BulletCarDriving, AcceleratesAndSquatsUnderADriveTorqueAsTheClosedFormsSay) {
  CarDef car;
  car.initial_speed_mps = 10.0;
  BulletCarPlant plant(car, testing::DryAsphalt());
  const CarState s = testing::DriveRearAxle(plant, 200.0, 3.0);
  const double a = 400.0 / (car.wheel_radius_m * testing::EffectiveMassKg(car));
  EXPECT_NEAR(s.speed_mps, 10.0 + a * 3.0, 0.006);
  EXPECT_NEAR(s.pitch_rad / (-a * ComputeBodyModes(car).pitch_per_decel_radpmps2), 1.0, 0.015);
}

// ISO 7975's steady state, R = 100 m at √500 m/s, rear-driven, on both plants after 15 s.
// Measured: a_y 4.99546 (Bullet) and 4.99516 (analytic), steer 1.539° / 1.548°, roll 5.11° / 5.18°.
TEST(BulletCarDriving, ReachesTheAnalyticCarsSteadyTurn) {
  const double v = std::sqrt(500.0);
  CarDef car = testing::ResistedCar(v);
  car.rolling_resistance_coefficient = 0.012;  // as car_iso7975_brake_in_turn.toml
  PowertrainDef pt;
  pt.drive = DriveAxle::kRear;
  DriverDef turn;
  turn.type = DriverType::kSteadyTurn;
  turn.turn_radius_m = 100.0;
  BulletCarPlant bullet(car, testing::DryAsphalt());
  DoubleTrackPlant analytic(car, testing::DryAsphalt(), 1e-3, LoadTransferSolve::kFixedPoint,
                            CarStepScheme::kAdaptive);
  const auto b = Drive(bullet, car, pt, turn, 15.0);
  const auto a = Drive(analytic, car, pt, turn, 15.0);
  EXPECT_NEAR(b.lateral_mps2, 5.0, 0.01 * 5.0);
  EXPECT_NEAR(b.lateral_mps2 / a.lateral_mps2, 1.0, 1e-3);
  EXPECT_NEAR(b.state.wheels[kFrontLeft].steer_rad / a.state.wheels[kFrontLeft].steer_rad, 1.0,
              0.02);
  EXPECT_NEAR(b.state.roll_rad / a.state.roll_rad, 1.0, 0.03);
  EXPECT_NEAR(b.drive_torque_nm / a.drive_torque_nm, 1.0, 0.03)
      << b.drive_torque_nm << " " << a.drive_torque_nm;
  EXPECT_NEAR(std::hypot(b.state.x_m, b.state.y_m - 100.0), 100.0, 0.2);
}

}  // namespace
}  // namespace brakelab
