#include "brakelab/plugin/core/quarter_car_def.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "brakelab/controller/validate.h"

namespace brakelab {

void ValidateQuarterCarDef(const QuarterCarDef& def) {
  RequirePositive(def.mass_kg, "vehicle.mass_kg");
  RequirePositive(def.wheel_mass_kg, "vehicle.wheel_mass_kg");
  if (!(def.wheel_mass_kg < def.mass_kg)) {
    throw ConfigError("vehicle.wheel_mass_kg", "a wheel mass below vehicle.mass_kg");
  }
  RequirePositive(def.wheel_inertia_kgm2, "vehicle.wheel_inertia_kgm2");
  RequirePositive(def.wheel_radius_m, "vehicle.wheel_radius_m");
  RequireNonNegative(def.initial_speed_mps, "vehicle.initial_speed_mps");
  RequirePositive(def.gravity_mps2, "sim.gravity_mps2");
  RequirePositive(def.slip_speed_floor_mps, "tire.slip_speed_floor_mps");
  ValidateRelaxationDef(def.relaxation);
  ValidateDisturbanceDef(def.disturbance);
}

double DisturbanceDef::TorqueAt(double t_s) const {
  if (amplitude_nm == 0.0) return bias_nm;
  return bias_nm + amplitude_nm * std::sin(2.0 * std::numbers::pi * frequency_hz * t_s);
}

double DisturbanceDef::BrakeCapacity(double tb_nm, double t_s) const {
  return std::max(0.0, tb_nm + TorqueAt(t_s));
}

void ValidateDisturbanceDef(const DisturbanceDef& def) {
  RequireFinite(def.bias_nm, "disturbance.brake_torque_bias_nm");
  RequireFinite(def.amplitude_nm, "disturbance.brake_torque_amplitude_nm");
  RequireNonNegative(def.frequency_hz, "disturbance.brake_torque_frequency_hz");
}

}  // namespace brakelab
