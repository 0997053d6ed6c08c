// A C plug-in that misbehaves is the plug-in's fault, and brakelab says so: a command that is not
// a brake torque is held at the previous one, counted and warned about (controller/README.md,
// "C plug-ins"); a plug-in that crashes, aborts or calls exit() inside `run` fails that run with
// exit 1, naming the library, and leaves no temporary file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "brakelab/app/commands.h"
#include "brakelab/app/parallel_runs.h"
#include "brakelab/app/sweep_command.h"
#include "brakelab/config/scene_loader.h"
#include "brakelab/tests/app/brakelab_process.h"

namespace brakelab {
namespace {

namespace fs = std::filesystem;

// One folder per test process: ctest -j runs the parameterised cases side by side.
fs::path Fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("brakelab_plugin_misbehaviour_test_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A quarter-car scene on the misbehaving plug-in: 400 N·m until at_s, then its `params`.
fs::path WriteScene(const fs::path& dir, const std::string& params) {
  std::ofstream(dir / "scene.toml") << "[vehicle]\ninitial_speed_mps = 10.0\n"
                                    << "[sim]\nplant = \"analytic\"\nmax_time_s = 20.0\n"
                                    << "[controller]\ntype = \"plugin\"\nlibrary = \""
                                    << BRAKELAB_MISBEHAVE_PLUGIN << "\"\n[controller.params]\n"
                                    << "torque_nm = 400.0\nat_s = 0.5\n"
                                    << params << "\n";
  return dir / "scene.toml";
}

std::vector<std::string> TemporaryFiles(const fs::path& dir) {
  std::vector<std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp.") != std::string::npos) out.push_back(name);
  }
  return out;
}

class BadCommand : public ::testing::TestWithParam<const char*> {};

TEST_P(BadCommand, ActsAsTheHeldPreviousCommandAndIsCounted) {
  const fs::path d = Fresh("held");
  const RunResult held = RunScene(LoadScene(WriteScene(d, "").string()));
  const RunResult bad =
      RunScene(LoadScene(WriteScene(d, std::string("value = ") + GetParam()).string()));
  ASSERT_TRUE(held.summary.stopped);
  EXPECT_EQ(held.summary.rejected_controller_outputs, 0);
  // Every kind of bad command gives the stop of the command it replaced, not 0 or full braking.
  EXPECT_TRUE(bad.summary.stopped) << GetParam();
  EXPECT_EQ(bad.summary.stopping_distance_m, held.summary.stopping_distance_m) << GetParam();
  // One rejection per control period (0.1 ms) from 0.5 s to the stop, a second and more later.
  EXPECT_GT(bad.summary.rejected_controller_outputs, 10000) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(NanInfNegativeAndTooLarge, BadCommand,
                         ::testing::Values("nan", "inf", "-inf", "-5.0", "1e300", "3000.5"));

TEST(PluginMisbehaviour, RunWarnsOnStderrWithTheFirstTimeAndValueAndCountsInTheSummary) {
  const fs::path d = Fresh("warn");
  const testing::Exited e = testing::Run(
      {"run", WriteScene(d, "value = nan").string(), "--out", (d / "out").string()}, d / "log");
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_NE(e.err.find("warning: controller plug-in " BRAKELAB_MISBEHAVE_PLUGIN
                       " returned nan N·m at t = 0.5"),
            std::string::npos)
      << e.err;
  EXPECT_NE(e.err.find("commands rejected, the previous one held"), std::string::npos) << e.err;
  std::ifstream in(d / "out" / "summary.json");
  std::stringstream json;
  json << in.rdbuf();
  EXPECT_NE(json.str().find("\"rejected_controller_outputs\": "), std::string::npos);
  EXPECT_EQ(json.str().find("\"rejected_controller_outputs\": 0,"), std::string::npos);
}

TEST(PluginMisbehaviour, SweepResultsHaveARejectedOutputsColumn) {
  const fs::path d = Fresh("sweep");
  WriteScene(d, "");
  std::ofstream(d / "sweep.toml") << "base = \"scene.toml\"\n[axes]\n"
                                  << "\"controller.params.value\" = [100.0, -1.0]\n";
  SweepOptions o;
  o.sweep_path = (d / "sweep.toml").string();
  o.out_dir = (d / "out").string();
  o.jobs = 1;
  std::ostringstream so, se;
  ASSERT_EQ(SweepCommand(o, so, se), 0) << se.str();
  std::ifstream in(d / "out" / "results.csv");
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    rows.push_back(f);
  }
  ASSERT_EQ(rows.size(), 3u);
  size_t col = 0;
  while (col < rows[0].size() && rows[0][col] != "rejected_controller_outputs") ++col;
  ASSERT_LT(col, rows[0].size());
  EXPECT_EQ(rows[1][col], "0");  // 100 N·m is a torque
  EXPECT_NE(rows[2][col], "0");  // −1 N·m is not
}

// A plug-in that ends the process inside compute(), by each way it can.
struct Ending {
  const char* action;
  const char* how;  // in the message
};

class PluginEndsTheProcess : public ::testing::TestWithParam<Ending> {};

TEST_P(PluginEndsTheProcess, RunExitsOneNamingTheLibraryAndLeavesNoTemporaryFile) {
  const fs::path d = Fresh(std::string("end") + GetParam().action);
  const fs::path out = d / "out";
  const testing::Exited e =
      testing::Run({"run", WriteScene(d, std::string("action = ") + GetParam().action).string(),
                    "--out", out.string()},
                   d / "log");
  EXPECT_EQ(e.code, 1) << e.err;
  EXPECT_NE(e.err.find("error: run failed: controller plug-in " BRAKELAB_MISBEHAVE_PLUGIN ": "),
            std::string::npos)
      << e.err;
  EXPECT_NE(e.err.find(GetParam().how), std::string::npos) << e.err;
  EXPECT_EQ(e.out.find("wrote"), std::string::npos) << e.out;
  EXPECT_TRUE(TemporaryFiles(out).empty());
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  EXPECT_FALSE(fs::exists(out / "trace.csv"));
}

// Under ASan a SIGSEGV is caught by its handler, which exits with code 1: the message then says
// so instead of naming the signal, so only "worker" is required of it.
INSTANTIATE_TEST_SUITE_P(SegfaultAbortAndExit, PluginEndsTheProcess,
                         ::testing::Values(Ending{"1", "worker "}, Ending{"2", "worker "},
                                           Ending{"3", "worker exited with code 0"}));

TEST(PluginMisbehaviour, CompareOfOnePluginAloneRunsItInAWorkerAndReportsItsCrash) {
  // One controller and --jobs 1 would run in this process; a plug-in goes to a worker anyway.
  const fs::path d = Fresh("compare_alone");
  CompareOptions o;
  o.scene_path = WriteScene(d, "action = 1").string();
  o.controllers = {"plugin:" BRAKELAB_MISBEHAVE_PLUGIN};
  o.out_dir = (d / "out").string();
  o.figures = false;
  o.jobs = 1;
  std::ostringstream so, se;
  EXPECT_EQ(CompareCommand(o, so, se), 1);
  EXPECT_NE(se.str().find("error: run failed for plugin:" BRAKELAB_MISBEHAVE_PLUGIN ": worker "),
            std::string::npos)
      << se.str();
}

TEST(PluginMisbehaviour, APluginThatCallsExitLeavesThePreviousRunsFilesAsTheyWere) {
  const fs::path d = Fresh("stale");
  const fs::path out = d / "out";
  const testing::Exited first =
      testing::Run({"run", WriteScene(d, "").string(), "--out", out.string()}, d / "log1");
  ASSERT_EQ(first.code, 0) << first.err;
  const std::string summary = testing::Slurp(out / "summary.json");
  const testing::Exited e = testing::Run(
      {"run", WriteScene(d, "action = 3").string(), "--out", out.string()}, d / "log2");
  EXPECT_EQ(e.code, 1) << e.err;
  EXPECT_EQ(testing::Slurp(out / "summary.json"), summary);
  EXPECT_TRUE(TemporaryFiles(out).empty());
}

}  // namespace
}  // namespace brakelab
