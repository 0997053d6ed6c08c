// The identified slip reference (reference.type = "identified", docs/design.md §10) on surfaces
// it was never given: ABSMC + NDO on the quarter car (ndo_dry_asphalt_20.toml) from 10 to 40 m/s
// on a preset at θ in [0.5, 1], on a Burckhardt curve between two presets (custom c1..c3), or on
// a tabulated weighted mix of two preset curves, which is not of Burckhardt's shape. With oracle
// sensors every stop is within 3 % of the ideal one (distance ratio ≤ 1.03). Through the μ-jump
// scenes λd is within 0.02 of the new λ* 0.15 s after the jump and the ratio is ≤ 1.06. The car
// and the ECU's own sensors follow, each with the envelope measured for it.
// Seeded: the same draws every time, none of them a tuning case. BRAKELAB_IDENTIFIED_CASES=N
// runs N analytic cases instead of the CI size.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "brakelab/config/scene_loader.h"
#include "brakelab/tests/support/scene_run.h"
#include "brakelab/tire/burckhardt_tire.h"

namespace brakelab {
namespace {

const std::string kBase = std::string(BRAKELAB_SOURCE_DIR) + "/scenes/ndo_dry_asphalt_20.toml";
const std::string kCarBase = std::string(BRAKELAB_SOURCE_DIR) + "/scenes/car_dry_100kmh.toml";

struct Draw {
  std::vector<std::string> overrides;
  bool custom_coefficients = false;  // the base scene's road.surface is dropped
  std::string description;
};

std::string Set(const std::string& key, double value) {
  std::ostringstream os;
  os.precision(17);
  os << key << "=" << value;
  return os.str();
}

double Mu(const BurckhardtCoefficients& c, double slip) {
  return c.c1 * (1.0 - std::exp(-c.c2 * slip)) - c.c3 * slip;
}

// Case `i` cycles through a preset, a Burckhardt blend and a tabulated mix; v0 is uniform in
// [v_min, v_max] m/s.
Draw DrawCase(std::mt19937_64& rng, int i, double v_min = 10.0, double v_max = 40.0) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto& names = BurckhardtPresetNames();
  auto pick = [&] { return names[static_cast<size_t>(u(rng) * names.size()) % names.size()]; };
  Draw d;
  const double theta = 0.5 + 0.5 * u(rng), v0 = v_min + (v_max - v_min) * u(rng);
  d.overrides = {Set("tire.theta", theta), Set("vehicle.initial_speed_mps", v0),
                 "sim.max_time_s=200", "reference.type=\"identified\""};
  std::ostringstream os;
  os.precision(3);
  const std::string p = pick();
  std::string q = pick();
  while (q == p) q = pick();
  const double w = 0.15 + 0.7 * u(rng);
  const BurckhardtCoefficients a = *BurckhardtPreset(p), b = *BurckhardtPreset(q);
  switch (i % 3) {
    case 0:
      d.overrides.push_back("road.surface=\"" + p + "\"");
      os << p;
      break;
    case 1:
      d.custom_coefficients = true;
      d.overrides.push_back(Set("road.c1", w * a.c1 + (1.0 - w) * b.c1));
      d.overrides.push_back(
          Set("road.c2", std::exp(w * std::log(a.c2) + (1.0 - w) * std::log(b.c2))));
      d.overrides.push_back(Set("road.c3", w * a.c3 + (1.0 - w) * b.c3));
      os << "Burckhardt " << w << " " << p << " + " << 1.0 - w << " " << q;
      break;
    default: {
      // 80 slips, geometric from 0.002 so that ice's knee (1/c2 = 0.003) is resolved.
      std::ostringstream slip, mu;
      slip.precision(9);
      mu.precision(9);
      slip << "tire.slip=[0";
      mu << "tire.mu=[0";
      for (int k = 0; k < 80; ++k) {
        const double l = 0.002 * std::pow(500.0, k / 79.0);
        slip << "," << l;
        mu << "," << w * Mu(a, l) + (1.0 - w) * Mu(b, l);
      }
      d.overrides.push_back("tire.model=\"tabulated\"");
      d.overrides.push_back(slip.str() + "]");
      d.overrides.push_back(mu.str() + "]");
      os << "tabulated " << w << " " << p << " + " << 1.0 - w << " " << q;
    }
  }
  os << ", theta " << theta << ", " << v0 << " m/s";
  d.description = os.str();
  return d;
}

Scene LoadDraw(const Draw& d, const std::string& plant, const std::string& base = kBase,
               std::vector<std::string> extra = {}) {
  std::vector<std::string> o = d.overrides;
  o.push_back("sim.plant=\"" + plant + "\"");
  o.insert(o.end(), extra.begin(), extra.end());
  auto load = [&](const std::vector<std::string>& sets) {
    if (!d.custom_coefficients) return LoadScene(base, sets);
    std::string text = ReadSceneFile(base);
    const std::string line = "surface = \"dry_asphalt\"";
    text.erase(text.find(line), line.size());
    return LoadSceneFromString(text, base, sets);
  };
  try {
    return load(o);
  } catch (const SceneError& e) {
    // A blend of a grippy curve's c1 with ice's c2 can be stiffer than the base scene's explicit
    // wheel step allows, which the loader refuses at the road's key: that case runs at 10 µs.
    if (e.key().rfind("road.", 0) != 0 && e.key().rfind("tire.", 0) != 0) throw;
    o.push_back("sim.physics_step_s=1e-5");
    return load(o);
  }
}

int AnalyticCases(int ci_default = 30) {
  if (const char* n = std::getenv("BRAKELAB_IDENTIFIED_CASES")) return std::atoi(n);
  return ci_default;
}

enum class Vehicle { kQuarterCar, kCar };

// `cases` seeded draws of `vehicle` on `plant`: each stops, unlocked, within `bound` of the ideal
// stop. The quarter car is ndo_dry_asphalt_20.toml; the car car_dry_100kmh.toml (ABSMC + NDO per
// wheel, pitch, load transfer), its identifiers dividing by the loads the ECU estimates through
// the pitch (controller/wheel_load_estimator.h). `oracle` picks the sensors.
void ExpectStopsWithin(Vehicle vehicle, const std::string& plant, int cases, uint64_t seed,
                       bool oracle, double bound, double v_min = 10.0, double v_max = 40.0) {
  std::mt19937_64 rng(seed);
  const std::vector<std::string> sensors = {std::string("sensors.oracle=") +
                                            (oracle ? "true" : "false")};
  for (int i = 0; i < cases; ++i) {
    const Draw d = DrawCase(rng, i, v_min, v_max);
    SCOPED_TRACE(d.description);
    const RunResult r = vehicle == Vehicle::kCar
                            ? testing::RunCarScene(LoadDraw(d, plant, kCarBase, sensors))
                            : testing::RunQuarterCarScene(LoadDraw(d, plant, kBase, sensors));
    EXPECT_TRUE(r.summary.stopped);
    EXPECT_FALSE(r.summary.wheel_locked);
    EXPECT_LE(r.summary.distance_ratio, bound);
  }
}

TEST(IdentifiedReference, StopsWithinThreePercentOfTheIdealOnSurfacesItWasNeverGiven) {
  ExpectStopsWithin(Vehicle::kQuarterCar, "analytic", AnalyticCases(), 20240611, true, 1.03);
}

TEST(IdentifiedReference, StopsWithinThreePercentOfTheIdealOnTheBulletPlantToo) {
  ExpectStopsWithin(Vehicle::kQuarterCar, "bullet", 4, 77, true, 1.03);
}

TEST(IdentifiedReference, StopsTheCarWithinThreePercentOfTheIdealOnSurfacesItWasNeverGiven) {
  ExpectStopsWithin(Vehicle::kCar, "analytic", AnalyticCases(12), 20261220, true, 1.03);
}

// The Bullet car's worst of 90 draws with oracle sensors is 1.026 (scenes/README.md, "The ECU"):
// a brake torque set between two steps re-plans the coming substep, so it acts in the next solve
// as in the analytic plant. Before that it acted one step late, and the ECU's μ̂, read from a
// torque one step ahead of ω, fell as the dither raised the slip (worst 1.36).
TEST(IdentifiedReference, StopsTheCarWithinThreePercentOfTheIdealOnTheBulletPlant) {
  ExpectStopsWithin(Vehicle::kCar, "bullet", 4, 91, true, 1.03);
}

// On the ECU's own sensors (tone wheels through their observers, v̂ from the wheels alone) the
// measured envelope is 1.038 (quarter car) and 1.032 (car) over 210 draws of each, and 1.043 and
// 1.046 over the θ × speed grid's corners (scenes/README.md, "The ECU"): the ≤ 1.05 asked.
TEST(IdentifiedReference, HoldsTheQuarterCarUnlockedAndWithinFivePercentOnItsOwnSensors) {
  ExpectStopsWithin(Vehicle::kQuarterCar, "analytic", AnalyticCases(12), 5150, false, 1.05);
}

TEST(IdentifiedReference, HoldsTheQuarterCarOnBulletUnlockedAndWithinFivePercentOnItsOwnSensors) {
  ExpectStopsWithin(Vehicle::kQuarterCar, "bullet", 4, 6061, false, 1.05);
}

TEST(IdentifiedReference, HoldsTheCarUnlockedAndWithinFivePercentOnItsOwnSensors) {
  ExpectStopsWithin(Vehicle::kCar, "analytic", AnalyticCases(8), 8086, false, 1.05);
}

TEST(IdentifiedReference, HoldsTheCarOnBulletUnlockedAndWithinFivePercentOnItsOwnSensors) {
  ExpectStopsWithin(Vehicle::kCar, "bullet", 3, 4242, false, 1.05);
}

// Stops from 10–12 m/s, which random draws over 10–40 m/s seldom give: the brake onset is a
// large share of the stop, and the tone wheel's edges are 4 ms apart. Starting λd at 0.1, the
// onset's fit held dry cobblestone's wheels at a third of the peak slip (docs/design.md §10,
// "Surface identification").
TEST(IdentifiedReference, HoldsShortStopsWithinFivePercentOnItsOwnSensors) {
  ExpectStopsWithin(Vehicle::kQuarterCar, "analytic", AnalyticCases(9), 1012, false, 1.05, 10.0,
                    12.0);
  ExpectStopsWithin(Vehicle::kCar, "analytic", AnalyticCases(9), 1012, false, 1.05, 10.0, 12.0);
}

TEST(IdentifiedReference, FindsTheNewOptimalSlipWithin150MsOfAMuJump) {
  // From the first row on the new surface, |λd − λ*| ≤ 0.02 within 0.15 s; from then on, while
  // the slip estimate means something (v > 2.5 m/s), its RMS stays within 0.02 (the probing
  // dither and the fit's wander about a flat peak); the stop is within 6 % of the ideal.
  for (const char* file : {"ndo_mu_jump_dry_to_ice.toml", "ndo_mu_jump_ice_to_dry.toml"}) {
    SCOPED_TRACE(file);
    const Scene s = LoadScene(std::string(BRAKELAB_SOURCE_DIR) + "/scenes/" + file,
                              {"sim.plant=\"analytic\"", "reference.type=\"identified\""});
    const RunResult r = testing::RunQuarterCarScene(s);
    const double before = QuarterRows(r.trace).front().slip_opt_true;
    double t_jump = -1.0, t_found = -1.0, sum_sq = 0.0;
    int n = 0;
    for (const TraceRow& row : QuarterRows(r.trace)) {
      const double error = row.slip_ref - row.slip_opt_true;
      if (t_jump < 0.0 && row.slip_opt_true != before) t_jump = row.t_s;
      if (t_jump < 0.0 || row.v_mps <= 2.5) continue;
      if (t_found < 0.0 && std::abs(error) <= 0.02) t_found = row.t_s;
      if (row.t_s >= t_jump + 0.15) {
        sum_sq += error * error;
        ++n;
      }
    }
    ASSERT_GT(t_jump, 0.0);
    ASSERT_GT(n, 0);
    EXPECT_GE(t_found, t_jump);
    EXPECT_LE(t_found, t_jump + 0.15);
    EXPECT_LE(std::sqrt(sum_sq / n), 0.02);
    EXPECT_LE(r.summary.distance_ratio, 1.06);
  }
}

}  // namespace
}  // namespace brakelab
