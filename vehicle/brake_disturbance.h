// The brake-torque ripple both vehicles take on every braked wheel (scene [disturbance]).
#ifndef BRAKELAB_VEHICLE_BRAKE_DISTURBANCE_H_
#define BRAKELAB_VEHICLE_BRAKE_DISTURBANCE_H_

#include <algorithm>
#include <cmath>
#include <numbers>

namespace brakelab {

// A known brake-torque ripple T_d(t) = bias + amplitude · sin(2π f t) (disc thickness variation,
// pad friction changes). It is part of the brake's friction torque in both plants: the brake's
// capacity is max(0, Tb + T_d(t)), so like the brake it opposes the spin, can hold the wheel, and
// never drives or reverses it. In the slip dynamics it enters as D = R T_d' / (J v) while the
// wheel spins (scene [disturbance]). On the car the same T_d(t) acts on each of the four brakes.
struct DisturbanceDef {
  double bias_nm = 0.0;       // disturbance.brake_torque_bias_nm
  double amplitude_nm = 0.0;  // disturbance.brake_torque_amplitude_nm
  double frequency_hz = 0.0;  // disturbance.brake_torque_frequency_hz
  // Inline: the plants ask for every wheel at every stage.
  double TorqueAt(double t_s) const {
    if (amplitude_nm == 0.0) return bias_nm;
    return bias_nm + amplitude_nm * std::sin(2.0 * std::numbers::pi * frequency_hz * t_s);
  }
  // The brake's friction capacity under the ripple: max(0, tb + T_d(t)).
  double BrakeCapacity(double tb_nm, double t_s) const {
    return std::max(0.0, tb_nm + TorqueAt(t_s));
  }
};

void ValidateDisturbanceDef(const DisturbanceDef& def);  // throws ConfigError

}  // namespace brakelab

#endif  // BRAKELAB_VEHICLE_BRAKE_DISTURBANCE_H_
