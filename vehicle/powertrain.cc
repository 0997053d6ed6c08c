#include "brakelab/vehicle/powertrain.h"

#include <algorithm>

#include "brakelab/common/config_error.h"

namespace brakelab {

const std::vector<std::string>& DriveAxleNames() {
  static const std::vector<std::string> names = {"none", "front", "rear", "all"};
  return names;
}

void ValidatePowertrainDef(const PowertrainDef& def) {
  RequireNonNegative(def.target_speed_mps, "powertrain.target_speed_mps");
  RequireNonNegative(def.speed_gain_nmspm, "powertrain.speed_gain_nmspm");
  RequireNonNegative(def.speed_integral_gain_nmpm, "powertrain.speed_integral_gain_nmpm");
  RequirePositive(def.max_torque_nm, "powertrain.max_torque_nm");
}

double TargetSpeedMps(const PowertrainDef& def, const CarDef& car) {
  return def.target_speed_mps > 0.0 ? def.target_speed_mps : car.initial_speed_mps;
}

bool IsDriven(DriveAxle drive, int i) {
  switch (drive) {
    case DriveAxle::kNone:
      return false;
    case DriveAxle::kFront:
      return IsFrontWheel(i);
    case DriveAxle::kRear:
      return !IsFrontWheel(i);
    case DriveAxle::kAll:
      return true;
  }
  return false;
}

SpeedController::SpeedController(const PowertrainDef& def, const CarDef& car)
    : def_((ValidatePowertrainDef(def), def)), target_mps_(TargetSpeedMps(def, car)) {
  // The straight cruise at the target speed (docs/design.md §9, "Driving resistances").
  const double v = target_mps_;
  feedforward_nm_ =
      car.wheel_radius_m * (car.rolling_resistance_coefficient * car.mass_kg * car.gravity_mps2 +
                            DragFactorKgpm(car) * v * v);
  for (int i = 0; i < kCarWheels; ++i) driven_ += IsDriven(def.drive, i) ? 1 : 0;
}

void SpeedController::Reset() {
  integral_nm_ = 0.0;
  total_nm_ = 0.0;
}

std::array<double, kCarWheels> SpeedController::Torques(const CarState& s, double step_s) {
  std::array<double, kCarWheels> out{};
  if (driven_ == 0) return out;
  const double e = target_mps_ - s.speed_mps;
  const double unclamped = feedforward_nm_ + def_.speed_gain_nmspm * e + integral_nm_;
  total_nm_ = std::clamp(unclamped, -def_.max_torque_nm, def_.max_torque_nm);
  // Anti-windup: integrate only while the output is not held at its limit.
  if (total_nm_ == unclamped) integral_nm_ += def_.speed_integral_gain_nmpm * e * step_s;
  for (int i = 0; i < kCarWheels; ++i) {
    out[i] = IsDriven(def_.drive, i) ? total_nm_ / driven_ : 0.0;
  }
  return out;
}

}  // namespace brakelab
