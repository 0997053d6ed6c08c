// The controller's nominal quarter-car model of the slip dynamics (docs/design.md §3, corrected
// paper eqs. 9–13). It may differ from the plant: that difference is part of the lumped uncertainty
// D.
//
//   λ'' = F(x) θ + G(x) u + D,   x = (x1, x2) = (λ, λ'),  u = Tb'
//   F = 2 Fz μ(x1) x2 / (m v) − ((1 − x1)/m + R²/J) Fz μ'(x1) x2 / v      (paper eq. 12 prints
//   G = R / (J v)                                                         "− R²/J": sign slip)
//
// Derivation: λ' = [−(R²/J + (1−λ)/m) Fz μ θ + R Tb / J] / v from paper eqs. 1–3 and 5; one more
// time derivative with Fz' = 0 and v' = −Fz μ θ / m gives the two x2 terms of F and G u.
#ifndef BRAKELAB_CONTROLLER_NOMINAL_MODEL_H_
#define BRAKELAB_CONTROLLER_NOMINAL_MODEL_H_

#include <functional>

#include "brakelab/controller/slip.h"

namespace brakelab {

struct NominalModel {
  double mass_kg = 342.0;              // controller.model_mass_kg
  double wheel_inertia_kgm2 = 0.65;    // controller.model_wheel_inertia_kgm2
  double wheel_radius_m = 0.33;        // controller.model_wheel_radius_m
  double normal_load_n = 342.0 * 9.8;  // m g
  double slip_speed_floor_mps = kDefaultSlipSpeedFloorMps;
  // Nominal friction curve at θ = 1 and its slope (from controller.model_surface).
  std::function<double(double)> mu;
  std::function<double(double)> mu_slope;
};

void ValidateNominalModel(const NominalModel& model);  // throws ConfigError

struct SlipDynamics {
  double f = 0.0, g = 0.0;
};

// F and G at slip x1, slip rate x2 and speed v (v floored as in the slip definition).
SlipDynamics EvaluateSlipDynamics(const NominalModel& model, double x1, double x2, double v_mps);

}  // namespace brakelab

#endif  // BRAKELAB_CONTROLLER_NOMINAL_MODEL_H_
