#include "brakelab/controller/axle_strategy.h"

#include <gtest/gtest.h>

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
  for (double t : {0.0, 0.2, 0.5, 1.0, 2.0}) {
    const auto out = ApplyAxleStrategy(d, kSplitMu, t);
    EXPECT_LE(out[0] - out[1], 200.0 + 1500.0 * t + 1e-9) << t;
    EXPECT_EQ(out[1], 120.0);   // the low side keeps its own torque
    EXPECT_EQ(out[2], out[3]);  // and the rear is select-low
  }
  // After (1800 − 120 − 200)/1500 = 0.99 s the front axle is individual again.
  EXPECT_EQ(ApplyAxleStrategy(d, kSplitMu, 1.0)[0], 1800.0);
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
