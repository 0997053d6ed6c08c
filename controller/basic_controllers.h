// Open-loop brake inputs: constant, ramp, lock. Each is a BrakeController (brake_controller.h).
#ifndef BRAKELAB_CONTROLLER_BASIC_CONTROLLERS_H_
#define BRAKELAB_CONTROLLER_BASIC_CONTROLLERS_H_

#include <memory>
#include <string>

#include "brakelab/controller/brake_controller.h"

namespace brakelab {

// Constant torque from brake onset: Tb(t) = torque_nm.
struct ConstantBrakeDef {
  double torque_nm = 1000.0;
};

// Linear ramp: Tb(t) = min(torque_nm, rate_nmps · t).
struct RampBrakeDef {
  double torque_nm = 1000.0;
  double rate_nmps = 10000.0;
};

// Lock: commands `max_torque_nm` (the actuator saturates it anyway): no ABS.
struct LockBrakeDef {
  double max_torque_nm = 3000.0;
};

// Validating factories: throw std::invalid_argument naming the key on a bad value.
std::unique_ptr<BrakeController> MakeConstantBrake(const ConstantBrakeDef& def);
std::unique_ptr<BrakeController> MakeRampBrake(const RampBrakeDef& def);
std::unique_ptr<BrakeController> MakeLockBrake(const LockBrakeDef& def);

}  // namespace brakelab

#endif  // BRAKELAB_CONTROLLER_BASIC_CONTROLLERS_H_
