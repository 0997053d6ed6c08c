#include "brakelab/controller/control_loop.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "brakelab/common/config_error.h"

namespace brakelab {
namespace {
constexpr double kReapplyBand = 0.01;  // "back at its ratio": ω/v within 1 % of it
}  // namespace

int StepsPerControlPeriod(double control_period_s, double physics_step_s) {
  RequirePositive(physics_step_s, "sim.physics_step_s");
  RequirePositive(control_period_s, "sim.control_period_s");
  const double ratio = control_period_s / physics_step_s;
  const double n = std::round(ratio);
  // The bound keeps the conversion to int defined (the fuzzer found 1e37 periods per step); a
  // control period of a million physics steps is already far outside any ABS use.
  if (!(n >= 1.0 && n <= kMaxStepsPerControlPeriod) || std::abs(ratio - n) > 1e-6 * ratio) {
    throw ConfigError("sim.control_period_s",
                      "a whole multiple (1 to 1000000 times) of sim.physics_step_s");
  }
  return static_cast<int>(n);
}

ControlLoop::ControlLoop(std::unique_ptr<BrakeController> controller, const ControlLoopDef& def)
    : controller_(std::move(controller)),
      def_(def),
      actuator_(def.actuator),
      steps_per_period_(StepsPerControlPeriod(def.control_period_s, def.physics_step_s)) {
  if (!controller_) throw std::invalid_argument("ControlLoop: controller is null");
  if (def.actuator.type == BrakeType::kHydraulic) {
    hydraulic_.emplace(def.actuator.hydraulic, def.physics_step_s, def.rear_axle);
  }
}

void ControlLoop::Reset() {
  controller_->Reset();
  actuator_.Reset();
  if (hydraulic_) hydraulic_->Reset();
  valves_.reset();
  release_torque_nm_ = 0.0;
  step_ = 0;
  command_nm_ = 0.0;
  released_ = reapplying_ = false;
  held_command_nm_ = 0.0;
  ratio_before_ = last_ratio_ = 0.0;
  reapplied_s_ = 0.0;
}

void ControlLoop::Release(bool released, double reapply_min_s) {
  if (released && !released_) {
    ratio_before_ = last_ratio_;
    release_torque_nm_ = torque_nm();
    // A release that comes during a re-apply keeps the T₀ of the first: command_nm_ is the
    // servo's output then.
    if (!reapplying_) held_command_nm_ = command_nm_;
  }
  if (!released && released_) {
    reapplying_ = true;
    reapplied_s_ = 0.0;
    reapply_min_s_ = reapply_min_s;
  }
  released_ = released;
}

double ControlLoop::Advance(BrakeMeasurement m) {
  if (step_ % steps_per_period_ == 0 && !paused()) {
    m.brake_torque_nm = torque_nm();
    command_nm_ = controller_->Compute(m, def_.control_period_s);
    if (hydraulic_) valves_ = controller_->Valves();
  }
  ++step_;
  if (!hydraulic_) return actuator_.Advance(released_ ? 0.0 : command_nm_, def_.physics_step_s);
  // A hydraulic brake (controller/README.md, "Hydraulic brakes"): a valve-commanding controller
  // drives the valves; a torque demand (every other controller's, and the ECU's own re-apply)
  // goes through the actuator's shaping and the pressure controller.
  if (valves_ && !paused()) return hydraulic_->AdvanceValves(*valves_);
  if (released_) {
    // A release lets the wheel go: the outlet opens and stays open. The pressure controller would
    // hold the caliper within its band of zero, about 25 N·m at the defaults, which is more than
    // the speed estimator allows a wheel it takes for the ground speed (speed_estimator.h). The
    // actuator's shaping follows 0 meanwhile, so the re-apply starts from there.
    actuator_.Advance(0.0, def_.physics_step_s);
    return hydraulic_->AdvanceValves(ValveMode::kDump);
  }
  const double demand = valves_ ? release_torque_nm_ : command_nm_;
  return hydraulic_->AdvanceTorque(actuator_.Advance(demand, def_.physics_step_s));
}

bool ControlLoop::Prepare(const BrakeMeasurement& m) {
  const double ratio = m.v_mps > 0.0 ? m.omega_radps / m.v_mps : 0.0;
  if (reapplying_) {
    reapplied_s_ += def_.control_period_s;
    reapplying_ = (ratio > ratio_before_ * (1.0 + kReapplyBand) || reapplied_s_ < reapply_min_s_) &&
                  reapplied_s_ < kMaxReapply_s;
    if (reapplying_ && def_.wheel_inertia_kgm2 > 0.0) {
      const double error_radps = m.omega_radps - ratio_before_ * m.v_mps;
      // At most twice T₀: the road held the wheel at T₀, so T₀ more decelerates it back about as
      // fast as the tyre spun it up. Uncapped, a wheel that recovered far (on ice, 3.6 rad/s)
      // got ten times the road's torque, which a hydraulic caliper, 3 ms late and slow to dump,
      // delivered after the wheel had passed its ratio: it dived to slip 0.4 and locked.
      // (A T₀ of 0, a brake its controller had let go, re-applies nothing.)
      const double servo_nm =
          held_command_nm_ + def_.wheel_inertia_kgm2 * error_radps / kReapplyTime_s;
      command_nm_ =
          std::min(std::max(servo_nm, 0.0), kMaxReapplyFactor * std::max(held_command_nm_, 0.0));
    }
  }
  if (!paused()) last_ratio_ = ratio;
  return paused();
}

}  // namespace brakelab
