// The paper scene and the baselines, end to end from the scene files, on both plants.
#include <gtest/gtest.h>

#include <cmath>

#include "brakelab/config/scene_loader.h"
#include "brakelab/sim/run.h"
#include "brakelab/tests/support/scene_run.h"

namespace brakelab {
namespace {

Scene Paper(const std::string& plant, const std::string& file = "paper_dry_asphalt.toml") {
  return LoadScene(std::string(BRAKELAB_SOURCE_DIR) + "/scenes/" + file,
                   {"sim.plant=\"" + plant + "\""});
}

// Slip stays within ±5 % of λd from the settling time to the end of the metric window.
void ExpectHoldsSlip(const RunResult& r) {
  const RunSummary& s = r.summary;
  EXPECT_TRUE(s.stopped);
  EXPECT_FALSE(s.wheel_locked);
  ASSERT_TRUE(std::isfinite(s.settling_time_s)) << "slip never settled into ±5 %";
  for (const TraceRow& row : QuarterRows(r.trace)) {
    if (row.t_s > s.settling_time_s && row.v_mps > 2.0) {
      EXPECT_NEAR(row.slip, 0.1, 0.005) << "t = " << row.t_s;
    }
  }
  EXPECT_LT(s.distance_ratio, 1.10);
  // The wheel never locks above the stop speed.
  for (const TraceRow& row : QuarterRows(r.trace)) {
    if (row.v_mps > 0.5) {
      EXPECT_GT(row.omega_radps * 0.33, 0.05 * row.v_mps) << row.t_s;
    }
  }
}

class PaperScene : public ::testing::TestWithParam<const char*> {};

TEST_P(PaperScene, NdoHoldsSlipAtTheReferenceWithoutLocking) {
  const RunResult r = testing::RunQuarterCarScene(Paper(GetParam()));
  ExpectHoldsSlip(r);
  RecordProperty("settling_time_s", std::to_string(r.summary.settling_time_s));
  EXPECT_LT(r.summary.settling_time_s, 0.15);  // measured 0.083 s on both plants
}

TEST_P(PaperScene, RbfHoldsSlipAtTheReferenceWithoutLocking) {
  ExpectHoldsSlip(testing::RunQuarterCarScene(Paper(GetParam(), "paper_dry_asphalt_rbf.toml")));
}

TEST_P(PaperScene, EcuTuningHoldsSlipAtOneKilohertz) {
  const Scene s = Paper(GetParam(), "ecu_1khz.toml");
  EXPECT_DOUBLE_EQ(s.control_period_s, 1e-3);
  EXPECT_DOUBLE_EQ(s.physics_step_s, 1e-4);
  ExpectHoldsSlip(testing::RunQuarterCarScene(s));
}

INSTANTIATE_TEST_SUITE_P(BothPlants, PaperScene, ::testing::Values("analytic", "bullet"));

TEST(PaperScene, PaperGainsLockTheWheelWhenSampledAtTheEcuRate) {
  // docs/design.md §3: the paper's gains need a fast controller; at 1 ms they cannot hold slip.
  const Scene s = LoadScene(BRAKELAB_SOURCE_DIR "/scenes/paper_dry_asphalt.toml",
                            {"sim.plant=\"analytic\"", "sim.control_period_s=1e-3"});
  const RunResult r = testing::RunQuarterCarScene(s);
  EXPECT_TRUE(r.summary.wheel_locked);
}

TEST(Baselines, LockLocksTheWheel) {
  const RunResult r = testing::RunQuarterCarScene(WithController(Paper("analytic"), "lock"));
  EXPECT_TRUE(r.summary.wheel_locked);
  EXPECT_GT(r.summary.distance_ratio, 1.3);
}

TEST(Baselines, BangBangOscillatesAroundItsThreshold) {
  const RunResult r = testing::RunQuarterCarScene(WithController(Paper("analytic"), "bang_bang"));
  int crossings = 0;
  double sum = 0.0;
  int n = 0;
  const std::vector<TraceRow> rows = QuarterRows(r.trace);
  for (size_t i = 1; i < rows.size(); ++i) {
    if (rows[i].v_mps < 2.0 || rows[i].t_s < 0.2) continue;
    if ((rows[i].slip - 0.1) * (rows[i - 1].slip - 0.1) < 0) ++crossings;
    sum += rows[i].slip;
    ++n;
  }
  EXPECT_GT(crossings, 20);  // a limit cycle, not convergence
  EXPECT_NEAR(sum / n, 0.1, 0.03);
  EXPECT_FALSE(r.summary.wheel_locked);
}

TEST(Baselines, PidTracksTheReference) {
  const RunResult r = testing::RunQuarterCarScene(WithController(Paper("analytic"), "pid"));
  EXPECT_FALSE(r.summary.wheel_locked);
  for (const TraceRow& row : QuarterRows(r.trace)) {
    if (row.t_s > 0.5 && row.v_mps > 2.0) {
      EXPECT_NEAR(row.slip, 0.1, 0.01) << row.t_s;
    }
  }
}

}  // namespace
}  // namespace brakelab
