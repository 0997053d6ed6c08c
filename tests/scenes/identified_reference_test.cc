// The identified slip reference (reference.type = "identified", docs/design.md §10) on surfaces
// it was never given: ABSMC + NDO on the quarter car (ndo_dry_asphalt_20.toml) from 10 to 40 m/s
// on a preset at θ in [0.5, 1], on a Burckhardt curve between two presets (custom c1..c3), or on
// a tabulated weighted mix of two preset curves, which is not of Burckhardt's shape. With oracle
// sensors every stop is within 3 % of the ideal one (distance ratio ≤ 1.03). Through the μ-jump
// scenes λd is within 0.02 of the new λ* 0.15 s after the jump and the ratio is ≤ 1.06.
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

#include "brakelab/plugin/tire/burckhardt_tire.h"
#include "brakelab/scenes/scene_loader.h"
#include "brakelab/tests/support/scene_run.h"

namespace brakelab {
namespace {

const std::string kBase = std::string(BRAKELAB_SOURCE_DIR) + "/scenes/ndo_dry_asphalt_20.toml";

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

// Case `i` cycles through a preset, a Burckhardt blend and a tabulated mix.
Draw DrawCase(std::mt19937_64& rng, int i) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto& names = BurckhardtPresetNames();
  auto pick = [&] { return names[static_cast<size_t>(u(rng) * names.size()) % names.size()]; };
  Draw d;
  const double theta = 0.5 + 0.5 * u(rng), v0 = 10.0 + 30.0 * u(rng);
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

Scene LoadDraw(const Draw& d, const std::string& plant) {
  std::vector<std::string> o = d.overrides;
  o.push_back("sim.plant=\"" + plant + "\"");
  if (!d.custom_coefficients) return LoadScene(kBase, o);
  std::string text = ReadSceneFile(kBase);
  const std::string line = "surface = \"dry_asphalt\"";
  text.erase(text.find(line), line.size());
  return LoadSceneFromString(text, kBase, o);
}

int AnalyticCases() {
  if (const char* n = std::getenv("BRAKELAB_IDENTIFIED_CASES")) return std::atoi(n);
  return 30;
}

void ExpectWithinThreePercentOfTheIdealStop(const std::string& plant, int cases, uint64_t seed) {
  std::mt19937_64 rng(seed);
  for (int i = 0; i < cases; ++i) {
    const Draw d = DrawCase(rng, i);
    SCOPED_TRACE(d.description);
    const RunResult r = testing::RunQuarterCarScene(LoadDraw(d, plant));
    EXPECT_TRUE(r.summary.stopped);
    EXPECT_LE(r.summary.distance_ratio, 1.03);
  }
}

TEST(IdentifiedReference, StopsWithinThreePercentOfTheIdealOnSurfacesItWasNeverGiven) {
  ExpectWithinThreePercentOfTheIdealStop("analytic", AnalyticCases(), 20240611);
}

TEST(IdentifiedReference, StopsWithinThreePercentOfTheIdealOnTheBulletPlantToo) {
  ExpectWithinThreePercentOfTheIdealStop("bullet", 4, 77);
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
    const double before = r.trace.front().slip_opt_true;
    double t_jump = -1.0, t_found = -1.0, sum_sq = 0.0;
    int n = 0;
    for (const TraceRow& row : r.trace) {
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
