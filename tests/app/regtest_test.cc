// `brakelab regtest` (app/regtest_command.h): short suites end to end (ABS passes, lock fails; a
// failed run marked; the measured values in results.csv); `compare` writes the car's figures. The
// arithmetic and the criteria are tested in tests/regulation/, the suite file in tests/config/.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "brakelab/app/commands.h"
#include "brakelab/app/figures.h"
#include "brakelab/app/regtest_command.h"
#include "brakelab/config/scene_loader.h"
#include "brakelab/tests/support/regtest_files.h"

namespace brakelab {
namespace {

namespace fs = std::filesystem;
using testing::FreshDir;
using testing::TestOn;
using testing::WriteSuite;

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

#define SCENES BRAKELAB_SOURCE_DIR "/scenes/"

// One short test on the analytic car: ABS holds every wheel on ice, lock does not; the command
// exits 0 for ABS alone and 1 with lock, and results.csv says which.
TEST(RegtestCommand, AbsPassesTheIceStopAndLockFailsIt) {
  const fs::path suite =
      WriteSuite("ice_suite", TestOn("car_dry_100kmh.toml", "ice") +
                                  "set = ['road.surface=\"ice\"', 'vehicle.initial_speed_mps=8.0', "
                                  "'sim.plant=\"analytic\"']\n"
                                  "no_lock_wheels = [\"all\"]\n");
  RegtestOptions o;
  o.suite = suite.string();
  o.figures = false;
  o.jobs = 1;
  o.out_dir = FreshDir("ice_out_abs").string();
  o.controllers = {"ndo"};
  std::ostringstream so, se;
  EXPECT_EQ(RegtestCommand(o, so, se), kExitOk) << se.str() << so.str();
  EXPECT_TRUE(fs::exists(fs::path(o.out_dir) / "report.md"));

  o.out_dir = FreshDir("ice_out_lock").string();
  o.controllers = {"ndo", "lock"};
  std::ostringstream so2, se2;
  EXPECT_EQ(RegtestCommand(o, so2, se2), kExitRunFailed) << se2.str();
  const std::string csv = Read(fs::path(o.out_dir) / "results.csv");
  EXPECT_NE(csv.find("ice,stop,ndo,no_lock,none locked,\"fl, fr, rl, rr unlocked\",true"),
            std::string::npos)
      << csv;
  EXPECT_NE(csv.find("ice,stop,lock,no_lock,\"fl, fr, rl, rr locked\",\"fl, fr, rl, rr "
                     "unlocked\",false"),
            std::string::npos)
      << csv;
  EXPECT_TRUE(fs::exists(fs::path(o.out_dir) / "ice" / "lock" / "trace.csv"));
}

// The car on hydraulic brakes and its own sensors (scenes/regtests/car_hydraulic.toml): ABSMC +
// NDO and the Bosch cycle pass every test. With the front caliper's compliance at the rear too,
// the rear accumulators filled on dry asphalt and ABSMC locked both rear wheels at the μ-jump to
// snow (controller/README.md, "Hydraulic brakes").
TEST(RegtestCommand, PassesTheHydraulicCarSuiteWithAbsmcAndTheBoschCycle) {
  RegtestOptions o;
  o.suite = SCENES "regtests/car_hydraulic.toml";
  o.plant = "analytic";
  o.figures = false;
  o.out_dir = FreshDir("hydraulic_suite_out").string();
  o.controllers = {"ndo", "rule_based"};
  std::ostringstream so, se;
  EXPECT_EQ(RegtestCommand(o, so, se), kExitOk) << se.str() << so.str();
}

// The ESC suite (docs/design.md §11): both cars meet the sine with dwell's criteria with ESC, the
// verdicts judged; without ESC (not judged) the oversteering car's yaw-rate criteria fail.
TEST(RegtestCommand, JudgesTheSineWithDwellWithEscAndReportsItWithoutEsc) {
  RegtestOptions o;
  o.suite = SCENES "regtests/esc.toml";
  o.plant = "analytic";
  o.figures = false;
  o.out_dir = FreshDir("esc_suite_out").string();
  std::ostringstream so, se;
  ASSERT_EQ(RegtestCommand(o, so, se), kExitOk) << se.str() << so.str();
  EXPECT_NE(so.str().find("not judged: swd_oversteering_car, ndo, ESC off: FAIL yaw_rate_ratio_1s"),
            std::string::npos)
      << so.str();
  const std::string csv = Read(fs::path(o.out_dir) / "results.csv");
  EXPECT_NE(csv.find("swd_oversteering_car,sine_with_dwell,ndo,yaw_rate_ratio_1s,"),
            std::string::npos)
      << csv;
  EXPECT_EQ(csv.find(",false,"), std::string::npos) << csv;
  // The report has each run of the series and the ESC-off verdicts.
  const std::string md = Read(fs::path(o.out_dir) / "report.md");
  EXPECT_NE(md.find("| A, their mean [°] |"), std::string::npos);
  EXPECT_NE(md.find("ESC off (not judged)"), std::string::npos);
}

// The handling suite: the default car answers a 4 m/s² step steer within the suite's targets on
// both sides; the oversteering car's yaw rate is still rising after the 4 s hold and fails the
// response-time target (docs/design.md §11, "Step steer").
TEST(RegtestCommand, ReadsTheStepSteerResponseAndJudgesItAgainstTheSuitesTargets) {
  RegtestOptions o;
  o.suite = SCENES "regtests/handling.toml";
  o.plant = "analytic";
  o.figures = false;
  o.out_dir = FreshDir("handling_suite_out").string();
  std::ostringstream so, se;
  EXPECT_EQ(RegtestCommand(o, so, se), kExitRunFailed) << se.str() << so.str();
  const std::string csv = Read(fs::path(o.out_dir) / "results.csv");
  EXPECT_NE(csv.find("step_steer_default_car,step_steer,ndo,max_yaw_rate_response_time_s,"),
            std::string::npos)
      << csv;
  std::istringstream lines(csv);
  int default_fails = 0, oversteer_response_fails = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("step_steer_default_car,", 0) == 0 && line.find(",false,") != std::string::npos)
      ++default_fails;
    if (line.rfind("step_steer_oversteering_car,", 0) == 0 &&
        line.find("max_yaw_rate_response_time_s") != std::string::npos &&
        line.find(",false,") != std::string::npos)
      ++oversteer_response_fails;
  }
  EXPECT_EQ(default_fails, 0) << csv;
  EXPECT_EQ(oversteer_response_fails, 1) << csv;
}

// ESC beyond its own scene: cars drawn at random (fixed seed) over mass, wheelbase, CG position
// and height, track, yaw inertia, rear grip and a high-friction surface each pass the whole
// series with ESC and fail it without. The envelope (docs/design.md §11): a car that slides before
// it tips, its static stability factor t/(2h) above the surface's μmax; one that tips first
// overturns in the first lobe, which ESC's yaw control does not prevent.
TEST(RegtestCommand, EscPassesTheSineWithDwellOnRandomCarsThatSlideBeforeTheyTip) {
  std::mt19937 rng(20261224);
  auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  const char* surfaces[] = {"dry_asphalt", "wet_asphalt", "dry_concrete"};
  const double mu_max[] = {1.17, 0.80, 1.09};  // Burckhardt's presets (tire/README.md)
  const char* grips[] = {"0.75", "0.8", "0.9", "1.0"};
  for (const std::string plant : {"analytic", "bullet"}) {
    std::string body;
    const int cars = plant == "analytic" ? 5 : 2;
    for (int k = 0; k < cars;) {
      const double m = uniform(900, 2200), l = uniform(2.4, 3.0), a = uniform(0.38, 0.58) * l;
      const double h = uniform(0.45, 0.65), t = uniform(1.4, 1.65);
      const double iz = 0.9 * m * 0.25 * l * l * uniform(0.9, 1.2);
      const int s = std::uniform_int_distribution<int>(0, 2)(rng);
      const char* grip = grips[std::uniform_int_distribution<int>(0, 3)(rng)];
      if (!(t / (2.0 * h) > mu_max[s])) continue;  // it would tip before it slides
      std::ostringstream set;
      set << "set = ['vehicle.mass_kg=" << m << "', 'vehicle.wheelbase_m=" << l
          << "', 'vehicle.cg_to_front_axle_m=" << a << "', 'vehicle.cg_height_m=" << h
          << "', 'vehicle.track_width_m=" << t << "', 'vehicle.yaw_inertia_kgm2=" << iz
          << "', 'vehicle.rear_grip_scale=" << grip << "', 'road.surface=\"" << surfaces[s]
          << "\"']\n";
      body += TestOn("car_sine_with_dwell.toml", "car" + std::to_string(k++)) +
              "procedure = \"sine_with_dwell\"\nesc_off = true\n" + set.str();
    }
    RegtestOptions o;
    o.suite = WriteSuite("esc_random_" + plant, body).string();
    o.plant = plant;
    o.figures = false;
    o.out_dir = FreshDir("esc_random_" + plant + "_out").string();
    std::ostringstream so, se;
    EXPECT_EQ(RegtestCommand(o, so, se), kExitOk) << plant << "\n" << body << so.str() << se.str();
    // Without ESC every one of them fails the yaw-rate criterion.
    for (int k = 0; k < cars; ++k) {
      EXPECT_NE(so.str().find("not judged: car" + std::to_string(k) +
                              ", ndo, ESC off: FAIL yaw_rate_ratio_1s"),
                std::string::npos)
          << plant << " car" << k << "\n"
          << so.str();
    }
  }
}

// A short quarter-car suite on the analytic plant: one test, the wheel must not lock.
RegtestOptions QuarterSuite(const std::string& name, const std::string& test_name = "a",
                            const std::string& set = "") {
  RegtestOptions o;
  o.suite = WriteSuite(name, TestOn("ecu_1khz.toml", test_name) +
                                 "set = ['sim.plant=\"analytic\"', "
                                 "'vehicle.initial_speed_mps=8.0'" +
                                 set + "]\nno_lock_wheels = [\"all\"]\n")
                .string();
  o.figures = false;
  o.jobs = 1;
  o.out_dir = FreshDir(name + "_out").string();
  return o;
}

TEST(RegtestCommand, KeepsGoingPastAFailedRunAndMarksItFailedWithItsMessage) {
  // The plug-in crashes its worker 0.2 s into its run; ndo's run is unaffected.
  RegtestOptions o = QuarterSuite("run_error", "a",
                                  ", 'controller.params.action=1.0', "
                                  "'controller.params.at_s=0.2'");
  o.controllers = {"ndo", "plugin:" BRAKELAB_MISBEHAVE_PLUGIN};
  o.jobs = 2;
  std::ostringstream so, se;
  EXPECT_EQ(RegtestCommand(o, so, se), kExitRunFailed) << se.str();
  EXPECT_NE(se.str().find("error: run failed: a, plugin:" BRAKELAB_MISBEHAVE_PLUGIN ": worker "),
            std::string::npos)
      << se.str();
  EXPECT_NE(so.str().find("FAIL run error"), std::string::npos) << so.str();
  EXPECT_NE(so.str().find("FAILED (run error): a, plugin:"), std::string::npos) << so.str();
  const std::string csv = Read(fs::path(o.out_dir) / "results.csv");
  EXPECT_NE(csv.find("a,stop,ndo,no_lock,none locked,wheel unlocked,true"), std::string::npos)
      << csv;
  EXPECT_NE(csv.find(",no_lock,run error: worker "), std::string::npos) << csv;
  EXPECT_TRUE(fs::exists(fs::path(o.out_dir) / "a" / "ndo" / "trace.csv"));
  EXPECT_FALSE(fs::exists(fs::path(o.out_dir) / "a" / "plugin:libtest_misbehave_plugin.so"));
}

TEST(RegtestCommand, TakesCompareControllerNamesWithAPluginPath) {
  RegtestOptions o = QuarterSuite("plugin_name");
  o.controllers = {"plugin:" BRAKELAB_PID_PLUGIN};
  std::ostringstream so, se;
  EXPECT_EQ(RegtestCommand(o, so, se), kExitOk) << se.str();
  EXPECT_TRUE(fs::exists(fs::path(o.out_dir) / "a" / "plugin:libpid_plugin.so" / "summary.json"));
}

TEST(RegtestCommand, WritesTheMeasuredValueAndTheLimitAsNumbersInResultsCsv) {
  RegtestOptions o = QuarterSuite("numeric");
  o.controllers = {"ndo"};
  std::ostringstream so, se;
  ASSERT_EQ(RegtestCommand(o, so, se), kExitOk) << se.str();
  const std::string csv = Read(fs::path(o.out_dir) / "results.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "test,procedure,controller,criterion,measured,limit,pass,measured_value,limit_value");
  EXPECT_NE(csv.find("a,stop,ndo,no_lock,none locked,wheel unlocked,true,0,0\n"), std::string::npos)
      << csv;
}

TEST(RegtestCommand, RemovesTheTestFoldersOfAnEarlierSuiteInTheSameOut) {
  RegtestOptions o = QuarterSuite("old_folders", "old_test");
  o.controllers = {"ndo"};
  std::ostringstream so, se;
  ASSERT_EQ(RegtestCommand(o, so, se), kExitOk) << se.str();
  ASSERT_TRUE(fs::exists(fs::path(o.out_dir) / "old_test"));
  RegtestOptions again = QuarterSuite("old_folders_again", "new_test");
  again.controllers = {"ndo"};
  again.out_dir = o.out_dir;
  ASSERT_EQ(RegtestCommand(again, so, se), kExitOk) << se.str();
  EXPECT_FALSE(fs::exists(fs::path(o.out_dir) / "old_test"));
  EXPECT_TRUE(fs::exists(fs::path(o.out_dir) / "new_test" / "ndo" / "summary.json"));
}

TEST(RegtestCommand, RefusesAMissingSuiteBeforeWritingAnything) {
  RegtestOptions o;
  o.suite = "no_such_suite";
  o.out_dir = FreshDir("missing_suite").string();
  std::ostringstream so, se;
  EXPECT_EQ(RegtestCommand(o, so, se), kExitBadInput);
  EXPECT_NE(se.str().find("no_such_suite"), std::string::npos) << se.str();
  EXPECT_FALSE(fs::exists(o.out_dir));
}

// `compare` on a car scene writes the car's figures: speed, slip per wheel, yaw rate
// and path, each as data and script.
TEST(CompareCommand, WritesTheCarFiguresForACarScene) {
  CompareOptions o;
  o.scene_path = SCENES "car_split_mu.toml";
  o.controllers = {"ndo", "lock"};
  o.plant = "analytic";
  o.overrides = {"sim.max_time_s=0.3"};
  o.out_dir = FreshDir("compare_car").string();
  o.figures = false;
  o.jobs = 1;
  std::ostringstream so, se;
  ASSERT_EQ(CompareCommand(o, so, se), kExitOk) << se.str();
  for (const char* fig : {"car_speed", "car_slip", "car_yaw_rate", "car_path"}) {
    for (const char* ext : {".dat", ".gp"}) {
      EXPECT_TRUE(fs::exists(fs::path(o.out_dir) / (std::string(fig) + ext))) << fig << ext;
    }
  }
  // Slip: 4 wheels × 2 runs × (slip, λd) blocks.
  const std::string dat = Read(fs::path(o.out_dir) / "car_slip.dat");
  size_t blocks = 0;
  for (size_t at = dat.find("# block "); at != std::string::npos; at = dat.find("# block ", at + 1))
    ++blocks;
  EXPECT_EQ(blocks, 16u);
  EXPECT_NE(Read(fs::path(o.out_dir) / "car_yaw_rate.gp").find("title \"lock\""),
            std::string::npos);
}

// A car table with the given columns, every value `row` + the column's index.
RunResult CarTable(const std::vector<std::string>& columns) {
  RunResult r;
  r.trace.columns = columns;
  for (int row = 0; row < 3; ++row) {
    for (size_t c = 0; c < columns.size(); ++c) r.trace.values.push_back(row + 0.1 * c);
  }
  return r;
}

// The estimate figures appear with their columns and not without them.
TEST(EstimateFigures, AreWrittenOnlyForTracesWithTheEstimateColumns) {
  const fs::path with = FreshDir("estimates_with"), without = FreshDir("estimates_without");
  fs::create_directories(with);
  fs::create_directories(without);
  const RunResult est = CarTable({"t_s", "v_mps", "v_est_mps", "fl_slip_ref", "fl_slip_opt_true"});
  const RunResult plain = CarTable({"t_s", "v_mps", "fl_slip_ref"});
  EXPECT_EQ(WriteEstimateFigureSources(with, {{"a", &est, 0.3}, {"b", &plain, 0.3}}, "t"),
            (std::vector<std::string>{"speed_estimate", "slip_optimum"}));
  EXPECT_TRUE(fs::exists(with / "speed_estimate.gp"));
  // Run a has both series (true and estimated v); run b has no estimate and is left out.
  const std::string dat = Read(with / "speed_estimate.dat");
  EXPECT_NE(dat.find("a: estimate"), std::string::npos);
  EXPECT_EQ(dat.find("b: "), std::string::npos);
  EXPECT_TRUE(WriteEstimateFigureSources(without, {{"b", &plain, 0.3}}, "t").empty());
  EXPECT_TRUE(fs::is_empty(without));
}

// A column of NaN only (an oracle run without an estimate) counts as absent.
TEST(EstimateFigures, TreatAColumnOfNanOnlyAsAbsent) {
  const fs::path d = FreshDir("estimates_nan");
  fs::create_directories(d);
  RunResult nan = CarTable({"t_s", "v_mps", "v_est_mps"});
  for (size_t row = 0; row < nan.trace.rows(); ++row) nan.trace.values[row * 3 + 2] = std::nan("");
  EXPECT_TRUE(WriteEstimateFigureSources(d, {{"a", &nan, 0.3}}, "t").empty());
}

}  // namespace
}  // namespace brakelab
