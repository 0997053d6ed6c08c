#include "brakelab/controller/rule_based.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "brakelab/common/config_error.h"

namespace brakelab {
namespace {

constexpr double kTs = 1e-3;
constexpr double kR = 0.33;

// Drives the controller with a wheel whose circumferential acceleration is set period by period
// (no filter, so a_w is exactly the backward difference) at a given slip.
class Wheel {
 public:
  explicit Wheel(RuleBasedDef def)
      : abs_((def.accel_filter_s = 0.0, def.wheel_radius_m = kR, def)) {
    abs_.Reset();
  }
  // One control period with the wheel's a_w [m/s²]; the vehicle at v, slip from ω.
  ValveMode Step(double a_w_mps2, double v_mps = 20.0) {
    omega_ += a_w_mps2 / kR * kTs;
    BrakeMeasurement m;
    m.t_s = t_;
    m.v_mps = v_mps;
    m.omega_radps = omega_;
    t_ += kTs;
    abs_.Compute(m, kTs);
    return *abs_.Valves();
  }
  void SetSlip(double slip, double v_mps = 20.0) { omega_ = (1.0 - slip) * v_mps / kR; }
  // The ECU holds the brake for `gap_s` (a speed-estimator release and its re-apply): the loop
  // does not call the controller, and the wheel spins up to `slip`.
  void Release(double gap_s, double slip) {
    t_ += gap_s;
    SetSlip(slip);
  }
  const RuleBasedAbs& abs() const { return abs_; }

 private:
  RuleBasedAbs abs_;
  double omega_ = 20.0 / kR, t_ = 0.0;
};

RuleBasedDef FivePhase() {
  RuleBasedDef d;
  d.variant = RuleBasedVariant::kFivePhase;
  return d;
}

// Phase 1 → 2 (−a) → 3 (λ1) → 4 (above −a after the shortest dump).
void ReachTheHoldAfterADump(Wheel& w) {
  w.Step(0.0);
  w.Step(-40.0);
  w.SetSlip(0.2);
  w.Step(-40.0);
  w.Step(-40.0);
  w.Step(-1.0);
  ASSERT_EQ(w.abs().phase(), 4);
}

TEST(RuleBasedAbs, BuildsUntilMinusAThenHoldsUntilTheSlipThresholdThenDumps) {
  Wheel w({});
  w.Step(0.0);
  EXPECT_EQ(w.Step(-10.0), ValveMode::kBuild);  // a vehicle's deceleration: no reaction
  EXPECT_EQ(w.abs().phase(), 1);
  EXPECT_EQ(w.Step(-40.0), ValveMode::kHold);  // past −a = −30 m/s², slip still below λ1
  EXPECT_EQ(w.abs().phase(), 2);
  w.SetSlip(0.13);  // past λ1 = 0.12
  EXPECT_EQ(w.Step(-40.0), ValveMode::kDump);
  EXPECT_EQ(w.abs().phase(), 3);
}

TEST(RuleBasedAbs, HoldsAfterTheDumpAndBuildsInPulsesOnceTheWheelHasPassedPlusA) {
  Wheel w({});
  w.Step(0.0);
  w.Step(-40.0);
  w.SetSlip(0.2);
  w.Step(-40.0);
  ASSERT_EQ(w.abs().phase(), 3);
  EXPECT_EQ(w.Step(-40.0), ValveMode::kDump);  // still past −a
  EXPECT_EQ(w.Step(-5.0), ValveMode::kHold);   // above −a: hold (phase 4)
  EXPECT_EQ(w.abs().phase(), 4);
  EXPECT_EQ(w.Step(10.0), ValveMode::kHold);  // re-accelerating past +a = 4, below +A = 30
  EXPECT_EQ(w.Step(10.0), ValveMode::kHold);
  // Below +a again: phase 7, pulses of 2 ms build and 6 ms hold at 1 ms periods.
  std::string pattern;
  for (int i = 0; i < 20; ++i) pattern += w.Step(0.0) == ValveMode::kBuild ? 'B' : 'h';
  EXPECT_EQ(w.abs().phase(), 7);
  EXPECT_EQ(pattern, "BBhhhhhhBBhhhhhhBBhh");
}

TEST(RuleBasedAbs, BuildsWhileTheWheelReacceleratesPastPlusAThenHolds) {
  Wheel w({});
  ReachTheHoldAfterADump(w);
  EXPECT_EQ(w.Step(40.0), ValveMode::kBuild);  // past +A: high μ, build (phase 5)
  EXPECT_EQ(w.abs().phase(), 5);
  EXPECT_EQ(w.Step(20.0), ValveMode::kHold);  // below +A: hold (phase 6)
  EXPECT_EQ(w.abs().phase(), 6);
  EXPECT_EQ(w.Step(2.0), ValveMode::kBuild);  // below +a: the pulses begin with a build
  EXPECT_EQ(w.abs().phase(), 7);
}

TEST(RuleBasedAbs, DumpsAtOnceWhenThePulsesDriveTheWheelPastMinusA) {
  Wheel w({});
  w.Step(0.0);
  w.Step(-40.0);
  w.Step(0.0);  // recovered above −a with the slip below λ1: phase 7 without a dump
  ASSERT_EQ(w.abs().phase(), 7);
  EXPECT_EQ(w.Step(-40.0), ValveMode::kDump);  // phase 8: no hold this time, whatever the slip
  EXPECT_EQ(w.abs().phase(), 3);
}

TEST(RuleBasedAbs, DumpsAgainOnLowFrictionWhenTheWheelDoesNotRecover) {
  Wheel w({});
  ReachTheHoldAfterADump(w);
  // The slip stays past λ1 and a_w below +a: after low_mu_hold_s = 20 ms of hold, dump again.
  int holds = 0;
  while (w.Step(1.0) == ValveMode::kHold) ++holds;
  EXPECT_EQ(w.abs().phase(), 3);
  EXPECT_EQ(holds, 19);  // the 20th period in phase 4 (after the one that entered it) dumps
}

TEST(RuleBasedAbs, DumpsPastTheSlipLimitInAnyPhase) {
  Wheel w({});
  w.Step(0.0);
  w.SetSlip(0.5);  // past max_slip = 0.25 in phase 1
  EXPECT_EQ(w.Step(0.0), ValveMode::kDump);
}

TEST(RuleBasedAbs, StopsRegulatingBelowItsMinimumSpeed) {
  Wheel w({});
  w.Step(0.0);
  w.SetSlip(0.9, 2.0);
  EXPECT_EQ(w.Step(-50.0, 2.0), ValveMode::kBuild);
  EXPECT_EQ(w.abs().phase(), 0);
}

TEST(RuleBasedAbs, ReadsNoAccelerationAcrossAnEcuReleaseAndHoldsWhenItResumes) {
  Wheel w({});
  ReachTheHoldAfterADump(w);  // phase 4, where a_w past +A means a high-μ build (phase 5)
  // 100 ms released: from slip 0.2 to 0.02 is 3.6 m/s, which over one period would read as
  // a_w = 3600 m/s², far past +A.
  w.Release(0.1, 0.02);
  EXPECT_EQ(w.Step(0.0), ValveMode::kHold);
  EXPECT_EQ(w.abs().phase(), 4);
  EXPECT_EQ(w.abs().wheel_accel_mps2(), 0.0);
}

TEST(RuleBasedAbs, FivePhaseResumesFromAnEcuReleaseWithTheSlowApply) {
  Wheel w(FivePhase());
  w.Step(0.0);
  w.Step(-8.0);
  ASSERT_EQ(w.abs().phase(), 2);
  w.Release(0.1, 0.02);
  EXPECT_EQ(w.Step(0.0), ValveMode::kBuild);  // the first pulse of the slow apply
  EXPECT_EQ(w.abs().phase(), 5);
  EXPECT_EQ(w.abs().wheel_accel_mps2(), 0.0);
}

TEST(RuleBasedAbs, FivePhaseCyclesApplyReleaseHoldFastThenSlowApply) {
  Wheel w(FivePhase());
  w.Step(0.0);
  EXPECT_EQ(w.Step(-3.0), ValveMode::kBuild);  // x2 = −3 > −ε1 = −6
  EXPECT_EQ(w.Step(-8.0), ValveMode::kDump);   // past −ε1: release (phase 2)
  EXPECT_EQ(w.Step(2.0), ValveMode::kDump);
  EXPECT_EQ(w.Step(8.0), ValveMode::kHold);  // past +ε2: hold (phase 3)
  EXPECT_EQ(w.Step(4.0), ValveMode::kHold);
  EXPECT_EQ(w.Step(2.0), ValveMode::kBuild);  // below +ε3: fast re-apply (phase 4)
  EXPECT_EQ(w.abs().phase(), 4);
  EXPECT_EQ(w.Step(-2.0), ValveMode::kBuild);  // below −ε4: slow apply, pulses (phase 5)
  EXPECT_EQ(w.abs().phase(), 5);
  EXPECT_EQ(w.Step(-2.0), ValveMode::kBuild);
  EXPECT_EQ(w.Step(-2.0), ValveMode::kHold);
  EXPECT_EQ(w.Step(-8.0), ValveMode::kDump);  // past −ε1 again: release
  EXPECT_EQ(w.abs().phase(), 2);
}

TEST(RuleBasedAbs, OnATorqueBrakeMovesItsCommandAtTheModeRates) {
  RuleBasedDef d;
  d.accel_filter_s = 0.0;
  d.wheel_radius_m = kR;
  RuleBasedAbs abs(d);
  abs.Reset();
  BrakeMeasurement m;
  m.v_mps = 20.0;
  m.omega_radps = 20.0 / kR;
  double t = 0.0;
  for (int i = 0; i < 10; ++i) t = abs.Compute(m, kTs);  // phase 1: build
  EXPECT_NEAR(t, 10 * d.torque_build_rate_nmps * kTs, 1e-9);
}

TEST(RuleBasedAbs, RefusesThresholdsOutOfOrderNamingTheKey) {
  RuleBasedDef d;
  d.high_accel_threshold_mps2 = 3.0;  // +A below +a
  try {
    ValidateRuleBasedDef(d);
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "controller.rule_based.high_accel_threshold_mps2");
  }
}

}  // namespace
}  // namespace brakelab
