#include "brakelab/vehicle/brake_disturbance.h"

#include "brakelab/common/config_error.h"

namespace brakelab {

void ValidateDisturbanceDef(const DisturbanceDef& def) {
  RequireFinite(def.bias_nm, "disturbance.brake_torque_bias_nm");
  RequireFinite(def.amplitude_nm, "disturbance.brake_torque_amplitude_nm");
  RequireNonNegative(def.frequency_hz, "disturbance.brake_torque_frequency_hz");
}

}  // namespace brakelab
