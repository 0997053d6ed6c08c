// Randomised robustness (issue #5): 2000 random scenarios on the analytic plant and 200 on
// Bullet, over v0 1–60 m/s, θ 0.3–1.2, every surface, μ-jumps and every controller. Each run must
// end (stop or max_time), keep every physical value finite, keep |Fx| ≤ θ μmax Fz, and never spin
// the wheel backwards. Seeded: the same scenarios every time. Split into shards for ctest -j.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "brakelab/controller/absmc.h"
#include "brakelab/controller/basic_controllers.h"
#include "brakelab/plugin/core/run.h"
#include "brakelab/scenes/registry.h"
#include "brakelab/scenes/scene_loader.h"

namespace brakelab {
namespace {

const std::vector<std::string> kControllers = {"constant", "ramp", "lock",      "ndo",
                                               "rbf",      "none", "bang_bang", "pid"};

struct Scenario {
  Scene scene;
  std::string description;
};

Scenario Draw(std::mt19937_64& rng, PlantKind plant) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto& surfaces = BurckhardtPresetNames();
  auto pick = [&](const auto& v) { return v[static_cast<size_t>(u(rng) * v.size()) % v.size()]; };
  Scene s = LoadScene(BRAKELAB_SOURCE_DIR "/scenes/ecu_1khz.toml");  // the 1 kHz ABSMC tuning
  s = WithController(s, pick(kControllers));
  s.plant = plant;
  s.vehicle.initial_speed_mps = 1.0 + 59.0 * u(rng);
  s.theta = 0.3 + 0.9 * u(rng);
  s.road.clear();
  SurfaceSpec first;
  first.preset = pick(surfaces);
  s.road.push_back(first);
  if (u(rng) < 0.3) {  // μ-jump
    SurfaceSpec second;
    second.preset = pick(surfaces);
    second.start_m = 1.0 + 40.0 * u(rng);
    s.road.push_back(second);
  }
  const double torque_nm = 3000.0 * u(rng);
  s.controller.MutableParams<ConstantParams>("constant").torque_nm = torque_nm;
  s.controller.MutableParams<RampBrakeDef>("ramp").torque_nm = torque_nm;
  s.controller.MutableParams<RampBrakeDef>("ramp").rate_nmps = 1e3 + 1e5 * u(rng);
  s.vehicle.disturbance.amplitude_nm = u(rng) < 0.5 ? 0.0 : 100.0 * u(rng);
  s.run.max_time_s = 1.0 + 5.0 * u(rng);
  std::ostringstream d;
  d << s.controller.type << "/" << ObserverName(s.controller.Params<AbsmcDef>("absmc").observer)
    << " v0=" << s.vehicle.initial_speed_mps << " theta=" << s.theta << " " << first.preset
    << (s.road.size() > 1 ? " -> " + s.road[1].preset + " at " + std::to_string(s.road[1].start_m)
                          : std::string())
    << " max_time=" << s.run.max_time_s;
  return {s, d.str()};
}

void CheckRun(const Scenario& sc) {
  SCOPED_TRACE(sc.description);
  const Scene& s = sc.scene;
  const Road road = BuildRoad(s);
  auto plant = BuildPlant(s);
  auto loop = BuildControlLoop(s);
  RunResult r;
  ASSERT_NO_THROW(r = RunBraking(*plant, *loop, road, s.run));
  // Every run ends, by stopping or at max_time.
  EXPECT_TRUE(r.summary.stopped || std::abs(r.summary.stopping_time_s - s.run.max_time_s) < 1e-3);
  for (const TraceRow& row : r.trace) {
    for (double x : {row.t_s, row.x_m, row.v_mps, row.omega_radps, row.slip, row.slip_ref, row.mu,
                     row.fx_n, row.fz_n, row.brake_torque_nm}) {
      ASSERT_TRUE(std::isfinite(x)) << "t = " << row.t_s;
    }
    // |Fx| ≤ θ μmax Fz on the surface under the wheel (either side of a segment boundary: the
    // force of a step may come from the step before the wheel crossed it).
    double mu_max = road.TireAt(row.x_m).MuMax();
    mu_max = std::max(mu_max, road.TireAt(row.x_m - 0.05).MuMax());
    ASSERT_LE(std::abs(row.fx_n), mu_max * row.fz_n * (1 + 1e-9) + 1e-9) << "t = " << row.t_s;
    ASSERT_GE(row.omega_radps, -1e-6) << "wheel spins backwards at t = " << row.t_s;
  }
}

class Robustness : public ::testing::TestWithParam<int> {};

TEST_P(Robustness, AnalyticPlantSurvives250RandomScenarios) {
  std::mt19937_64 rng(1000 + GetParam());
  for (int i = 0; i < 250; ++i) CheckRun(Draw(rng, PlantKind::kAnalytic));
}

TEST_P(Robustness, BulletPlantSurvives25RandomScenarios) {
  std::mt19937_64 rng(2000 + GetParam());
  for (int i = 0; i < 25; ++i) CheckRun(Draw(rng, PlantKind::kBullet));
}

INSTANTIATE_TEST_SUITE_P(Shard, Robustness, ::testing::Range(0, 8));  // 8 × 250 and 8 × 25

}  // namespace
}  // namespace brakelab
