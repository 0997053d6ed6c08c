// The sampled control loop: a BrakeController run at its control period with a zero-order hold,
// feeding the shared BrakeActuator, which advances at the physics step. Both plants use this one
// loop, so the analytic and Bullet runs see the same sampling (docs/design.md §3, "Sample rate").
#ifndef BRAKELAB_CONTROLLER_CONTROL_LOOP_H_
#define BRAKELAB_CONTROLLER_CONTROL_LOOP_H_

#include <memory>
#include <optional>

#include "brakelab/controller/actuator.h"
#include "brakelab/controller/brake_controller.h"

namespace brakelab {

struct ControlLoopDef {
  double control_period_s = 1e-4;  // sim.control_period_s: must be a whole number of physics steps
  double physics_step_s = 1e-4;    // sim.physics_step_s
  ActuatorDef actuator;
  bool rear_axle = false;  // the car's rl, rr: the rear caliper of a hydraulic brake
  // The ECU's nominal wheel inertia, for the re-apply after a release (Release): 0 re-applies
  // the last command unchanged.
  double wheel_inertia_kgm2 = 0.0;
};

// Largest accepted number of physics steps per control period.
inline constexpr double kMaxStepsPerControlPeriod = 1e6;

// Number of physics steps per control period; throws ConfigError unless it is a whole number
// in [1, kMaxStepsPerControlPeriod].
int StepsPerControlPeriod(double control_period_s, double physics_step_s);

class ControlLoop {
 public:
  ControlLoop(std::unique_ptr<BrakeController> controller, const ControlLoopDef& def);

  void Reset();

  // Call once per physics step, before the plant advances, with the current measurement
  // (its brake_torque_nm is filled in here). Returns the brake torque to hold for this step.
  double Advance(BrakeMeasurement m);

  // While released, the ECU holds this wheel's brake off (the speed estimator's re-anchoring,
  // speed_estimator.h): the actuator follows 0 (a hydraulic brake's outlet opens) and the
  // controller is not computed, so its state and its last command wait, unchanged, for the
  // release to end. Then the loop re-applies that last command, the controller still paused, for
  // at least `reapply_min_s` and until the wheel is back at the speed ratio ω/v it had before
  // (within 1 %), but never longer than kMaxReapply_s: the controller resumes where it left off
  // (one that integrates a torque rate, within kMaxCommandLeadNm of the re-applied torque:
  // brake_controller.h), once the ECU's wheel-speed estimate has settled, instead of answering a
  // slip step it did not cause. The re-applied torque is the last command T₀, the slip
  // equilibrium before the release, plus a servo on the wheel's speed toward the ratio it had
  // (docs/design.md §10, "Releases"):
  //   T = clamp(T₀ + J (ω − r₀ v) / kReapplyTime_s, 0, kMaxReapplyFactor T₀),
  // r₀ = ω/v before the release, so J ω' = R Fx − T ≈ −J (ω − r₀ v)/kReapplyTime_s near T₀: the
  // wheel returns to its slip in a few kReapplyTime_s whatever the curve's slope there. With T₀
  // alone it returns only as fast as the tyre's force grows, which on a flat peak (cobblestone,
  // λ* ≈ 0.4) takes 50 ms. A valve-commanding controller (a hydraulic brake's rule-based ABS) has
  // no torque command to servo: its re-apply demands the torque the brake had when the release
  // began, through the pressure controller.
  void Release(bool released, double reapply_min_s = 0.0);
  // At a control instant, before Advance, with the measurement the controller is to get: ends a
  // re-apply once its conditions hold. Returns whether the controller is paused this period
  // (released or re-applying): BrakeMeasurement::held.
  bool Prepare(const BrakeMeasurement& m);
  bool paused() const { return released_ || reapplying_; }
  static constexpr double kMaxReapply_s = 0.05;
  static constexpr double kReapplyTime_s = 0.008;
  static constexpr double kMaxReapplyFactor = 2.0;  // the re-apply's torque ≤ this × T₀

  double command_nm() const { return command_nm_; }
  double torque_nm() const { return hydraulic_ ? hydraulic_->torque_nm() : actuator_.torque_nm(); }
  // The hydraulic brake under brake.type = "hydraulic" (its pressure and valves for the trace),
  // else nullptr.
  const HydraulicModulator* hydraulic() const { return hydraulic_ ? &*hydraulic_ : nullptr; }
  // The hydraulic brake's valve mode now; none for a torque brake.
  std::optional<ValveMode> valve() const {
    return hydraulic_ ? std::optional<ValveMode>(hydraulic_->valve()) : std::nullopt;
  }
  const BrakeController& controller() const { return *controller_; }
  int steps_per_period() const { return steps_per_period_; }

 private:
  std::unique_ptr<BrakeController> controller_;
  ControlLoopDef def_;
  BrakeActuator actuator_;
  std::optional<HydraulicModulator> hydraulic_;
  std::optional<ValveMode> valves_;  // a valve-commanding controller's last mode
  double release_torque_nm_ = 0.0;   // the torque when the current release began
  int steps_per_period_;
  long step_ = 0;
  double command_nm_ = 0.0;
  bool released_ = false, reapplying_ = false;
  double ratio_before_ = 0.0;  // ω/v of the last measurement before the release
  double last_ratio_ = 0.0;
  double reapplied_s_ = 0.0;
  double reapply_min_s_ = 0.0;
  double held_command_nm_ = 0.0;  // T₀: the last command before the release
};

}  // namespace brakelab

#endif  // BRAKELAB_CONTROLLER_CONTROL_LOOP_H_
