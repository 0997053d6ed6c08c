// The BrakeController seam (DESIGN §3, Chrono::Vehicle style: inputs first, then compute).
// Every brake input, from a constant torque to the ABS controllers, implements this interface.
// A controller sees measurements only: never θ, the lumped uncertainty D, or plant internals.
#ifndef BRAKELAB_CONTROLLER_BRAKE_CONTROLLER_H_
#define BRAKELAB_CONTROLLER_BRAKE_CONTROLLER_H_

#include <string>
#include <string_view>

namespace brakelab {

// What a wheel's sensors report at one control instant. SI units throughout.
struct BrakeMeasurement {
  double t_s = 0.0;              // time since brake onset
  double omega_radps = 0.0;      // wheel angular speed (wheel-speed sensor)
  double v_mps = 0.0;            // vehicle longitudinal speed (reference-speed estimate)
  double brake_torque_nm = 0.0;  // the torque the brake actuator delivers now (own output)
  double wheel_radius_m = 0.0;   // nominal rolling radius the controller is configured with
};

class BrakeController {
 public:
  virtual ~BrakeController() = default;

  // Returns the controller to its initial state. Called once before a run.
  virtual void Reset() = 0;

  // Returns the commanded brake torque [N·m] for this control period. `period_s` is the control
  // period (zero-order hold): the command is held until the next call.
  virtual double Compute(const BrakeMeasurement& m, double period_s) = 0;

  // Short name used in summaries and tables, e.g. "constant".
  virtual std::string Name() const = 0;
};

}  // namespace brakelab

#endif  // BRAKELAB_CONTROLLER_BRAKE_CONTROLLER_H_
