// Open-loop brake inputs: constant, ramp, lock, and a command from outside the loop. Each is a
// BrakeController (brake_controller.h).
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

// A command given from outside the control loop, by a controller that runs elsewhere and steps
// the run itself (the Python module's Simulation, python/README.md): Compute returns the torque,
// and Diagnostics the signals, last passed to Command. Name "external". It is a controller
// like the others, so the loop, the actuator and the run treat its command exactly as a built-in
// controller's.
class ExternalBrake final : public BrakeController {
 public:
  // `abs`: whether the ECU treats it as an ABS (BrakeController::IsAbs): the scene's own
  // controller's answer, so a run driven from outside gets the ECU the scene would.
  explicit ExternalBrake(bool abs = true) : abs_(abs) {}
  bool IsAbs() const override { return abs_; }
  void Command(double torque_nm, const ControllerDiagnostics& diagnostics = {}) {
    torque_nm_ = torque_nm;
    diagnostics_ = diagnostics;
  }
  void Reset() override {
    torque_nm_ = 0.0;
    diagnostics_ = {};
  }
  double Compute(const BrakeMeasurement&, double) override { return torque_nm_; }
  std::string Name() const override { return "external"; }
  ControllerDiagnostics Diagnostics() const override { return diagnostics_; }

 private:
  bool abs_;
  double torque_nm_ = 0.0;
  ControllerDiagnostics diagnostics_;
};

// Validating factories: throw std::invalid_argument naming the key on a bad value.
std::unique_ptr<BrakeController> MakeConstantBrake(const ConstantBrakeDef& def);
std::unique_ptr<BrakeController> MakeRampBrake(const RampBrakeDef& def);
std::unique_ptr<BrakeController> MakeLockBrake(const LockBrakeDef& def);

}  // namespace brakelab

#endif  // BRAKELAB_CONTROLLER_BASIC_CONTROLLERS_H_
