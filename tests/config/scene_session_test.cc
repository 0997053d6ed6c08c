// SceneSession (config/scene_session.h) and the car's CarBrakingSession (sim/car_run.h): a
// scene's run stepped one control period at a time, by the scene's controller or by commands from
// outside, is the run `brakelab run` makes.
#include "brakelab/config/scene_session.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "brakelab/config/scene_loader.h"
#include "brakelab/sim/metrics.h"

namespace brakelab {
namespace {

Scene Load(const std::string& file, const std::string& plant, std::vector<std::string> sets = {}) {
  sets.push_back("sim.plant=\"" + plant + "\"");
  return LoadScene(BRAKELAB_SOURCE_DIR "/scenes/" + file, sets);
}

// The car braking with a constant 900 N·m on the front wheels and 500 N·m on the rear.
Scene ConstantCar(const std::string& plant) {
  return Load("car_dry_100kmh.toml", plant,
              {"controller.type=\"constant\"", "controller.torque_nm=900.0",
               "controller.rear_torque_nm=500.0", "sensors.oracle=true"});
}

void ExpectSameCarRun(const RunResult& a, RunResult b) {
  EXPECT_EQ(b.summary.controller, "external");
  b.summary.controller = a.summary.controller;
  std::string which;
  EXPECT_TRUE(SameMetrics(a.summary, b.summary, &which)) << which;
  EXPECT_EQ(a.trace.columns, b.trace.columns);
  ASSERT_EQ(a.trace.values.size(), b.trace.values.size());
  for (size_t i = 0; i < a.trace.values.size(); ++i) {
    const double x = a.trace.values[i], y = b.trace.values[i];
    ASSERT_TRUE(x == y || (std::isnan(x) && std::isnan(y)))
        << a.trace.columns[i % a.trace.columns.size()] << " row " << i / a.trace.columns.size();
  }
}

class SceneSessionOnBothPlants : public ::testing::TestWithParam<const char*> {};

TEST_P(SceneSessionOnBothPlants, CommandsPerWheelBrakeTheCarAsTheScenesConstantController) {
  const Scene scene = ConstantCar(GetParam());
  const RunResult reference = RunScene(scene);
  SceneSession session(scene, CommandSource::kExternal);
  const std::array<double, kCarWheels> torques = {900.0, 900.0, 500.0, 500.0};
  while (!session.done()) session.Step(torques);
  ASSERT_TRUE(reference.summary.stopped);
  ExpectSameCarRun(reference, session.TakeResult());
}

INSTANTIATE_TEST_SUITE_P(Plants, SceneSessionOnBothPlants, ::testing::Values("analytic", "bullet"));

TEST(SceneSession, RefusesACommandOutOfRangeNamingTheWheelAndStepsNothing) {
  SceneSession session(ConstantCar("analytic"), CommandSource::kExternal);
  const std::array<double, kCarWheels> torques = {900.0, 900.0, 3000.5, 500.0};
  try {
    session.Step(torques);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "command[rl]: expected a brake torque in [0, 3000] N·m (brake.max_torque_nm), "
                 "got 3000.5");
  }
  EXPECT_EQ(session.time_s(), 0.0);
}

TEST(SceneSession, RefusesANonFiniteCommandOnTheQuarterCar) {
  SceneSession session(Load("ecu_1khz.toml", "analytic"), CommandSource::kExternal);
  const double nan = std::nan("");
  try {
    session.Step(std::span<const double>(&nan, 1));
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "command: expected a brake torque in [0, 3000] N·m (brake.max_torque_nm), got "
                 "nan");
  }
}

TEST(SceneSession, RefusesAsManyCommandsAsTheQuarterCarHasNot) {
  SceneSession session(Load("ecu_1khz.toml", "analytic"), CommandSource::kExternal);
  const std::array<double, kCarWheels> torques{};
  EXPECT_THROW(session.Step(torques), std::invalid_argument);
}

TEST(SceneSession, MeasuresEachWheelsTrueSpeedsUnderTheOracle) {
  SceneSession session(ConstantCar("analytic"), CommandSource::kExternal);
  const std::array<double, kCarWheels> torques = {900.0, 900.0, 500.0, 500.0};
  for (int k = 0; k < 100; ++k) session.Step(torques);
  const CarState& s = session.car_state();
  ASSERT_EQ(session.measurements().size(), 4u);
  for (int i = 0; i < kCarWheels; ++i) {
    const BrakeMeasurement& m = session.measurements()[i];
    EXPECT_EQ(m.t_s, s.t_s);
    EXPECT_EQ(m.omega_radps, s.wheels[i].omega_radps) << kCarWheelNames[i];
    EXPECT_EQ(m.v_mps, s.wheels[i].hub_speed_mps) << kCarWheelNames[i];
  }
}

TEST(CarBrakingSession, RefusesWheelsWithDifferentControlPeriods) {
  const Scene scene = ConstantCar("analytic");
  Scene slower = scene;
  slower.control_period_s = 2.0 * scene.control_period_s;
  auto plant = BuildCarPlant(scene);
  std::array<std::unique_ptr<ControlLoop>, kCarWheels> owned;
  std::array<ControlLoop*, kCarWheels> loops{};
  for (int i = 0; i < kCarWheels; ++i) {
    owned[i] = BuildControlLoop(i == kRearRight ? slower : scene, i);
    loops[i] = owned[i].get();
  }
  EXPECT_THROW((void)CarBrakingSession(*plant, loops, {}, scene.car, BuildRoad(scene), scene.run),
               std::invalid_argument);
}

}  // namespace
}  // namespace brakelab
