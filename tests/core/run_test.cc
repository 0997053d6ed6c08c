#include "plugin/core/run.h"

#include <gtest/gtest.h>

#include "tests/support/braking_fixture.h"

namespace brakelab {
namespace {

using testing::Brake;
using testing::Which;

TEST(RunBraking, InterpolatesTheStopSpeedCrossingExactly) {
  const auto o = Brake(Which::kAnalytic, MakeConstantBrake({1000.0}));
  ASSERT_TRUE(o.result.summary.stopped);
  EXPECT_NEAR(o.result.trace.back().v_mps, 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(o.result.trace.back().t_s, o.result.summary.stopping_time_s);
}

TEST(RunBraking, SamplesTheTraceAtTheOutputPeriod) {
  const auto o = Brake(Which::kAnalytic, MakeConstantBrake({1000.0}));
  const auto& tr = o.result.trace;
  ASSERT_GT(tr.size(), 3u);
  EXPECT_NEAR(tr[2].t_s - tr[1].t_s, 1e-3, 1e-12);
}

TEST(RunBraking, StopsAtMaxTimeWhenTheVehicleDoesNotStop) {
  RunDef run;
  run.max_time_s = 0.5;
  const auto o =
      Brake(Which::kAnalytic, MakeConstantBrake({0.0}), {}, testing::PresetRoad(), 1e-4, run);
  EXPECT_FALSE(o.result.summary.stopped);
  EXPECT_NEAR(o.result.summary.stopping_time_s, 0.5, 1e-9);
}

TEST(RunBraking, ReportsDistanceRatioAgainstTheIdealStop) {
  const auto o = Brake(Which::kAnalytic, MakeConstantBrake({1000.0}));
  const auto& s = o.result.summary;
  EXPECT_DOUBLE_EQ(s.distance_ratio, s.stopping_distance_m / s.ideal_distance_m);
  EXPECT_GT(s.distance_ratio, 1.0);  // nothing beats the physical limit
}

TEST(RunBraking, HashesIdenticalTracesEquallyAndDifferentTracesDifferently) {
  const auto a = Brake(Which::kAnalytic, MakeConstantBrake({1000.0}));
  const auto b = Brake(Which::kAnalytic, MakeConstantBrake({1000.0}));
  const auto c = Brake(Which::kAnalytic, MakeConstantBrake({1000.000001}));
  EXPECT_EQ(HashTrace(a.result.trace), HashTrace(b.result.trace));
  EXPECT_NE(HashTrace(a.result.trace), HashTrace(c.result.trace));
}

}  // namespace
}  // namespace brakelab
