// The car end to end through the scene format and the run loop (scenes/car_*.toml): both plants,
// the regulation distance, their agreement, split-μ yaw, steering with and without ABS, a sweep
// over car keys, and bit-identical parallel runs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "brakelab/app/commands.h"
#include "brakelab/app/parallel_runs.h"
#include "brakelab/app/sweep_command.h"
#include "brakelab/config/scene_loader.h"
#include "brakelab/sim/metrics.h"

namespace brakelab {
namespace {

namespace fs = std::filesystem;

Scene Car(const std::string& file, const std::string& plant, std::vector<std::string> sets = {}) {
  sets.push_back("sim.plant=\"" + plant + "\"");
  return LoadScene(BRAKELAB_SOURCE_DIR "/scenes/" + file, sets);
}

// The same scene with the oracle ECU (the true ω and hub speeds). The plants are compared under
// it: on its own sensors the ECU re-anchors v̂ by releasing one rear wheel at instants that
// depend on each plant's tyre forces, so a comparison would measure those instants.
Scene OracleCar(const std::string& file, const std::string& plant,
                std::vector<std::string> sets = {}) {
  sets.push_back("sensors.oracle=true");
  return Car(file, plant, std::move(sets));
}

double At(const RunResult& r, double t_s, const std::string& column) {
  const size_t t = r.trace.Column("t_s"), c = r.trace.Column(column);
  for (size_t i = 0; i < r.trace.rows(); ++i) {
    if (r.trace.at(i, t) >= t_s - 1e-9) return r.trace.at(i, c);
  }
  return r.trace.at(r.trace.rows() - 1, c);
}

class CarOnBothPlants : public ::testing::TestWithParam<const char*> {};

// FMVSS 135: from 100 km/h within 70 m; ABS: no wheel locked, within 10 % of the ideal stop.
// Measured: 35.69 m (Bullet), 35.71 m (analytic), ratio 1.062 / 1.063.
TEST_P(CarOnBothPlants, StopsFrom100KmhWithin70MetresWithNoWheelLocked) {
  const RunResult r = RunScene(Car("car_dry_100kmh.toml", GetParam()));
  ASSERT_TRUE(r.summary.stopped);
  EXPECT_LT(r.summary.stopping_distance_m, 70.0);
  EXPECT_LE(r.summary.distance_ratio, 1.10);
  EXPECT_FALSE(r.summary.wheel_locked);
  ASSERT_EQ(r.summary.wheels.size(), 4u);
  for (const WheelSummary& w : r.summary.wheels) EXPECT_FALSE(w.locked) << w.name;
  // Braking loads the front axle: every front wheel carries more than every rear one.
  EXPECT_GT(r.summary.wheels[kFrontLeft].mean_fz_n, r.summary.wheels[kRearLeft].mean_fz_n);
}

// Split-μ, every wheel locked: the dry (left) side drags harder, so the car yaws left, toward
// the high-μ side. Measured at 0.5 s: ψ = 10.1° (Bullet).
TEST_P(CarOnBothPlants, YawsTowardTheHighMuSideOnSplitMuWithEveryWheelLocked) {
  const RunResult r = RunScene(Car("car_split_mu_locked.toml", GetParam(), {"sim.max_time_s=0.5"}));
  EXPECT_GT(At(r, 0.5, "yaw_deg"), 2.0);
  EXPECT_GT(At(r, 0.5, "yaw_rate_degps"), 0.0);
}

// A symmetric car on a uniform road does not yaw (|ψ| < 1e-6 rad), with ABS on every wheel.
TEST_P(CarOnBothPlants, DoesNotYawWhenSymmetricOnAUniformRoad) {
  const RunResult r = RunScene(OracleCar("car_dry_100kmh.toml", GetParam()));
  EXPECT_LT(std::abs(r.summary.heading_change_deg) * M_PI / 180.0, 1e-6);
  EXPECT_LT(std::abs(r.summary.lateral_offset_m), 1e-6);
}

// On its own sensors the ECU releases one rear wheel at a time to re-anchor v̂: a brief yaw
// moment of one rear brake's force times half the track. It stays a few tenths of a degree
// (measured: −0.16° and 1.5 cm on both plants).
TEST_P(CarOnBothPlants, YawsOnlyTenthsOfADegreeFromItsSpeedReAnchoringReleases) {
  const RunResult r = RunScene(Car("car_dry_100kmh.toml", GetParam()));
  EXPECT_LT(std::abs(r.summary.heading_change_deg), 0.5);
  EXPECT_LT(std::abs(r.summary.lateral_offset_m), 0.05);
}

// A locked front axle cannot steer; ABS keeps the car steerable. Measured (Bullet): lateral
// offset 1.128 m and heading 6.1° with ABS, 0.000 m / 0.00° locked.
TEST_P(CarOnBothPlants, FollowsASineSteerWithAbsButNotLocked) {
  const RunResult abs = RunScene(Car("car_lane_change_abs_vs_locked.toml", GetParam()));
  const RunResult locked =
      RunScene(WithController(Car("car_lane_change_abs_vs_locked.toml", GetParam()), "lock"));
  EXPECT_GT(abs.summary.lateral_offset_m, 0.5);
  EXPECT_GT(abs.summary.max_yaw_rate_degps, 5.0);
  EXPECT_LT(std::abs(locked.summary.lateral_offset_m), 0.05);
  EXPECT_LT(locked.summary.max_yaw_rate_degps, 0.5);
}

// Split-μ, steering held by a lane-keeping driver: select-low on the rear keeps the car in its
// lane (|y| ≤ 1.75 m, ECE R13-H's lane), individual control spins it even with the driver.
// Measured: select_low_rear 0.89 m / −4.2° (Bullet), 0.52 m / 0.3° (analytic); individual 288°.
TEST_P(CarOnBothPlants, StaysInItsLaneOnSplitMuWithSelectLowAndTheLaneKeeper) {
  const RunResult low =
      RunScene(Car("car_split_mu.toml", GetParam(),
                   {"abs.strategy=\"select_low_rear\"", "driver.type=\"lane_keep\""}));
  EXPECT_LE(std::abs(low.summary.lateral_offset_m), 1.75);
  EXPECT_LT(std::abs(low.summary.heading_change_deg), 10.0);
  EXPECT_FALSE(low.summary.wheel_locked);
  const RunResult ind = RunScene(Car("car_split_mu.toml", GetParam(),
                                     {"abs.strategy=\"individual\"", "driver.type=\"lane_keep\""}));
  EXPECT_GT(std::abs(ind.summary.heading_change_deg), 90.0);
}

// Split-μ with the steering held straight and no driver (ISO 14512 open loop): the scene's own
// production strategy (modified_individual, front difference capped at 300 N·m) keeps the heading
// within 15°, individual control spins the car past 90°. Measured: 6.9° (Bullet), 6.8°
// (analytic), against 289° and 314°. 15° is twice the measurement, and a car that turns less
// than that in a 3 s stop has not left its heading's control: the spin threshold lies between caps
// of 600 and 800 N·m (docs/design.md §10, "Why the car spins").
TEST_P(CarOnBothPlants, KeepsItsHeadingOnSplitMuWithTheProductionStrategyButNotIndividually) {
  const RunResult prod = RunScene(Car("car_split_mu.toml", GetParam()));
  EXPECT_TRUE(prod.summary.stopped);
  EXPECT_LT(std::abs(prod.summary.heading_change_deg), 15.0);
  EXPECT_FALSE(prod.summary.wheel_locked);
  const RunResult ind =
      RunScene(Car("car_split_mu.toml", GetParam(), {"abs.strategy=\"individual\""}));
  EXPECT_GT(std::abs(ind.summary.heading_change_deg), 90.0);
}

// Select-low: the two rear brakes carry the same torque at every row of the trace.
TEST(CarRuns, HoldEqualRearTorquesUnderSelectLow) {
  const RunResult r = RunScene(Car("car_split_mu.toml", "analytic",
                                   {"abs.strategy=\"select_low_rear\"", "sim.max_time_s=1"}));
  const auto rl = r.trace.ColumnValues("rl_brake_torque_nm");
  const auto rr = r.trace.ColumnValues("rr_brake_torque_nm");
  ASSERT_GT(rl.size(), 100u);
  for (size_t i = 0; i < rl.size(); ++i) ASSERT_EQ(rl[i], rr[i]) << i;
}

INSTANTIATE_TEST_SUITE_P(Plants, CarOnBothPlants, ::testing::Values("bullet", "analytic"));

// Straight ABS braking: the Bullet car against the double-track reference within 1 %.
// Measured: 35.692 m against 35.712 m (5.7e-4).
TEST(CarPlants, AgreeOnStraightAbsBrakingWithinOnePercent) {
  const RunResult b = RunScene(OracleCar("car_dry_100kmh.toml", "bullet"));
  const RunResult a = RunScene(OracleCar("car_dry_100kmh.toml", "analytic"));
  EXPECT_NEAR(b.summary.stopping_distance_m / a.summary.stopping_distance_m, 1.0, 0.01);
  EXPECT_NEAR(b.summary.stopping_time_s / a.summary.stopping_time_s, 1.0, 0.01);
}

// The yaw response to a steer step (1° at 0.2 s, 20 m/s, no brake) within 5 % between the
// plants once it has settled (1.5 s).
TEST(CarPlants, AgreeOnTheYawRateAfterASteerStepWithinFivePercent) {
  const std::vector<std::string> sets = {"controller.type=\"constant\"",
                                         "controller.torque_nm=0",
                                         "vehicle.initial_speed_mps=20",
                                         "steering.type=\"step\"",
                                         "steering.angle_deg=1",
                                         "steering.start_s=0.2",
                                         "sim.max_time_s=1.5"};
  const RunResult b = RunScene(Car("car_dry_100kmh.toml", "bullet", sets));
  const RunResult a = RunScene(Car("car_dry_100kmh.toml", "analytic", sets));
  const double rb = At(b, 1.5, "yaw_rate_degps"), ra = At(a, 1.5, "yaw_rate_degps");
  ASSERT_GT(ra, 1.0);  // v δ / L = 20 · 0.01745 / 2.578 = 7.76 °/s
  EXPECT_NEAR(rb / ra, 1.0, 0.05) << rb << " vs " << ra;
}

// Both plants integrate the body (docs/design.md §9, "Body dynamics in the analytic plant"): an
// ABS stop on dry asphalt over CG heights 0.4-1.0 m. They agree on how it ends, on whether the rear
// lifts, on the peak pitch within 10 % (measured: the analytic 3.8-5.9 % higher) and on the time
// in the air within 0.3 s where both stop (measured: 0.557 against 0.801 s at 0.8 m, the widest).
// Left out: 0.7 m and 0.85 m, where a threshold falls within a few per cent (Bullet lifts its rear
// for 0.125 s at 0.7 m and pitches over at 0.85 m; the analytic car does neither: its body is
// linear in θ).
TEST(CarPlants, AgreeOnLiftOffPitchAndOverturningOverCgHeights) {
  for (double h : {0.4, 0.5, 0.6, 0.75, 0.8, 0.9, 1.0}) {
    SCOPED_TRACE("h = " + std::to_string(h));
    const std::vector<std::string> sets = {"vehicle.cg_height_m=" + std::to_string(h)};
    const RunSummary b = RunScene(OracleCar("car_dry_100kmh.toml", "bullet", sets)).summary;
    const RunSummary a = RunScene(OracleCar("car_dry_100kmh.toml", "analytic", sets)).summary;
    EXPECT_EQ(a.end_reason, b.end_reason);
    EXPECT_EQ(a.max_air_time_s > 0.0, b.max_air_time_s > 0.0);
    if (b.stopped) {  // an overturned run ends where it tipped: its air time is cut short
      EXPECT_NEAR(a.max_air_time_s, b.max_air_time_s, 0.3);
      EXPECT_NEAR(a.max_pitch_deg / b.max_pitch_deg, 1.0, 0.1);
      EXPECT_NEAR(a.stopping_distance_m / b.stopping_distance_m, 1.0, 0.01);
    }
  }
}

// A steady turn (2° at 20 m/s, no brake): the roll within 5 % (measured 5.56° against 5.50°).
TEST(CarPlants, AgreeOnTheRollOfASteadyTurnWithinFivePercent) {
  const std::vector<std::string> sets = {
      "controller.type=\"constant\"", "controller.torque_nm=0", "vehicle.initial_speed_mps=20",
      "steering.type=\"constant\"",   "steering.angle_deg=2",   "sim.max_time_s=3"};
  const RunSummary b = RunScene(Car("car_dry_100kmh.toml", "bullet", sets)).summary;
  const RunSummary a = RunScene(Car("car_dry_100kmh.toml", "analytic", sets)).summary;
  ASSERT_GT(b.max_roll_deg, 3.0);
  EXPECT_NEAR(a.max_roll_deg / b.max_roll_deg, 1.0, 0.05);
}

TEST(CarRuns, GiveBitIdenticalResultsInWorkerProcesses) {
  std::vector<Scene> scenes;
  for (const char* name : {"ndo", "lock"}) {
    scenes.push_back(
        WithController(Car("car_dry_100kmh.toml", "bullet", {"sim.max_time_s=1"}), name));
  }
  const auto one = RunScenes(scenes, 1), two = RunScenes(scenes, 2);
  for (size_t i = 0; i < scenes.size(); ++i) {
    std::string differs;
    EXPECT_TRUE(SameMetrics(one[i].summary, two[i].summary, &differs)) << differs;
    EXPECT_EQ(one[i].trace.columns, two[i].trace.columns);
    // Bit for bit (NaN columns included, so bytes, not ==).
    ASSERT_EQ(one[i].trace.values.size(), two[i].trace.values.size());
    EXPECT_EQ(0, std::memcmp(one[i].trace.values.data(), two[i].trace.values.data(),
                             one[i].trace.values.size() * sizeof(double)));
  }
}

TEST(CarRuns, WriteThePerWheelColumnsAndRecords) {
  const fs::path out = fs::temp_directory_path() / "brakelab_car_runs_test_out";
  fs::remove_all(out);
  RunOptions o;
  o.scene_path = BRAKELAB_SOURCE_DIR "/scenes/car_dry_100kmh.toml";
  o.plant = "analytic";
  o.out_dir = out.string();
  std::ostringstream so, se;
  ASSERT_EQ(RunCommand(o, so, se), kExitOk) << se.str();
  std::ifstream trace(out / "trace.csv");
  std::string header;
  std::getline(trace, header);
  for (const char* col : {"yaw_deg", "fl_slip", "fr_fy_n", "rl_fz_n", "rr_brake_torque_nm"}) {
    EXPECT_NE(header.find(col), std::string::npos) << col;
  }
  std::stringstream json;
  json << std::ifstream(out / "summary.json").rdbuf();
  EXPECT_NE(json.str().find("\"wheels\": [{\"name\": \"fl\""), std::string::npos);
  EXPECT_NE(json.str().find("\"heading_change_deg\": "), std::string::npos);
  EXPECT_NE(json.str().find("\"vehicle\": \"car\""), std::string::npos);
}

TEST(CarRuns, SweepOverACarKeyWithTheCarsColumns) {
  const fs::path d = fs::temp_directory_path() / "brakelab_car_sweep_test";
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream(d / "sweep.toml") << "base = \"" BRAKELAB_SOURCE_DIR
                                     "/scenes/car_dry_100kmh.toml\"\n[axes]\n"
                                     "\"vehicle.cg_height_m\" = [0.5, 0.6]\n";
  SweepOptions o;
  o.sweep_path = (d / "sweep.toml").string();
  o.out_dir = (d / "out").string();
  o.overrides = {"sim.plant=\"analytic\""};
  o.jobs = 2;
  std::ostringstream so, se;
  ASSERT_EQ(SweepCommand(o, so, se), kExitOk) << se.str();
  std::ifstream in(d / "out" / "results.csv");
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_NE(lines[0].find("lateral_offset_m"), std::string::npos) << lines[0];
  EXPECT_EQ(lines[1].substr(0, 9), "0,0.5,ok,");
  EXPECT_EQ(std::count(lines[1].begin(), lines[1].end(), ','),
            std::count(lines[0].begin(), lines[0].end(), ','));
}

}  // namespace
}  // namespace brakelab
