// The ECU on its own sensors with nothing but `sensors.oracle = false` set (docs/design.md §10,
// "Sensors and speed estimation"), on cases no scene uses: a preset at θ in [0.5, 1] from 10 to
// 40 m/s, on both vehicles and both plants, with the slip reference at the true λ*
// (`reference.type = "optimal"`, so that what is measured is the ECU's speed estimate, not the
// surface identification). Every stop holds its wheels out of lock above 15 km/h, stays within
// 5 % of the ideal stop, and keeps |v̂ − v| within the slip error the estimator accepts,
// ε v + 0.05 m/s, while the car is faster than the speed below which it stops re-anchoring.
// Half the quarter-car draws also carry an accelerometer with a bias up to its 0.5 m/s² bound
// and an ECU whose nominal mass is up to 4 % off. Seeded: the same draws every time.
// BRAKELAB_ECU_ENVELOPE_CASES=N runs N analytic cases per vehicle instead of the CI size.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "brakelab/config/registry.h"
#include "brakelab/config/scene.h"
#include "brakelab/config/scene_loader.h"
#include "brakelab/tests/support/scene_run.h"
#include "brakelab/tire/burckhardt_tire.h"

namespace brakelab {
namespace {

std::string Set(const std::string& key, double value) {
  std::ostringstream os;
  os.precision(17);
  os << key << "=" << value;
  return os.str();
}

int Cases(int ci_default) {
  const char* n = std::getenv("BRAKELAB_ECU_ENVELOPE_CASES");
  return n ? std::max(1, std::atoi(n)) : ci_default;
}

struct Draw {
  std::vector<std::string> sets;
  std::string description;
};

Draw DrawCase(std::mt19937_64& rng, bool car, bool perturb_ecu) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto& names = BurckhardtPresetNames();
  const std::string surface = names[static_cast<size_t>(u(rng) * names.size()) % names.size()];
  const double theta = 0.5 + 0.5 * u(rng), v0 = 10.0 + 30.0 * u(rng);
  Draw d;
  d.sets = {"sensors.oracle=false",   "reference.type=\"optimal\"",
            "sim.max_time_s=300",     "road.surface=\"" + surface + "\"",
            Set("tire.theta", theta), Set("vehicle.initial_speed_mps", v0)};
  std::ostringstream os;
  os.precision(3);
  os << surface << " θ " << theta << " from " << v0 << " m/s";
  if (perturb_ecu && !car) {
    const double bias = -0.5 + u(rng), mass = 342.0 * (0.96 + 0.08 * u(rng));
    d.sets.push_back("sensors.accelerometer=true");
    d.sets.push_back(Set("sensors.accel_bias_mps2", bias));
    d.sets.push_back("sensors.accel_noise_mps2=0.1");
    d.sets.push_back(Set("controller.model_mass_kg", mass));
    os << ", accelerometer bias " << bias << " m/s², nominal mass " << mass << " kg";
  }
  d.description = os.str();
  return d;
}

struct Outcome {
  RunSummary summary;
  std::vector<double> t, v, v_hat;
};

Outcome Run(const std::string& scene, const std::vector<std::string>& sets, bool car) {
  const Scene s = LoadScene(std::string(BRAKELAB_SOURCE_DIR) + "/scenes/" + scene, sets);
  Outcome o;
  if (car) {
    const RunResult r = testing::RunCarScene(s);
    o.summary = r.summary;
    o.t = r.trace.ColumnValues("t_s");
    o.v = r.trace.ColumnValues("v_mps");
    o.v_hat = r.trace.ColumnValues("v_est_mps");
  } else {
    const RunResult r = testing::RunQuarterCarScene(s);
    o.summary = r.summary;
    for (const TraceRow& row : QuarterRows(r.trace)) {
      o.t.push_back(row.t_s);
      o.v.push_back(row.v_mps);
      o.v_hat.push_back(row.v_est_mps);
    }
  }
  return o;
}

void ExpectTheEnvelope(const std::string& scene, bool car, const std::string& plant, int cases,
                       std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const SensorDef defaults;
  for (int i = 0; i < cases; ++i) {
    Draw d = DrawCase(rng, car, i % 2 == 1);
    d.sets.push_back("sim.plant=\"" + plant + "\"");
    SCOPED_TRACE(d.description);
    const Outcome o = Run(scene, d.sets, car);
    EXPECT_TRUE(o.summary.stopped);
    EXPECT_FALSE(o.summary.wheel_locked);
    EXPECT_LE(o.summary.distance_ratio, 1.05);
    double worst = -1e9;
    for (size_t k = 0; k < o.v.size() && o.v[k] > defaults.release_min_speed_mps; ++k) {
      worst =
          std::max(worst, std::abs(o.v_hat[k] - o.v[k]) - (defaults.release_error * o.v[k] + 0.05));
    }
    EXPECT_LE(worst, 0.0) << "|v̂ − v| beyond ε v + 0.05 m/s";
  }
}

TEST(EcuEnvelope, HoldsTheQuarterCarsWheelOutOfLockOnTheAnalyticPlant) {
  ExpectTheEnvelope("ndo_dry_asphalt_20.toml", false, "analytic", Cases(16), 20261);
}

TEST(EcuEnvelope, HoldsTheQuarterCarsWheelOutOfLockOnBullet) {
  ExpectTheEnvelope("ndo_dry_asphalt_20.toml", false, "bullet", 2, 20262);
}

TEST(EcuEnvelope, HoldsTheCarsWheelsOutOfLockOnTheAnalyticPlant) {
  ExpectTheEnvelope("car_dry_100kmh.toml", true, "analytic", Cases(8), 20263);
}

TEST(EcuEnvelope, HoldsTheCarsWheelsOutOfLockOnBullet) {
  ExpectTheEnvelope("car_dry_100kmh.toml", true, "bullet", 2, 20264);
}

// Every ABS in the registry that commands a torque (ABSMC with each observer, PID, bang-bang;
// not the rule-based ABS, which drives the valves and whose open cases controller/README.md
// lists), with nothing but the scene's `sensors.oracle = false`, on brakes of `brake_type`: no
// wheel locks above 15 km/h and every stop ends. `only_type` (if not empty) keeps the controllers
// of that controller.type. The draws come from ExpectTheEnvelope's generator, without its ECU
// perturbations (a preset at θ in [0.5, 1] from 10 to 40 m/s, the true λ* as reference).
// SCOPED_TRACE gives each case as `--set` arguments. `expected_controllers`: how many compare
// names that selects.
void ExpectEveryTorqueCommandingAbsUnlocked(const std::string& plant, const std::string& brake_type,
                                            const std::string& only_type, int expected_controllers,
                                            int cases, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  int checked = 0;
  for (const std::string& name : CompareNames()) {
    for (const bool car : {false, true}) {
      const std::string scene = car ? "car_dry_100kmh.toml" : "ndo_dry_asphalt_20.toml";
      const Scene base = WithController(
          LoadScene(std::string(BRAKELAB_SOURCE_DIR) + "/scenes/" + scene, {}), name);
      const std::unique_ptr<ControlLoop> loop = BuildControlLoop(base);
      if (!loop->controller().IsAbs() || loop->controller().Valves()) continue;
      if (!only_type.empty() && base.controller.type != only_type) continue;
      for (int i = 0; i < cases; ++i) {
        Draw d = DrawCase(rng, car, false);
        d.sets.push_back("sim.plant=\"" + plant + "\"");
        d.sets.push_back("brake.type=\"" + brake_type + "\"");
        d.sets.push_back("controller.type=\"" + base.controller.type + "\"");
        if (base.controller.type == "absmc")
          d.sets.push_back("controller.observer=\"" + name + "\"");
        std::string sets;  // the whole case, to rerun it with `brakelab run --set`
        for (const std::string& set : d.sets) sets += " --set '" + set + "'";
        SCOPED_TRACE(name + (car ? " on the car: " : " on the quarter car: ") + d.description +
                     ":" + sets);
        const Outcome o = Run(scene, d.sets, car);
        EXPECT_TRUE(o.summary.stopped);
        EXPECT_FALSE(o.summary.wheel_locked);
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, expected_controllers * 2 * cases);  // both vehicles
}

TEST(EcuEnvelope, HoldsEveryTorqueCommandingAbsOutOfLockOnTheAnalyticPlant) {
  ExpectEveryTorqueCommandingAbsUnlocked("analytic", "torque", "", 5, Cases(3), 20267);
}

TEST(EcuEnvelope, HoldsEveryTorqueCommandingAbsOutOfLockOnBullet) {
  ExpectEveryTorqueCommandingAbsUnlocked("bullet", "torque", "", 5, 1, 20268);
}

// The hydraulic brake lags its command (3 ms dead times, rate caps, an exponential dump): the
// ABSMC's command once wound up hundreds of N·m ahead of the caliper and locked 8 of 30 draws
// with oracle sensors (brake_controller.h, kMaxCommandLeadNm). PID and bang-bang still lock there
// on some draws (controller/README.md, "Baselines").
TEST(EcuEnvelope, HoldsTheAbsmcOutOfLockOnHydraulicBrakesOnTheAnalyticPlant) {
  ExpectEveryTorqueCommandingAbsUnlocked("analytic", "hydraulic", "absmc", 3, Cases(3), 20269);
}

TEST(EcuEnvelope, HoldsTheAbsmcOutOfLockOnHydraulicBrakesOnBullet) {
  ExpectEveryTorqueCommandingAbsUnlocked("bullet", "hydraulic", "absmc", 3, 1, 20270);
}

// The longest span, after the first 50 ms, over which the car rolled faster than `stop_mps`
// with all four brakes released [s].
double LongestCoastWithEveryBrakeReleased(const RunResult& r, double stop_mps) {
  const std::vector<double> t = r.trace.ColumnValues("t_s"), v = r.trace.ColumnValues("v_mps");
  std::vector<std::vector<double>> torque;
  for (std::string_view w : kCarWheelNames) {
    torque.push_back(r.trace.ColumnValues(std::string(w) + "_brake_torque_nm"));
  }
  double longest = 0.0, start = -1.0;
  for (size_t k = 0; k < t.size(); ++k) {
    bool released = t[k] > 0.05 && v[k] > stop_mps;
    for (const std::vector<double>& tb : torque) released = released && tb[k] == 0.0;
    if (released && start < 0.0) start = t[k];
    if (start >= 0.0) longest = std::max(longest, t[k] - start);
    if (!released) start = -1.0;
  }
  return longest;
}

void ExpectNoCoastOnSplitMu(const std::string& plant, int cases, std::uint64_t seed) {
  // Two different presets left and right, θ in [0.5, 1], 10 to 40 m/s, the CG 0.45 to 0.7 m
  // high, no steering: the car yaws, often far, and its longitudinal speed then falls faster
  // than the tyre forces explain. An ECU whose v̂ stays high releases every brake; it must take
  // the free wheels' speed again within the time any road needs to spin an unbraked wheel up
  // (speed_estimator.cc, kMinMuSlope: 0.47 s for this car's rear wheel at 40 m/s) plus the
  // brake's ramp.
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto& names = BurckhardtPresetNames();
  for (int i = 0; i < cases; ++i) {
    const size_t a = static_cast<size_t>(u(rng) * names.size()) % names.size();
    const size_t b = (a + 1 + static_cast<size_t>(u(rng) * (names.size() - 1))) % names.size();
    const double theta = 0.5 + 0.5 * u(rng), v0 = 10.0 + 30.0 * u(rng), h = 0.45 + 0.25 * u(rng);
    const std::vector<std::string> sets = {"sim.plant=\"" + plant + "\"",
                                           "sim.max_time_s=20",
                                           "road.surface=\"" + names[a] + "\"",
                                           "road.right_surface=\"" + names[a] + "\"",
                                           "road.left_surface=\"" + names[b] + "\"",
                                           Set("tire.theta", theta),
                                           Set("vehicle.initial_speed_mps", v0),
                                           Set("vehicle.cg_height_m", h)};
    std::ostringstream os;
    os.precision(3);
    os << names[b] << " left, " << names[a] << " right, θ " << theta << " from " << v0
       << " m/s, CG " << h << " m";
    SCOPED_TRACE(os.str());
    const Scene s =
        LoadScene(std::string(BRAKELAB_SOURCE_DIR) + "/scenes/car_dry_100kmh.toml", sets);
    ASSERT_FALSE(s.run.sensors.oracle);
    const double coast_s =
        LongestCoastWithEveryBrakeReleased(testing::RunCarScene(s), s.run.stop_speed_mps);
    // BRAKELAB_ECU_ENVELOPE_VERBOSE=1 prints each draw's longest coast (docs/design.md §10).
    if (std::getenv("BRAKELAB_ECU_ENVELOPE_VERBOSE")) {
      std::printf("coast %.3f s: %s\n", coast_s, os.str().c_str());
    }
    EXPECT_LE(coast_s, 0.6);
  }
}

TEST(EcuEnvelope, NeverLeavesTheCarCoastingWithEveryBrakeReleasedOnSplitMuOnTheAnalyticPlant) {
  ExpectNoCoastOnSplitMu("analytic", Cases(8), 20265);
}

TEST(EcuEnvelope, NeverLeavesTheCarCoastingWithEveryBrakeReleasedOnSplitMuOnBullet) {
  ExpectNoCoastOnSplitMu("bullet", 2, 20266);
}

}  // namespace
}  // namespace brakelab
