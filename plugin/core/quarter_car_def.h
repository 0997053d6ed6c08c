// Quarter-vehicle parameters shared by the analytic and the Bullet plant (paper Table 1).
#ifndef BRAKELAB_PLUGIN_CORE_QUARTER_CAR_DEF_H_
#define BRAKELAB_PLUGIN_CORE_QUARTER_CAR_DEF_H_

#include "brakelab/controller/slip.h"
#include "brakelab/plugin/tire/relaxation.h"

namespace brakelab {

// A known brake-torque ripple T_d(t) = bias + amplitude · sin(2π f t) (disc thickness variation,
// pad friction changes). It is part of the brake's friction torque in both plants: the brake's
// capacity is max(0, Tb + T_d(t)), so like the brake it opposes the spin, can hold the wheel, and
// never drives or reverses it. In the slip dynamics it enters as D = R T_d' / (J v) while the
// wheel spins (scene [disturbance]).
struct DisturbanceDef {
  double bias_nm = 0.0;       // disturbance.brake_torque_bias_nm
  double amplitude_nm = 0.0;  // disturbance.brake_torque_amplitude_nm
  double frequency_hz = 0.0;  // disturbance.brake_torque_frequency_hz
  double TorqueAt(double t_s) const;
  // The brake's friction capacity under the ripple: max(0, tb + T_d(t)).
  double BrakeCapacity(double tb_nm, double t_s) const;
};

void ValidateDisturbanceDef(const DisturbanceDef& def);  // throws ConfigError

struct QuarterCarDef {
  double mass_kg = 342.0;            // vehicle.mass_kg: whole quarter-vehicle mass, wheel included
  double wheel_mass_kg = 20.0;       // vehicle.wheel_mass_kg: part of mass_kg (Bullet's wheel body)
  double wheel_inertia_kgm2 = 0.65;  // vehicle.wheel_inertia_kgm2: spin inertia J
  double wheel_radius_m = 0.33;      // vehicle.wheel_radius_m: rolling radius R
  double initial_speed_mps = 20.0;  // vehicle.initial_speed_mps: v0 (wheel rolls freely: ω0 = v0/R)
  double gravity_mps2 = 9.8;        // sim.gravity_mps2: paper Table 1 uses 9.8
  double slip_speed_floor_mps = kDefaultSlipSpeedFloorMps;  // tire.slip_speed_floor_mps
  // tire.relaxation_*_m: the relaxed slip that takes over below the floor (relaxation.h
  // TireSlipRatio; the quarter car uses the longitudinal length only).
  RelaxationDef relaxation;
  DisturbanceDef disturbance;
};

void ValidateQuarterCarDef(const QuarterCarDef& def);  // throws ConfigError naming the key

}  // namespace brakelab

#endif  // BRAKELAB_PLUGIN_CORE_QUARTER_CAR_DEF_H_
