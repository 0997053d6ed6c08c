// The car that drives to a steady state before it brakes (scenes/car_iso7975_brake_in_turn.toml;
// docs/design.md §9, "Driving and steady state"): ISO 7975's steady turn reached before the
// brakes come on, the clutch open from the onset, a stop with no wheel locked, and every metric
// counted from the onset; the new keys' refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "brakelab/config/scene_loader.h"
#include "brakelab/sim/car_run.h"
#include "brakelab/tests/support/refusal.h"
#include "brakelab/tests/support/scene_run.h"

namespace brakelab {
namespace {

constexpr double kDeg = 180.0 / M_PI;

Scene Iso7975(const std::string& plant, std::vector<std::string> sets = {}) {
  sets.push_back("sim.plant=\"" + plant + "\"");
  return LoadScene(BRAKELAB_SOURCE_DIR "/scenes/car_iso7975_brake_in_turn.toml", sets);
}

class Iso7975OnBothPlants : public ::testing::TestWithParam<const char*> {};

// Measured: onset at 4.35 s (analytic) / 4.33 s (Bullet) with a_y 4.977 / 4.969 m/s² and
// v 22.355 / 22.356 m/s; a stop in 25.05 / 26.24 m, ratio 1.151 / 1.206, no wheel locked
// (scenes/README.md, "Driving and steady state").
TEST_P(Iso7975OnBothPlants, ReachesItsSteadyTurnBeforeBrakingThenStopsWithNoWheelLocked) {
  const Scene scene = Iso7975(GetParam());
  auto plant = BuildCarPlant(scene);
  const testing::CarLoops loops = testing::BuildCarLoops(scene);
  const Road road = BuildRoad(scene);
  CarBrakingSession session(*plant, loops.loops, BuildCarRunDef(scene), scene.car, road, scene.run);
  double first_brake_s = -1.0;
  bool drove = false;
  while (!session.done()) {
    session.Step();
    const CarState& s = session.state();
    bool braked = false;
    for (const CarWheelState& w : s.wheels) braked = braked || w.brake_torque_nm > 0.0;
    if (braked && first_brake_s < 0.0) first_brake_s = s.t_s;
    if (braked) {
      ASSERT_TRUE(session.braking()) << "t = " << s.t_s;
    }
    // Before the brakes the rear axle drives; from the onset the clutch is open.
    for (int i = 0; i < kCarWheels; ++i) {
      if (first_brake_s >= 0.0) {
        ASSERT_EQ(s.wheels[i].drive_torque_nm, 0.0) << "t = " << s.t_s;
      } else if (!IsFrontWheel(i)) {
        drove = drove || s.wheels[i].drive_torque_nm > 0.0;
      }
    }
  }
  const RunSummary& sum = session.result().summary;
  const RunSummary::BrakeOnset& on = sum.onset;
  ASSERT_TRUE(on.pre_braking);
  ASSERT_TRUE(on.reached);
  EXPECT_TRUE(drove);
  // The steady state: a_y within 2 % of 5 m/s², v within 0.1 % of √500, held for 2 s.
  EXPECT_NEAR(on.lateral_accel_mps2, 5.0, 0.02 * 5.0);
  EXPECT_NEAR(on.speed_mps, std::sqrt(500.0), 1e-3 * std::sqrt(500.0));
  EXPECT_GE(on.t_s, 2.0);
  EXPECT_NEAR(first_brake_s, on.t_s, 1.5e-3);  // the first step after the onset brakes
  // On the circle: the CG about R from its centre (0, R), heading along its tangent.
  EXPECT_NEAR(std::hypot(on.x_m, on.y_m - 100.0), 100.0, 0.5);
  EXPECT_NEAR(on.yaw_deg, std::atan2(on.y_m - 100.0, on.x_m) * kDeg + 90.0, 1.0);
  // Then it brakes to a stop with no wheel locked.
  ASSERT_TRUE(sum.stopped);
  EXPECT_FALSE(sum.wheel_locked);
  for (const WheelSummary& w : sum.wheels) EXPECT_FALSE(w.locked) << w.name;
  // Every metric from the onset: the stop's time, the ideal stop from the onset's speed along
  // its heading, the heading change and the yaw rate of the braking alone.
  const TraceTable& t = session.result().trace;
  EXPECT_NEAR(sum.stopping_time_s, t.at(t.rows() - 1, t.Column("t_s")) - on.t_s, 1e-12);
  EXPECT_LT(sum.stopping_time_s, 3.0);
  EXPECT_DOUBLE_EQ(sum.ideal_distance_m,
                   CarIdealStoppingDistance(scene.car, road, on.speed_mps, scene.run.stop_speed_mps,
                                            {on.x_m, on.y_m, on.yaw_deg / kDeg}));
  EXPECT_LT(sum.stopping_distance_m, 1.3 * sum.ideal_distance_m);
  EXPECT_NEAR(sum.heading_change_deg, t.at(t.rows() - 1, t.Column("yaw_deg")) - on.yaw_deg, 1e-9);
  // The lateral offset: to the left of the onset's heading line (the held steering turns left).
  const double x_end = t.at(t.rows() - 1, t.Column("x_m")),
               y_end = t.at(t.rows() - 1, t.Column("y_m"));
  const double psi0 = on.yaw_deg / kDeg;
  EXPECT_NEAR(sum.lateral_offset_m,
              -(x_end - on.x_m) * std::sin(psi0) + (y_end - on.y_m) * std::cos(psi0), 1e-9);
  EXPECT_GT(sum.lateral_offset_m, 0.0);
  EXPECT_GT(sum.heading_change_deg, 0.0);  // still turning left, less than before the onset
  EXPECT_LT(sum.heading_change_deg, 30.0);
}

INSTANTIATE_TEST_SUITE_P(Plants, Iso7975OnBothPlants, ::testing::Values("analytic", "bullet"));

// brake.start_s alone: the brakes come on at the first control instant at or after it.
TEST(BrakeStart, BrakesAtItsStartTimeAndCountsTheStopFromThere) {
  const Scene scene = Iso7975("analytic", {"brake.start_condition=\"time\"", "brake.start_s=1.5"});
  const RunResult r = testing::RunCarScene(scene);
  EXPECT_NEAR(r.summary.onset.t_s, 1.5, 1e-9);
  ASSERT_TRUE(r.summary.stopped);
  const TraceTable& t = r.trace;
  EXPECT_NEAR(r.summary.stopping_time_s, t.at(t.rows() - 1, t.Column("t_s")) - 1.5, 1e-9);
}

// A steady state that does not come by sim.max_time_s (which counts the drive too): no onset,
// no stop, no ratio, and nothing braked.
TEST(BrakeStart, EndsAtMaxTimeWithNoStopWhenTheSteadyStateNeverComes) {
  const RunResult r =
      testing::RunCarScene(Iso7975("analytic", {"brake.steady_hold_s=10", "sim.max_time_s=5"}));
  EXPECT_TRUE(r.summary.onset.pre_braking);
  EXPECT_FALSE(r.summary.onset.reached);
  EXPECT_FALSE(r.summary.stopped);
  EXPECT_EQ(r.summary.end_reason, "max_time");
  EXPECT_TRUE(std::isnan(r.summary.distance_ratio));
  EXPECT_EQ(r.summary.stopping_distance_m, 0.0);
  EXPECT_EQ(r.summary.peak_brake_torque_nm, 0.0);
  const TraceTable& t = r.trace;
  EXPECT_NEAR(t.at(t.rows() - 1, t.Column("t_s")), 5.0, 1e-9);
}

SceneError Refused(const std::string& text) {
  return testing::RefusalOf([&] { LoadSceneFromString(text, "bad.toml"); }, text);
}

TEST(DrivingKeys, AreRefusedAtTheirPositionWithWhatTheyExpect) {
  const std::string car = "[vehicle]\ntype = \"car\"\n";
  const SceneError drive = Refused(car + "[powertrain]\ndrive = \"fwd\"\n");
  EXPECT_EQ(drive.key(), "powertrain.drive");
  EXPECT_EQ(drive.line(), 4);
  EXPECT_EQ(Refused(car + "[powertrain]\nmax_torque_nm = 0\n").key(), "powertrain.max_torque_nm");
  EXPECT_EQ(Refused(car + "rolling_resistance_coefficient = 0.5\n").key(),
            "vehicle.rolling_resistance_coefficient");
  EXPECT_EQ(Refused(car + "drag_coefficient = -0.1\n").key(), "vehicle.drag_coefficient");
  const SceneError turn = Refused(car + "[driver]\ntype = \"steady_turn\"\n");
  EXPECT_EQ(turn.key(), "driver.turn_radius_m");
  EXPECT_NE(turn.message().find("exactly one of"), std::string::npos) << turn.message();
  const SceneError tol = Refused(car + "[brake]\nsteady_lateral_tolerance = 0\n");
  EXPECT_EQ(tol.key(), "brake.steady_lateral_tolerance");
  EXPECT_EQ(tol.line(), 4);
  EXPECT_EQ(tol.column(), 28);
  // The quarter car has no pre-braking phase.
  const SceneError quarter = Refused("[brake]\nstart_s = 1.0\n");
  EXPECT_EQ(quarter.key(), "brake.start_s");
  EXPECT_EQ(quarter.message(), "needs vehicle.type = \"car\"");
}

}  // namespace
}  // namespace brakelab
