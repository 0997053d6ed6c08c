#include "brakelab/controller/wheel_observer.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace brakelab {

WheelObserver::WheelObserver(int teeth, double inertia_kgm2, double bandwidth_radps)
    : delta_rad_(2.0 * std::numbers::pi / teeth),
      inertia_(inertia_kgm2),
      bandwidth_(bandwidth_radps) {}

void WheelObserver::Reset(double t0_s, double omega0_radps) {
  t_s_ = edge_s_ = t0_s;
  theta_ = 0.0;
  omega_ = std::max(omega0_radps, 0.0);
  d_ = 0.0;
  tb_nm_ = 0.0;
}

void WheelObserver::Propagate(double t_s, double brake_torque_nm) {
  const double tau = t_s - t_s_;
  tb_nm_ = brake_torque_nm;
  if (tau <= 0.0) return;
  const double a = d_ - brake_torque_nm / inertia_;
  // A braked wheel stops and stays stopped (friction brake): ω ≥ 0, the angle stops with it.
  if (omega_ + a * tau < 0.0) {
    const double stop = a < 0.0 ? -omega_ / a : tau;
    theta_ += omega_ * stop + 0.5 * a * stop * stop;
    omega_ = 0.0;
  } else {
    theta_ += omega_ * tau + 0.5 * a * tau * tau;
    omega_ += a * tau;
  }
  t_s_ = t_s;
}

void WheelObserver::Correct(double error_rad, double interval_s) {
  const double r = std::exp(-bandwidth_ * interval_s);
  const double q = 1.0 - r;
  theta_ += (1.0 - r * r * r) * error_rad;
  omega_ += 1.5 * q * q * (1.0 + r) / interval_s * error_rad;
  d_ += q * q * q / (interval_s * interval_s) * error_rad;
  omega_ = std::max(omega_, 0.0);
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
