#include "brakelab/vehicle/car_def.h"

#include "brakelab/common/config_error.h"

namespace brakelab {

void ValidateCarDef(const CarDef& d) {
  RequirePositive(d.mass_kg, "vehicle.mass_kg");
  RequirePositive(d.wheelbase_m, "vehicle.wheelbase_m");
  RequirePositive(d.cg_to_front_axle_m, "vehicle.cg_to_front_axle_m");
  if (!(d.cg_to_front_axle_m < d.wheelbase_m)) {
    throw ConfigError("vehicle.cg_to_front_axle_m",
                      "a CG between the axles: 0 < cg_to_front_axle_m < vehicle.wheelbase_m");
  }
  RequirePositive(d.track_width_m, "vehicle.track_width_m");
  RequirePositive(d.yaw_inertia_kgm2, "vehicle.yaw_inertia_kgm2");
  RequirePositive(d.pitch_inertia_kgm2, "vehicle.pitch_inertia_kgm2");
  RequirePositive(d.roll_inertia_kgm2, "vehicle.roll_inertia_kgm2");
  RequirePositive(d.suspension_stiffness_npm, "vehicle.suspension_stiffness_npm");
  RequireNonNegative(d.suspension_damping_nspm, "vehicle.suspension_damping_nspm");
  RequirePositive(d.wheel_mass_kg, "vehicle.wheel_mass_kg");
  if (!(kCarWheels * d.wheel_mass_kg < d.mass_kg)) {
    throw ConfigError("vehicle.wheel_mass_kg", "four wheels lighter than vehicle.mass_kg");
  }
  RequirePositive(d.wheel_inertia_kgm2, "vehicle.wheel_inertia_kgm2");
  RequirePositive(d.wheel_radius_m, "vehicle.wheel_radius_m");
  RequirePositive(d.tire_vertical_stiffness_npm, "vehicle.tire_vertical_stiffness_npm");
  RequireNonNegative(d.tire_vertical_damping_nspm, "vehicle.tire_vertical_damping_nspm");
  RequirePositive(d.cg_height_m, "vehicle.cg_height_m");
  if (!(d.cg_height_m > d.wheel_radius_m)) {
    throw ConfigError("vehicle.cg_height_m", "a CG above the wheel centres (> wheel_radius_m)");
  }
  RequireNonNegative(d.initial_speed_mps, "vehicle.initial_speed_mps");
  // A tire's rolling resistance is of order 0.01; 0.1 is a soft sand track's.
  RequireInRange(d.rolling_resistance_coefficient, 0.0, 0.1,
                 "vehicle.rolling_resistance_coefficient");
  RequireInRange(d.drag_coefficient, 0.0, 2.0, "vehicle.drag_coefficient");
  RequirePositive(d.frontal_area_m2, "vehicle.frontal_area_m2");
  RequirePositive(d.air_density_kgpm3, "vehicle.air_density_kgpm3");
  // At most 1: the step control of the analytic plant bounds the tyre's slope by the road's.
  RequireInRange(d.rear_grip_scale, 0.1, 1.0, "vehicle.rear_grip_scale");
  RequirePositive(d.gravity_mps2, "sim.gravity_mps2");
  RequirePositive(d.slip_speed_floor_mps, "tire.slip_speed_floor_mps");
  ValidateRelaxationDef(d.relaxation);
  ValidateDisturbanceDef(d.disturbance);
}

CarMassProperties DeriveMassProperties(const CarDef& d) {
  ValidateCarDef(d);
  CarMassProperties p;
  p.a_m = d.cg_to_front_axle_m;
  p.b_m = d.wheelbase_m - d.cg_to_front_axle_m;
  const double mw = d.wheel_mass_kg;
  p.chassis_mass_kg = d.mass_kg - kCarWheels * mw;
  const double half_track = 0.5 * d.track_width_m;
  for (int i = 0; i < kCarWheels; ++i) {
    p.hub_x_m[i] = IsFrontWheel(i) ? p.a_m : -p.b_m;
    p.hub_y_m[i] = IsLeftWheel(i) ? half_track : -half_track;
    p.hub_z_m[i] = d.wheel_radius_m - d.cg_height_m;
  }
  // Σ m_i r_i = 0 over chassis + wheels.
  p.chassis_cg_x_m = -2.0 * mw * (p.a_m - p.b_m) / p.chassis_mass_kg;
  p.chassis_cg_z_m = -kCarWheels * mw * (d.wheel_radius_m - d.cg_height_m) / p.chassis_mass_kg;
  const double weight = d.mass_kg * d.gravity_mps2;
  for (int i = 0; i < kCarWheels; ++i) {
    p.static_fz_n[i] = 0.5 * weight * (IsFrontWheel(i) ? p.b_m : p.a_m) / d.wheelbase_m;
  }
  double iz = d.yaw_inertia_kgm2 + p.chassis_mass_kg * p.chassis_cg_x_m * p.chassis_cg_x_m;
  for (int i = 0; i < kCarWheels; ++i) {
    iz += mw * (p.hub_x_m[i] * p.hub_x_m[i] + p.hub_y_m[i] * p.hub_y_m[i]) +
          0.5 * d.wheel_inertia_kgm2;
  }
  p.total_yaw_inertia_kgm2 = iz;
  return p;
}

}  // namespace brakelab
