#include "brakelab/config/sweep.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "brakelab/tests/support/refusal.h"

namespace brakelab {
namespace {

const std::string kDir = BRAKELAB_SOURCE_DIR "/scenes";

Sweep Load(const std::string& text) { return LoadSweepFromString(text, "s.toml", kDir); }

// Loads `text` (with `sets` as --set) and returns the error; fails the test if it loads.
SceneError Refused(const std::string& text, const std::vector<std::string>& sets = {}) {
  return testing::RefusalOf([&] { LoadSweepFromString(text, "s.toml", kDir, sets); }, text);
}

TEST(Sweep, ExpandsAGridAsACartesianProductWithTheLastAxisFastest) {
  const Sweep s = Load(
      "base = \"ecu_1khz.toml\"\n[axes]\n\"vehicle.initial_speed_mps\" = [10.0, 20.0]\n"
      "\"road.surface\" = [\"dry_asphalt\", \"ice\", \"snow\"]\n");
  ASSERT_EQ(s.runs.size(), 6u);
  ASSERT_EQ(s.columns.size(), 2u);
  EXPECT_EQ(s.columns[0], "vehicle.initial_speed_mps");  // the file's order, not the key order
  EXPECT_EQ(s.runs[0].Overrides()[0], "vehicle.initial_speed_mps=10");
  EXPECT_EQ(s.runs[0].Overrides()[1], "road.surface=\"dry_asphalt\"");
  EXPECT_EQ(s.runs[1].Overrides()[1], "road.surface=\"ice\"");
  EXPECT_EQ(s.runs[3].Overrides()[0], "vehicle.initial_speed_mps=20");
  EXPECT_EQ(s.runs[5].id, 5);
}

TEST(Sweep, ResolvesTheBaseSceneRelativeToTheSweepFile) {
  const Sweep s = Load("base = \"ecu_1khz.toml\"\n[axes]\n\"tire.theta\" = [0.5]\n");
  EXPECT_EQ(s.base_path, kDir + "/ecu_1khz.toml");
}

TEST(Sweep, ExpandsARangeInclusively) {
  const Sweep s = Load(
      "base = \"ecu_1khz.toml\"\n[axes]\n\"tire.theta\" = {from = 0.5, to = 1.0, steps = 6}\n");
  ASSERT_EQ(s.runs.size(), 6u);
  EXPECT_EQ(s.runs.front().values[0].second, "0.5");
  EXPECT_EQ(s.runs.back().values[0].second, "1");
}

TEST(Sweep, DrawsReproducibleSamplesInsideTheirDistributions) {
  const std::string text =
      "base = \"ecu_1khz.toml\"\nsamples = 200\nseed = 7\n[distributions]\n"
      "\"tire.theta\" = {uniform = [0.3, 1.2]}\n\"road.surface\" = {choice = [\"ice\", "
      "\"snow\"]}\n";
  const Sweep a = Load(text), b = Load(text);
  ASSERT_EQ(a.runs.size(), 200u);
  std::set<std::string> surfaces;
  for (size_t i = 0; i < a.runs.size(); ++i) {
    EXPECT_EQ(a.runs[i].Overrides(), b.runs[i].Overrides());
    const double theta = std::stod(a.runs[i].values[0].second);
    EXPECT_GE(theta, 0.3);
    EXPECT_LE(theta, 1.2);
    surfaces.insert(a.runs[i].values[1].second);
  }
  EXPECT_EQ(surfaces.size(), 2u);
  EXPECT_EQ(a.fingerprint, b.fingerprint);
  const Sweep c = Load(text.substr(0, text.find("seed = 7")) + "seed = 8" +
                       text.substr(text.find("seed = 7") + 8));
  EXPECT_NE(c.runs[0].Overrides(), a.runs[0].Overrides());
  EXPECT_NE(c.fingerprint, a.fingerprint);
}

TEST(Sweep, RefusesAnAxisThatIsNotASceneKeyAtItsPosition) {
  const SceneError e = Refused("base = \"ecu_1khz.toml\"\n[axes]\n\"vehicle.sped\" = [1.0]\n");
  EXPECT_EQ(e.file(), "s.toml");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.key(), "vehicle.sped");
}

TEST(Sweep, RefusesAValueOfTheWrongTypeAtTheValue) {
  const SceneError e = Refused(
      "base = \"ecu_1khz.toml\"\n[axes]\n\"vehicle.initial_speed_mps\" = [\"fast\", 3.0]\n");
  EXPECT_EQ(e.file(), "s.toml");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.column(), 32);  // the element "fast", not the axis
  EXPECT_EQ(e.message(), "expected a number, got a string");
}

TEST(Sweep, ReportsARunValueOutOfRangeAtItsPlaceInTheSweepFile) {
  // Out of range is not an input error (a random draw may cross it): the run fails, and its
  // error points at the value in the sweep file, not at an anonymous override.
  // Runs: (-5, ice), (-5, icee), (10, ice), (10, icee).
  const Sweep sw = Load(
      "base = \"ecu_1khz.toml\"\n[axes]\n\"vehicle.initial_speed_mps\" = "
      "[-5.0, 10.0]\n\"road.surface\" = [\"ice\", \"icee\"]\n");
  ASSERT_EQ(sw.runs.size(), 4u);
  try {
    LoadSweepRunScene(sw, sw.runs[0]);
    ADD_FAILURE() << "run 0 loaded";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.file(), "s.toml");
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.column(), 32);
    EXPECT_EQ(e.key(), "vehicle.initial_speed_mps");
    EXPECT_NE(e.message().find("(run 0: -5)"), std::string::npos) << e.what();
  }
  try {
    LoadSweepRunScene(sw, sw.runs[3]);
    ADD_FAILURE() << "run 3 loaded";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.line(), 4);
    EXPECT_EQ(e.column(), 26);
    EXPECT_EQ(e.key(), "road.surface");
  }
  try {
    LoadSweepRunScene(sw, sw.runs[2]);
  } catch (const SceneError& e) {
    ADD_FAILURE() << e.what();
  }
}

TEST(Sweep, RefusesAMissingBaseScene) {
  const SceneError e = Refused("base = \"nope.toml\"\n[axes]\n\"tire.theta\" = [1.0]\n");
  EXPECT_EQ(e.key(), "base");
  EXPECT_EQ(e.line(), 1);
}

TEST(Sweep, RefusesAnUnknownTopLevelKeyWithASuggestion) {
  const SceneError e = Refused("base = \"ecu_1khz.toml\"\naxis = 3\n");
  EXPECT_EQ(e.line(), 2);
  EXPECT_NE(std::string(e.what()).find("did you mean 'axes'"), std::string::npos) << e.what();
}

TEST(Sweep, ShardsPartitionTheRunsWithoutOverlap) {
  const Sweep s = Load(
      "base = \"ecu_1khz.toml\"\n[axes]\n\"tire.theta\" = {from = 0.1, to = 1.0, steps = 10}\n");
  std::set<long> seen;
  for (int k = 1; k <= 3; ++k) {
    for (const SweepRun& r : ShardRuns(s, k, 3)) EXPECT_TRUE(seen.insert(r.id).second);
  }
  EXPECT_EQ(seen.size(), 10u);
}

}  // namespace
}  // namespace brakelab

namespace brakelab {
namespace {

TEST(Sweep, EveryShippedSweepLoads) {
  int n = 0;
  for (const auto& f : std::filesystem::directory_iterator(BRAKELAB_SOURCE_DIR "/scenes/sweeps")) {
    EXPECT_NO_THROW(LoadSweep(f.path().string())) << f.path();
    ++n;
  }
  EXPECT_GE(n, 3);
}

}  // namespace
}  // namespace brakelab

// Every axis value's type is checked before any run, and a --set on a varied key is
// refused.
namespace brakelab {
namespace {

// Every value is checked, not only the first, so "fast" refuses the file instead of failing
// its run.
TEST(Sweep, RefusesAValueOfTheWrongTypeAfterTheFirstAtThatValue) {
  const SceneError e = Refused(
      "base = \"ecu_1khz.toml\"\n[axes]\n\"vehicle.initial_speed_mps\" = [10.0, \"fast\"]\n");
  EXPECT_EQ(std::string(e.what()),
            "s.toml:3:38: vehicle.initial_speed_mps: expected a number, got a string");
}

TEST(Sweep, RefusesAFloatOnAnIntegerKeyAnywhereInARange) {
  const SceneError e =
      Refused("base = \"ecu_1khz.toml\"\n[axes]\n\"sim.solver_iterations\" = [4, 8, 12.5]\n");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.column(), 34);  // 12.5
  EXPECT_EQ(e.message(), "expected an integer, got a float");
}

TEST(Sweep, RefusesAChoiceOfTheWrongTypeAtThatChoice) {
  const SceneError e = Refused(
      "base = \"ecu_1khz.toml\"\nsamples = 10\n[distributions]\n"
      "\"road.surface\" = { choice = [\"ice\", \"snow\", 3] }\n");
  EXPECT_EQ(std::string(e.what()), "s.toml:4:45: road.surface: expected a string, got an integer");
}

TEST(Sweep, StillLeavesAValueOutOfRangeToItsRun) {
  // -5 m/s is a number (the key's type) but out of range: run 0 fails, the file loads.
  const Sweep sw =
      Load("base = \"ecu_1khz.toml\"\n[axes]\n\"vehicle.initial_speed_mps\" = [10.0, -5.0, 20]\n");
  EXPECT_EQ(sw.runs.size(), 3u);
}

TEST(Sweep, LeavesAValueThatBreaksARuleWithABaseKeyToItsRun) {
  // 25 m/s is above the base scene's 20 m/s start: that run is refused (at the base's key), the
  // file and its other run are not.
  const Sweep sw = Load("base = \"ecu_1khz.toml\"\n[axes]\n\"sim.stop_speed_mps\" = [25.0, 0.5]\n");
  ASSERT_EQ(sw.runs.size(), 2u);
  try {
    LoadSweepRunScene(sw, sw.runs[0]);
    ADD_FAILURE() << "run 0 loaded";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.key(), "vehicle.initial_speed_mps");
    EXPECT_EQ(e.file(), kDir + "/ecu_1khz.toml");
  }
  EXPECT_EQ(LoadSweepRunScene(sw, sw.runs[1]).run.stop_speed_mps, 0.5);
}

// The drawn θ would silently replace `--set tire.theta=0.3` in every run.
TEST(Sweep, RefusesASetOnADrawnKeyNamingTheKeyAndTheAxis) {
  const SceneError e = Refused(
      "base = \"ecu_1khz.toml\"\nsamples = 10\n[distributions]\n"
      "\"tire.theta\" = { uniform = [0.5, 1.1] }\n",
      {"tire.theta=0.3"});
  EXPECT_EQ(std::string(e.what()),
            "--set tire.theta=0.3:1:1: tire.theta: is drawn by this sweep (tire.theta at "
            "s.toml:4:16): every run would replace the --set; drop one of them");
}

TEST(Sweep, RefusesASetOnASweptKeyWrittenAsATable) {
  const SceneError e =
      Refused("base = \"ecu_1khz.toml\"\n[axes]\n\"vehicle.initial_speed_mps\" = [10.0, 20.0]\n",
              {"sim.plant=\"analytic\"", "vehicle={initial_speed_mps=5.0}"});
  EXPECT_EQ(e.key(), "vehicle.initial_speed_mps");
  EXPECT_EQ(e.file(), "--set vehicle={initial_speed_mps=5.0}");
  EXPECT_NE(e.message().find("is an axis of this sweep (vehicle.initial_speed_mps at s.toml:3:31)"),
            std::string::npos)
      << e.what();
  // A --set on any other key is fine.
  EXPECT_EQ(LoadSweepFromString("base = \"ecu_1khz.toml\"\n[axes]\n\"tire.theta\" = [0.5]\n",
                                "s.toml", kDir, {"vehicle.initial_speed_mps=30"})
                .runs.size(),
            1u);
}

}  // namespace
}  // namespace brakelab
