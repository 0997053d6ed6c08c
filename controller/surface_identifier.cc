#include "brakelab/controller/surface_identifier.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "brakelab/controller/slip.h"
#include "brakelab/controller/validate.h"

namespace brakelab {
namespace {

constexpr double kSlipScale = 0.1;  // the size of the slips the fit sees
constexpr double kRidgeA = 1e-9;
constexpr double kRiseStep = 1.2;  // the slope-sign test's target, × λd
constexpr double kMuFloor = 0.02;  // μ-jump test: relative errors of μ below this are absolute

}  // namespace

void ValidateSurfaceIdentifierDef(const SurfaceIdentifierDef& def) {
  RequirePositive(def.memory_s, "reference.memory_s");
  RequirePositive(def.filter_s, "reference.filter_s");
  RequireNonNegative(def.min_speed_mps, "reference.min_speed_mps");
  RequireInRange(def.slip_min, 0.0, 1.0, "reference.slip_min");
  RequireInRange(def.slip_max, 0.0, 1.0, "reference.slip_max");
  if (!(def.slip_max > def.slip_min)) {
    throw ConfigError("reference.slip_max", "a value above reference.slip_min");
  }
  RequirePositive(def.slip_rate_ps, "reference.slip_rate_ps");
  RequireInRange(def.dither, 0.0, 0.5, "reference.dither");
  RequirePositive(def.dither_hz, "reference.dither_hz");
  RequirePositive(def.prior, "reference.prior");
  RequireNonNegative(def.flat_slope, "reference.flat_slope");
  RequireNonNegative(def.rise_slope, "reference.rise_slope");
  RequirePositive(def.jump_error, "reference.jump_error");
  if (def.jump_periods < 1) throw ConfigError("reference.jump_periods", "an integer >= 1");
  RequirePositive(def.wheel_inertia_kgm2, "controller.model_wheel_inertia_kgm2");
  RequirePositive(def.wheel_radius_m, "controller.model_wheel_radius_m");
  RequirePositive(def.slip_speed_floor_mps, "tire.slip_speed_floor_mps");
  if (def.normal_load_n.empty()) throw ConfigError("vehicle.mass_kg", "a normal load per wheel");
  for (double f : def.normal_load_n) RequirePositive(f, "vehicle.mass_kg");
}

double SurfaceIdentifier::Knee(double a, double b, double c) const {
  // Where the fitted slope a c e^(−c λ) − b falls to flat_slope · a: the peak on a curve that
  // falls after it, the start of the plateau on one that stays flat (ice).
  const double knee = std::max(b, 0.0) + def_.flat_slope * a;
  if (!(knee > 0.0)) return def_.slip_max;    // no fall in the data: the peak lies beyond them
  if (!(a * c > knee)) return def_.slip_min;  // falling from λ = 0
  return std::clamp(std::log(a * c / knee) / c, def_.slip_min, def_.slip_max);
}

SurfaceIdentifier::SurfaceIdentifier(const SurfaceIdentifierDef& def, int wheel,
                                     double initial_slip)
    : def_(def),
      fz_n_(def.normal_load_n.at(
          std::min<size_t>(static_cast<size_t>(wheel), def.normal_load_n.size() - 1))),
      initial_slip_(initial_slip) {
  ValidateSurfaceIdentifierDef(def);
  for (int k = 0; k < kShapes; ++k) {
    shape_[k] = kShapeMin * std::pow(kShapeMax / kShapeMin, k / (kShapes - 1.0));
  }
  Reset();
}

void SurfaceIdentifier::Reset() {
  primed_ = false;
  fit_.fill(Fit{});
  weight_ = y_sq_ = 0.0;
  local_ = Local{};
  best_ = -1;
  misses_ = 0;
  rise_wait_s_ = 0.0;
  peak_ = centre_ = slip_ = initial_slip_;
  phase_ = 0.0;
  mu_hat_ = slip_hat_ = 0.0;
}

double SurfaceIdentifier::Update(double brake_torque_nm, double omega_radps, double v_mps,
                                 double period_s) {
  const double lambda =
      BrakingSlip(v_mps, omega_radps, def_.wheel_radius_m, def_.slip_speed_floor_mps);
  if (!primed_) {
    primed_ = true;
    tb_f_ = brake_torque_nm;
    omega_f_ = omega_radps;
    lambda_f_ = lambda;
    for (int k = 0; k < kShapes; ++k) fit_[k].f1 = 1.0 - std::exp(-shape_[k] * lambda);
    return slip_;
  }
  // Exact discretisation of 1/(τ s + 1) for an input held over the period.
  const double a = std::exp(-period_s / def_.filter_s);
  auto filter = [a](double& f, double x) { f = x + (f - x) * a; };
  filter(tb_f_, brake_torque_nm);
  filter(omega_f_, omega_radps);
  filter(lambda_f_, lambda);
  for (int k = 0; k < kShapes; ++k) filter(fit_[k].f1, 1.0 - std::exp(-shape_[k] * lambda));
  // J ω' = R Fx − Tb (docs/design.md §2, eq. 1), through F: F[R Fx] = F[Tb] + J F[ω'].
  const double omega_dot = (omega_radps - omega_f_) / def_.filter_s;
  mu_hat_ = (tb_f_ + def_.wheel_inertia_kgm2 * omega_dot) / (def_.wheel_radius_m * fz_n_);
  slip_hat_ = lambda_f_;
  if (!(tb_f_ > 0.0 && v_mps > def_.min_speed_mps && lambda_f_ > 0.0)) return slip_;

  // A μ-jump: the last fit mispredicts μ̂ by more than jump_error (relative) for jump_periods
  // periods in a row. The old surface's data would outweigh the new one's for many T_mem (their
  // residuals are the size of the jump), so they are dropped.
  if (best_ >= 0 && weight_ * period_s > def_.memory_s) {
    const double predicted = fit_[best_].a * fit_[best_].f1 - fit_[best_].b * lambda_f_;
    const double scale = std::max({std::abs(predicted), std::abs(mu_hat_), kMuFloor});
    misses_ = std::abs(mu_hat_ - predicted) > def_.jump_error * scale ? misses_ + 1 : 0;
    if (misses_ >= def_.jump_periods) {
      for (Fit& f : fit_) f.s11 = f.s12 = f.s22 = f.r1 = f.r2 = 0.0;
      weight_ = y_sq_ = 0.0;
      local_ = Local{};
      misses_ = 0;
    }
  }
  const double rho = std::exp(-period_s / def_.memory_s);
  weight_ = rho * weight_ + 1.0;
  y_sq_ = rho * y_sq_ + mu_hat_ * mu_hat_;
  Local& l = local_;
  l.w = rho * l.w + 1.0;
  l.x = rho * l.x + lambda_f_;
  l.y = rho * l.y + mu_hat_;
  l.xx = rho * l.xx + lambda_f_ * lambda_f_;
  l.xy = rho * l.xy + lambda_f_ * mu_hat_;
  // The ridge on b, scaled by W (so its pull is the same whatever the memory) and by the size of
  // φ2 = −λ squared; a vanishing one on a keeps S + P positive definite before any data.
  const double ridge_b = def_.prior * weight_ * kSlipScale * kSlipScale;
  const double ridge_a = kRidgeA * weight_;
  std::array<double, kShapes> cost, target;
  int best = -1;
  for (int k = 0; k < kShapes; ++k) {
    Fit& f = fit_[k];
    const double p1 = f.f1, p2 = -lambda_f_;
    f.s11 = rho * f.s11 + p1 * p1;
    f.s12 = rho * f.s12 + p1 * p2;
    f.s22 = rho * f.s22 + p2 * p2;
    f.r1 = rho * f.r1 + p1 * mu_hat_;
    f.r2 = rho * f.r2 + p2 * mu_hat_;
    const double m11 = f.s11 + ridge_a, m22 = f.s22 + ridge_b, det = m11 * m22 - f.s12 * f.s12;
    f.a = (m22 * f.r1 - f.s12 * f.r2) / det;
    f.b = (m11 * f.r2 - f.s12 * f.r1) / det;
    cost[k] = y_sq_ - (f.a * f.r1 + f.b * f.r2);
    target[k] = Knee(f.a, f.b, shape_[k]);
    if (best < 0 || cost[k] < cost[best]) best = k;
  }
  best_ = best;
  // Between grid points: the vertex of the parabola through the three costs around the best,
  // so that λ̂* moves continuously as the data move the best c (a jump of one grid step would
  // be a step in λd).
  double peak = target[best];
  if (best > 0 && best < kShapes - 1) {
    const double lo = cost[best - 1], mid = cost[best], hi = cost[best + 1];
    const double curvature = lo - 2.0 * mid + hi;
    if (curvature > 0.0) {
      const double offset = std::clamp(0.5 * (lo - hi) / curvature, -0.5, 0.5);
      const int side = offset > 0.0 ? best + 1 : best - 1;
      peak += std::abs(offset) * (target[side] - target[best]);
    }
  }
  if (fit_[best].a > 0.0) peak_ = peak;  // else no rising curve in the data yet: keep the last
  // Slope-sign test: the local regression line of μ̂ on λ over the same memory. Where it still
  // rises steeply the peak lies above, whatever the fit says (a fit misled by a transient).
  // After a push the test waits T_mem, until the line is drawn through the new slip's data and
  // not through the sweep up to it (which rises by construction).
  const double var = l.xx - l.x * l.x / l.w;
  rise_wait_s_ = std::max(rise_wait_s_ - period_s, 0.0);
  if (var > 1e-12 * l.w && def_.rise_slope > 0.0 && rise_wait_s_ == 0.0) {
    const double slope = (l.xy - l.x * l.y / l.w) / var;
    if (slope > def_.rise_slope * l.y / l.w && peak_ < kRiseStep * centre_) {
      peak_ = std::min(kRiseStep * centre_, def_.slip_max);
      rise_wait_s_ = def_.memory_s;
    }
  }
  // λd's rate and dither fade out between twice the gate speed and the gate, so that λd is
  // steady when the updates stop (a controller that then holds its torque holds it there, on a
  // slip the data have shown).
  const double fade =
      def_.min_speed_mps > 0.0 ? std::clamp(v_mps / def_.min_speed_mps - 1.0, 0.0, 1.0) : 1.0;
  const double step = fade * def_.slip_rate_ps * period_s * centre_;
  centre_ += std::clamp(peak_ - centre_, -step, step);
  phase_ = std::fmod(phase_ + 2.0 * std::numbers::pi * def_.dither_hz * period_s,
                     2.0 * std::numbers::pi);
  slip_ = centre_ * (1.0 + fade * def_.dither * std::sin(phase_));
  return slip_;
}

}  // namespace brakelab
