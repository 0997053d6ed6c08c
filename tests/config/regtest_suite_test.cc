// The regtest suite file (config/regtest_suite.h): the shipped suites load, and every refusal
// with its position.
#include "brakelab/config/regtest_suite.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "brakelab/tests/support/refusal.h"
#include "brakelab/tests/support/regtest_files.h"

namespace brakelab {
namespace {

namespace fs = std::filesystem;
using testing::FreshDir;
using testing::TestOn;
using testing::WriteSuite;

// The message the suite loader refuses `suite` with.
std::string RefusalOf(const fs::path& suite) {
  return testing::RefusalOf([&] { LoadRegtestSuite(suite.string()); }, suite.string()).what();
}

#define SCENES BRAKELAB_SOURCE_DIR "/scenes/"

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

TEST(RegtestSuite, TheEscSuiteRunsTheSineWithDwellWithEscOffBeside) {
  const RegtestSuite esc = LoadRegtestSuite(SCENES "regtests/esc.toml");
  ASSERT_EQ(esc.tests.size(), 2u);
  for (const RegtestCase& t : esc.tests) {
    EXPECT_EQ(t.procedure, RegtestProcedure::kSineWithDwell) << t.name;
    EXPECT_TRUE(t.esc_off) << t.name;
  }
}

TEST(RegtestSuite, RefusesEscOffOnAPlainStop) {
  const fs::path p = WriteSuite("esc_off_stop", TestOn("car_dry_100kmh.toml") +
                                                    "no_lock_wheels = [\"all\"]\nesc_off = true\n");
  EXPECT_EQ(RefusalOf(p), p.string() +
                              ":5:11: tests[0].esc_off: expected procedure = \"sine_with_dwell\" "
                              "for esc_off");
}

TEST(RegtestSuite, RefusesTheSineWithDwellOnTheQuarterCar) {
  const fs::path p =
      WriteSuite("swd_quarter", TestOn("ecu_1khz.toml") + "procedure = \"sine_with_dwell\"\n");
  EXPECT_NE(RefusalOf(p).find("tests[0].scene: expected a car scene"), std::string::npos)
      << RefusalOf(p);
}

TEST(RegtestSuite, RefusesAStepSteerCriterionOnAnotherProcedure) {
  const fs::path p = WriteSuite("step_on_stop", TestOn("car_dry_100kmh.toml") +
                                                    "no_lock_wheels = [\"all\"]\n"
                                                    "max_yaw_rate_overshoot_pct = 20\n");
  EXPECT_EQ(RefusalOf(p), p.string() +
                              ":5:30: tests[0].max_yaw_rate_overshoot_pct: expected procedure = "
                              "\"step_steer\" for this criterion");
}

TEST(RegtestSuite, RefusesAStepSteerWithoutACriterion) {
  const fs::path p =
      WriteSuite("step_bare", TestOn("car_step_steer.toml") + "procedure = \"step_steer\"\n");
  EXPECT_NE(RefusalOf(p).find(":1:1: tests[0]: expected at least one criterion: "
                              "max_yaw_rate_response_time_s"),
            std::string::npos)
      << RefusalOf(p);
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

}  // namespace
}  // namespace brakelab
