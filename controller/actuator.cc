#include "brakelab/controller/actuator.h"

#include <algorithm>
#include <cmath>

#include "brakelab/common/config_error.h"

namespace brakelab {

void ValidateActuatorDef(const ActuatorDef& def) {
  RequirePositive(def.max_torque_nm, "brake.max_torque_nm");
  RequireNonNegative(def.rate_limit_nmps, "brake.rate_limit_nmps");
  RequireNonNegative(def.lag_time_constant_s, "brake.lag_s");
  // Checked whatever brake.type is, as every controller's keys are (scenes/README.md).
  ValidateHydraulicDef(def.hydraulic);
}

BrakeActuator::BrakeActuator(const ActuatorDef& def) : def_(def) { ValidateActuatorDef(def); }

double BrakeActuator::Advance(double command_nm, double dt_s) {
  // A NaN command must not reach the plant: treat it as a controller fault (no braking).
  const double cmd =
      std::isfinite(command_nm) ? std::clamp(command_nm, 0.0, def_.max_torque_nm) : 0.0;
  double next = cmd;
  if (def_.lag_time_constant_s > 0.0) {
    const double a = std::exp(-dt_s / def_.lag_time_constant_s);
    next = cmd + (torque_nm_ - cmd) * a;
  }
  if (def_.rate_limit_nmps > 0.0) {
    const double max_delta = def_.rate_limit_nmps * dt_s;
    next = std::clamp(next, torque_nm_ - max_delta, torque_nm_ + max_delta);
  }
  torque_nm_ = std::clamp(next, 0.0, def_.max_torque_nm);
  return torque_nm_;
}

}  // namespace brakelab
