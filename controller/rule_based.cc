#include "brakelab/controller/rule_based.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "brakelab/common/config_error.h"

namespace brakelab {
namespace {

// Bosch cycle phases (controller/README.md, "Rule-based ABS", table R1).
enum BoschPhase : int {
  kInitialBuild = 1,  // build until a_w < −a
  kHoldOnset = 2,     // hold: dump once λ > λ1, back to pulses if the wheel recovers first
  kDump = 3,          // dump until a_w > −a (phase 8, the dump from the pulses, is this state)
  kHoldRecover = 4,  // hold while the wheel re-accelerates: +A → 5, +a passed → 7; low μ → 3
  kBuildHighMu = 5,  // build while a_w > +A
  kHoldHighMu = 6,   // hold until a_w < +a
  kPulsedBuild = 7,  // build in pulses until a_w < −a
};
// Five-phase phases (table R2).
enum FivePhase : int {
  kApply = 1,        // build until x2 < −ε1
  kRelease = 2,      // dump until x2 > +ε2
  kHold = 3,         // hold until x2 < +ε3
  kReapplyFast = 4,  // build until x2 < −ε4
  kApplySlow = 5,    // build in pulses until x2 < −ε1
};
constexpr int kOff = 0;  // below min_speed_mps
// A call this many periods or more after the last one comes after an ECU release (Compute).
constexpr double kResumeGapPeriods = 1.5;

}  // namespace

void ValidateRuleBasedDef(const RuleBasedDef& d) {
  const std::string k = "controller.rule_based.";
  RequirePositive(d.decel_threshold_mps2, k + "decel_threshold_mps2");
  RequirePositive(d.accel_threshold_mps2, k + "accel_threshold_mps2");
  RequirePositive(d.high_accel_threshold_mps2, k + "high_accel_threshold_mps2");
  if (!(d.high_accel_threshold_mps2 > d.accel_threshold_mps2)) {
    throw ConfigError(k + "high_accel_threshold_mps2",
                      "a number > controller.rule_based.accel_threshold_mps2 (+A > +a)");
  }
  RequireInRange(d.slip_threshold, 0.0, 1.0, k + "slip_threshold");
  RequireInRange(d.max_slip, 0.0, 1.0, k + "max_slip");
  if (!(d.max_slip > d.slip_threshold)) {
    throw ConfigError(k + "max_slip", "a number > controller.rule_based.slip_threshold");
  }
  RequireNonNegative(d.low_mu_hold_s, k + "low_mu_hold_s");
  RequireNonNegative(d.min_dump_s, k + "min_dump_s");
  RequirePositive(d.pulse_build_s, k + "pulse_build_s");
  RequireNonNegative(d.pulse_hold_s, k + "pulse_hold_s");
  RequirePositive(d.five_phase_eps1_mps2, k + "five_phase_eps1_mps2");
  RequirePositive(d.five_phase_eps2_mps2, k + "five_phase_eps2_mps2");
  RequireNonNegative(d.five_phase_eps3_mps2, k + "five_phase_eps3_mps2");
  if (!(d.five_phase_eps3_mps2 < d.five_phase_eps2_mps2)) {
    throw ConfigError(k + "five_phase_eps3_mps2",
                      "a number < controller.rule_based.five_phase_eps2_mps2 (ε3 < ε2)");
  }
  RequireNonNegative(d.five_phase_eps4_mps2, k + "five_phase_eps4_mps2");
  if (!(d.five_phase_eps4_mps2 < d.five_phase_eps1_mps2)) {
    throw ConfigError(k + "five_phase_eps4_mps2",
                      "a number < controller.rule_based.five_phase_eps1_mps2 (ε4 < ε1)");
  }
  RequireNonNegative(d.accel_filter_s, k + "accel_filter_s");
  RequireNonNegative(d.min_speed_mps, k + "min_speed_mps");
  RequirePositive(d.torque_build_rate_nmps, k + "torque_build_rate_nmps");
  RequirePositive(d.torque_dump_rate_nmps, k + "torque_dump_rate_nmps");
  RequirePositive(d.wheel_radius_m, "controller.model_wheel_radius_m");
  RequirePositive(d.max_torque_nm, "brake.max_torque_nm");
}

RuleBasedAbs::RuleBasedAbs(const RuleBasedDef& def) : def_(def) { ValidateRuleBasedDef(def); }

void RuleBasedAbs::Reset() {
  first_ = true;
  omega_prev_ = v_prev_ = t_prev_s_ = 0.0;
  a_w_ = a_v_ = slip_ = 0.0;
  phase_ = 1;  // both variants start by building (Bosch phase 1, five-phase phase 1)
  in_phase_s_ = 0.0;
  seen_plus_a_ = false;
  mode_ = ValveMode::kBuild;
  torque_nm_ = 0.0;
}

std::string RuleBasedAbs::Name() const {
  return def_.variant == RuleBasedVariant::kBosch ? "rule_based" : "five_phase";
}

void RuleBasedAbs::Enter(int phase) {
  phase_ = phase;
  in_phase_s_ = 0.0;
  seen_plus_a_ = false;
}

void RuleBasedAbs::StepBosch() {
  const double a = a_w_, minus_a = -def_.decel_threshold_mps2;
  const double plus_a = def_.accel_threshold_mps2, plus_big_a = def_.high_accel_threshold_mps2;
  switch (phase_) {
    case kOff:
    case kInitialBuild:
      if (a < minus_a) Enter(kHoldOnset);
      break;
    case kHoldOnset:
      // Past −a but not yet past the slip threshold: the deceleration may be the road's (a μ
      // rise, a bump), so hold rather than dump (Bosch: "the slip switching threshold").
      if (slip_ > def_.slip_threshold) {
        Enter(kDump);
      } else if (a > minus_a) {
        Enter(kPulsedBuild);
      }
      break;
    case kDump:
      if (a > minus_a && in_phase_s_ >= def_.min_dump_s) Enter(kHoldRecover);
      break;
    case kHoldRecover:
      if (a > plus_big_a) {
        Enter(kBuildHighMu);
      } else if (a > plus_a) {
        seen_plus_a_ = true;
      } else if (seen_plus_a_) {
        Enter(kPulsedBuild);
      } else if (in_phase_s_ >= def_.low_mu_hold_s) {
        // The wheel does not re-accelerate to +a within the hold. With its slip still past λ1
        // the pressure is too high for this road (low μ): dump again, in steps. With the slip
        // below λ1 it is rolling stably at less than the road could take: build in pulses.
        Enter(slip_ > def_.slip_threshold ? kDump : kPulsedBuild);
      }
      break;
    case kBuildHighMu:
      if (a < plus_big_a) Enter(kHoldHighMu);
      break;
    case kHoldHighMu:
      if (a < plus_a) Enter(kPulsedBuild);
      break;
    case kPulsedBuild:
      if (a < minus_a) Enter(kDump);  // phase 8: dump at once, no hold this time
      break;
    default:
      break;
  }
  if (slip_ > def_.max_slip && phase_ != kDump) Enter(kDump);
}

void RuleBasedAbs::StepFivePhase() {
  const double x2 = a_w_ - a_v_;
  const double e1 = def_.five_phase_eps1_mps2, e2 = def_.five_phase_eps2_mps2;
  const double e3 = def_.five_phase_eps3_mps2, e4 = def_.five_phase_eps4_mps2;
  switch (phase_) {
    case kOff:
    case kApply:
      if (x2 < -e1) Enter(kRelease);
      break;
    case kRelease:
      // Also out of the release once the wheel has recovered to half the slip threshold: a
      // release the filtered x2 never sees past +ε2 (a quick recovery) must not empty the brake.
      if ((x2 > e2 || slip_ < 0.5 * def_.slip_threshold) && in_phase_s_ >= def_.min_dump_s) {
        Enter(kHold);
      }
      break;
    case kHold:
      if (x2 < e3) Enter(kReapplyFast);
      break;
    case kReapplyFast:
      if (x2 < -e4) Enter(kApplySlow);
      break;
    case kApplySlow:
      if (x2 < -e1) Enter(kRelease);
      break;
    default:
      break;
  }
  if (slip_ > def_.max_slip && phase_ != kRelease) Enter(kRelease);
}

ValveMode RuleBasedAbs::ModeOf(int phase, double period_s) {
  const bool bosch = def_.variant == RuleBasedVariant::kBosch;
  const bool pulsed = bosch ? phase == kPulsedBuild : phase == kApplySlow;
  if (pulsed) {
    // The pulse train starts with a build; in_phase_s_ is the time since the phase began, at
    // this control instant (a whole number of periods).
    const double cycle = def_.pulse_build_s + def_.pulse_hold_s;
    const double t = std::fmod(in_phase_s_ + 1e-9 * period_s, cycle);
    return t < def_.pulse_build_s ? ValveMode::kBuild : ValveMode::kHold;
  }
  if (phase == kOff) return ValveMode::kBuild;
  if (bosch) {
    switch (phase) {
      case kInitialBuild:
      case kBuildHighMu:
        return ValveMode::kBuild;
      case kDump:
        return ValveMode::kDump;
      default:
        return ValveMode::kHold;
    }
  }
  switch (phase) {
    case kApply:
    case kReapplyFast:
      return ValveMode::kBuild;
    case kRelease:
      return ValveMode::kDump;
    default:
      return ValveMode::kHold;
  }
}

double RuleBasedAbs::Compute(const BrakeMeasurement& m, double period_s) {
  // A gap since the last call is an ECU release and its re-apply (control_loop.h): the loop
  // brought the wheel back to its ratio and the brake to its torque before the release, without
  // this controller. A difference of ω across the gap is the wheel's spin-up, not its
  // acceleration now (it read as +A, a high-μ build, and locked the wheel on ice), so the filters
  // start again. The Bosch cycle resumes in its hold after a dump (phase 4), which watches the
  // wheel: a re-acceleration leads to the pulses, a slip still past λ1 after the hold to a dump;
  // the five-phase cycle resumes in its slow apply.
  if (!first_ && m.t_s - t_prev_s_ > kResumeGapPeriods * period_s) {
    first_ = true;
    Enter(def_.variant == RuleBasedVariant::kBosch ? int{kHoldRecover} : int{kApplySlow});
  }
  t_prev_s_ = m.t_s;
  slip_ = BrakingSlip(m.v_mps, m.omega_radps, def_.wheel_radius_m, def_.slip_speed_floor_mps);
  // The wheel's circumferential and the vehicle's acceleration: backward differences of the
  // ECU's ω and v̂ over the period, low-passed (exact discretisation of 1/(τ s + 1)).
  const double raw_w =
      first_ ? 0.0 : def_.wheel_radius_m * (m.omega_radps - omega_prev_) / period_s;
  const double raw_v = first_ ? 0.0 : (m.v_mps - v_prev_) / period_s;
  const double k =
      def_.accel_filter_s > 0.0 ? 1.0 - std::exp(-period_s / def_.accel_filter_s) : 1.0;
  a_w_ = first_ ? 0.0 : a_w_ + k * (raw_w - a_w_);
  a_v_ = first_ ? 0.0 : a_v_ + k * (raw_v - a_v_);
  omega_prev_ = m.omega_radps;
  v_prev_ = m.v_mps;
  first_ = false;
  in_phase_s_ += period_s;

  if (m.v_mps < def_.min_speed_mps) {
    // The ECU stops regulating at walking pace (lock below 15 km/h is allowed, docs/design.md
    // §6): the driver's pressure passes.
    if (phase_ != kOff) Enter(kOff);
  } else if (def_.variant == RuleBasedVariant::kBosch) {
    StepBosch();
  } else {
    StepFivePhase();
  }
  mode_ = ModeOf(phase_, period_s);

  // On a torque brake the modes move the command at fixed rates (the valves' torque rates).
  if (mode_ == ValveMode::kBuild) torque_nm_ += def_.torque_build_rate_nmps * period_s;
  if (mode_ == ValveMode::kDump) torque_nm_ -= def_.torque_dump_rate_nmps * period_s;
  torque_nm_ = std::clamp(torque_nm_, 0.0, def_.max_torque_nm);
  return torque_nm_;
}

std::unique_ptr<BrakeController> MakeRuleBased(const RuleBasedDef& def) {
  return std::make_unique<RuleBasedAbs>(def);
}

}  // namespace brakelab
