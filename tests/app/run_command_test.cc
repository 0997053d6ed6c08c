#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "brakelab/app/commands.h"
#include "brakelab/app/out_dir.h"
#include "brakelab/app/publish.h"
#include "brakelab/app/version.h"
#include "brakelab/sim/metrics.h"
#include "brakelab/tests/app/brakelab_process.h"
#include "brakelab/tire/burckhardt_tire.h"

namespace brakelab {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("brakelab_app_test_" + name);
  fs::remove_all(d);
  return d;
}

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(RunCommand, WritesTraceAndSummaryForTheDefaultScene) {
  const fs::path out = FreshDir("ok");
  RunOptions o;
  o.scene_path = BRAKELAB_SOURCE_DIR "/scenes/paper_dry_asphalt_constant.toml";
  o.out_dir = out.string();
  o.plant = "analytic";
  std::ostringstream so, se;
  ASSERT_EQ(RunCommand(o, so, se), kExitOk) << se.str();
  const std::string csv = Read(out / "trace.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "t_s,x_m,v_mps,v_est_mps,omega_radps,slip,slip_ref,slip_opt_true,mu,fx_n,fz_n,"
            "brake_torque_nm,slip_rate_est,theta_hat,d_hat,d_actual");
  // Every row has as many fields as the header.
  std::istringstream lines(csv);
  std::string line;
  while (std::getline(lines, line))
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 15) << line;
  const std::string json = Read(out / "summary.json");
  // Every metric of the table the quarter car reports (none of the car's), and the version of
  // the code that made them.
  for (const MetricDef& m : Metrics()) {
    EXPECT_EQ(json.find("\"" + std::string(m.name) + "\": ") != std::string::npos,
              Reports(m, /*is_car=*/false))
        << m.name;
  }
  EXPECT_NE(json.find("\"brakelab_version\": \"" + BrakelabVersion() + "\""), std::string::npos);
  EXPECT_NE(json.find("\"plant\": \"analytic\""), std::string::npos);
  // No temporary file is left behind.
  for (const auto& f : fs::directory_iterator(out)) {
    EXPECT_EQ(f.path().filename().string().find(".tmp"), std::string::npos);
  }
}

TEST(RunCommand, RefusesABadSceneWithANonZeroExitAndWritesNothing) {
  const fs::path dir = FreshDir("bad");
  fs::create_directories(dir);
  const fs::path scene = dir / "bad.toml";
  std::ofstream(scene) << "[vehicle]\nmass_kg = 0\n";
  RunOptions o;
  o.scene_path = scene.string();
  o.out_dir = (dir / "out").string();
  std::ostringstream so, se;
  EXPECT_EQ(RunCommand(o, so, se), kExitBadInput);
  EXPECT_NE(se.str().find("bad.toml:2:11: vehicle.mass_kg"), std::string::npos) << se.str();
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(RunCommand, RefusesAnUnknownPlant) {
  RunOptions o;
  o.scene_path = BRAKELAB_SOURCE_DIR "/scenes/locked_wheel.toml";
  o.plant = "mujoco";
  o.out_dir = FreshDir("plant").string();
  std::ostringstream so, se;
  EXPECT_EQ(RunCommand(o, so, se), kExitBadInput);
  EXPECT_FALSE(fs::exists(o.out_dir));
}

TEST(BrakelabBinary, PrintsItsVersionAndCommit) {
  FILE* p = popen((std::string(BRAKELAB_BINARY) + " --version").c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[256] = {};
  const size_t n = fread(buf, 1, sizeof buf - 1, p);
  EXPECT_EQ(pclose(p), 0);
  const std::string text(buf, n);
  EXPECT_EQ(text, "brakelab " + BrakelabVersion() + "\n");
  EXPECT_NE(text.find("(commit "), std::string::npos) << text;
}

TEST(BrakelabBinary, ExitsNonZeroOnABadSetOverride) {
  const fs::path out = FreshDir("cli");
  const std::string cmd = std::string(BRAKELAB_BINARY) + " run " + BRAKELAB_SOURCE_DIR +
                          "/scenes/locked_wheel.toml --set vehicle.wheel_radius_m=-1 --out " +
                          out.string() + " 2>/dev/null";
  const int status = std::system(cmd.c_str());
  EXPECT_NE(status, 0);
  EXPECT_FALSE(fs::exists(out));
}

TEST(BrakelabBinary, HandsRenderToBrakelabRenderWithTheSameArguments) {
  // `brakelab` is built without the renderer; only brakelab-render can read this scene and
  // refuse its bad override, so the refusal proves the hand-over (with argv intact).
  const fs::path out = FreshDir("render_handover");
  const std::string log = (out.parent_path() / "render_handover.log").string();
  const std::string cmd = std::string(BRAKELAB_BINARY) + " render " + BRAKELAB_SOURCE_DIR +
                          "/scenes/locked_wheel.toml --set vehicle.mass_kg=-1 --out " +
                          out.string() + " 2>" + log;
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), kExitBadInput);
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("vehicle.mass_kg"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace brakelab

namespace brakelab {
namespace {

TEST(CompareCommand, WritesEveryFileAndNoneIsEmpty) {
  const std::filesystem::path out = FreshDir("compare");
  CompareOptions o;
  o.scene_path = BRAKELAB_SOURCE_DIR "/scenes/ecu_1khz.toml";
  o.controllers = {"ndo", "rbf", "lock"};
  o.plant = "analytic";
  o.out_dir = out.string();
  std::ostringstream so, se;
  ASSERT_EQ(CompareCommand(o, so, se), kExitOk) << se.str();
  std::vector<std::string> files = {"comparison.csv"};
  for (const char* fig :
       {"fig2_speeds", "fig3_slip", "fig4_uncertainty", "fig5_torque", "fig6_distance"}) {
    for (const char* ext : {".dat", ".gp", ".png"}) files.push_back(std::string(fig) + ext);
  }
  for (const char* c : {"ndo", "rbf", "lock"}) {
    files.push_back(std::string(c) + "/trace.csv");
    files.push_back(std::string(c) + "/summary.json");
  }
  for (const auto& f : files) {
    ASSERT_TRUE(std::filesystem::exists(out / f)) << f;
    EXPECT_GT(std::filesystem::file_size(out / f), 0u) << f;
  }
  const std::string csv = Read(out / "comparison.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);  // header + 3 controllers
  EXPECT_NE(so.str().find("lock"), std::string::npos);     // the table on stdout
}

TEST(CompareCommand, RefusesAnUnknownControllerBeforeRunningAnything) {
  const std::filesystem::path out = FreshDir("compare_bad");
  CompareOptions o;
  o.scene_path = BRAKELAB_SOURCE_DIR "/scenes/ecu_1khz.toml";
  o.controllers = {"ndo", "mpc"};
  o.out_dir = out.string();
  std::ostringstream so, se;
  EXPECT_EQ(CompareCommand(o, so, se), kExitBadInput);
  EXPECT_NE(se.str().find("mpc"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(ValidateCommand, ChecksARegtestSuiteAsASuite) {
  std::ostringstream so, se;
  EXPECT_EQ(ValidateCommand(BRAKELAB_SOURCE_DIR "/scenes/regtests/car.toml", {}, so, se), kExitOk)
      << se.str();
  EXPECT_NE(so.str().find("(regtest suite, 7 tests)"), std::string::npos) << so.str();
}

TEST(BrakelabBinary, CompareHelpNamesTheCarsFiguresBesideThePapers) {
  const fs::path d = FreshDir("compare_help");
  fs::create_directories(d);
  const testing::Exited e = testing::Run({"compare", "--help"}, d / "log");
  EXPECT_EQ(e.code, 0);
  EXPECT_NE(e.out.find("Figures 2-6 for the quarter car; speed, slip per wheel, yaw rate and path "
                       "for the car"),
            std::string::npos)
      << e.out;
}

TEST(CompareCommand, RefusesAControllerGivenTwiceBeforeRunningAnything) {
  const std::filesystem::path out = FreshDir("compare_twice");
  CompareOptions o;
  o.scene_path = BRAKELAB_SOURCE_DIR "/scenes/ecu_1khz.toml";
  o.controllers = {"ndo", "ndo"};
  o.out_dir = out.string();
  std::ostringstream so, se;
  EXPECT_EQ(CompareCommand(o, so, se), kExitBadInput);
  EXPECT_NE(se.str().find("--controllers: 'ndo': expected each controller once"), std::string::npos)
      << se.str();
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace brakelab

// --out problems before the run, the folder lock, --plant over a bad sim.plant, and the
// publication of trace.csv and summary.json as one unit.
namespace brakelab {
namespace {

RunOptions LockedWheel(const fs::path& out) {
  RunOptions o;
  o.scene_path = BRAKELAB_SOURCE_DIR "/scenes/locked_wheel.toml";
  o.plant = "analytic";
  o.out_dir = out.string();
  return o;
}

// Found before the run, not as rc 1 after the whole simulation with std::filesystem's raw message.
TEST(RunCommand, RefusesAnOutThatIsARegularFileBeforeRunning) {
  const fs::path d = FreshDir("out_is_file");
  fs::create_directories(d);
  std::ofstream(d / "taken") << "mine\n";
  std::ostringstream so, se;
  EXPECT_EQ(RunCommand(LockedWheel(d / "taken"), so, se), kExitBadInput);
  EXPECT_EQ(se.str(), "error: --out: " + (d / "taken").string() + " exists and is not a folder\n");
  EXPECT_EQ(so.str(), "");  // no summary: nothing ran
  EXPECT_EQ(Read(d / "taken"), "mine\n");
}

TEST(RunCommand, RefusesAnOutWhoseParentCannotHoldItBeforeRunning) {
  const fs::path d = FreshDir("out_parent");
  fs::create_directories(d);
  std::ofstream(d / "file") << "x";
  std::ostringstream so, se;
  EXPECT_EQ(RunCommand(LockedWheel(d / "file" / "out"), so, se), kExitBadInput);
  EXPECT_EQ(se.str(), "error: --out: cannot create " + (d / "file" / "out").string() + ": " +
                          (d / "file").string() + " is not a folder\n");
  // sysfs refuses new folders to everyone, root included (a chmod would not stop root).
  std::ostringstream so2, se2;
  EXPECT_EQ(RunCommand(LockedWheel("/sys/brakelab_test_out"), so2, se2), kExitBadInput);
  EXPECT_EQ(se2.str().rfind("error: --out: cannot create /sys/brakelab_test_out: ", 0), 0u)
      << se2.str();
  EXPECT_EQ(so2.str(), "");
}

TEST(RunCommand, RefusesAnOutFolderInUseByAnotherProcessWithItsPid) {
  const fs::path d = FreshDir("run_held");
  std::string why;
  const auto lock = OutDirLock::Acquire(d, why);
  ASSERT_TRUE(lock) << why;
  std::ostringstream so, se;
  EXPECT_EQ(RunCommand(LockedWheel(d), so, se), kExitBadInput);
  EXPECT_NE(se.str().find("in use by brakelab process " + std::to_string(getpid())),
            std::string::npos)
      << se.str();
  EXPECT_FALSE(fs::exists(d / "trace.csv"));
}

// `--plant analytic` must not replace a bad sim.plant before it is checked.
TEST(RunCommand, ChecksTheScenesOwnPlantEvenWhenPlantIsGiven) {
  const fs::path d = FreshDir("plant_foo");
  fs::create_directories(d);
  std::ofstream(d / "foo.toml") << "[sim]\nplant = \"foo\"\n";
  RunOptions o = LockedWheel(d / "out");
  o.scene_path = (d / "foo.toml").string();
  std::ostringstream so, se;
  EXPECT_EQ(RunCommand(o, so, se), kExitBadInput);
  EXPECT_EQ(se.str(), "error: " + (d / "foo.toml").string() +
                          ":2:9: sim.plant: expected one of bullet, analytic, got 'foo'\n");
  EXPECT_FALSE(fs::exists(d / "out"));
}

TEST(RunCommand, RefusesAPlantFlagThatNamesNoPlantAndListsThePlants) {
  const fs::path d = FreshDir("plant_flag_foo");
  RunOptions o = LockedWheel(d);
  o.plant = "rk4";
  std::ostringstream so, se;
  EXPECT_EQ(RunCommand(o, so, se), kExitBadInput);
  EXPECT_EQ(se.str(), "error: --plant: expected bullet or analytic, got 'rk4'\n");
  EXPECT_FALSE(fs::exists(d));
}

TEST(RunCommand, UsesThePlantGivenByPlantOverTheScenesOwn) {
  const fs::path d = FreshDir("plant_given");
  RunOptions o = LockedWheel(d);  // locked_wheel.toml runs Bullet; --plant analytic
  std::ostringstream so, se;
  ASSERT_EQ(RunCommand(o, so, se), kExitOk) << se.str();
  EXPECT_NE(Read(d / "summary.json").find("\"plant\": \"analytic\""), std::string::npos);
}

// Item 4: a second run into the same folder replaces both files, and the summary describes the
// trace beside it: its stopping time is the trace's last row, the interpolated stop.
TEST(RunCommand, ReplacesTraceAndSummaryTogetherAndLeavesNoTemporaryFileOrLock) {
  const fs::path d = FreshDir("replace");
  std::ostringstream so, se;
  ASSERT_EQ(RunCommand(LockedWheel(d), so, se), kExitOk) << se.str();
  RunOptions faster = LockedWheel(d);
  faster.overrides = {"vehicle.initial_speed_mps=10"};
  ASSERT_EQ(RunCommand(faster, so, se), kExitOk) << se.str();
  const std::string json = Read(d / "summary.json"), csv = Read(d / "trace.csv");
  auto field = [&json](const std::string& key) {
    return std::stod(json.substr(json.find("\"" + key + "\": ") + key.size() + 4));
  };
  // The trace's last row is the interpolated stop the summary reports: the same run.
  const std::string last = csv.substr(csv.rfind('\n', csv.size() - 2) + 1);
  std::vector<double> row;
  for (std::stringstream cells(last); cells.good();) {
    std::string c;
    std::getline(cells, c, ',');
    row.push_back(std::stod(c));
  }
  EXPECT_EQ(row[0], field("stopping_time_s"));
  EXPECT_EQ(row[1], field("stopping_distance_m"));
  // And it is the new run: the locked wheel slides to a stop in (v0² − vs²)/(2 g θ μ(1)), within
  // 2 % (it passes μmax while locking), here from 10 m/s, a quarter of the 20 m/s distance.
  BurckhardtDef dry;
  dry.c = *BurckhardtPreset("dry_asphalt");  // θ = 1
  const double mu1 = BurckhardtTire(dry).Mu(1.0);
  const double closed = (10.0 * 10.0 - 0.5 * 0.5) / (2 * 9.8 * mu1);
  EXPECT_NEAR(field("stopping_distance_m"), closed, 0.02 * closed);
  for (const auto& f : fs::directory_iterator(d)) {
    EXPECT_EQ(f.path().filename().string().find(".tmp"), std::string::npos) << f.path();
  }
  EXPECT_FALSE(fs::exists(d / ".brakelab.lock"));
  EXPECT_EQ(RegisteredTempPaths(), 0);
}

}  // namespace
}  // namespace brakelab
