// The car's powertrain before braking (docs/design.md §9, "Driving and steady state"): a drive
// torque on the driven axle(s) from a speed controller that holds the target speed, split equally
// over the driven wheels (open differentials), and opened (zero torque) once braking starts.
//
//   T = clamp(T_ff + k_p e + k_i ∫e dt, −T_max, T_max),   e = v_target − v
//
// T_ff = R (f_r m g + ½ ρ Cd A v_target²) is the straight cruise's closed form, so the integral
// term only takes what the closed form leaves out (a turn's cornering drag, the loaded radius).
// The integral stops while T is at its limit (anti-windup).
#ifndef BRAKELAB_VEHICLE_POWERTRAIN_H_
#define BRAKELAB_VEHICLE_POWERTRAIN_H_

#include <array>
#include <string>
#include <vector>

#include "brakelab/vehicle/car_def.h"
#include "brakelab/vehicle/car_state.h"

namespace brakelab {

// powertrain.drive: which wheels the drive torque reaches.
enum class DriveAxle { kNone, kFront, kRear, kAll };
const std::vector<std::string>& DriveAxleNames();  // "none", "front", "rear", "all"

struct PowertrainDef {
  DriveAxle drive = DriveAxle::kNone;  // powertrain.drive: none keeps every wheel undriven
  // powertrain.target_speed_mps: the speed held before braking; 0 means vehicle.initial_speed_mps.
  double target_speed_mps = 0.0;
  // powertrain.speed_gain_nmspm, powertrain.speed_integral_gain_nmpm: k_p [N·m per m/s] and
  // k_i [N·m per m]. On the default car (m R = 376 kg·m, the wheels' spin inertia adds 5 %) they
  // place the speed loop's poles at a double root of about 1 rad/s: m R s² + k_p s + k_i = 0.
  double speed_gain_nmspm = 750.0;
  double speed_integral_gain_nmpm = 375.0;
  // powertrain.max_torque_nm: |T| of the whole drive, both directions (engine braking); about a
  // 2-litre engine's 200 N·m through a 12:1 first gear and final drive.
  double max_torque_nm = 2500.0;
};

void ValidatePowertrainDef(const PowertrainDef& def);  // throws ConfigError

// The speed the powertrain holds: def.target_speed_mps, or the car's initial speed.
double TargetSpeedMps(const PowertrainDef& def, const CarDef& car);

// Whether wheel `i` (car_def.h order) is driven.
bool IsDriven(DriveAxle drive, int i);

// The speed controller. Torques() is called once per physics step before braking.
class SpeedController {
 public:
  SpeedController(const PowertrainDef& def, const CarDef& car);  // validates def
  void Reset();
  // Each wheel's drive torque [N·m] for the next step of `step_s`, from the state now.
  std::array<double, kCarWheels> Torques(const CarState& state, double step_s);
  double total_torque_nm() const { return total_nm_; }  // the last Torques()'s sum
  double target_speed_mps() const { return target_mps_; }

 private:
  PowertrainDef def_;
  double target_mps_;
  double feedforward_nm_;
  int driven_ = 0;  // driven wheels
  double integral_nm_ = 0.0;
  double total_nm_ = 0.0;
};

}  // namespace brakelab

#endif  // BRAKELAB_VEHICLE_POWERTRAIN_H_
