// A C plug-in controller through the commands: compare (plugin:PATH), sweep (a crashing plug-in
// costs its run only) and the car (one instance per wheel), against the built-in pid.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "brakelab/app/commands.h"
#include "brakelab/app/parallel_runs.h"
#include "brakelab/app/sweep_command.h"
#include "brakelab/config/scene_loader.h"
#include "brakelab/tests/app/brakelab_process.h"

namespace brakelab {
namespace {

namespace fs = std::filesystem;

fs::path Fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("brakelab_plugin_runs_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::vector<std::string> Lines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<std::string> Fields(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, ',');) out.push_back(f);
  return out;
}

// compare on the 1 kHz ECU scene, analytic, in this process, without gnuplot.
CompareOptions EcuCompare(std::vector<std::string> controllers, const fs::path& out) {
  CompareOptions o;
  o.scene_path = BRAKELAB_SOURCE_DIR "/scenes/ecu_1khz.toml";
  o.controllers = std::move(controllers);
  o.plant = "analytic";
  o.out_dir = out.string();
  o.figures = false;
  o.jobs = 1;
  return o;
}

TEST(ControllerPluginRuns, CompareGivesThePluginThePidsRowWithTheSameGains) {
  const fs::path d = Fresh("compare");
  const CompareOptions o = EcuCompare({"pid", "plugin:" BRAKELAB_PID_PLUGIN}, d / "out");
  std::ostringstream so, se;
  ASSERT_EQ(CompareCommand(o, so, se), kExitOk) << se.str();
  const auto lines = Lines(d / "out" / "comparison.csv");
  ASSERT_EQ(lines.size(), 3u);
  // Every metric of the two rows agrees (the C PID mirrors the built-in's arithmetic).
  const auto pid = Fields(lines[1]), plugin = Fields(lines[2]);
  ASSERT_EQ(pid.size(), plugin.size());
  EXPECT_EQ(plugin[0], "plugin:" BRAKELAB_PID_PLUGIN);
  for (size_t i = 1; i < pid.size(); ++i) EXPECT_EQ(pid[i], plugin[i]) << lines[0];
  // Its outputs sit under the library's file name, not a path nested under --out.
  EXPECT_TRUE(fs::exists(d / "out" / "plugin:libpid_plugin.so" / "summary.json"));
}

TEST(ControllerPluginRuns, SweepRecordsACrashingPluginAsAFailedRunAndFinishesTheOthers) {
  const fs::path d = Fresh("sweep");
  std::ofstream(d / "scene.toml")
      << "[vehicle]\ninitial_speed_mps = 10.0\n"
      << "[controller]\ntype = \"plugin\"\nlibrary = \"" BRAKELAB_CRASH_PLUGIN
         "\"\n[controller.params]\ntorque_nm = 300.0\n";
  std::ofstream(d / "sweep.toml") << "base = \"scene.toml\"\n[axes]\n"
                                  << "\"controller.params.crash\" = [0.0, 1.0, 0.0]\n";
  SweepOptions o;
  o.sweep_path = (d / "sweep.toml").string();
  o.out_dir = (d / "out").string();
  o.overrides = {"sim.plant=\"analytic\"", "sim.max_time_s=10.0"};
  o.jobs = 2;
  std::ostringstream so, se;
  ASSERT_EQ(SweepCommand(o, so, se), kExitOk) << se.str();
  const auto lines = Lines(d / "out" / "results.csv");
  ASSERT_EQ(lines.size(), 4u);
  // "worker crashed: signal 11 (Segmentation fault)"; under ASan its handler exits with code 1.
  EXPECT_NE(lines[2].find(",failed,worker "), std::string::npos) << lines[2];
  const auto header = Fields(lines[0]);
  const size_t col =
      std::find(header.begin(), header.end(), "stopping_distance_m") - header.begin();
  ASSERT_LT(col, header.size()) << lines[0];
  for (int i : {1, 3}) {
    ASSERT_NE(lines[i].find(",ok,"), std::string::npos) << lines[i];
    // A constant 300 N·m well below the lock torque: the car decelerates at about
    // T / (R m) (the wheel's spin-down and the slip take a little), so it stops near
    // v0² R m / (2 T) from 10 m/s.
    const Scene s = LoadScene((d / "scene.toml").string());
    const double closed_m =
        10.0 * 10.0 * s.vehicle.wheel_radius_m * s.vehicle.mass_kg / (2 * 300.0);
    EXPECT_NEAR(std::stod(Fields(lines[i])[col]), closed_m, 0.05 * closed_m) << lines[i];
  }
}

TEST(ControllerPluginRuns, TheCarRunsOnePluginInstancePerWheelAsThePidDoes) {
  const std::string car = BRAKELAB_SOURCE_DIR "/scenes/car_dry_100kmh.toml";
  const RunResult a =
      RunScene(LoadScene(car, {"sim.plant=\"analytic\"", "controller.type=\"pid\""}));
  const RunResult b =
      RunScene(LoadScene(car, {"sim.plant=\"analytic\"", "controller.type=\"plugin\"",
                               "controller.library=\"" BRAKELAB_PID_PLUGIN "\""}));
  ASSERT_TRUE(a.summary.stopped);
  EXPECT_EQ(a.summary.stopping_distance_m, b.summary.stopping_distance_m);
  ASSERT_EQ(b.summary.wheels.size(), 4u);
  for (size_t w = 0; w < 4; ++w) {
    EXPECT_EQ(a.summary.wheels[w].slip_rms_error, b.summary.wheels[w].slip_rms_error) << w;
    EXPECT_FALSE(b.summary.wheels[w].locked) << w;
  }
}

// README.md's plug-in workflow with the scene given by bare name from its own folder: the
// library beside it is found through the scene's folder, as with any other spelling.
fs::path PluginBesideScene(const std::string& name) {
  const fs::path d = Fresh(name);
  fs::copy_file(BRAKELAB_PID_PLUGIN, d / "libpid_plugin.so");
  std::ofstream(d / "scene.toml") << "[vehicle]\ninitial_speed_mps = 10.0\n"
                                  << "[sim]\nplant = \"analytic\"\n"
                                  << "[controller]\ntype = \"plugin\"\n"
                                  << "library = \"libpid_plugin.so\"\n";
  return d;
}

TEST(ControllerPluginRuns, RunFindsTheLibraryBesideASceneGivenByBareName) {
  const fs::path d = PluginBesideScene("bare_run");
  const auto e = testing::Run({"run", "scene.toml", "--out", "out"}, d / "log", d);
  EXPECT_EQ(e.code, 0) << e.err;
  EXPECT_TRUE(fs::exists(d / "out" / "summary.json"));
}

TEST(ControllerPluginRuns, CompareFindsTheLibraryBesideASceneGivenByBareName) {
  const fs::path d = PluginBesideScene("bare_compare");
  const auto e = testing::Run(
      {"compare", "scene.toml", "--controllers", "pid", "--no-figures", "--out", "out"}, d / "log",
      d);
  EXPECT_EQ(e.code, 0) << e.err;
}

TEST(ControllerPluginRuns, ASweepWithARelativeBaseFindsTheLibraryBesideTheBase) {
  const fs::path d = PluginBesideScene("bare_sweep");
  std::ofstream(d / "sweep.toml") << "base = \"scene.toml\"\n[axes]\n"
                                  << "\"vehicle.initial_speed_mps\" = [8.0, 9.0]\n";
  const auto e = testing::Run({"sweep", "sweep.toml", "--jobs", "1", "--out", "out"}, d / "log", d);
  EXPECT_EQ(e.code, 0) << e.err;
  const auto lines = Lines(d / "out" / "results.csv");
  ASSERT_EQ(lines.size(), 3u);
  for (int i : {1, 2}) EXPECT_NE(lines[i].find(",ok,"), std::string::npos) << lines[i];
}

TEST(ControllerPluginRuns, CompareGivesTwoLibrariesOfOneFileNameAFolderEach) {
  const fs::path d = Fresh("same_file_name");
  for (const char* sub : {"a", "b"}) {
    fs::create_directories(d / sub);
    fs::copy_file(BRAKELAB_PID_PLUGIN, d / sub / "libx.so");
  }
  const CompareOptions o = EcuCompare(
      {"plugin:" + (d / "a" / "libx.so").string(), "plugin:" + (d / "b" / "libx.so").string()},
      d / "out");
  std::ostringstream so, se;
  ASSERT_EQ(CompareCommand(o, so, se), kExitOk) << se.str();
  EXPECT_TRUE(fs::exists(d / "out" / "plugin:libx.so" / "summary.json"));
  EXPECT_TRUE(fs::exists(d / "out" / "plugin:libx.so-2" / "summary.json"));
}

TEST(ControllerPluginRuns, CompareRefusesOneLibraryGivenTwiceUnderTwoSpellings) {
  const fs::path d = Fresh("same_library");
  const fs::path lib(BRAKELAB_PID_PLUGIN);
  const CompareOptions o = EcuCompare(
      {"plugin:" + lib.string(), "plugin:" + (lib.parent_path() / "." / lib.filename()).string()},
      d / "out");
  std::ostringstream so, se;
  EXPECT_EQ(CompareCommand(o, so, se), kExitBadInput);
  EXPECT_NE(se.str().find("expected each controller once"), std::string::npos) << se.str();
  EXPECT_FALSE(fs::exists(d / "out"));
}

}  // namespace
}  // namespace brakelab
