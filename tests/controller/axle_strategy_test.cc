#include "brakelab/controller/axle_strategy.h"

#include <gtest/gtest.h>

#include <cmath>

#include "brakelab/common/config_error.h"

namespace brakelab {
namespace {

constexpr std::array<double, 4> kSplitMu = {1800.0, 120.0, 900.0, 60.0};  // fl fr rl rr

TEST(AxleStrategy, PassesEveryTorqueThroughUnderIndividualControl) {
  EXPECT_EQ(ApplyAxleStrategy({}, kSplitMu, 0.3), kSplitMu);
}

TEST(AxleStrategy, GivesBothRearWheelsTheLowerRearTorqueUnderSelectLow) {
  AxleStrategyDef d;
  d.type = AxleStrategyType::kSelectLowRear;
  const auto out = ApplyAxleStrategy(d, kSplitMu, 0.3);
  EXPECT_EQ(out[2], 60.0);
  EXPECT_EQ(out[3], 60.0);
  EXPECT_EQ(out[0], 1800.0);  // the front axle is untouched
  EXPECT_EQ(out[1], 120.0);
}

TEST(AxleStrategy, LimitsTheFrontDifferenceToARampUnderModifiedIndividualControl) {
  AxleStrategyDef d;
  d.type = AxleStrategyType::kModifiedIndividual;
  d.yaw_limit_initial_nm = 200.0;
  d.yaw_limit_rate_nmps = 1500.0;
  d.yaw_limit_max_nm = 1e9;  // no cap: the ramp alone
  for (double t : {0.0, 0.2, 0.5, 1.0, 2.0}) {
    const auto out = ApplyAxleStrategy(d, kSplitMu, t);
    EXPECT_LE(out[0] - out[1], 200.0 + 1500.0 * t + 1e-9) << t;
    EXPECT_EQ(out[1], 120.0);   // the low side keeps its own torque
    EXPECT_EQ(out[2], out[3]);  // and the rear is select-low
  }
  // After (1800 − 120 − 200)/1500 = 0.99 s the front axle is individual again.
  EXPECT_EQ(ApplyAxleStrategy(d, kSplitMu, 1.0)[0], 1800.0);
}

// The defaults: ΔT(t) = min(200 + 1500 t, 300) N·m, so the cap holds from t = 1/15 s on, for as
// long as the stop lasts.
TEST(AxleStrategy, CapsTheFrontDifferenceAtYawLimitMaxForever) {
  AxleStrategyDef d;
  d.type = AxleStrategyType::kModifiedIndividual;
  EXPECT_EQ(d.yaw_limit_max_nm, 300.0);
  EXPECT_DOUBLE_EQ(FrontDifferenceLimitNm(d, 0.0), 200.0);
  EXPECT_DOUBLE_EQ(FrontDifferenceLimitNm(d, 0.05), 275.0);
  for (double t : {0.1, 1.0, 10.0, 1e6}) {
    EXPECT_EQ(FrontDifferenceLimitNm(d, t), 300.0) << t;
    EXPECT_EQ(ApplyAxleStrategy(d, kSplitMu, t)[0], 120.0 + 300.0) << t;
  }
}

// The invariant at every t, on either side: |T_fl − T_fr| ≤ ΔT(t), the low side untouched.
TEST(AxleStrategy, NeverLetsTheFrontDifferenceExceedTheLimitAtAnyTime) {
  AxleStrategyDef d;
  d.type = AxleStrategyType::kModifiedIndividual;
  const std::array<double, 4> mirrored = {kSplitMu[1], kSplitMu[0], kSplitMu[3], kSplitMu[2]};
  for (const auto& in : {kSplitMu, mirrored}) {
    for (int k = 0; k <= 3000; ++k) {
      const double t = -0.1 + 1e-3 * k;
      const auto out = ApplyAxleStrategy(d, in, t);
      EXPECT_LE(std::abs(out[0] - out[1]), FrontDifferenceLimitNm(d, t) + 1e-9) << t;
      EXPECT_LE(FrontDifferenceLimitNm(d, t), d.yaw_limit_max_nm);
      EXPECT_EQ(std::min(out[0], out[1]), 120.0) << t;
    }
  }
}

TEST(AxleStrategy, RejectsACapBelowTheInitialLimit) {
  AxleStrategyDef d;
  d.yaw_limit_initial_nm = 500.0;
  d.yaw_limit_max_nm = 400.0;
  try {
    ValidateAxleStrategyDef(d);
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "abs.yaw_limit_max_nm: expected a number >= abs.yaw_limit_initial_nm");
  }
}

TEST(AxleStrategy, NeverRaisesATorque) {
  for (AxleStrategyType type : {AxleStrategyType::kIndividual, AxleStrategyType::kSelectLowRear,
                                AxleStrategyType::kModifiedIndividual}) {
    AxleStrategyDef d;
    d.type = type;
    const auto out = ApplyAxleStrategy(d, kSplitMu, 0.1);
    for (int i = 0; i < 4; ++i) EXPECT_LE(out[i], kSplitMu[i]);
  }
}

}  // namespace
}  // namespace brakelab

namespace brakelab {
namespace {

AxleStrategyDef Yielding() {
  AxleStrategyDef d;
  d.type = AxleStrategyType::kModifiedIndividual;
  return d;
}

constexpr double kDeg = 3.14159265358979323846 / 180.0;

TEST(AxleStrategyYield, KeepsTheFixedCapBitForBitWhileTheSteeringIsHeldStraight) {
  AxleStrategy s(Yielding());
  for (int k = 0; k < 2000; ++k) {
    const double t = k * 1e-3;
    EXPECT_EQ(s.Apply(kSplitMu, t, 2.0 * kDeg, 0.0, 1e-3),
              ApplyAxleStrategy(Yielding(), kSplitMu, t));
  }
  EXPECT_EQ(s.yield_nm(), 0.0);
  // A counter-steer below yaw_yield_steer_deg is none either.
  for (int k = 0; k < 500; ++k) {
    const double t = 2.0 + k * 1e-3;
    EXPECT_EQ(s.Apply(kSplitMu, t, 0.0, -0.5 * Yielding().yaw_yield_steer_deg * kDeg, 1e-3),
              ApplyAxleStrategy(Yielding(), kSplitMu, t));
  }
}

TEST(AxleStrategyYield, NeverOpensBeyondTheLargestDifferenceTheAbsAskedFor) {
  AxleStrategy s(Yielding());
  double t = 0.1;
  for (int k = 0; k < 3000; ++k, t += 1e-3) s.Apply(kSplitMu, t, 0.0, -1.0 * kDeg, 1e-3);
  // 1800 − 120 = 1680 N·m asked, 300 of it the cap: the yield stops at 1380.
  EXPECT_DOUBLE_EQ(s.yield_nm(), 1680.0 - 300.0);
}

TEST(AxleStrategyYield, OpensTheFrontLimitWhileTheDriverCounterSteersWithTheYawInHand) {
  AxleStrategy s(Yielding());
  const AxleStrategyDef d = Yielding();
  // Past the build-up (0.07 s to the 300 N·m cap), 0.1 s of counter-steer: the left (dry) side
  // brakes harder, the driver steers right, the yaw rate 2°/s.
  double t = 0.1;
  for (int k = 0; k < 100; ++k, t += 1e-3) s.Apply(kSplitMu, t, 2.0 * kDeg, -1.0 * kDeg, 1e-3);
  EXPECT_NEAR(s.yield_nm(), 0.1 * d.yaw_yield_rate_nmps, 1e-6);
  const auto out = s.Apply(kSplitMu, t, 2.0 * kDeg, -1.0 * kDeg, 1e-3);
  EXPECT_NEAR(out[0], 120.0 + 300.0 + 1000.0, 1e-6);  // the low side + cap + yield
  EXPECT_EQ(out[2], 60.0);                            // the rear stays select-low
  EXPECT_EQ(out[3], 60.0);
  // Steering the same way as the moment is no counter-steer: the limit closes again.
  for (int k = 0; k < 200; ++k, t += 1e-3) s.Apply(kSplitMu, t, 2.0 * kDeg, 1.0 * kDeg, 1e-3);
  EXPECT_EQ(s.yield_nm(), 0.0);
}

TEST(AxleStrategyYield, HoldsUpToTwiceTheThresholdAndClosesBeyond) {
  AxleStrategy s(Yielding());
  const AxleStrategyDef d = Yielding();
  double t = 0.1;
  for (int k = 0; k < 50; ++k, t += 1e-3) s.Apply(kSplitMu, t, 0.0, -1.0 * kDeg, 1e-3);
  const double opened = s.yield_nm();
  const double th = d.yaw_yield_threshold_degps * kDeg;
  s.Apply(kSplitMu, t, 1.5 * th, -1.0 * kDeg, 1e-3);
  EXPECT_EQ(s.yield_nm(), opened);
  s.Apply(kSplitMu, t, 2.5 * th, -1.0 * kDeg, 1e-3);
  EXPECT_NEAR(s.yield_nm(), opened - d.yaw_yield_rate_nmps * 1e-3, 1e-9);
}

}  // namespace
}  // namespace brakelab
