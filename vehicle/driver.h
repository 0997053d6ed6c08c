// The driver of the full vehicle: the open-loop [steering] input, or a lane-keeping driver that
// closes the loop on the car's heading and lateral offset (docs/design.md §10; vehicle/README.md,
// "Driver and powertrain"):
//   δ_cmd = −(k_y y + k_ψ ψ + k_r r),  |δ̇| ≤ δ̇max,  |δ| ≤ δmax
// with y the CG's road y (> 0 left of the start line), ψ the heading, r the yaw rate. A PD on the
// heading (ψ, r) plus a proportional term on the offset; the rate limit is a driver's hands.
// The steady-turn driver (docs/design.md §9, "Driving and steady state") closes the same loop on a
// circle of radius R through the start, tangent to +x there (its centre at road (0, R)):
//   δ_cmd = atan(L/R) − (k_y y_c + k_ψ ψ_c + k_r (r − v/R))
// with y_c the CG's offset to the left of the circle, ψ_c the heading against the circle's
// tangent and atan(L/R) the kinematic (Ackermann) angle; from brake onset it holds δ, as ISO 7975's
// open-loop procedure holds the steering wheel.
#ifndef BRAKELAB_VEHICLE_DRIVER_H_
#define BRAKELAB_VEHICLE_DRIVER_H_

#include <string>
#include <vector>

#include "brakelab/vehicle/car_state.h"
#include "brakelab/vehicle/steering.h"

namespace brakelab {

enum class DriverType { kOpenLoop, kLaneKeep, kSteadyTurn };

struct DriverDef {
  // driver.type: "open_loop" ([steering]) | "lane_keep" | "steady_turn"
  DriverType type = DriverType::kOpenLoop;
  double lateral_gain_radpm = 0.05;  // driver.lateral_gain_radpm: k_y
  double heading_gain = 0.5;         // driver.heading_gain: k_ψ [rad/rad]
  double yaw_rate_gain_s = 0.05;     // driver.yaw_rate_gain_s: k_r [rad per rad/s]
  // driver.max_steer_rate_degps: δ̇max; CommonRoad vehicle 2 allows 0.4 rad/s (23°/s) of
  // road-wheel rate, a quick driver's hands about twice that.
  double max_steer_rate_degps = 40.0;
  double max_angle_deg = 30.0;  // driver.max_angle_deg: δmax
  // steady_turn: the circle's radius R [m, > 0 a left turn], or the lateral acceleration a_y
  // [m/s², > 0 left] whose circle at the target speed v is R = v²/a_y; exactly one is non-zero.
  double turn_radius_m = 0.0;                   // driver.turn_radius_m
  double turn_lateral_acceleration_mps2 = 0.0;  // driver.turn_lateral_acceleration_mps2
};

void ValidateDriverDef(const DriverDef& def);  // throws ConfigError
// The steady turn's signed radius [m] at the target speed (0 for the other drivers).
double TurnRadiusM(const DriverDef& def, double target_speed_mps);
const std::vector<std::string>& DriverTypeNames();

// Steers the car one step at a time: open loop from the SteeringDef, or the lane keeper.
class Driver {
 public:
  // wheelbase_m and target_speed_mps: the steady turn's feedforward and its radius from a_y.
  Driver(const DriverDef& def, const SteeringDef& steering, double wheelbase_m = 0.0,
         double target_speed_mps = 0.0);
  void Reset();
  // Brakes come on: the steady turn holds its angle from here on; the others go on as they were.
  void BrakeOnset() { holding_ = def_.type == DriverType::kSteadyTurn; }
  // The road-wheel angle [rad] to hold over the next step of `step_s`, from the state now.
  double Steer(const CarState& state, double step_s);
  double turn_radius_m() const { return radius_m_; }

 private:
  DriverDef def_;
  SteeringDef steering_;
  double wheelbase_m_;
  double radius_m_;
  double steer_rad_ = 0.0;
  bool holding_ = false;
};

}  // namespace brakelab

#endif  // BRAKELAB_VEHICLE_DRIVER_H_
