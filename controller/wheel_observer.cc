#include "brakelab/controller/wheel_observer.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace brakelab {
namespace {

// The longest edge interval over which the ramp model is trusted: a tyre torque builds and
// saturates within tens of ms, so extrapolating its last slope over a longer interval (below
// about 4.3 m/s at 48 teeth, R = 0.33 m) predicts a torque the tyre never reaches.
constexpr double kRampMaxIntervalS = 0.01;

}  // namespace

WheelObserver::WheelObserver(int teeth, double inertia_kgm2, double bandwidth_radps)
    : delta_rad_(2.0 * std::numbers::pi / teeth),
      inertia_(inertia_kgm2),
      bandwidth_(bandwidth_radps) {}

void WheelObserver::Reset(double t0_s, double omega0_radps) {
  t_s_ = edge_s_ = t0_s;
  theta_ = 0.0;
  omega_ = std::max(omega0_radps, 0.0);
  d_ = d_rate_ = 0.0;
  tb_nm_ = 0.0;
}

void WheelObserver::Propagate(double t_s, double brake_torque_nm) {
  const double tau = t_s - t_s_;
  tb_nm_ = brake_torque_nm;
  if (tau <= 0.0) return;
  const double a = d_ - brake_torque_nm / inertia_, s = d_rate_;
  // A braked wheel stops and stays stopped (friction brake): ω ≥ 0, the angle stops with it, and
  // so does the tyre's torque.
  if (omega_ + a * tau + 0.5 * s * tau * tau < 0.0) {
    const double stop = a < 0.0 ? -omega_ / a : tau;
    theta_ += omega_ * stop + 0.5 * a * stop * stop;
    omega_ = 0.0;
    d_rate_ = 0.0;
  } else {
    theta_ += omega_ * tau + 0.5 * a * tau * tau + s * tau * tau * tau / 6.0;
    omega_ += a * tau + 0.5 * s * tau * tau;
    d_ += s * tau;
  }
  t_s_ = t_s;
}

void WheelObserver::Correct(double error_rad, double interval_s) {
  // Gains that place every pole of (I − L C) A(T) at z = r, A(T) the transition over T of the
  // chain θ' = ω, ω' = d, d' = s and C = (1, 0, ...): Ackermann's formula for an estimator
  // corrected after its prediction, L = (A − r I)ⁿ [C A; ...; C Aⁿ]⁻¹ eₙ, in closed form.
  const double r = std::exp(-bandwidth_ * interval_s), q = 1.0 - r, t = interval_s;
  if (interval_s <= kRampMaxIntervalS) {
    // Four states (the tyre's torque ramping).
    theta_ += (1.0 - r * r * r * r) * error_rad;
    omega_ =
        std::max(omega_ + q * q * (11.0 * r * r + 14.0 * r + 11.0) / (6.0 * t) * error_rad, 0.0);
    d_ += 2.0 * q * q * q * (1.0 + r) / (t * t) * error_rad;
    d_rate_ += q * q * q * q / (t * t * t) * error_rad;
    return;
  }
  // Slow edges: three states, the tyre's torque held (d' = 0).
  d_rate_ = 0.0;
  theta_ += (1.0 - r * r * r) * error_rad;
  omega_ = std::max(omega_ + 1.5 * q * q * (1.0 + r) / t * error_rad, 0.0);
  d_ += q * q * q / (t * t) * error_rad;
}

void WheelObserver::Edge(double t_s) {
  const double interval = t_s - edge_s_;
  if (interval > 0.0) Correct(delta_rad_ - theta_, interval);
  theta_ -= delta_rad_;  // angles count from the newest edge
  edge_s_ = t_s;
}

void WheelObserver::Constrain(double t_s) {
  const double since = t_s - edge_s_;
  if (theta_ > delta_rad_ && since > 0.0) Correct(delta_rad_ - theta_, since);
}

}  // namespace brakelab
