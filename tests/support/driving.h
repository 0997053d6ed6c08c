// A car driven with its brakes off by the powertrain's speed controller and the driver, straight
// on the plant (no run loop): what the driving tests of both plants share.
#ifndef BRAKELAB_TESTS_SUPPORT_DRIVING_H_
#define BRAKELAB_TESTS_SUPPORT_DRIVING_H_

#include <array>
#include <cmath>
#include <memory>

#include "brakelab/tire/burckhardt_tire.h"
#include "brakelab/tire/road.h"
#include "brakelab/vehicle/car_plant.h"
#include "brakelab/vehicle/driver.h"
#include "brakelab/vehicle/powertrain.h"

namespace brakelab::testing {

// The driving tests' road: dry asphalt everywhere.
inline Road DryAsphalt() {
  BurckhardtDef d;
  d.c = *BurckhardtPreset("dry_asphalt");
  d.label = "dry_asphalt";
  return Road::Uniform(std::make_shared<BurckhardtTire>(d));
}

// The default car with rolling resistance f_r = 0.015 and drag Cd = 0.3 (½ ρ Cd A = 0.404 kg/m),
// starting at v0.
inline CarDef ResistedCar(double v0_mps) {
  CarDef car;
  car.initial_speed_mps = v0_mps;
  car.rolling_resistance_coefficient = 0.015;
  car.drag_coefficient = 0.3;
  return car;
}

// The straight cruise's drive torque at v: Σ T_d = R (f_r m g + ½ ρ Cd A v²) (docs/design.md §9,
// "Driving resistances").
inline double CruiseTorqueNm(const CarDef& car, double v_mps) {
  return car.wheel_radius_m * (car.rolling_resistance_coefficient * car.mass_kg * car.gravity_mps2 +
                               DragFactorKgpm(car) * v_mps * v_mps);
}

// The mass a coasting car's forces decelerate: the wheels' spin inertia slows with it through
// the tires, m_eff = m + 4 J/R².
inline double EffectiveMassKg(const CarDef& c) {
  return c.mass_kg + kCarWheels * c.wheel_inertia_kgm2 / (c.wheel_radius_m * c.wheel_radius_m);
}

struct Driven {
  CarState state;              // at the end
  double drive_torque_nm = 0;  // the whole drive's, averaged over the last window_s
  double lateral_mps2 = 0;     // the CG's a_y (body y), averaged over the last window_s
};

// Drives `plant` (built from `car`) for `time_s`; with drive = none the car coasts.
inline Driven Drive(CarPlant& plant, const CarDef& car, const PowertrainDef& powertrain,
                    const DriverDef& driver_def, double time_s, double window_s = 1.0) {
  SpeedController speed(powertrain, car);
  Driver driver(driver_def, {}, car.wheelbase_m, speed.target_speed_mps());
  const double h = plant.step_s();
  const long steps = std::lround(time_s / h), window = std::lround(window_s / h);
  Driven out;
  CarState s = plant.State();
  auto road_velocity = [](const CarState& c) {
    return std::array<double, 2>{c.vx_mps * std::cos(c.yaw_rad) - c.vy_mps * std::sin(c.yaw_rad),
                                 c.vx_mps * std::sin(c.yaw_rad) + c.vy_mps * std::cos(c.yaw_rad)};
  };
  for (long k = 0; k < steps; ++k) {
    const double steer = driver.Steer(s, h);
    plant.SetDriveTorque(speed.Torques(s, h));
    plant.Advance({}, steer);
    const CarState next = plant.State();
    if (k >= steps - window) {
      const std::array<double, 2> v0 = road_velocity(s), v1 = road_velocity(next);
      const double psi = 0.5 * (s.yaw_rad + next.yaw_rad);
      out.lateral_mps2 +=
          (-(v1[0] - v0[0]) * std::sin(psi) + (v1[1] - v0[1]) * std::cos(psi)) / h / window;
      out.drive_torque_nm += speed.total_torque_nm() / window;
    }
    s = next;
  }
  out.state = s;
  return out;
}

// `torque_nm` on each rear wheel for `time_s`, no resistances, no steering: the state at the end.
// The car accelerates at a = Σ T / (R m_eff) and its body squats by a · pitch_per_decel (the
// drive's reaction is the brake's mirror: docs/design.md §9, "Driving and steady state").
inline CarState DriveRearAxle(CarPlant& plant, double torque_nm, double time_s) {
  plant.SetDriveTorque({0.0, 0.0, torque_nm, torque_nm});
  const long steps = std::lround(time_s / plant.step_s());
  for (long k = 0; k < steps; ++k) plant.Advance({}, 0.0);
  return plant.State();
}

}  // namespace brakelab::testing

#endif  // BRAKELAB_TESTS_SUPPORT_DRIVING_H_
