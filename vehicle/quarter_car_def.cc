#include "brakelab/vehicle/quarter_car_def.h"

#include "brakelab/common/config_error.h"

namespace brakelab {

void ValidateQuarterCarDef(const QuarterCarDef& def) {
  RequirePositive(def.mass_kg, "vehicle.mass_kg");
  RequirePositive(def.wheel_mass_kg, "vehicle.wheel_mass_kg");
  if (!(def.wheel_mass_kg < def.mass_kg)) {
    throw ConfigError("vehicle.wheel_mass_kg", "a wheel mass below vehicle.mass_kg");
  }
  RequirePositive(def.wheel_inertia_kgm2, "vehicle.wheel_inertia_kgm2");
  RequirePositive(def.wheel_radius_m, "vehicle.wheel_radius_m");
  RequireNonNegative(def.initial_speed_mps, "vehicle.initial_speed_mps");
  RequirePositive(def.gravity_mps2, "sim.gravity_mps2");
  RequirePositive(def.slip_speed_floor_mps, "tire.slip_speed_floor_mps");
  ValidateRelaxationDef(def.relaxation);
  ValidateDisturbanceDef(def.disturbance);
}

}  // namespace brakelab
