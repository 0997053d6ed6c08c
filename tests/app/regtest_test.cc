// `brakelab regtest` (app/regtest_command.h): the Annex 6 arithmetic against closed forms, the
// pass/fail logic criterion by criterion, the suite file's refusals with their positions, and one
// short suite end to end (ABS passes, lock fails); `compare` writes the car's figures.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "brakelab/app/commands.h"
#include "brakelab/app/figures.h"
#include "brakelab/app/regtest_command.h"
#include "brakelab/config/scene_loader.h"
#include "brakelab/tests/support/refusal.h"

namespace brakelab {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("brakelab_regtest_test_" + name);
  fs::remove_all(d);
  return d;
}

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A suite file in a fresh folder whose scenes are the repository's.
fs::path WriteSuite(const std::string& name, const std::string& body) {
  const fs::path d = FreshDir(name);
  fs::create_directories(d);
  const fs::path p = d / "suite.toml";
  std::ofstream(p) << body;
  return p;
}

// The message the suite loader refuses `suite` with.
std::string RefusalOf(const fs::path& suite) {
  return testing::RefusalOf([&] { LoadRegtestSuite(suite.string()); }, suite.string()).what();
}

#define SCENES BRAKELAB_SOURCE_DIR "/scenes/"

// The first three lines of a suite file's test `name` on the repository's scene `scene`; the
// test's own keys follow from line 4.
std::string TestOn(const std::string& scene, const std::string& name = "a") {
  return "[[tests]]\nname = \"" + name + "\"\nscene = \"" SCENES + scene + "\"\n";
}

// v = v0 − a t: the crossing of any speed is at (v0 − v)/a, interpolated between samples.
TEST(RegtestArithmetic, CrossingTimeInterpolatesBetweenSamples) {
  EXPECT_DOUBLE_EQ(CrossingTime({0.0, 1.0, 2.0}, {10.0, 8.0, 6.0}, 7.0), 1.5);
  EXPECT_DOUBLE_EQ(CrossingTime({0.0, 1.0, 2.0}, {10.0, 8.0, 6.0}, 8.0), 1.0);
}

TEST(RegtestArithmetic, CrossingTimeIsNanForASpeedNeverReached) {
  EXPECT_TRUE(std::isnan(CrossingTime({0.0, 1.0}, {10.0, 8.0}, 5.0)));
}

// A constant deceleration a: t(45 → 15 km/h) = (30/3.6)/a, so z_AL = 0.849 a / (30/3.6).
TEST(RegtestArithmetic, BrakingRateOfAConstantDecelerationIsTheAnnexConstantOverTheTime) {
  const double a = 6.0;
  std::vector<double> t, v;
  for (int i = 0; i <= 300; ++i) {
    t.push_back(0.01 * i);
    v.push_back(55.0 / 3.6 - a * t.back());
  }
  EXPECT_NEAR(BrakingRate(t, v, 45.0, 15.0, 0.849), 0.849 * a / (30.0 / 3.6), 1e-12);
}

AxleLoads Loads() {
  AxleLoads l;
  l.mass_kg = 1000.0;
  l.gravity_mps2 = 9.81;
  l.front_n = 5500.0;
  l.rear_n = 1000.0 * 9.81 - 5500.0;
  l.cg_height_m = 0.55;
  l.wheelbase_m = 2.6;
  return l;
}

// Front axle alone at adhesion k, load transfer h/E z P g onto it, no rolling resistance:
// z P g = k (F_f + (h/E) z P g), so z = k F_f / (P g (1 − k h/E)); k_f gives k back.
TEST(RegtestArithmetic, FrontAxleAdhesionInvertsTheLoadTransferOntoTheFrontAxle) {
  const AxleLoads l = Loads();
  const double k = 0.8, pg = l.mass_kg * l.gravity_mps2;
  const double z = k * l.front_n / (pg * (1.0 - k * l.cg_height_m / l.wheelbase_m));
  EXPECT_NEAR(FrontAxleAdhesion(z, l, 0.0), k, 1e-12);
}

// Rear axle alone: z P g = k (F_r − (h/E) z P g), z = k F_r / (P g (1 + k h/E)).
TEST(RegtestArithmetic, RearAxleAdhesionInvertsTheLoadTransferOffTheRearAxle) {
  const AxleLoads l = Loads();
  const double k = 0.3, pg = l.mass_kg * l.gravity_mps2;
  const double z = k * l.rear_n / (pg * (1.0 + k * l.cg_height_m / l.wheelbase_m));
  EXPECT_NEAR(RearAxleAdhesion(z, l, 0.0), k, 1e-12);
}

// The annex subtracts the unbraked axle's rolling resistance from the braking force.
TEST(RegtestArithmetic, AxleAdhesionSubtractsTheUnbrakedAxlesRollingResistance) {
  const AxleLoads l = Loads();
  const double z = 0.5, pg = l.mass_kg * l.gravity_mps2, he = l.cg_height_m / l.wheelbase_m;
  EXPECT_NEAR(FrontAxleAdhesion(z, l, 0.015),
              (z * pg - 0.015 * l.rear_n) / (l.front_n + he * z * pg), 1e-12);
  EXPECT_NEAR(RearAxleAdhesion(z, l, 0.010),
              (z * pg - 0.010 * l.front_n) / (l.rear_n - he * z * pg), 1e-12);
}

// The dynamic axle loads sum to P g, so equal axle adhesions weight to themselves.
TEST(RegtestArithmetic, WeightedAdhesionOfEqualAxlesIsThatAdhesion) {
  EXPECT_NEAR(WeightedAdhesion(0.9, 0.9, 0.7, Loads()), 0.9, 1e-12);
}

TEST(RegtestArithmetic, WeightedAdhesionWeightsByTheDynamicAxleLoads) {
  const AxleLoads l = Loads();
  const double pg = l.mass_kg * l.gravity_mps2, z = 0.7;
  const double ff = l.front_n + l.cg_height_m / l.wheelbase_m * z * pg;
  EXPECT_NEAR(WeightedAdhesion(1.0, 0.0, z, l), ff / pg, 1e-12);
}

// max |y_m| over the trace, whichever side of the centre line it is on.
TEST(RegtestArithmetic, MaxAbsLateralOffsetIsTheLargestExcursionEitherSide) {
  TraceTable t;
  t.columns = {"t_s", "y_m"};
  t.values = {0.0, 0.2, 0.1, -1.3, 0.2, 0.5};
  EXPECT_DOUBLE_EQ(MaxAbsLateralOffset(t), 1.3);
}

// The criteria a test sets and the measurement of its run; Check() is the verdict of the one
// criterion set.
class RegtestCriteriaTest : public ::testing::Test {
 protected:
  RegtestCheck Check() const {
    const std::vector<RegtestCheck> checks = EvaluateCriteria(c, m);
    EXPECT_EQ(checks.size(), 1u);
    return checks.empty() ? RegtestCheck{} : checks[0];
  }

  RegtestCriteria c;
  RegtestMeasurement m;
};

TEST_F(RegtestCriteriaTest, NoLockFailsNamingTheLockedWheel) {
  c.no_lock_wheels = {"fl", "rl"};
  m.wheel_locked = {{"fl", false}, {"fr", true}, {"rl", true}, {"rr", false}};
  EXPECT_FALSE(Check().pass);
  EXPECT_EQ(Check().measured, "rl locked");
  EXPECT_EQ(Check().limit, "fl, rl unlocked");
}

TEST_F(RegtestCriteriaTest, NoLockPassesWhenOnlyAnUnlistedWheelLocks) {
  c.no_lock_wheels = {"fl", "rl"};
  m.wheel_locked = {{"fl", false}, {"fr", true}, {"rl", false}, {"rr", true}};
  EXPECT_TRUE(Check().pass);
  EXPECT_EQ(Check().measured, "none locked");
}

TEST_F(RegtestCriteriaTest, NoLockFailsForAWheelTheRunDoesNotHave) {
  c.no_lock_wheels = {"fl"};
  m.wheel_locked = {{"wheel", false}};
  EXPECT_FALSE(Check().pass);
  EXPECT_EQ(Check().measured, "no wheel fl");
}

TEST_F(RegtestCriteriaTest, StoppingDistanceIsAnInclusiveUpperBound) {
  c.max_stopping_distance_m = 70.0;
  m.stopped = true;
  m.stopping_distance_m = 70.0;
  EXPECT_TRUE(Check().pass);
  m.stopping_distance_m = 70.001;
  EXPECT_FALSE(Check().pass);
}

TEST_F(RegtestCriteriaTest, ARunThatDidNotStopFailsTheDistance) {
  c.max_stopping_distance_m = 70.0;
  m.stopped = false;
  m.stopping_distance_m = 10.0;  // where max_time_s ended it
  EXPECT_FALSE(Check().pass);
  EXPECT_EQ(Check().measured, "did not stop");
}

TEST_F(RegtestCriteriaTest, LateralOffsetFailsPastTheLaneHalfWidth) {
  c.max_abs_lateral_offset_m = 1.75;
  m.max_abs_lateral_offset_m = 1.76;
  EXPECT_FALSE(Check().pass);
  m.max_abs_lateral_offset_m = 1.2;
  EXPECT_TRUE(Check().pass);
}

TEST_F(RegtestCriteriaTest, AdhesionUtilisationPassesAtTheBoundAndFailsWhenNotMeasured) {
  c.min_adhesion_utilisation = 0.75;
  m.adhesion_utilisation = 0.75;
  EXPECT_TRUE(Check().pass);
  m.adhesion_utilisation = 0.7499;
  EXPECT_FALSE(Check().pass);
  m.adhesion_utilisation = std::nan("");
  EXPECT_FALSE(Check().pass);
  EXPECT_EQ(Check().measured, "ε not measured");
}

TEST_F(RegtestCriteriaTest, ACarRunThatOverturnedFailsOnItsWheels) {
  m.end_reason = "overturned";
  m.air_time_s = {{"fl", 0.0}, {"fr", 0.0}, {"rl", 0.4}, {"rr", 0.4}};
  EXPECT_EQ(Check().criterion, "on_wheels");
  EXPECT_FALSE(Check().pass);
  EXPECT_EQ(Check().measured, "overturned");
}

TEST_F(RegtestCriteriaTest, ACarRunWithALiftedWheelFailsOnItsWheelsNamingIt) {
  m.end_reason = "stopped";
  m.air_time_s = {{"fl", 0.0}, {"fr", 0.0}, {"rl", 0.8}, {"rr", 0.75}};
  EXPECT_FALSE(Check().pass);
  EXPECT_EQ(Check().measured, "rl, rr lifted (0.80 s)");
  m.air_time_s = {{"fl", 0.0}, {"fr", 0.0}, {"rl", 0.0}, {"rr", 0.0}};
  EXPECT_TRUE(Check().pass);
  EXPECT_EQ(Check().measured, "on 4 wheels");
}

TEST_F(RegtestCriteriaTest, AQuarterCarRunHasNoOnTheWheelsCheck) {
  c.max_stopping_distance_m = 70.0;
  m.stopped = true;
  EXPECT_EQ(Check().criterion, "max_stopping_distance_m");
}

TEST_F(RegtestCriteriaTest, EveryCriterionSetIsCheckedInOrder) {
  c.no_lock_wheels = {"wheel"};
  c.max_stopping_distance_m = 1.0;
  c.max_abs_lateral_offset_m = 1.0;
  c.min_adhesion_utilisation = 0.75;
  const auto checks = EvaluateCriteria(c, m);
  ASSERT_EQ(checks.size(), 4u);
  EXPECT_EQ(checks[0].criterion, "no_lock");
  EXPECT_EQ(checks[1].criterion, "max_stopping_distance_m");
  EXPECT_EQ(checks[2].criterion, "max_abs_lateral_offset_m");
  EXPECT_EQ(checks[3].criterion, "min_adhesion_utilisation");
}

TEST(RegtestSuite, TheShippedSuitesLoad) {
  const RegtestSuite car = LoadRegtestSuite(SCENES "regtests/car.toml");
  EXPECT_EQ(car.tests.size(), 7u);
  const RegtestSuite quarter = LoadRegtestSuite(SCENES "regtests/quarter_car.toml");
  EXPECT_EQ(quarter.tests.size(), 4u);
  for (const RegtestCase& t : car.tests) {
    if (t.procedure == RegtestProcedure::kAdhesionUtilisation) {
      EXPECT_EQ(t.criteria.min_adhesion_utilisation, 0.75) << t.name;
    }
  }
}

TEST(RegtestSuite, RefusesAnUnknownKeyAtItsPosition) {
  const fs::path p =
      WriteSuite("unknown_key", TestOn("ecu_1khz.toml") + "max_stoping_distance_m = 70\n");
  EXPECT_EQ(RefusalOf(p), p.string() +
                              ":4:1: tests[0].max_stoping_distance_m: unknown key; did you mean "
                              "'tests[0].max_stopping_distance_m'?");
}

TEST(RegtestSuite, RefusesAWheelTheVehicleDoesNotHave) {
  const fs::path p =
      WriteSuite("bad_wheel", TestOn("ecu_1khz.toml") + "no_lock_wheels = [\"fl\"]\n");
  EXPECT_EQ(RefusalOf(p), p.string() +
                              ":4:19: tests[0].no_lock_wheels: expected one of all, wheel (the "
                              "scene's quarter_car), got 'fl'");
}

TEST(RegtestSuite, RefusesATestWithoutACriterion) {
  const fs::path p = WriteSuite("no_criterion", TestOn("ecu_1khz.toml"));
  EXPECT_NE(RefusalOf(p).find(":1:1: tests[0]: expected at least one criterion"), std::string::npos)
      << RefusalOf(p);
}

TEST(RegtestSuite, RefusesAnAdhesionCriterionOnAPlainStop) {
  const fs::path p =
      WriteSuite("adhesion_on_stop", TestOn("ecu_1khz.toml") + "min_adhesion_utilisation = 0.75\n");
  EXPECT_EQ(RefusalOf(p), p.string() +
                              ":4:28: tests[0].min_adhesion_utilisation: expected procedure = "
                              "\"adhesion_utilisation\" for this criterion");
}

// A `set` entry the scene refuses is blamed on the entry in the suite file.
TEST(RegtestSuite, RefusesABadSetEntryAtItsPlaceInTheSuite) {
  const fs::path p =
      WriteSuite("bad_set", TestOn("ecu_1khz.toml") +
                                "set = [\"sim.plant=\\\"bullet\\\"\", \"road.surface=icee\"]\n"
                                "no_lock_wheels = [\"all\"]\n");
  const std::string why = RefusalOf(p);
  EXPECT_EQ(why.rfind(p.string() + ":4:32: road.surface: expected one of", 0), 0u) << why;
  EXPECT_NE(why.find("(set in tests[0])"), std::string::npos) << why;
}

TEST(RegtestSuite, RefusesStrategiesOnTheQuarterCar) {
  const fs::path p = WriteSuite("strategy_quarter", TestOn("ecu_1khz.toml") +
                                                        "no_lock_wheels = [\"all\"]\n"
                                                        "strategies = [\"individual\"]\n");
  EXPECT_EQ(RefusalOf(p), p.string() +
                              ":5:15: tests[0].strategies: expected a car scene (vehicle.type = "
                              "\"car\"): abs.strategy is the car's");
}

TEST(RegtestSuite, RefusesAnUnknownStrategyAtItsPlace) {
  const fs::path p = WriteSuite("strategy_unknown", TestOn("car_split_mu.toml") +
                                                        "no_lock_wheels = [\"all\"]\n"
                                                        "strategies = [\"select_low\"]\n");
  const std::string why = RefusalOf(p);
  EXPECT_EQ(why.rfind(p.string() + ":5:15: abs.strategy: expected one of", 0), 0u) << why;
}

TEST(RegtestSuite, RefusesTwoTestsOfTheSameName) {
  const std::string test = TestOn("ecu_1khz.toml") + "no_lock_wheels = [\"all\"]\n";
  const fs::path p = WriteSuite("same_name", test + test);
  EXPECT_EQ(RefusalOf(p), p.string() +
                              ":6:8: tests[1].name: expected a name no other test has, got 'a' "
                              "again");
}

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
  r.table.columns = columns;
  for (int row = 0; row < 3; ++row) {
    for (size_t c = 0; c < columns.size(); ++c) r.table.values.push_back(row + 0.1 * c);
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
  for (size_t row = 0; row < nan.table.rows(); ++row) nan.table.values[row * 3 + 2] = std::nan("");
  EXPECT_TRUE(WriteEstimateFigureSources(d, {{"a", &nan, 0.3}}, "t").empty());
}

}  // namespace
}  // namespace brakelab
