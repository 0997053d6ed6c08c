#include "brakelab/controller/surface_identifier.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "brakelab/common/config_error.h"
#include "brakelab/controller/slip.h"

namespace brakelab {
namespace {

constexpr double kSlipScale = 0.1;  // the size of the slips the fit sees
constexpr double kRidgeA = 1e-9;
constexpr double kRiseStep = 1.2;  // the slope-sign test's target, × λd
constexpr double kMuFloor = 0.02;  // μ-jump test: relative errors of μ below this are absolute
// The fit's third parameter, e = J_nominal − J, the ECU's error in the wheel's inertia: a ridge
// toward 0 of (σy / σe)² per unit of W, σe = kInertiaUncertainty J_nominal, σy = kMuNoise (μ̂'s
// noise). The prior is weak: the dither's swings of ω' fix e within a few T_mem, and a nominal J
// off by 10 % otherwise puts a μ̂ error in quadrature with the dither's slip, of the size of the
// curve's own swing near the peak, which biases λ̂* (0.6 % of stopping distance, median, on the
// quarter car).
constexpr double kInertiaUncertainty = 2.0;
constexpr double kMuNoise = 0.001;
constexpr double kLocalSpread = 0.2;  // the slope-sign test's widest steady spread of λ, × λd
constexpr double kRiseFit = 0.5;      // the slope-sign test's least r² of its line
constexpr double kHoldFilterSpans = 3.0;  // a hold lasts this many filter τ past its end
// Below the gate λd holds its centre's exponential mean, of time constant this many T_mem.
constexpr double kSettleMemories = 2.5;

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
  if (!(def.start_slip >= def.slip_min && def.start_slip <= def.slip_max)) {
    throw ConfigError("reference.start_slip",
                      "a value in [reference.slip_min, reference.slip_max]");
  }
  RequirePositive(def.slip_rate_ps, "reference.slip_rate_ps");
  RequireInRange(def.dither, 0.0, 0.5, "reference.dither");
  RequirePositive(def.dither_hz, "reference.dither_hz");
  RequirePositive(def.prior, "reference.prior");
  ValidateWheelLoadDef(def.load_transfer, def.normal_load_n);
  RequireNonNegative(def.flat_slope, "reference.flat_slope");
  RequireNonNegative(def.rise_slope, "reference.rise_slope");
  RequirePositive(def.jump_error, "reference.jump_error");
  if (def.wheel_teeth < 0) {
    throw ConfigError("sensors.wheel_teeth", "an integer >= 0 (0: oracle sensors)");
  }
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

SurfaceIdentifier::SurfaceIdentifier(const SurfaceIdentifierDef& def, int wheel)
    : def_(def),
      static_fz_n_(def.normal_load_n.at(
          std::min<size_t>(static_cast<size_t>(wheel), def.normal_load_n.size() - 1))) {
  ValidateSurfaceIdentifierDef(def);
  gate_mps_ = def.min_speed_mps;
  if (def.wheel_teeth > 0) {
    // kEdgesPerMemory edges in T_mem: ω = 2π kEdgesPerMemory / (N T_mem), at λ = 0.3.
    const double omega =
        2.0 * std::numbers::pi * kEdgesPerMemory / (def.wheel_teeth * def.memory_s);
    gate_mps_ = std::max(gate_mps_, omega * def.wheel_radius_m / (1.0 - 0.3));
  }
  for (int k = 0; k < kShapes; ++k) {
    shape_[k] = kShapeMin * std::pow(kShapeMax / kShapeMin, k / (kShapes - 1.0));
  }
  Reset();
}

void SurfaceIdentifier::Reset() {
  primed_ = false;
  fz_n_ = static_fz_n_;
  fit_.fill(Fit{});
  y_sq_ = samples_ = 0.0;
  local_ = Local{};
  best_ = -1;
  misses_ = 0;
  rise_wait_s_ = rise_floor_ = hold_left_s_ = 0.0;
  peak_ = centre_ = slip_ = def_.start_slip;
  settled_sum_ = settled_weight_ = 0.0;
  reached_ = 0.0;
  phase_ = 0.0;
  mu_hat_ = slip_hat_ = 0.0;
}

double SurfaceIdentifier::Update(double brake_torque_nm, double omega_radps, double v_mps,
                                 double period_s, bool held) {
  const double lambda =
      BrakingSlip(v_mps, omega_radps, def_.wheel_radius_m, def_.slip_speed_floor_mps);
  if (!primed_) {
    // The first call (at brake onset) gives the end of a period whose start it has not seen: the
    // filters start from the wheel rolling free before it (no torque, no slip, steady), so that
    // both sides of μ = φᵀ(a, b) leave the same state together.
    primed_ = true;
    tb_f_ = omega_dot_f_ = lambda_f_ = 0.0;
    omega_prev_ = omega_radps;
    lambda_prev_ = lambda;
    for (int k = 0; k < kShapes; ++k) {
      fit_[k].f1 = 0.0;
      fit_[k].g_prev = 1.0 - std::exp(-shape_[k] * lambda);
    }
    return slip_;
  }
  // Exact discretisation of 1/(τ s + 1) for an input held over the period. Each input is the
  // period's mean, so that the wheel-spin equation holds between them exactly:
  // R mean(Fx) = mean(Tb) + J (ω_k − ω_{k−1}) / Ts. The mean Tb is the caller's; ω' is constant
  // over a period whose Tb and Fx are; the regressors' means are their trapezoids. (Filtering ω
  // as if it were held at its end value would read F[ω'] low by 1 − (Ts/τ) e^(−Ts/τ)/(1 −
  // e^(−Ts/τ)), 10 % at Ts/τ = 0.2, and put that share of J ω' into μ̂ while the torque ramps.)
  const double a = std::exp(-period_s / def_.filter_s);
  auto filter = [a](double& f, double x) { f = x + (f - x) * a; };
  filter(tb_f_, brake_torque_nm);
  filter(omega_dot_f_, (omega_radps - omega_prev_) / period_s);
  omega_prev_ = omega_radps;
  filter(lambda_f_, 0.5 * (lambda + lambda_prev_));
  lambda_prev_ = lambda;
  for (int k = 0; k < kShapes; ++k) {
    const double g = 1.0 - std::exp(-shape_[k] * lambda);
    filter(fit_[k].f1, 0.5 * (g + fit_[k].g_prev));
    fit_[k].g_prev = g;
  }
  // J ω' = R Fx − Tb (docs/design.md §2, eq. 1), through F: F[R Fx] = F[Tb] + J F[ω'].
  mu_hat_ = (tb_f_ + def_.wheel_inertia_kgm2 * omega_dot_f_) / (def_.wheel_radius_m * fz_n_);
  slip_hat_ = lambda_f_;
  // A held period's transient stays in the filters for a few τ after it: so does the hold.
  if (held) hold_left_s_ = kHoldFilterSpans * def_.filter_s;
  if (hold_left_s_ > 0.0) {
    hold_left_s_ = std::max(hold_left_s_ - (held ? 0.0 : period_s), 0.0);
    return slip_;
  }
  if (v_mps <= gate_mps_ && samples_ > 0.0) {
    // Below the gate λd goes to its centre's exponential mean (settled_) and stays there: the data
    // said that much, and a momentary wander of the fit, at the moment the updates stop, would
    // otherwise be held to the stop.
    const double step = def_.slip_rate_ps * period_s * centre_;
    const double settled = settled_weight_ > 0.0 ? settled_sum_ / settled_weight_ : centre_;
    centre_ += std::clamp(settled - centre_, -step, step);
    slip_ = centre_;
    return slip_;
  }
  if (!(tb_f_ > 0.0 && v_mps > gate_mps_ && lambda_f_ > 0.0)) return slip_;

  // The inertia regressor: μ̂ = μ + e ω'/(R F̂z), e = J_nominal − J. A nominal J off by 10 % puts
  // a tenth of J ω' into μ̂, in step with the wheel's deceleration and so with the slip's swings
  // (docs/design.md §10, "Surface identification").
  const double p3 = omega_dot_f_ / (def_.wheel_radius_m * fz_n_);

  // A μ-jump: the last fit mispredicts μ̂ by more than jump_error (relative) for jump_periods
  // periods in a row. The old surface's data would outweigh the new one's for many T_mem (their
  // residuals are the size of the jump), so they are dropped.
  if (best_ >= 0 && samples_ * period_s > def_.memory_s) {
    const Fit& f = fit_[best_];
    const double predicted = f.a * f.f1 - f.b * lambda_f_ + f.e * p3;
    const double scale = std::max({std::abs(predicted), std::abs(mu_hat_), kMuFloor});
    misses_ = std::abs(mu_hat_ - predicted) > def_.jump_error * scale ? misses_ + 1 : 0;
    if (misses_ >= def_.jump_periods) {
      for (Fit& g : fit_) {
        g.s11 = g.s12 = g.s13 = g.s22 = g.s23 = g.s33 = g.r1 = g.r2 = g.r3 = 0.0;
      }
      y_sq_ = samples_ = 0.0;
      local_ = Local{};
      misses_ = 0;
      rise_floor_ = 0.0;
      // The old surface's λd is no mean to hold on the new one.
      settled_sum_ = settled_weight_ = 0.0;
    }
  }
  // μ̂ less the last fit's inertia term: what the local line reads.
  const double mu_local = mu_hat_ - (best_ >= 0 ? fit_[best_].e * p3 : 0.0);
  const double rho = std::exp(-period_s / def_.memory_s);
  // Each sample weighs by how far μ̂ is the tyre's torque and not the wheel's inertia: where
  // J ω' is as large as the tyre's term (a wheel diving or spinning up while the torque ramps) the
  // weight halves, for there μ̂ carries the J error and the torque's timing within the period.
  const double tyre = std::max(std::abs(mu_hat_), kMuFloor);
  const double ratio = def_.wheel_inertia_kgm2 * std::abs(p3) / tyre;
  const double w = 1.0 / (1.0 + ratio * ratio);
  samples_ = rho * samples_ + 1.0;
  y_sq_ = rho * y_sq_ + w * mu_hat_ * mu_hat_;
  Local& l = local_;
  l.w = rho * l.w + w;
  l.x = rho * l.x + w * lambda_f_;
  l.y = rho * l.y + w * mu_local;
  l.xx = rho * l.xx + w * lambda_f_ * lambda_f_;
  l.xy = rho * l.xy + w * lambda_f_ * mu_local;
  l.yy = rho * l.yy + w * mu_local * mu_local;
  // The ridge on b, scaled by W = l.w (so its pull is the same whatever the memory) and by the
  // size of φ2 = −λ squared; a vanishing one on a keeps S + P positive definite before any data.
  const double ridge_b = def_.prior * l.w * kSlipScale * kSlipScale;
  const double ridge_a = kRidgeA * l.w;
  const double sigma_e = kInertiaUncertainty * def_.wheel_inertia_kgm2;
  const double ridge_e = l.w * (kMuNoise / sigma_e) * (kMuNoise / sigma_e);
  std::array<double, kShapes> cost, target;
  int best = -1;
  for (int k = 0; k < kShapes; ++k) {
    Fit& f = fit_[k];
    const double p1 = f.f1, p2 = -lambda_f_;
    f.s11 = rho * f.s11 + w * p1 * p1;
    f.s12 = rho * f.s12 + w * p1 * p2;
    f.s13 = rho * f.s13 + w * p1 * p3;
    f.s22 = rho * f.s22 + w * p2 * p2;
    f.s23 = rho * f.s23 + w * p2 * p3;
    f.s33 = rho * f.s33 + w * p3 * p3;
    f.r1 = rho * f.r1 + w * p1 * mu_hat_;
    f.r2 = rho * f.r2 + w * p2 * mu_hat_;
    f.r3 = rho * f.r3 + w * p3 * mu_hat_;
    // (S + P) θ = r for θ = (a, b, e), S symmetric: by its cofactors.
    const double m11 = f.s11 + ridge_a, m22 = f.s22 + ridge_b, m33 = f.s33 + ridge_e;
    const double m12 = f.s12, m13 = f.s13, m23 = f.s23;
    const double c11 = m22 * m33 - m23 * m23, c12 = m13 * m23 - m12 * m33,
                 c13 = m12 * m23 - m13 * m22, c22 = m11 * m33 - m13 * m13,
                 c23 = m12 * m13 - m11 * m23, c33 = m11 * m22 - m12 * m12;
    const double det = m11 * c11 + m12 * c12 + m13 * c13;
    f.a = (c11 * f.r1 + c12 * f.r2 + c13 * f.r3) / det;
    f.b = (c12 * f.r1 + c22 * f.r2 + c23 * f.r3) / det;
    f.e = (c13 * f.r1 + c23 * f.r2 + c33 * f.r3) / det;
    cost[k] = y_sq_ - (f.a * f.r1 + f.b * f.r2 + f.e * f.r3);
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
  const double sxx = l.xx - l.x * l.x / l.w;
  const double sxy = l.xy - l.x * l.y / l.w, syy = l.yy - l.y * l.y / l.w;
  rise_wait_s_ = std::max(rise_wait_s_ - period_s, 0.0);
  const bool testable = sxx > 1e-12 * l.w && def_.rise_slope > 0.0 && rise_wait_s_ == 0.0;
  // The rise holds a floor under λ̂* for as long as the line rises, which is where the line is
  // steep (μ'/μ̄ > rise_slope) and explains most of μ̂'s variance (r² > kRiseFit): on a plateau
  // the dither's slip swing is so small that μ̂'s noise alone would draw steep lines either way.
  // A spread wider than kLocalSpread λd is a transient (the onset's sweep, the swing after a
  // μ-jump), whose line rises by construction: it neither sets nor clears the floor.
  const double spread_max = kLocalSpread * centre_;
  if (testable && sxx < spread_max * spread_max * l.w) {
    const bool rising = sxy / sxx > def_.rise_slope * l.y / l.w && sxy * sxy > kRiseFit * sxx * syy;
    if (!rising) {
      rise_floor_ = 0.0;
    } else if (std::max(peak_, rise_floor_) < kRiseStep * centre_) {
      rise_floor_ = std::min(kRiseStep * centre_, def_.slip_max);
      rise_wait_s_ = def_.memory_s;
    }
  }
  peak_ = std::max(peak_, rise_floor_);
  // Until the wheel's slip has first reached the start, the data cover only the curve's rise
  // below it, which cannot place a peak: a fit of Burckhardt's shape through a nearly straight
  // segment puts its knee anywhere, and on the ECU's own sensors the onset's transient put it
  // at 0.06 on dry cobblestone (λ* 0.4), where the wheel then stayed for 80 ms at 60 % of μ.
  reached_ = std::max(reached_, lambda_f_);
  if (reached_ < def_.start_slip) peak_ = std::max(peak_, def_.start_slip);
  const double step = def_.slip_rate_ps * period_s * centre_;
  centre_ += std::clamp(peak_ - centre_, -step, step);
  // The mean starts once the memory has filled: the start value and the onset's sweep are no
  // estimate of the peak, and a mean that began at them held λd 0.25 on dry asphalt (λ* 0.17)
  // below the gate of a stop from 10 m/s.
  if (samples_ * period_s >= def_.memory_s) {
    const double keep = std::exp(-period_s / (kSettleMemories * def_.memory_s));
    settled_sum_ = keep * settled_sum_ + (1.0 - keep) * centre_;
    settled_weight_ = keep * settled_weight_ + (1.0 - keep);
  }
  phase_ = std::fmod(phase_ + 2.0 * std::numbers::pi * def_.dither_hz * period_s,
                     2.0 * std::numbers::pi);
  slip_ = centre_ * (1.0 + def_.dither * std::sin(phase_));
  return slip_;
}

}  // namespace brakelab
