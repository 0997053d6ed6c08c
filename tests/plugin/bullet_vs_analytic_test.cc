// The Bullet plant against the analytic reference plant on the same inputs (docs/design.md §2, §4).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "brakelab/tests/support/braking_fixture.h"

namespace brakelab {
namespace {

using testing::Brake;
using testing::PresetRoad;
using testing::RelErr;
using testing::Which;

// RMS of the slip difference over the rows both traces share (same output times), excluding the
// interpolated stop row.
double SlipRmsDifference(const std::vector<TraceRow>& a, const std::vector<TraceRow>& b) {
  const size_t n = std::min(a.size(), b.size()) - 1;
  double sum = 0.0;
  for (size_t i = 0; i < n; ++i) {
    EXPECT_NEAR(a[i].t_s, b[i].t_s, 1e-9);
    sum += (a[i].slip - b[i].slip) * (a[i].slip - b[i].slip);
  }
  return std::sqrt(sum / static_cast<double>(n));
}

class ConstantTorque : public ::testing::TestWithParam<double> {};

TEST_P(ConstantTorque, BulletAgreesWithAnalyticOnDistanceTimeAndSlip) {
  const double torque = GetParam();
  const auto a = Brake(Which::kAnalytic, MakeConstantBrake({torque}));
  const auto b = Brake(Which::kBullet, MakeConstantBrake({torque}));
  ASSERT_TRUE(a.result.summary.stopped);
  ASSERT_TRUE(b.result.summary.stopped);
  // Measured 4.5e-9 (500 N·m) and 3.6e-8 (1000 N·m) in distance (docs/design.md §4).
  EXPECT_LT(RelErr(b.result.summary.stopping_distance_m, a.result.summary.stopping_distance_m),
            1e-6);
  EXPECT_LT(RelErr(b.result.summary.stopping_time_s, a.result.summary.stopping_time_s), 1e-6);
  EXPECT_LT(SlipRmsDifference(a.result.trace, b.result.trace), 1e-3);
}

INSTANTIATE_TEST_SUITE_P(PaperVehicleDryAsphalt, ConstantTorque, ::testing::Values(500.0, 1000.0));

// The quarter car's coarse scheme (plugin/README.md, "Wheel substeps"): Bullet at 1e-3 s with the
// wheel loop in 10 substeps, the analytic plant at 1e-4 s seen every 1e-3 s. Measured: distance
// 1.5e-5 (500 N·m) and 4.5e-5 (1000 N·m) relative, time 1e-12. The distance gap is the contact's
// Fz, which 4 solver iterations leave scattered at 1e-3 s (plugin/README.md); hence 1e-4, not the
// fine scheme's 1e-6.
class WheelSubsteps : public ::testing::TestWithParam<double> {};

TEST_P(WheelSubsteps, BulletAtAMillisecondAgreesWithAnalyticOnDistanceAndTime) {
  const Road road = PresetRoad();
  ControlLoopDef loop_def;
  loop_def.physics_step_s = 1e-3;
  loop_def.control_period_s = 1e-3;
  RunSummary sum[2];
  for (int i = 0; i < 2; ++i) {
    std::unique_ptr<Plant> plant;
    if (i == 0) {
      plant = std::make_unique<SubsteppedPlant>(
          std::make_unique<AnalyticPlant>(QuarterCarDef{}, road, 1e-4), 10);
    } else {
      BulletWorldDef w;
      w.physics_step_s = 1e-3;
      w.wheel_substeps = 10;
      plant = std::make_unique<BulletPlant>(QuarterCarDef{}, road, w);
    }
    ControlLoop loop(MakeConstantBrake({GetParam()}), loop_def);
    sum[i] = RunBraking(*plant, loop, road, RunDef{}).summary;
    ASSERT_TRUE(sum[i].stopped);
  }
  EXPECT_LT(RelErr(sum[1].stopping_distance_m, sum[0].stopping_distance_m), 1e-4);
  EXPECT_LT(RelErr(sum[1].stopping_time_s, sum[0].stopping_time_s), 1e-6);
}

INSTANTIATE_TEST_SUITE_P(PaperVehicleDryAsphalt, WheelSubsteps, ::testing::Values(500.0, 1000.0));

TEST(LockedWheel, BothPlantsStopWithinOnePercentOfTheSlidingClosedForm) {
  const double mu1 = PresetRoad().TireAt(0).Mu(1.0);
  const double closed = (20.0 * 20.0 - 0.5 * 0.5) / (2 * 9.8 * mu1);
  const auto a = Brake(Which::kAnalytic, MakeLockBrake({3000.0}));
  const auto b = Brake(Which::kBullet, MakeLockBrake({3000.0}));
  EXPECT_TRUE(b.result.summary.wheel_locked);
  EXPECT_LT(RelErr(a.result.summary.stopping_distance_m, closed), 0.01);
  EXPECT_LT(RelErr(b.result.summary.stopping_distance_m, closed), 0.01);
  EXPECT_LT(RelErr(b.result.summary.stopping_distance_m, a.result.summary.stopping_distance_m),
            1e-3);
}

TEST(LockedWheel, BulletAgreesWithAnalyticOnIceAtReducedTheta) {
  const Road road = PresetRoad("ice", 0.8);
  const auto a = Brake(Which::kAnalytic, MakeLockBrake({3000.0}), {}, road);
  const auto b = Brake(Which::kBullet, MakeLockBrake({3000.0}), {}, road);
  EXPECT_LT(RelErr(b.result.summary.stopping_distance_m, a.result.summary.stopping_distance_m),
            1e-3);
}

}  // namespace
}  // namespace brakelab
