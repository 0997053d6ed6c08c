#include "brakelab/app/parallel_runs.h"

#include <gtest/gtest.h>

#include <cstring>

#include "brakelab/config/scene_loader.h"
#include "brakelab/sim/metrics.h"

namespace brakelab {
namespace {

std::vector<Scene> ThreeControllers(const std::string& plant) {
  std::vector<Scene> scenes;
  for (const char* type : {"absmc", "pid", "lock"}) {
    scenes.push_back(LoadScene(BRAKELAB_SOURCE_DIR "/scenes/ecu_1khz.toml",
                               {"sim.plant=\"" + plant + "\"", "sim.max_time_s=1.0",
                                std::string("controller.type=\"") + type + "\""}));
  }
  return scenes;
}

void ExpectSameRuns(const std::vector<RunResult>& a, const std::vector<RunResult>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(HashTrace(a[i].trace), HashTrace(b[i].trace)) << i;
    // Every metric of the table (sim/metrics.h) except the wall-clock time.
    std::string differs;
    EXPECT_TRUE(SameMetrics(a[i].summary, b[i].summary, &differs)) << i << ": " << differs;
    EXPECT_EQ(0, std::memcmp(&a[i].ledger, &b[i].ledger, sizeof(PlantLedger))) << i;
  }
}

TEST(RunScenes, GivesBitIdenticalResultsInWorkerProcessesOnBothPlants) {
  for (const char* plant : {"analytic", "bullet"}) {
    const auto scenes = ThreeControllers(plant);
    ExpectSameRuns(RunScenes(scenes, 1), RunScenes(scenes, 2));
  }
}

TEST(RunScenes, KeepsTheScenesOrderWhateverFinishesFirst) {
  const auto scenes = ThreeControllers("analytic");
  const auto results = RunScenes(scenes, 3);
  EXPECT_EQ(results[0].summary.controller, "absmc_ndo");
  EXPECT_EQ(results[1].summary.controller, "pid");
  EXPECT_EQ(results[2].summary.controller, "lock");
  EXPECT_TRUE(results[2].summary.wheel_locked);
}

}  // namespace
}  // namespace brakelab
