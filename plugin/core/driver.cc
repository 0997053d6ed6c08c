#include "brakelab/plugin/core/driver.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "brakelab/controller/validate.h"

namespace brakelab {

constexpr double kRad = std::numbers::pi / 180.0;

void ValidateDriverDef(const DriverDef& def) {
  RequireNonNegative(def.lateral_gain_radpm, "driver.lateral_gain_radpm");
  RequireNonNegative(def.heading_gain, "driver.heading_gain");
  RequireNonNegative(def.yaw_rate_gain_s, "driver.yaw_rate_gain_s");
  RequirePositive(def.max_steer_rate_degps, "driver.max_steer_rate_degps");
  RequireInRange(def.max_angle_deg, 0.0, 45.0, "driver.max_angle_deg");
}

const std::vector<std::string>& DriverTypeNames() {
  static const std::vector<std::string> names = {"open_loop", "lane_keep"};
  return names;
}

Driver::Driver(const DriverDef& def, const SteeringDef& steering) : def_(def), steering_(steering) {
  ValidateDriverDef(def);
  ValidateSteeringDef(steering);
}

void Driver::Reset() { steer_rad_ = 0.0; }

double Driver::Steer(const CarState& s, double step_s) {
  if (def_.type == DriverType::kOpenLoop) return SteeringAngleAt(steering_, s.t_s);
  const double target =
      std::clamp(-(def_.lateral_gain_radpm * s.y_m + def_.heading_gain * s.yaw_rad +
                   def_.yaw_rate_gain_s * s.yaw_rate_radps),
                 -def_.max_angle_deg * kRad, def_.max_angle_deg * kRad);
  const double max_step = def_.max_steer_rate_degps * kRad * step_s;
  steer_rad_ += std::clamp(target - steer_rad_, -max_step, max_step);
  return steer_rad_;
}

}  // namespace brakelab
