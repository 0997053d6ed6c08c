// controller.type = "plugin" (config/controller_plugin.cc): the C PID of examples/controller_plugin
// against the built-in pid, and the loader's refusals, each at controller.library's position.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "brakelab/config/registry.h"
#include "brakelab/config/scene_loader.h"
#include "brakelab/sim/run.h"
#include "brakelab/tests/support/refusal.h"

namespace brakelab {
namespace {

namespace fs = std::filesystem;

const std::string kEcuScene = BRAKELAB_SOURCE_DIR "/scenes/ecu_1khz.toml";

fs::path Fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("brakelab_plugin_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

RunResult RunOnce(const Scene& s) {
  const auto plant = BuildPlant(s);
  const auto loop = BuildControlLoop(s);
  return RunBraking(*plant, *loop, BuildRoad(s), s.run);
}

// The PID gains both runs use: not the defaults (they must pass through [controller.params]),
// and kd > 0 so the filtered slip-rate path is exercised too.
const std::vector<std::string> kGains = {"kp=6000.0", "ki=1.5e5", "kd=10.0",
                                         "slip_rate_filter_s=0.004"};

std::vector<std::string> With(std::vector<std::string> base, const std::string& table) {
  std::vector<std::string> o = {"sim.plant=\"analytic\""};
  for (const auto& g : base) o.push_back(table + g);
  return o;
}

TEST(ControllerPlugin, CPidStopsInTheBuiltInPidsDistanceBitForBitOnTheEcuScene) {
  std::vector<std::string> builtin = With(kGains, "controller.pid.");
  builtin.push_back("controller.type=\"pid\"");
  std::vector<std::string> plugin = With(kGains, "controller.params.");
  plugin.push_back("controller.type=\"plugin\"");
  plugin.push_back("controller.library=\"" BRAKELAB_PID_PLUGIN "\"");
  const RunResult a = RunOnce(LoadScene(kEcuScene, builtin));
  const RunResult b = RunOnce(LoadScene(kEcuScene, plugin));
  ASSERT_TRUE(a.summary.stopped);
  // Same law in the same operation order, ISO C99 vs ISO C++20 (no FP contraction on either),
  // same libm exp: every rounding is the same, so the whole trace is bit-identical.
  EXPECT_EQ(a.summary.stopping_distance_m, b.summary.stopping_distance_m);
  EXPECT_EQ(a.summary.stopping_time_s, b.summary.stopping_time_s);
  EXPECT_EQ(HashTrace(a.trace), HashTrace(b.trace));
  EXPECT_EQ(b.summary.controller, "plugin:pid_c");
  // And it is ABS, not a lock: within 30 % of the ideal θμ_max distance, wheel never locked.
  EXPECT_FALSE(b.summary.wheel_locked);
  EXPECT_LT(b.summary.distance_ratio, 1.3);
  EXPECT_GT(b.summary.distance_ratio, 1.0);
}

// The refusal of `library` (with optional extra scene text) as the loader reports it.
SceneError Refusal(const std::string& library, const std::string& extra = "",
                   const std::string& path = "") {
  const std::string text =
      "[controller]\ntype = \"plugin\"\nlibrary = \"" + library + "\"\n" + extra;
  return testing::RefusalOf(
      [&] {
        if (path.empty()) {
          LoadSceneFromString(text, "p.toml");
        } else {
          std::ofstream(path) << text;
          LoadScene(path);
        }
      },
      text);
}

void ExpectAtLibrary(const SceneError& e, const std::string& file) {
  EXPECT_EQ(e.file(), file) << e.what();
  EXPECT_EQ(e.line(), 3) << e.what();
  EXPECT_EQ(e.column(), 11) << e.what();  // the value after `library = `
  EXPECT_EQ(e.key(), "controller.library") << e.what();
}

TEST(ControllerPlugin, RefusesAMissingLibraryNamingThePathBesideTheScene) {
  const fs::path d = Fresh("missing");
  const std::string scene = (d / "s.toml").string();
  const SceneError e = Refusal("libmissing.so", "", scene);
  ExpectAtLibrary(e, scene);
  EXPECT_NE(e.message().find("no such file: " + (d / "libmissing.so").string()), std::string::npos)
      << e.what();
}

TEST(ControllerPlugin, RefusesALibraryWithoutThePluginSymbol) {
  const SceneError e = Refusal(BRAKELAB_NO_SYMBOL_PLUGIN);
  ExpectAtLibrary(e, "p.toml");
  EXPECT_NE(e.message().find("exporting brakelab_controller_plugin()"), std::string::npos)
      << e.what();
}

TEST(ControllerPlugin, RefusesAPluginOfAnotherAbiVersion) {
  const SceneError e = Refusal(BRAKELAB_WRONG_ABI_PLUGIN);
  ExpectAtLibrary(e, "p.toml");
  EXPECT_NE(e.message().find("ABI version 1 (controller/controller_plugin.h), got version 2"),
            std::string::npos)
      << e.what();
}

TEST(ControllerPlugin, RefusesAFailedCreateWithThePluginsOwnReason) {
  const SceneError e = Refusal(BRAKELAB_PID_PLUGIN, "[controller.params]\nkp = -1.0\n");
  ExpectAtLibrary(e, "p.toml");
  EXPECT_NE(e.message().find("pid_c's create failed: kp: expected a finite number >= 0, got -1"),
            std::string::npos)
      << e.what();
}

TEST(ControllerPlugin, RefusesAParameterThatIsNotANumberAtItsOwnPosition) {
  try {
    LoadSceneFromString("[controller]\ntype = \"plugin\"\nlibrary = \"" BRAKELAB_PID_PLUGIN
                        "\"\n[controller.params]\nkp = \"high\"\n",
                        "p.toml");
    FAIL() << "accepted";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.line(), 5) << e.what();
    EXPECT_EQ(e.column(), 6) << e.what();
    EXPECT_EQ(e.key(), "controller.params.kp") << e.what();
  }
}

TEST(ControllerPlugin, RefusesThePluginTypeWithoutALibrary) {
  try {
    LoadSceneFromString("[controller]\ntype = \"plugin\"\n", "p.toml");
    FAIL() << "accepted";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.key(), "controller.library") << e.what();
    EXPECT_EQ(e.line(), 1) << e.what();  // the [controller] table that lacks it
  }
}

TEST(ControllerPlugin, IsSelectedByTheCompareNamePluginColonPath) {
  const Scene base = LoadScene(kEcuScene, {"sim.plant=\"analytic\""});
  const Scene s = WithController(base, "plugin:" BRAKELAB_PID_PLUGIN);
  EXPECT_EQ(s.controller.type, "plugin");
  EXPECT_EQ(BuildController(s)->Name(), "plugin:pid_c");
  // The default gains of both are the same, so compare's two rows agree.
  const RunResult a = RunOnce(WithController(base, "pid"));
  const RunResult b = RunOnce(s);
  EXPECT_EQ(a.summary.stopping_distance_m, b.summary.stopping_distance_m);
  const auto patterns = CompareNamePatterns();
  EXPECT_NE(std::find(patterns.begin(), patterns.end(), "plugin:PATH"), patterns.end());
}

TEST(ControllerPlugin, GivesEachCarWheelItsOwnInstance) {
  // Two instances step independently: one wheel's calls must not move another's state. The pid
  // plugin's integrator would: after wheel 0 computes with a slip error, wheel 1 from reset must
  // give the same torque as wheel 0 did on its first call.
  const Scene s =
      LoadScene(BRAKELAB_SOURCE_DIR "/scenes/car_dry_100kmh.toml",
                {"controller.type=\"plugin\"", "controller.library=\"" BRAKELAB_PID_PLUGIN "\"",
                 "sim.plant=\"analytic\""});
  const auto w0 = BuildController(s, 0);
  const auto w1 = BuildController(s, 1);
  w0->Reset();
  w1->Reset();
  BrakeMeasurement m;
  m.v_mps = 20.0;
  m.omega_radps = 20.0 / s.car.wheel_radius_m;  // λ = 0
  m.slip_ref = 0.1;
  const double first = w0->Compute(m, 1e-3);
  const double second = w0->Compute(m, 1e-3);
  EXPECT_GT(second, first);  // wheel 0's integrator grew
  EXPECT_EQ(w1->Compute(m, 1e-3), first);
  // kp e on the first call, as the built-in pid: 8000 N·m × 0.1.
  EXPECT_DOUBLE_EQ(first, 800.0);
  EXPECT_TRUE(w0->Diagnostics().valid);
  EXPECT_DOUBLE_EQ(w0->Diagnostics().slip, 0.0);
}

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The text between `from` and the next `to` after it in `text` (empty if absent).
std::string Between(const std::string& text, const std::string& from, const std::string& to) {
  const size_t a = text.find(from);
  if (a == std::string::npos) return "";
  const size_t b = text.find(to, a + from.size());
  return b == std::string::npos ? "" : text.substr(a + from.size(), b - a - from.size());
}

TEST(ControllerPlugin, TheReadmeExampleBuildsWithItsCommandAndRunsAsPasted) {
  // README.md, "Use from your project / C plug-in": its cc command builds the example into a
  // fresh folder, and its scene block, written there as is, runs the built library.
  const std::string readme = ReadFile(BRAKELAB_SOURCE_DIR "/README.md");
  const std::string section = Between(readme, "### C plug-in", "\n## ");
  std::string command = Between(section, "`cc ", "`");
  const std::string scene = Between(section, "```toml\n", "```");
  ASSERT_FALSE(command.empty());
  ASSERT_FALSE(scene.empty());
  std::replace(command.begin(), command.end(), '\n', ' ');
  // The build tree's include folder holds brakelab/ as an installed prefix's include/ does.
  const std::string include = "<prefix>/include";
  command.replace(command.find(include), include.size(), BRAKELAB_INCLUDE_DIR);
  const fs::path d = Fresh("readme");
  fs::copy_file(BRAKELAB_SOURCE_DIR "/examples/controller_plugin/pid_plugin.c", d / "pid_plugin.c");
  const std::string shell = "cd '" + d.string() + "' && " BRAKELAB_C_COMPILER " " + command;
  ASSERT_EQ(std::system(shell.c_str()), 0) << shell;
  std::ofstream(d / "scene.toml") << scene;
  const Scene s = LoadScene((d / "scene.toml").string(), {"sim.plant=\"analytic\""});
  const RunResult r = RunOnce(s);
  EXPECT_EQ(r.summary.controller, "plugin:pid_c");
  // The block's gains are the built-in pid's defaults: the same stop on the default scene.
  const RunResult pid = RunOnce(LoadSceneFromString(
      "[controller]\ntype = \"pid\"\n[sim]\nplant = \"analytic\"\n", "pid.toml"));
  EXPECT_EQ(r.summary.stopping_distance_m, pid.summary.stopping_distance_m);
  EXPECT_FALSE(r.summary.wheel_locked);
}

}  // namespace
}  // namespace brakelab
