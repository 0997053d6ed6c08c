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
  RequireNonNegative(def.scale_prior, "reference.scale_prior");
  RequireInRange(def.switch_ratio, 0.0, 1.0, "reference.switch_ratio");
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
      cross_(def.candidates.size(), 0.0),
      model_sq_(def.candidates.size(), 0.0) {
  ValidateSurfaceIdentifierDef(def);
  Reset();
}

void SurfaceIdentifier::Reset() {
  primed_ = false;
  std::fill(cross_.begin(), cross_.end(), 0.0);
  std::fill(model_sq_.begin(), model_sq_.end(), 0.0);
  weight_ = mu_sq_ = 0.0;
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
  if (cross_.empty() || !(tb_f_ > 0.0 && v_f_ > def_.min_speed_mps && slip_hat_ > 0.0)) {
    return slip_;
  }
  const double rho = std::exp(-period_s / def_.memory_s);
  weight_ = rho * weight_ + 1.0;
  mu_sq_ = rho * mu_sq_ + mu_hat_ * mu_hat_;
  const double prior = def_.scale_prior * weight_;
  int arg = -1;
  double best = 0.0, current = 0.0;
  for (size_t p = 0; p < cross_.size(); ++p) {
    const double m = def_.candidates[p].mu(slip_hat_);
    cross_[p] = rho * cross_[p] + mu_hat_ * m;
    model_sq_[p] = rho * model_sq_[p] + m * m;
    // min over s of Σ ρ^j (μ̂ − s μ_p)² + prior (s − 1)²: s = (B + P)/(C + P).
    const double cost =
        mu_sq_ + prior - (cross_[p] + prior) * (cross_[p] + prior) / (model_sq_[p] + prior);
    if (arg < 0 || cost < best) {
      best = cost;
      arg = static_cast<int>(p);
    }
    if (static_cast<int>(p) == best_) current = cost;
  }
  // Hysteresis: a challenger replaces the current match only below switch_ratio times its cost.
  if (best_ < 0 || best < def_.switch_ratio * current) best_ = arg;
  slip_ = def_.candidates[best_].optimal_slip;
  return slip_;
}

}  // namespace brakelab
