#include "brakelab/tire/relaxation.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "brakelab/common/config_error.h"

namespace brakelab {
namespace {

// Exact step of σ dx/dt + |vx| x = u with vx, u held: x(h) = x e^(−a h) + u (h/σ) φ(a h), where
// a = |vx|/σ and φ(y) = (1 − e^(−y))/y (φ(0) = 1). Written with φ rather than u/|vx| so it stays
// finite and exact at vx = 0 (no speed floor), and the two weights e^(−a h) and
// (1 − e^(−a h)) keep x between its old value and the steady state u/|vx|.
double RelaxStep(double x, double u, double vx_abs, double sigma, double h) {
  const double y = vx_abs * h / sigma;
  const double decay = std::exp(-y);
  const double phi = y > 1e-9 ? -std::expm1(-y) / y : 1.0 - 0.5 * y;
  return decay * x + u * (h / sigma) * phi;
}

}  // namespace

void ValidateRelaxationDef(const RelaxationDef& def) {
  RequirePositive(def.longitudinal_m, "tire.relaxation_longitudinal_m");
  RequirePositive(def.lateral_m, "tire.relaxation_lateral_m");
}

double TireSlipAngle(double vx_mps, double vy_mps, double tan_alpha_state, double speed_floor_mps) {
  const double v = std::abs(vx_mps);
  const double d = std::max(v, speed_floor_mps);
  const double lateral = vy_mps + (d - v) * tan_alpha_state;
  // atan2(±0, d > 0) is ±0: a wheel rolling straight costs no arctangent.
  if (lateral == 0.0) return lateral;
  return std::atan2(lateral, d);
}

SlipRelaxation::SlipRelaxation(const RelaxationDef& def) : def_(def) { ValidateRelaxationDef(def); }

void SlipRelaxation::Step(const WheelVelocity& v, double step_s) { Step(v, step_s, 1.0); }

void SlipRelaxation::Step(const WheelVelocity& v, double step_s, double stiffness_ratio) {
  if (!std::isfinite(step_s) || step_s < 0.0) {
    throw std::invalid_argument("SlipRelaxation::Step: step_s must be finite and >= 0");
  }
  const double vx_abs = std::abs(v.vx_mps);
  kappa_ = RelaxStep(kappa_, v.vx_mps - v.rolling_speed_mps, vx_abs,
                     def_.longitudinal_m * stiffness_ratio, step_s);
  tan_alpha_ = RelaxStep(tan_alpha_, v.vy_mps, vx_abs, def_.lateral_m * stiffness_ratio, step_s);
}

void SlipRelaxation::Track(const WheelVelocity& v, double step_s, double speed_floor_mps,
                           const TireModel& tire) {
  const double vx_abs = std::abs(v.vx_mps);
  if (vx_abs >= speed_floor_mps) {
    kappa_ = (v.vx_mps - v.rolling_speed_mps) / vx_abs;
    tan_alpha_ = v.vy_mps / vx_abs;
    return;
  }
  // The resultant slip of the relaxed state, as TireModel::Force forms it.
  const double alpha = std::atan(tan_alpha_);
  const double s = std::hypot(kappa_ * std::cos(alpha), std::sin(alpha));
  const double slope0 = tire.MuSlope(0.0);
  const double ratio = slope0 > 0.0 ? tire.MuSlope(s) / slope0 : 1.0;
  Step(v, step_s, std::clamp(ratio, kMinRelaxationRatio, 1.0));
  // Full sliding bounds the carcass deflection: |κ'| ≤ 1 (every model's μ is flat past |κ| = 1)
  // and |α'| ≤ 45°. Unbounded, the steady state (vx − ωR)/|vx| of a wheel whose hub nearly stops
  // would wind κ' far past −1, and unwinding it would drive the wheel backwards (a car spinning
  // on split-μ tripped the run's backwards-spin guard).
  kappa_ = std::clamp(kappa_, -1.0, 1.0);
  tan_alpha_ = std::clamp(tan_alpha_, -kMaxRelaxedTanSlipAngle, kMaxRelaxedTanSlipAngle);
}

void SlipRelaxation::Reset(double slip_ratio, double slip_angle_rad) {
  if (!std::isfinite(slip_ratio) || !(std::abs(slip_angle_rad) < 0.5 * std::numbers::pi)) {
    throw std::invalid_argument(
        "SlipRelaxation::Reset: a finite slip ratio and a slip angle in (-pi/2, pi/2)");
  }
  kappa_ = slip_ratio;
  tan_alpha_ = std::tan(slip_angle_rad);
}

double SlipRelaxation::slip_angle_rad() const { return std::atan(tan_alpha_); }

}  // namespace brakelab
