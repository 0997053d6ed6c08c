// The brake-torque ripple both vehicles take on every braked wheel (scene [disturbance]).
#ifndef BRAKELAB_VEHICLE_BRAKE_DISTURBANCE_H_
#define BRAKELAB_VEHICLE_BRAKE_DISTURBANCE_H_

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
  double TorqueAt(double t_s) const;
  // The brake's friction capacity under the ripple: max(0, tb + T_d(t)).
  double BrakeCapacity(double tb_nm, double t_s) const;
};

void ValidateDisturbanceDef(const DisturbanceDef& def);  // throws ConfigError

}  // namespace brakelab

#endif  // BRAKELAB_VEHICLE_BRAKE_DISTURBANCE_H_
