#include "brakelab/plugin/core/steering.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "brakelab/controller/validate.h"

namespace brakelab {

// A road-wheel angle beyond this is not a passenger car's (full lock is about 35–40°).
constexpr double kMaxRoadWheelAngleDeg = 45.0;

void ValidateSteeringDef(const SteeringDef& def) {
  RequireInRange(def.angle_deg, -kMaxRoadWheelAngleDeg, kMaxRoadWheelAngleDeg,
                 "steering.angle_deg");
  RequireNonNegative(def.start_s, "steering.start_s");
  RequirePositive(def.ramp_time_s, "steering.ramp_time_s");
  RequireNonNegative(def.frequency_hz, "steering.frequency_hz");
}

const std::vector<std::string>& SteeringTypeNames() {
  static const std::vector<std::string> names = {"none", "constant", "step", "ramp", "sine"};
  return names;
}

std::string SteeringTypeName(SteeringType type) {
  return SteeringTypeNames()[static_cast<size_t>(type)];
}

double SteeringAngleAt(const SteeringDef& def, double t_s) {
  const double a = def.angle_deg * std::numbers::pi / 180.0;
  switch (def.type) {
    case SteeringType::kNone:
      return 0.0;
    case SteeringType::kConstant:
      return a;
    case SteeringType::kStep:
      return t_s >= def.start_s ? a : 0.0;
    case SteeringType::kRamp:
      return a * std::clamp((t_s - def.start_s) / def.ramp_time_s, 0.0, 1.0);
    case SteeringType::kSine:
      return t_s >= def.start_s
                 ? a * std::sin(2.0 * std::numbers::pi * def.frequency_hz * (t_s - def.start_s))
                 : 0.0;
  }
  return 0.0;
}

}  // namespace brakelab
