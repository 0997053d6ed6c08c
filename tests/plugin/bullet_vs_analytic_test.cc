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
  EXPECT_LT(SlipRmsDifference(QuarterRows(a.result.trace), QuarterRows(b.result.trace)), 1e-3);
}

INSTANTIATE_TEST_SUITE_P(PaperVehicleDryAsphalt, ConstantTorque, ::testing::Values(500.0, 1000.0));

// The quarter car's coarse scheme (plugin/README.md, "Wheel substeps"), the one
// scenes/paper_dry_asphalt_constant.toml runs: Bullet at 5e-4 s with the wheel loop in 5 substeps
// and 10 solver iterations, the analytic plant at 1e-4 s seen every 5e-4 s. Measured: distance
// 8.6e-9 (500 N·m) and 4.4e-8 (1000 N·m) relative, as close as the fine scheme. At 1e-3 s the
// contact does not converge in 4 (or even 20) iterations: Fz scatters by σ = 894 N (407 N) around
// m g, which averages out in the distance (4.5e-5) but not in the trace; hence this scheme.
struct CoarseScheme {
  double step_s = 5e-4;
  int wheel_substeps = 5;
  int solver_iterations = 10;
};

RunResult RunCoarse(bool bullet, double torque_nm) {
  const Road road = PresetRoad();
  const CoarseScheme c;
  ControlLoopDef loop_def;
  loop_def.physics_step_s = c.step_s;
  loop_def.control_period_s = c.step_s;
  std::unique_ptr<Plant> plant;
  if (!bullet) {
    plant = std::make_unique<SubsteppedPlant>(
        std::make_unique<AnalyticPlant>(QuarterCarDef{}, road, c.step_s / c.wheel_substeps),
        c.wheel_substeps);
  } else {
    BulletWorldDef w;
    w.physics_step_s = c.step_s;
    w.wheel_substeps = c.wheel_substeps;
    w.solver_iterations = c.solver_iterations;
    plant = std::make_unique<BulletPlant>(QuarterCarDef{}, road, w);
  }
  ControlLoop loop(MakeConstantBrake({torque_nm}), loop_def);
  return RunBraking(*plant, loop, road, RunDef{});
}

class WheelSubsteps : public ::testing::TestWithParam<double> {};

TEST_P(WheelSubsteps, BulletAtTheCoarseSchemeAgreesWithAnalyticOnDistanceAndTime) {
  const RunSummary analytic = RunCoarse(false, GetParam()).summary;
  const RunSummary bullet = RunCoarse(true, GetParam()).summary;
  ASSERT_TRUE(analytic.stopped);
  ASSERT_TRUE(bullet.stopped);
  EXPECT_LT(RelErr(bullet.stopping_distance_m, analytic.stopping_distance_m), 1e-6);
  EXPECT_LT(RelErr(bullet.stopping_time_s, analytic.stopping_time_s), 1e-6);
}

TEST_P(WheelSubsteps, BulletAtTheCoarseSchemeHoldsTheNormalLoadSteady) {
  // Measured: Fz in [3351.559, 3351.608] N after the first 20 ms (σ = 0.0009 N), m g = 3351.6 N.
  const QuarterCarDef car;
  const double weight_n = car.mass_kg * 9.8;
  for (const TraceRow& r : QuarterRows(RunCoarse(true, GetParam()).trace)) {
    if (r.t_s < 0.02) continue;
    ASSERT_NEAR(r.fz_n, weight_n, 1.0) << "at t = " << r.t_s << " s";
  }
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
