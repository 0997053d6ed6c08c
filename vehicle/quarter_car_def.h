// Quarter-vehicle parameters shared by the analytic and the Bullet plant (paper Table 1).
#ifndef BRAKELAB_VEHICLE_QUARTER_CAR_DEF_H_
#define BRAKELAB_VEHICLE_QUARTER_CAR_DEF_H_

#include "brakelab/controller/slip.h"
#include "brakelab/tire/relaxation.h"
#include "brakelab/vehicle/brake_disturbance.h"

namespace brakelab {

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

#endif  // BRAKELAB_VEHICLE_QUARTER_CAR_DEF_H_
