#include "brakelab/controller/sensors.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "brakelab/common/config_error.h"

namespace brakelab {

void ValidateSensorDef(const SensorDef& def) {
  // 4 to 1000 teeth: real tone wheels carry 40 to 100; below 4 an edge is a quarter turn apart.
  if (def.wheel_teeth < 4 || def.wheel_teeth > 1000) {
    throw ConfigError("sensors.wheel_teeth", "an integer in [4, 1000]");
  }
  RequireNonNegative(def.wheel_noise_radps, "sensors.wheel_noise_radps");
  RequireNonNegative(def.wheel_resolution_radps, "sensors.wheel_resolution_radps");
  RequireNonNegative(def.accel_noise_mps2, "sensors.accel_noise_mps2");
  RequireFinite(def.accel_bias_mps2, "sensors.accel_bias_mps2");
  RequireNonNegative(def.accel_resolution_mps2, "sensors.accel_resolution_mps2");
  RequireNonNegative(def.accel_bias_bound_mps2, "sensors.accel_bias_bound_mps2");
  RequireInRange(def.accel_calibration_s, 0.0, 60.0, "sensors.accel_calibration_s");
  RequireInRange(def.decel_uncertainty, 0.0, 1.0, "sensors.decel_uncertainty");
  RequireNonNegative(def.accel_margin_mps2, "sensors.accel_margin_mps2");
  RequirePositive(def.max_decel_mps2, "sensors.max_decel_mps2");
  RequireNonNegative(def.max_accel_mps2, "sensors.max_accel_mps2");
  RequireInRange(def.release_error, 0.0, 1.0, "sensors.release_error");
  RequirePositive(def.release_max_s, "sensors.release_max_s");
  RequireNonNegative(def.release_min_speed_mps, "sensors.release_min_speed_mps");
  RequireNonNegative(def.release_gap_s, "sensors.release_gap_s");
  RequireNonNegative(def.yaw_rate_noise_radps, "sensors.yaw_rate_noise_radps");
  RequireFinite(def.yaw_rate_bias_radps, "sensors.yaw_rate_bias_radps");
  if (def.seed < 0) throw ConfigError("sensors.seed", "an integer >= 0");
  RequirePositive(def.observer_bandwidth_radps, "sensors.observer_bandwidth_radps");
  RequirePositive(def.wheel_inertia_kgm2, "controller.model_wheel_inertia_kgm2");
  RequirePositive(def.wheel_radius_m, "controller.model_wheel_radius_m");
  RequirePositive(def.mass_kg, "controller.model_mass_kg");
}

double GaussianNoise::Next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // Two uniforms in (0, 1]: 53 random bits each, shifted off zero so log() stays finite.
  constexpr double kScale = 1.0 / 9007199254740992.0;  // 2^-53
  const double u1 = (static_cast<double>(engine_() >> 11) + 1.0) * kScale;
  const double u2 = (static_cast<double>(engine_() >> 11) + 1.0) * kScale;
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double a = 2.0 * std::numbers::pi * u2;
  spare_ = r * std::sin(a);
  has_spare_ = true;
  return r * std::cos(a);
}

double Quantize(double x, double quantum) {
  return quantum > 0.0 ? quantum * std::round(x / quantum) : x;
}

// Distinct, reproducible streams per sensor from one scene seed (splitmix64's finaliser).
std::uint64_t StreamSeed(std::int64_t seed, std::uint64_t stream) {
  std::uint64_t z = static_cast<std::uint64_t>(seed) + 0x9e3779b97f4a7c15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

WheelSpeedSensor::WheelSpeedSensor(const SensorDef& def, std::uint64_t stream)
    : delta_rad_(2.0 * std::numbers::pi / def.wheel_teeth),
      noise_radps_(def.wheel_noise_radps),
      resolution_radps_(def.wheel_resolution_radps),
      noise_(StreamSeed(def.seed, stream)) {}

void WheelSpeedSensor::Reset(double t0_s, double omega0_radps) {
  noise_.Reset();
  t_prev_s_ = t0_s;
  omega_prev_radps_ = omega0_radps;
  phase_rad_ = 0.0;
  const double period = omega0_radps > 0.0 ? delta_rad_ / omega0_radps : 1e9;
  edge_last_s_ = t0_s;
  edge_prev_s_ = t0_s - period;
  window_first_s_ = edge_prev_s_;
  window_edges_ = 2;  // the edges at t0 − Δ/ω0 and t0
  last_edges_.clear();
}

void WheelSpeedSensor::AddEdge(double t_s) {
  edge_prev_s_ = edge_last_s_;
  edge_last_s_ = t_s;
  ++window_edges_;
  last_edges_.push_back(t_s);
}

void WheelSpeedSensor::Observe(double t_s, double omega_radps) {
  last_edges_.clear();
  const double h = t_s - t_prev_s_;
  // ω is linear over the step, so the angle is quadratic: the edge time τ solves
  // phase + ω0 τ + (ω1 − ω0) τ²/(2h) = Δ.
  const double w0 = std::max(omega_prev_radps_, 0.0), w1 = std::max(omega_radps, 0.0);
  const double slope = h > 0.0 ? (w1 - w0) / h : 0.0;  // dω/dt over the step
  double covered = 0.0;                                // time into the step already accounted for
  while (h > 0.0) {
    const double rest = h - covered;
    const double w_start = w0 + slope * covered;
    const double gain = w_start * rest + 0.5 * slope * rest * rest;
    if (phase_rad_ + gain < delta_rad_) {
      phase_rad_ += gain;
      break;
    }
    const double need = delta_rad_ - phase_rad_;
    const double disc = std::max(w_start * w_start + 2.0 * slope * need, 0.0);
    const double tau = std::clamp(2.0 * need / (w_start + std::sqrt(disc)), 0.0, rest);
    covered += tau;
    phase_rad_ = 0.0;
    AddEdge(t_prev_s_ + covered);
  }
  t_prev_s_ = t_s;
  omega_prev_radps_ = omega_radps;
}

double WheelSpeedSensor::Read(double t_s) {
  // The mean speed over the whole edges since the last report (with the last edge before it),
  // else over the latest edge interval.
  double omega = window_edges_ >= 2
                     ? delta_rad_ * (window_edges_ - 1) / (edge_last_s_ - window_first_s_)
                     : delta_rad_ / (edge_last_s_ - edge_prev_s_);
  // No edge for `since`: the mean speed over that time is below Δ / since.
  const double since = t_s - edge_last_s_;
  if (since > 0.0) omega = std::min(omega, delta_rad_ / since);
  window_first_s_ = edge_last_s_;  // the next window starts at the newest edge
  window_edges_ = 1;
  if (noise_radps_ > 0.0) omega += noise_radps_ * noise_.Next();
  return std::max(Quantize(omega, resolution_radps_), 0.0);
}

Accelerometer::Accelerometer(const SensorDef& def, std::uint64_t stream)
    : bias_(def.accel_bias_mps2),
      sigma_(def.accel_noise_mps2),
      resolution_(def.accel_resolution_mps2),
      noise_(StreamSeed(def.seed, stream)) {}

double Accelerometer::Read(double true_accel_mps2) {
  double a = true_accel_mps2 + bias_;
  if (sigma_ > 0.0) a += sigma_ * noise_.Next();
  return Quantize(a, resolution_);
}

}  // namespace brakelab
