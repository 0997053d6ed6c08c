// Proves the corrected slip dynamics (docs/design.md §3) against the analytic plant: λ'' measured
// on the plant equals F θ + G u with the corrected F, and not with the paper's printed sign.
#include <gtest/gtest.h>

#include <cmath>

#include "brakelab/controller/nominal_model.h"
#include "brakelab/tests/support/braking_fixture.h"

namespace brakelab {
namespace {

using testing::PresetRoad;

struct Residuals {
  double corrected = 0, paper = 0, scale = 0;
};

// Brake torque ramp Tb = 5000 t (u = 5000 N·m/s), exact slip sampled at h.
Residuals MeasureSlipAcceleration() {
  const double h = 1e-5, u = 5000.0;
  QuarterCarDef car;
  const Road road = PresetRoad("dry_asphalt", 0.9);
  AnalyticPlant plant(car, road, h);
  NominalModel m;
  auto tire = PresetRoad("dry_asphalt", 1.0);
  m.mu = [tire](double s) { return tire.TireAt(0).Mu(s); };
  m.mu_slope = [tire](double s) { return tire.TireAt(0).MuSlope(s); };
  std::vector<double> slip, v;
  for (int k = 0; k < 20000; ++k) {  // 0.2 s: slip rises from 0 to about 0.07
    const PlantState s = plant.State();
    slip.push_back(s.slip);
    v.push_back(s.v_mps);
    plant.Advance(u * (k + 0.5) * h);  // midpoint torque: Tb' = u exactly on average
  }
  Residuals r;
  const double j = m.wheel_inertia_kgm2, rad = m.wheel_radius_m, mass = m.mass_kg,
               fz = m.normal_load_n;
  for (size_t k = 100; k + 1 < slip.size(); k += 50) {
    const double x1 = slip[k], x2 = (slip[k + 1] - slip[k - 1]) / (2 * h);
    const double acc = (slip[k + 1] - 2 * slip[k] + slip[k - 1]) / (h * h);
    const SlipDynamics fg = EvaluateSlipDynamics(m, x1, x2, v[k]);
    // The paper's eq. 12 as printed: − R²/J inside the bracket.
    const double f_paper = 2 * fz * m.mu(x1) * x2 / (mass * v[k]) -
                           ((1 - x1) / mass - rad * rad / j) * fz * m.mu_slope(x1) * x2 / v[k];
    r.corrected += std::pow(acc - (0.9 * fg.f + fg.g * u), 2);
    r.paper += std::pow(acc - (0.9 * f_paper + fg.g * u), 2);
    r.scale += acc * acc;
  }
  return r;
}

TEST(SlipDynamics, CorrectedModelReproducesThePlantsSlipAcceleration) {
  const Residuals r = MeasureSlipAcceleration();
  EXPECT_LT(std::sqrt(r.corrected / r.scale), 1e-3);
}

TEST(SlipDynamics, ThePapersPrintedSignDoesNot) {
  const Residuals r = MeasureSlipAcceleration();
  EXPECT_GT(std::sqrt(r.paper / r.scale), 0.1);
}

}  // namespace
}  // namespace brakelab
