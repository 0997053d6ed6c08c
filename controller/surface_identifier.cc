#include "brakelab/controller/surface_identifier.h"

#include <algorithm>
#include <cmath>

#include "brakelab/controller/slip.h"
#include "brakelab/controller/validate.h"

namespace brakelab {

void ValidateSurfaceIdentifierDef(const SurfaceIdentifierDef& def) {
  RequirePositive(def.memory_s, "reference.memory_s");
  RequirePositive(def.filter_s, "reference.filter_s");
  RequireNonNegative(def.min_speed_mps, "reference.min_speed_mps");
  RequirePositive(def.wheel_inertia_kgm2, "controller.model_wheel_inertia_kgm2");
  RequirePositive(def.wheel_radius_m, "controller.model_wheel_radius_m");
  RequirePositive(def.slip_speed_floor_mps, "tire.slip_speed_floor_mps");
  if (def.normal_load_n.empty()) throw ConfigError("vehicle.mass_kg", "a normal load per wheel");
  for (double f : def.normal_load_n) RequirePositive(f, "vehicle.mass_kg");
}

SurfaceIdentifier::SurfaceIdentifier(const SurfaceIdentifierDef& def, int wheel,
                                     double initial_slip)
    : def_(def),
      fz_n_(def.normal_load_n.at(
          std::min<size_t>(static_cast<size_t>(wheel), def.normal_load_n.size() - 1))),
      initial_slip_(initial_slip),
      residual_(def.candidates.size(), 0.0) {
  ValidateSurfaceIdentifierDef(def);
  Reset();
}

void SurfaceIdentifier::Reset() {
  primed_ = false;
  std::fill(residual_.begin(), residual_.end(), 0.0);
  best_ = -1;
  slip_ = initial_slip_;
  mu_hat_ = slip_hat_ = 0.0;
}

double SurfaceIdentifier::Update(double brake_torque_nm, double omega_radps, double v_mps,
                                 double period_s) {
  if (!primed_) {
    primed_ = true;
    tb_f_ = brake_torque_nm;
    omega_f_ = omega_radps;
    v_f_ = v_mps;
    return slip_;
  }
  // Exact discretisation of 1/(τ s + 1) for a input held over the period.
  const double a = std::exp(-period_s / def_.filter_s);
  tb_f_ = brake_torque_nm + (tb_f_ - brake_torque_nm) * a;
  omega_f_ = omega_radps + (omega_f_ - omega_radps) * a;
  v_f_ = v_mps + (v_f_ - v_mps) * a;
  const double omega_dot = (omega_radps - omega_f_) / def_.filter_s;
  const double fx = (tb_f_ - def_.wheel_inertia_kgm2 * omega_dot) / def_.wheel_radius_m;
  mu_hat_ = fx / fz_n_;
  slip_hat_ = BrakingSlip(v_f_, omega_f_, def_.wheel_radius_m, def_.slip_speed_floor_mps);
  if (residual_.empty() || !(tb_f_ > 0.0 && v_f_ > def_.min_speed_mps && slip_hat_ > 0.0)) {
    return slip_;
  }
  const double rho = std::exp(-period_s / def_.memory_s);
  double best = 0.0;
  for (size_t p = 0; p < residual_.size(); ++p) {
    const double e = mu_hat_ - def_.candidates[p].mu(slip_hat_);
    residual_[p] = rho * residual_[p] + e * e;
    if (p == 0 || residual_[p] < best) {
      best = residual_[p];
      best_ = static_cast<int>(p);
    }
  }
  slip_ = def_.candidates[best_].optimal_slip;
  return slip_;
}

}  // namespace brakelab
