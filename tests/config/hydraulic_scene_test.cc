// Hydraulic brakes through the scene loader, on both plants and both vehicles
// (controller/README.md, "Hydraulic brakes").
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "brakelab/config/scene_loader.h"
#include "brakelab/controller/hydraulic_modulator.h"
#include "brakelab/tests/support/refusal.h"
#include "brakelab/tests/support/scene_run.h"

namespace brakelab {
namespace {

std::string Scene(const std::string& name) {
  return std::string(BRAKELAB_SOURCE_DIR) + "/scenes/" + name;
}

TEST(HydraulicScene, RefusesABadHydraulicValueAtItsPosition) {
  const std::string text = "[brake]\ntype = \"hydraulic\"\n[brake.hydraulic]\npad_mu = -0.4\n";
  const SceneError e = testing::RefusalOf([&] { LoadSceneFromString(text, "bad.toml"); }, text);
  EXPECT_EQ(std::string(e.what()),
            "bad.toml:4:10: brake.hydraulic.pad_mu: expected a finite number > 0");
}

TEST(HydraulicScene, RefusesAnUnknownBrakeTypeAndAnUnknownHydraulicKey) {
  const std::string type = "[brake]\ntype = \"pneumatic\"\n";
  const SceneError t = testing::RefusalOf([&] { LoadSceneFromString(type, "bad.toml"); }, type);
  EXPECT_EQ(t.key(), "brake.type");
  EXPECT_EQ(t.line(), 2);
  const std::string key = "[brake.hydraulic]\npad_muu = 0.4\n";
  const SceneError k = testing::RefusalOf([&] { LoadSceneFromString(key, "bad.toml"); }, key);
  EXPECT_EQ(k.key(), "brake.hydraulic.pad_muu");
  EXPECT_NE(std::string(k.what()).find("did you mean 'brake.hydraulic.pad_mu'?"),
            std::string::npos);
}

TEST(HydraulicScene, ReadsEachCalipersCompliance) {
  const std::string text =
      "[brake]\ntype = \"hydraulic\"\n[brake.hydraulic]\ncaliper_compliance_m3_per_pa = 2e-13\n"
      "rear_caliper_compliance_m3_per_pa = 1e-13\n";
  const brakelab::Scene s = LoadSceneFromString(text, "two.toml");
  EXPECT_EQ(s.brake.hydraulic.caliper_compliance_m3_per_pa, 2e-13);
  EXPECT_EQ(s.brake.hydraulic.rear_caliper_compliance_m3_per_pa, 1e-13);
}

TEST(HydraulicScene, TorqueBrakesStayTheDefaultWithoutPressureColumns) {
  const brakelab::Scene s = LoadScene(Scene("ecu_1khz.toml"), {"sim.plant=analytic"});
  EXPECT_EQ(s.brake.type, BrakeType::kTorque);
  EXPECT_FALSE(testing::RunQuarterCarScene(s).trace.HasColumn("pressure_pa"));
  for (const std::string& c : CarTraceColumns()) EXPECT_EQ(c.find("pressure"), std::string::npos);
}

// Every pair of trace rows one physics step apart changes the pressure within the valves' rate
// caps (controller/README.md, eq. H2); the trace is at the physics step, so this is every step.
void ExpectWithinRateLimits(const std::vector<double>& t, const std::vector<double>& p,
                            const std::string& what) {
  const HydraulicDef d;
  ASSERT_GT(t.size(), 100u) << what;
  double peak = 0.0;
  for (size_t i = 1; i < t.size(); ++i) {
    const double dt = t[i] - t[i - 1];
    ASSERT_LE(p[i] - p[i - 1], d.build_rate_pa_per_s * dt * (1.0 + 1e-9) + 1e-6) << what << i;
    ASSERT_GE(p[i] - p[i - 1], -d.dump_rate_pa_per_s * dt * (1.0 + 1e-9) - 1e-6) << what << i;
    ASSERT_LE(p[i], d.master_pressure_pa * (1.0 + 1e-12)) << what << i;
    peak = std::max(peak, p[i]);
  }
  EXPECT_GT(peak, 2e6) << what;  // it braked
}

TEST(HydraulicScene, QuarterCarPressureRespectsTheValveRatesOnBothPlants) {
  for (const char* plant : {"analytic", "bullet"}) {
    const brakelab::Scene s =
        LoadScene(Scene("ecu_1khz.toml"), {std::string("sim.plant=") + plant,
                                           "brake.type=\"hydraulic\"", "sim.output_period_s=1e-4"});
    const RunResult r = testing::RunQuarterCarScene(s);
    ASSERT_TRUE(r.trace.HasColumn("pressure_pa"));
    EXPECT_TRUE(r.summary.stopped);
    std::vector<double> t, p;
    for (const TraceRow& row : QuarterRows(r.trace)) {
      t.push_back(row.t_s);
      p.push_back(row.pressure_pa);
      ASSERT_TRUE(row.valve == -1.0 || row.valve == 0.0 || row.valve == 1.0);
    }
    ExpectWithinRateLimits(t, p, plant);
  }
}

TEST(HydraulicScene, CarPressureRespectsTheValveRatesOnBothPlantsAtEveryWheel) {
  for (const char* plant : {"analytic", "bullet"}) {
    const brakelab::Scene s =
        LoadScene(Scene("car_dry_100kmh.toml"),
                  {std::string("sim.plant=") + plant, "brake.type=\"hydraulic\""});
    const RunResult r = testing::RunCarScene(s);
    EXPECT_TRUE(r.summary.stopped);
    EXPECT_EQ(r.trace.columns, CarTraceColumns(true));
    const std::vector<double> t = r.trace.ColumnValues("t_s");
    for (const char* w : {"fl", "fr", "rl", "rr"}) {
      ExpectWithinRateLimits(t, r.trace.ColumnValues(std::string(w) + "_pressure_pa"),
                             std::string(plant) + " " + w);
    }
  }
}

// The summary's brake activity (sim/slip_metrics.h BrakeActivity): the rule-based ABS
// releases its brake several times a second and switches its valves in pulses (measured: 13.7 and
// 4.7 cycles/s, 158 and 150 switches/s on the quarter car and the car, analytic plant), while
// ABSMC + NDO on a torque brake modulates without releasing (0 and 0.7 cycles/s) and has no valves.
TEST(HydraulicScene, TheRuleBasedAbsCyclesItsBrakeAndPulsesItsValvesOnBothVehicles) {
  for (const bool car : {false, true}) {
    const auto s = LoadScene(Scene(car ? "car_rule_based_hydraulic_100kmh.toml"
                                       : "rule_based_hydraulic_dry_asphalt_20.toml"),
                             {"sim.plant=\"analytic\""});
    const RunResult r = car ? testing::RunCarScene(s) : testing::RunQuarterCarScene(s);
    SCOPED_TRACE(car ? "car" : "quarter car");
    EXPECT_TRUE(r.summary.stopped);
    EXPECT_FALSE(r.summary.wheel_locked);
    EXPECT_GT(r.summary.brake_cycles_per_s, 2.0);
    EXPECT_LT(r.summary.brake_cycles_per_s, 25.0);
    EXPECT_GT(r.summary.valve_switches_per_s, 50.0);
  }
}

TEST(HydraulicScene, AbsmcOnATorqueBrakeModulatesWithoutReleasesAndHasNoValves) {
  const RunResult r = testing::RunQuarterCarScene(
      LoadScene(Scene("ndo_dry_asphalt_20.toml"), {"sim.plant=\"analytic\""}));
  EXPECT_LT(r.summary.brake_cycles_per_s, 1.0);
  EXPECT_TRUE(std::isnan(r.summary.valve_switches_per_s));
}

}  // namespace
}  // namespace brakelab
