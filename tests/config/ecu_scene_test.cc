// The ECU's scene keys ([sensors], reference.type = "identified") and their runs end to end
// (docs/design.md §10).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "brakelab/config/scene_loader.h"
#include "brakelab/sim/car_run.h"
#include "brakelab/sim/run.h"
#include "brakelab/tests/support/refusal.h"
#include "brakelab/tests/support/scene_run.h"

namespace brakelab {
namespace {

Scene Load(const std::string& file, std::vector<std::string> sets = {}) {
  sets.push_back("sim.plant=\"analytic\"");
  return LoadScene(std::string(BRAKELAB_SOURCE_DIR) + "/scenes/" + file, sets);
}

TEST(EcuScene, KeepsTheOracleByDefault) {
  const Scene s = LoadSceneFromString("", "empty.toml");
  EXPECT_TRUE(s.run.sensors.oracle);
  EXPECT_EQ(s.run.sensors.wheel_teeth, 48);
}

TEST(EcuScene, RefusesTooFewTeethAtTheKey) {
  const SceneError e = testing::RefusalOf(
      [&] { LoadSceneFromString("[sensors]\noracle = false\nwheel_teeth = 2\n", "bad.toml"); }, "");
  EXPECT_EQ(std::string(e.what()),
            "bad.toml:3:15: sensors.wheel_teeth: expected an integer in [4, 1000]");
}

TEST(EcuScene, RefusesANonBooleanOracle) {
  const SceneError e =
      testing::RefusalOf([&] { LoadSceneFromString("[sensors]\noracle = 1\n", "bad.toml"); }, "");
  EXPECT_EQ(std::string(e.what()),
            "bad.toml:2:10: sensors.oracle: expected a boolean, got an integer");
}

TEST(EcuScene, RefusesANegativeMemoryAtTheKey) {
  const SceneError e = testing::RefusalOf(
      [&] {
        LoadSceneFromString("[reference]\ntype = \"identified\"\nmemory_s = -1.0\n", "bad.toml");
      },
      "");
  EXPECT_EQ(e.key(), "reference.memory_s");
  EXPECT_EQ(e.line(), 3);
}

TEST(EcuScene, FillsTheIdentifierWithTheNominalWheelAndItsReferenceKeys) {
  const Scene s = Load("ecu_identified_cobblestone_dry_20.toml",
                       {"reference.slip_max=0.45", "reference.memory_s=0.05"});
  const SurfaceIdentifierDef& id = s.run.reference.identifier;
  EXPECT_DOUBLE_EQ(id.wheel_inertia_kgm2, 0.715);  // controller.model_wheel_inertia_kgm2
  ASSERT_EQ(id.normal_load_n.size(), 1u);
  EXPECT_DOUBLE_EQ(id.normal_load_n[0], 342.0 * 9.8);
  EXPECT_DOUBLE_EQ(id.slip_max, 0.45);
  EXPECT_DOUBLE_EQ(id.memory_s, 0.05);
}

TEST(EcuScene, RefusesAnEmptySlipRangeAtTheKey) {
  const SceneError e = testing::RefusalOf(
      [&] {
        LoadSceneFromString("[reference]\ntype = \"identified\"\nslip_min = 0.3\nslip_max = 0.2\n",
                            "bad.toml");
      },
      "");
  EXPECT_EQ(e.key(), "reference.slip_max");
}

TEST(EcuScene, OracleSensorsGiveTheTrueSpeedInTheTrace) {
  const RunResult r = testing::RunQuarterCarScene(Load("ndo_dry_asphalt_20.toml"));
  for (const TraceRow& row : QuarterRows(r.trace)) EXPECT_EQ(row.v_est_mps, row.v_mps) << row.t_s;
}

// The speed estimator's claim (controller/speed_estimator.h): between re-anchorings its drift is
// bounded by B ≤ ε v̂ (sensors.release_error), so |v̂ − v| ≤ ε v plus the tone wheel's own
// error (a few cm/s) while the car is faster than the speed below which it stops releasing.
void ExpectWithinTheAcceptedSlipError(const Scene& s, const std::vector<double>& v,
                                      const std::vector<double>& v_hat,
                                      const std::vector<double>& t) {
  const double eps = s.run.sensors.release_error;
  for (size_t k = 0; k < v.size(); ++k) {
    if (v[k] < s.run.sensors.release_min_speed_mps) break;
    EXPECT_LE(std::abs(v_hat[k] - v[k]), eps * v[k] + 0.05) << t[k];
  }
}

TEST(EcuScene, TheEstimateOnIceStaysWithinTheSlipErrorItAccepts) {
  const Scene s = Load("ecu_sensors_ice_20.toml");
  const RunResult r = testing::RunQuarterCarScene(s);
  std::vector<double> v, v_hat, t;
  for (const TraceRow& row : QuarterRows(r.trace)) {
    v.push_back(row.v_mps);
    v_hat.push_back(row.v_est_mps);
    t.push_back(row.t_s);
  }
  ExpectWithinTheAcceptedSlipError(s, v, v_hat, t);
  EXPECT_FALSE(r.summary.wheel_locked);
}

TEST(EcuScene, NoisySensorsRepeatBitForBitAndDependOnTheSeed) {
  const std::vector<std::string> noisy = {"sim.max_time_s=2.0", "sensors.wheel_noise_radps=0.05"};
  std::vector<std::string> other = noisy;
  other.push_back("sensors.seed=2");
  const Scene a = Load("ecu_sensors_ice_20.toml", noisy),
              c = Load("ecu_sensors_ice_20.toml", other);
  EXPECT_EQ(HashTrace(testing::RunQuarterCarScene(a).trace),
            HashTrace(testing::RunQuarterCarScene(a).trace));
  EXPECT_NE(HashTrace(testing::RunQuarterCarScene(a).trace),
            HashTrace(testing::RunQuarterCarScene(c).trace));
}

TEST(EcuScene, TheTraceCarriesTheTrueOptimalSlip) {
  const RunResult r = testing::RunQuarterCarScene(Load("ecu_identified_mu_jump_dry_to_ice.toml"));
  EXPECT_NEAR(QuarterRows(r.trace).front().slip_opt_true, std::log(1.2801 * 23.99 / 0.52) / 23.99,
              1e-12);
  EXPECT_NEAR(QuarterRows(r.trace).back().slip_opt_true, std::log(0.05 * 306.39 / 0.001) / 306.39,
              1e-12);
}

TEST(EcuScene, TheIdentifiedReferenceFindsIceAfterTheMuJump) {
  // λd ends near ice's λ* (0.0315; the target sits at the plateau's knee, where the fitted
  // slope has fallen to κ a), never told the surface, from 0.3 s after reaching ice.
  const RunResult r = testing::RunQuarterCarScene(Load("ecu_identified_mu_jump_dry_to_ice.toml"));
  const double ice = std::log(0.05 * 306.39 / 0.001) / 306.39;
  double t_ice = -1.0;
  for (const TraceRow& row : QuarterRows(r.trace)) {
    if (t_ice < 0.0 && row.x_m >= 8.0) t_ice = row.t_s;
    if (t_ice >= 0.0 && row.t_s > t_ice + 0.3 && row.v_mps > 2.5) {
      EXPECT_NEAR(row.slip_ref, ice, 0.01) << row.t_s;
    }
  }
  EXPECT_LT(r.summary.distance_ratio, 1.06);
}

TEST(EcuScene, TheCarsIdentifierFollowsItsWheelsLoadsThroughThePitch) {
  // Dry asphalt from 10.9 m/s: the front loads grow by 60 % over the pitch's first swing, a
  // third of the stop. Read against the static loads, μ̂ rises at a steady slip, the fit takes
  // that for a curve past its peak, and λd falls to 0.06 (ratio 1.074); with the loads through
  // the pitch mode (controller/wheel_load_estimator.h) it stays near λ*.
  const Scene s =
      Load("car_dry_100kmh.toml",
           {"sensors.oracle=true", "reference.type=\"identified\"", "road.surface=\"dry_asphalt\"",
            "tire.theta=0.95", "vehicle.initial_speed_mps=10.9"});
  const RunResult r = testing::RunCarScene(s);
  EXPECT_FALSE(r.summary.wheel_locked);
  EXPECT_LE(r.summary.distance_ratio, 1.04);
}

TEST(EcuScene, TheCarsEstimateFromFourWheelSensorsStaysWithinTheSlipErrorItAccepts) {
  // Four 48-tooth wheels through their angle observers, no accelerometer: the production case.
  const Scene s = Load("car_dry_100kmh.toml", {"sensors.oracle=false"});
  const RunResult r = testing::RunCarScene(s);
  const std::vector<double> t = r.trace.ColumnValues("t_s"), v = r.trace.ColumnValues("v_mps"),
                            v_hat = r.trace.ColumnValues("v_est_mps");
  ASSERT_GT(t.size(), 100u);
  ExpectWithinTheAcceptedSlipError(s, v, v_hat, t);
  EXPECT_FALSE(r.summary.wheel_locked);
  EXPECT_NO_THROW(r.trace.Column("fl_slip_opt_true"));
}

TEST(EcuScene, TheToneWheelTuningHoldsSlipWithoutLockOnDryAsphalt) {
  // 48 teeth through the angle observer, the accelerometer's v̂, the identified λ* and the torque
  // hold below 2 m/s: no lock (docs/design.md §6) and the own-sensor target ratio ≤ 1.05.
  const RunResult r = testing::RunQuarterCarScene(Load("ecu_tonewheel_dry_asphalt_20.toml"));
  EXPECT_TRUE(r.summary.stopped);
  EXPECT_FALSE(r.summary.wheel_locked);
  EXPECT_LE(r.summary.distance_ratio, 1.05);
}

TEST(EcuScene, TheToneWheelTuningHoldsSlipThroughTheMuJump) {
  const RunResult r = testing::RunQuarterCarScene(Load("ecu_tonewheel_mu_jump_dry_to_ice.toml"));
  EXPECT_FALSE(r.summary.wheel_locked);
  EXPECT_LE(r.summary.distance_ratio, 1.06);
}

TEST(EcuScene, WithoutTheObserverTheSameTuningStopsFarLonger) {
  // The period reading alone (up to 1.5 edge intervals old) destabilises the 1 kHz loop: the
  // wheel cycles between lock and release instead of holding its slip.
  const double with =
      testing::RunQuarterCarScene(Load("ecu_tonewheel_dry_asphalt_20.toml")).summary.distance_ratio;
  const double without = testing::RunQuarterCarScene(
                             Load("ecu_tonewheel_dry_asphalt_20.toml", {"sensors.observer=false"}))
                             .summary.distance_ratio;
  EXPECT_GT(without, with + 0.1);
}

TEST(EcuScene, RefusesANonBooleanObserver) {
  const SceneError e = testing::RefusalOf(
      [&] { LoadSceneFromString("[sensors]\noracle = false\nobserver = 1\n", "bad.toml"); }, "");
  EXPECT_EQ(std::string(e.what()),
            "bad.toml:3:12: sensors.observer: expected a boolean, got an integer");
}

TEST(EcuScene, RefusesANonPositiveLockDurationAtTheKey) {
  try {
    LoadSceneFromString("[metrics]\nlock_min_duration_s = 0.0\n", "bad.toml");
    FAIL() << "accepted";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.key(), "metrics.lock_min_duration_s");
    EXPECT_EQ(e.line(), 2);
  }
}

TEST(EcuScene, ReadsTheLockRuleFromTheMetricsTable) {
  const Scene s = LoadSceneFromString(
      "[metrics]\nlock_min_speed_mps = 1.0\nlock_min_duration_s = 0.2\n", "m.toml");
  EXPECT_EQ(s.run.lock.min_speed_mps, 1.0);
  EXPECT_EQ(s.run.lock.min_duration_s, 0.2);
}

TEST(EcuScene, RefusesANegativeHoldSpeed) {
  const SceneError e = testing::RefusalOf(
      [&] {
        LoadSceneFromString("[controller]\ntype = \"absmc\"\nhold_speed_mps = -1.0\n", "bad.toml");
      },
      "");
  EXPECT_EQ(e.key(), "controller.hold_speed_mps");
}

TEST(EcuScene, RunsAnAngleObserverOnEveryWheelOfTheCar) {
  // The car's run loop hands each observer its own wheel's brake torque, after the strategy.
  const Scene s = Load("car_dry_100kmh.toml", {"sensors.oracle=false", "sensors.observer=true"});
  const RunResult r = testing::RunCarScene(s);
  EXPECT_TRUE(r.summary.stopped);
  EXPECT_FALSE(r.summary.wheel_locked);
  EXPECT_LT(r.summary.distance_ratio, 1.1);
}

}  // namespace
}  // namespace brakelab
