#include "brakelab/vehicle/driver.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "brakelab/common/config_error.h"

namespace brakelab {

constexpr double kRad = std::numbers::pi / 180.0;

void ValidateDriverDef(const DriverDef& def) {
  RequireNonNegative(def.lateral_gain_radpm, "driver.lateral_gain_radpm");
  RequireNonNegative(def.heading_gain, "driver.heading_gain");
  RequireNonNegative(def.yaw_rate_gain_s, "driver.yaw_rate_gain_s");
  RequirePositive(def.max_steer_rate_degps, "driver.max_steer_rate_degps");
  RequireInRange(def.max_angle_deg, 0.0, 45.0, "driver.max_angle_deg");
  RequireFinite(def.turn_radius_m, "driver.turn_radius_m");
  RequireFinite(def.turn_lateral_acceleration_mps2, "driver.turn_lateral_acceleration_mps2");
  if (def.type != DriverType::kSteadyTurn) return;
  const bool radius = def.turn_radius_m != 0.0;
  const bool accel = def.turn_lateral_acceleration_mps2 != 0.0;
  if (radius == accel) {
    throw ConfigError(radius ? "driver.turn_lateral_acceleration_mps2" : "driver.turn_radius_m",
                      "driver.type = \"steady_turn\" needs exactly one of driver.turn_radius_m "
                      "and driver.turn_lateral_acceleration_mps2");
  }
  // Below about two wheelbases the kinematic angle leaves the small-angle range the loop assumes.
  if (radius && std::abs(def.turn_radius_m) < 5.0) {
    throw ConfigError("driver.turn_radius_m", "|R| >= 5 m");
  }
}

double TurnRadiusM(const DriverDef& def, double v_mps) {
  if (def.type != DriverType::kSteadyTurn) return 0.0;
  if (def.turn_radius_m != 0.0) return def.turn_radius_m;
  // a_y = v²/R on the circle (docs/design.md §9, "Driving and steady state").
  return v_mps * v_mps / def.turn_lateral_acceleration_mps2;
}

const std::vector<std::string>& DriverTypeNames() {
  static const std::vector<std::string> names = {"open_loop", "lane_keep", "steady_turn"};
  return names;
}

Driver::Driver(const DriverDef& def, const SteeringDef& steering, double wheelbase_m,
               double target_speed_mps)
    : def_(def), steering_(steering), wheelbase_m_(wheelbase_m) {
  ValidateDriverDef(def);
  ValidateSteeringDef(steering);
  radius_m_ = TurnRadiusM(def, target_speed_mps);
  if (def.type == DriverType::kSteadyTurn && !(std::abs(radius_m_) >= 5.0)) {
    throw ConfigError("driver.turn_lateral_acceleration_mps2",
                      "a lateral acceleration whose circle at the target speed has |R| >= 5 m");
  }
}

void Driver::Reset() {
  steer_rad_ = 0.0;
  holding_ = false;
}

double Driver::Steer(const CarState& s, double step_s) {
  if (def_.type == DriverType::kOpenLoop) return SteeringAngleAt(steering_, s.t_s);
  if (holding_) return steer_rad_;
  // The path's frame: the start line (lane keeper) or the circle (steady turn).
  double offset_m = s.y_m, heading_rad = s.yaw_rad, yaw_rate_radps = s.yaw_rate_radps;
  double feedforward_rad = 0.0;  // the steady turn's kinematic angle
  if (def_.type == DriverType::kSteadyTurn) {
    const double r = radius_m_, side = r > 0.0 ? 1.0 : -1.0;
    const double dx = s.x_m, dy = s.y_m - r;  // from the circle's centre (0, R)
    offset_m = side * (std::abs(r) - std::hypot(dx, dy));
    const double tangent = std::atan2(dy, dx) + side * 0.5 * std::numbers::pi;
    heading_rad = std::remainder(s.yaw_rad - tangent, 2.0 * std::numbers::pi);
    yaw_rate_radps = s.yaw_rate_radps - s.speed_mps / r;
    feedforward_rad = std::atan(wheelbase_m_ / r);
  }
  const double feedback = def_.lateral_gain_radpm * offset_m + def_.heading_gain * heading_rad +
                          def_.yaw_rate_gain_s * yaw_rate_radps;
  const double command =
      def_.type == DriverType::kSteadyTurn ? feedforward_rad - feedback : -feedback;
  const double target = std::clamp(command, -def_.max_angle_deg * kRad, def_.max_angle_deg * kRad);
  const double max_step = def_.max_steer_rate_degps * kRad * step_s;
  steer_rad_ += std::clamp(target - steer_rad_, -max_step, max_step);
  return steer_rad_;
}

}  // namespace brakelab
