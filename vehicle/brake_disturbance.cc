#include "brakelab/vehicle/brake_disturbance.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "brakelab/common/config_error.h"

namespace brakelab {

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
