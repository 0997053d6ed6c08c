#include "brakelab/controller/speed_estimator.h"

#include <algorithm>

namespace brakelab {

double SpeedEstimator::Update(std::span<const double> rim_speeds_mps,
                              std::optional<double> accel_mps2, double period_s) {
  double fastest = 0.0;
  for (double s : rim_speeds_mps) fastest = std::max(fastest, s);
  if (!primed_) {
    primed_ = true;
    v_ = fastest;
    return v_;
  }
  double lo, hi;
  if (accel_mps2) {
    lo = v_ + period_s * (*accel_mps2 - def_.accel_margin_mps2);
    hi = v_ + period_s * (*accel_mps2 + def_.accel_margin_mps2);
  } else {
    lo = v_ - period_s * def_.max_decel_mps2;
    hi = v_ + period_s * def_.max_accel_mps2;
  }
  v_ = std::max(std::clamp(fastest, lo, hi), 0.0);
  return v_;
}

EcuSensors::EcuSensors(const SensorDef& def, int wheels, double radius_m)
    : def_(def),
      radius_m_(radius_m),
      accel_(def, static_cast<std::uint64_t>(wheels)),
      estimator_(def),
      omega_(wheels, 0.0),
      rim_(wheels, 0.0) {
  ValidateSensorDef(def);
  for (int i = 0; i < wheels; ++i) {
    wheels_.emplace_back(def, static_cast<std::uint64_t>(i));
    if (def.observer) {
      observers_.emplace_back(def.wheel_teeth, def.wheel_inertia_kgm2,
                              def.observer_bandwidth_radps);
    }
  }
}

void EcuSensors::Reset(double t0_s, std::span<const double> omega0_radps) {
  for (size_t i = 0; i < wheels_.size(); ++i) wheels_[i].Reset(t0_s, omega0_radps[i]);
  for (size_t i = 0; i < observers_.size(); ++i) observers_[i].Reset(t0_s, omega0_radps[i]);
  accel_.Reset();
  estimator_.Reset();
}

void EcuSensors::Observe(double t_s, std::span<const double> omega_radps) {
  const std::vector<double> no_torque(wheels_.size(), 0.0);
  Observe(t_s, omega_radps, no_torque);
}

void EcuSensors::Observe(double t_s, std::span<const double> omega_radps,
                         std::span<const double> brake_torque_nm) {
  for (size_t i = 0; i < wheels_.size(); ++i) {
    wheels_[i].Observe(t_s, omega_radps[i]);
    if (observers_.empty()) continue;
    // Tb is held over the step: run the model to each edge, correct there, then on to t_s.
    WheelObserver& o = observers_[i];
    for (double edge_s : wheels_[i].last_edges()) {
      o.Propagate(edge_s, brake_torque_nm[i]);
      o.Edge(edge_s);
    }
    o.Propagate(t_s, brake_torque_nm[i]);
  }
}

void EcuSensors::Sample(double t_s, double true_accel_mps2, double period_s) {
  for (size_t i = 0; i < wheels_.size(); ++i) {
    omega_[i] = wheels_[i].Read(t_s);
    if (!observers_.empty()) {
      observers_[i].Constrain(t_s);
      omega_[i] = observers_[i].omega_radps();
    }
    rim_[i] = omega_[i] * radius_m_;
  }
  std::optional<double> a;
  if (def_.accelerometer) a = accel_.Read(true_accel_mps2);
  estimator_.Update(rim_, a, period_s);
}

}  // namespace brakelab
