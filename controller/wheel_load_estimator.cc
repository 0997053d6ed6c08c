#include "brakelab/controller/wheel_load_estimator.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "brakelab/common/config_error.h"

namespace brakelab {

void ValidateWheelLoadDef(const WheelLoadDef& def, const std::vector<double>& static_load_n) {
  // Derived from the vehicle's keys (scenes fill it), so the errors name those.
  if (static_load_n.empty()) throw ConfigError("vehicle.mass_kg", "a static load per wheel");
  if (!def.transfer_n_per_mps2.empty() && def.transfer_n_per_mps2.size() != static_load_n.size()) {
    throw ConfigError("vehicle.cg_height_m", "a load transfer per wheel");
  }
  for (double f : static_load_n) RequirePositive(f, "vehicle.mass_kg");
  for (double k : def.transfer_n_per_mps2) RequireFinite(k, "vehicle.cg_height_m");
  RequirePositive(def.mass_kg, "vehicle.mass_kg");
  RequireNonNegative(def.pitch_frequency_hz, "vehicle.suspension_stiffness_npm");
  RequireNonNegative(def.pitch_damping_ratio, "vehicle.suspension_damping_nspm");
  RequireNonNegative(def.damper_lead_s, "vehicle.suspension_damping_nspm");
  RequireInRange(def.min_load_fraction, 0.0, 1.0, "vehicle.mass_kg");
}

WheelLoadEstimator::WheelLoadEstimator(const WheelLoadDef& def, std::vector<double> static_load_n)
    : def_(def), static_load_n_(std::move(static_load_n)) {
  ValidateWheelLoadDef(def_, static_load_n_);
  Reset();
}

void WheelLoadEstimator::Reset() {
  x_ = x_rate_ = 0.0;
  load_n_ = static_load_n_;
}

void WheelLoadEstimator::Advance(double force_n, double period_s) {
  const double decel = force_n / def_.mass_kg;
  if (def_.pitch_frequency_hz > 0.0) {
    // Semi-implicit Euler: stable for ωp Ts < 2, and ωp Ts ≈ 0.01 at 1.5 Hz and 1 kHz.
    const double wp = 2.0 * std::numbers::pi * def_.pitch_frequency_hz;
    x_rate_ += period_s * (wp * wp * (decel - x_) - 2.0 * def_.pitch_damping_ratio * wp * x_rate_);
    x_ += period_s * x_rate_;
  } else {
    x_ = decel;
  }
  if (def_.transfer_n_per_mps2.empty()) return;
  // The corners' dampers carry their share with the pitch's rate: k θ + c θ' ∝ x + (c/k) x'.
  const double y = def_.pitch_frequency_hz > 0.0 ? x_ + def_.damper_lead_s * x_rate_ : x_;
  for (size_t i = 0; i < load_n_.size(); ++i) {
    const double fz = static_load_n_[i];
    load_n_[i] = std::max(fz + def_.transfer_n_per_mps2[i] * y, def_.min_load_fraction * fz);
  }
}

}  // namespace brakelab
