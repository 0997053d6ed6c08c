#include "brakelab/controller/nominal_model.h"

#include <algorithm>
#include <cmath>

#include "brakelab/common/config_error.h"

namespace brakelab {

void ValidateNominalModel(const NominalModel& m) {
  RequirePositive(m.mass_kg, "controller.model_mass_kg");
  RequirePositive(m.wheel_inertia_kgm2, "controller.model_wheel_inertia_kgm2");
  RequirePositive(m.wheel_radius_m, "controller.model_wheel_radius_m");
  RequirePositive(m.normal_load_n, "controller.model_mass_kg");
  RequirePositive(m.slip_speed_floor_mps, "tire.slip_speed_floor_mps");
  if (!m.mu || !m.mu_slope)
    throw ConfigError("controller.model_surface", "a nominal friction curve");
}

SlipDynamics EvaluateSlipDynamics(const NominalModel& m, double x1, double x2, double v_mps) {
  const double v = std::max(std::abs(v_mps), m.slip_speed_floor_mps);
  const double r = m.wheel_radius_m;
  const double fz = m.normal_load_n;
  const double mu = m.mu(x1), dmu = m.mu_slope(x1);
  SlipDynamics d;
  d.f = 2.0 * fz * mu * x2 / (m.mass_kg * v) -
        ((1.0 - x1) / m.mass_kg + r * r / m.wheel_inertia_kgm2) * fz * dmu * x2 / v;
  d.g = r / (m.wheel_inertia_kgm2 * v);
  return d;
}

}  // namespace brakelab
