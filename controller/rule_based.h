// The rule-based ABS baseline (controller.type = "rule_based"; controller/README.md, "Rule-based
// ABS"): phase logic on the wheel's deceleration and slip, commanding the hydraulic modulator's
// valves (build, hold, dump) the way production ABS does, with pressure build-up in pulses.
// Two variants: the Bosch control cycle of eight phases (seven states, phase 8 being a dump
// entered from the pulses without a hold) and the five-phase hybrid algorithm after
// Pasillas-Lépine (2006). It reads only the ECU's measurements: ω, v̂ and its own valve history.
#ifndef BRAKELAB_CONTROLLER_RULE_BASED_H_
#define BRAKELAB_CONTROLLER_RULE_BASED_H_

#include <memory>
#include <optional>

#include "brakelab/controller/brake_controller.h"
#include "brakelab/controller/slip.h"

namespace brakelab {

enum class RuleBasedVariant { kBosch, kFivePhase };

struct RuleBasedDef {
  RuleBasedVariant variant = RuleBasedVariant::kBosch;  // controller.rule_based.variant
  // Bosch cycle: thresholds on the wheel's circumferential acceleration a_w = R ω' [m/s²].
  double decel_threshold_mps2 = 30.0;       // −a (given as its magnitude a > 0)
  double accel_threshold_mps2 = 4.0;        // +a
  double high_accel_threshold_mps2 = 30.0;  // +A (> +a): the wheel re-accelerates on high μ
  double slip_threshold = 0.12;             // λ1: the hold after −a turns into a dump past it
  double max_slip = 0.25;                   // any phase dumps past it (both variants)
  double low_mu_hold_s = 0.02;  // a hold that does not see +a with λ > λ1 this long dumps again
  double min_dump_s = 0.002;    // a dump lasts at least this
  // Pressure build-up in pulses: build this long, then hold this long, repeated.
  double pulse_build_s = 0.002;
  double pulse_hold_s = 0.006;
  // Five-phase: thresholds on x2 = a_w − a_v, the wheel's acceleration relative to the vehicle's
  // (v̂'), [m/s²].
  double five_phase_eps1_mps2 = 6.0;  // apply → release below −ε1
  double five_phase_eps2_mps2 = 6.0;  // release → hold above +ε2
  double five_phase_eps3_mps2 = 3.0;  // hold → fast re-apply below +ε3
  double five_phase_eps4_mps2 = 1.0;  // fast → slow (pulsed) apply below −ε4
  double accel_filter_s = 0.01;       // low-pass τ of a_w and a_v (exact discretisation)
  double min_speed_mps = 2.5;         // below this v̂ the ECU stops regulating: build
  // On a torque brake (brake.type = "torque") the modes move the command at these rates.
  double torque_build_rate_nmps = 3.0e4;
  double torque_dump_rate_nmps = 6.0e4;
  double wheel_radius_m = 0.33;  // nominal
  double slip_speed_floor_mps = kDefaultSlipSpeedFloorMps;
  double max_torque_nm = 3000.0;
};

void ValidateRuleBasedDef(const RuleBasedDef& def);  // throws ConfigError (controller.rule_based.*)

class RuleBasedAbs final : public BrakeController {
 public:
  explicit RuleBasedAbs(const RuleBasedDef& def);  // validates
  void Reset() override;
  // Called every period_s with m.t_s advancing by it (ControlLoop does), except while the ECU
  // holds the brake: a call long after the last one (kResumeGapPeriods, rule_based.cc) is taken
  // for the end of such a hold, and restarts the acceleration filters.
  double Compute(const BrakeMeasurement& m, double period_s) override;
  std::string Name() const override;
  std::optional<ValveMode> Valves() const override { return mode_; }

  // The phase the last Compute left (Bosch 1–7, five-phase 1–5; 0: below min_speed_mps), and
  // the signals it decided on.
  int phase() const { return phase_; }
  double wheel_accel_mps2() const { return a_w_; }
  double vehicle_accel_mps2() const { return a_v_; }
  double slip() const { return slip_; }

 private:
  void Enter(int phase);
  void StepBosch();
  void StepFivePhase();
  ValveMode ModeOf(int phase, double period_s);

  RuleBasedDef def_;
  bool first_ = true;
  double omega_prev_ = 0.0, v_prev_ = 0.0;
  double t_prev_s_ = 0.0;  // the last call's m.t_s
  double a_w_ = 0.0, a_v_ = 0.0, slip_ = 0.0;
  int phase_ = 1;
  double in_phase_s_ = 0.0;
  bool seen_plus_a_ = false;  // Bosch phase 4: +a was passed
  ValveMode mode_ = ValveMode::kBuild;
  double torque_nm_ = 0.0;  // the command on a torque brake
};

std::unique_ptr<BrakeController> MakeRuleBased(const RuleBasedDef& def);

}  // namespace brakelab

#endif  // BRAKELAB_CONTROLLER_RULE_BASED_H_
