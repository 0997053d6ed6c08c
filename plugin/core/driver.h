// The driver of the full vehicle: the open-loop [steering] input, or a lane-keeping driver that
// closes the loop on the car's heading and lateral offset (docs/design.md §10; plugin/core/
// README.md, "Driver"):
//   δ_cmd = −(k_y y + k_ψ ψ + k_r r),  |δ̇| ≤ δ̇max,  |δ| ≤ δmax
// with y the CG's road y (> 0 left of the start line), ψ the heading, r the yaw rate. A PD on the
// heading (ψ, r) plus a proportional term on the offset; the rate limit is a driver's hands.
#ifndef BRAKELAB_PLUGIN_CORE_DRIVER_H_
#define BRAKELAB_PLUGIN_CORE_DRIVER_H_

#include <string>
#include <vector>

#include "brakelab/plugin/core/car_state.h"
#include "brakelab/plugin/core/steering.h"

namespace brakelab {

enum class DriverType { kOpenLoop, kLaneKeep };

struct DriverDef {
  DriverType type = DriverType::kOpenLoop;  // driver.type: "open_loop" ([steering]) | "lane_keep"
  double lateral_gain_radpm = 0.05;         // driver.lateral_gain_radpm: k_y
  double heading_gain = 0.5;                // driver.heading_gain: k_ψ [rad/rad]
  double yaw_rate_gain_s = 0.05;            // driver.yaw_rate_gain_s: k_r [rad per rad/s]
  // driver.max_steer_rate_degps: δ̇max; CommonRoad vehicle 2 allows 0.4 rad/s (23°/s) of
  // road-wheel rate, a quick driver's hands about twice that.
  double max_steer_rate_degps = 40.0;
  double max_angle_deg = 30.0;  // driver.max_angle_deg: δmax
};

void ValidateDriverDef(const DriverDef& def);  // throws ConfigError
const std::vector<std::string>& DriverTypeNames();

// Steers the car one step at a time: open loop from the SteeringDef, or the lane keeper.
class Driver {
 public:
  Driver(const DriverDef& def, const SteeringDef& steering);
  void Reset();
  // The road-wheel angle [rad] to hold over the next step of `step_s`, from the state now.
  double Steer(const CarState& state, double step_s);

 private:
  DriverDef def_;
  SteeringDef steering_;
  double steer_rad_ = 0.0;
};

}  // namespace brakelab

#endif  // BRAKELAB_PLUGIN_CORE_DRIVER_H_
