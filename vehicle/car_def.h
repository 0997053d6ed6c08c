// The full vehicle's parameters, shared by the Bullet car (plugin/bullet_car.h) and the analytic
// double-track reference (vehicle/double_track_plant.h), so both plants read one definition.
// Frames (docs/design.md §9): body x forward, y left, z up; the road's x forward at the start,
// y to the driver's left. Wheels are indexed front-left, front-right, rear-left, rear-right.
//
// Defaults: a mid-size passenger car, the BMW 320i parameter set of the CommonRoad vehicle
// models (vehicle ID 2; Althoff, Koschi & Manzinger, "CommonRoad: Composable benchmarks for
// motion planning on roads", IEEE IV 2017), converted to SI: total mass 1093.3 kg, a = 1.156 m,
// b = 1.422 m, CG height 0.574 m, front track 1.387 m, sprung-mass inertias (yaw 1791.6, pitch
// 1565.8, roll 207.3 kg·m²), wheel spin inertia 1.7 kg·m², rolling radius 0.344 m, and the mean
// of its front/rear spring (24 445 / 19 629 N/m) and damper (1786 / 1649 N·s/m) rates.
#ifndef BRAKELAB_VEHICLE_CAR_DEF_H_
#define BRAKELAB_VEHICLE_CAR_DEF_H_

#include <array>
#include <string_view>

#include "brakelab/controller/slip.h"
#include "brakelab/tire/relaxation.h"
#include "brakelab/vehicle/brake_disturbance.h"

namespace brakelab {

inline constexpr int kCarWheels = 4;
enum CarWheel : int { kFrontLeft = 0, kFrontRight = 1, kRearLeft = 2, kRearRight = 3 };
// Trace-column prefixes and record names, in wheel-index order.
inline constexpr std::array<std::string_view, kCarWheels> kCarWheelNames = {"fl", "fr", "rl", "rr"};
inline constexpr bool IsFrontWheel(int i) { return i < 2; }
inline constexpr bool IsLeftWheel(int i) { return i % 2 == 0; }

// How the analytic plant finds the wheel loads (vehicle.load_transfer; the Bullet car always
// integrates its bodies): kDynamic integrates the sprung body's heave, pitch and roll on the
// springs, dampers and the tires' vertical springs (docs/design.md §9, "Body dynamics in the
// analytic plant"); kQuasiStatic takes the steady transfer m a_x h/L and m a_y h/t at every
// instant.
enum class LoadTransfer { kDynamic, kQuasiStatic };
inline constexpr std::array<std::string_view, 2> kLoadTransferNames = {"dynamic", "quasi_static"};

struct CarDef {
  double mass_kg = 1093.3;             // vehicle.mass_kg: total, the four wheels included
  double wheelbase_m = 2.578;          // vehicle.wheelbase_m: L = a + b
  double cg_to_front_axle_m = 1.156;   // vehicle.cg_to_front_axle_m: a (whole car's CG at rest)
  double cg_height_m = 0.574;          // vehicle.cg_height_m: h above the road (whole car, at rest)
  double track_width_m = 1.387;        // vehicle.track_width_m: both axles
  double yaw_inertia_kgm2 = 1791.6;    // vehicle.yaw_inertia_kgm2: chassis (sprung body) about z
  double pitch_inertia_kgm2 = 1565.8;  // vehicle.pitch_inertia_kgm2: chassis about y
  double roll_inertia_kgm2 = 207.3;    // vehicle.roll_inertia_kgm2: chassis about x
  double suspension_stiffness_npm = 22000.0;  // vehicle.suspension_stiffness_npm: per corner
  double suspension_damping_nspm = 1700.0;    // vehicle.suspension_damping_nspm: per corner
  double wheel_mass_kg = 20.0;                // vehicle.wheel_mass_kg: per wheel
  double wheel_inertia_kgm2 = 1.7;            // vehicle.wheel_inertia_kgm2: spin inertia J
  double wheel_radius_m = 0.344;              // vehicle.wheel_radius_m: rolling radius R
  // vehicle.tire_vertical_*: the tire's radial spring k_t (CommonRoad vehicle 2's K_zt =
  // 10 842.89 lbf/ft) and damper c_t (CommonRoad gives none): Fz = k_t · deflection + c_t ·
  // deflection rate, ≥ 0, the normal load of both plants' bodies.
  double tire_vertical_stiffness_npm = 158243.0;
  double tire_vertical_damping_nspm = 0.0;
  LoadTransfer load_transfer = LoadTransfer::kDynamic;  // vehicle.load_transfer (analytic plant)
  double initial_speed_mps = 100.0 / 3.6;  // vehicle.initial_speed_mps: v0, straight ahead
  // Driving resistances (docs/design.md §9, "Driving resistances"), both 0 by default so a car
  // that only brakes keeps its numbers. vehicle.rolling_resistance_coefficient: f_r, a torque
  // f_r Fz r_l against each wheel's spin (the contact pressure's offset ahead of the hub), so a
  // free-rolling wheel's tire carries Fx = f_r Fz.
  double rolling_resistance_coefficient = 0.0;
  // vehicle.drag_coefficient, vehicle.frontal_area_m2, vehicle.air_density_kgpm3: the
  // aerodynamic drag ½ ρ Cd A |v| v against the CG's horizontal velocity in still air, on the
  // sprung body (no lift, no pitch moment). ρ = 1.225 kg/m³ is ISO 2533's sea-level atmosphere;
  // A = 2.2 m² about a mid-size saloon's frontal area.
  double drag_coefficient = 0.0;
  double frontal_area_m2 = 2.2;
  double air_density_kgpm3 = 1.225;
  // vehicle.rear_grip_scale: the rear tyres' friction relative to the road's, their force (and
  // μmax) times this: a car whose rear axle lets go first, the oversteering car of the sine with
  // dwell (docs/design.md §11). 1: every tyre alike.
  double rear_grip_scale = 1.0;
  double gravity_mps2 = 9.81;                               // sim.gravity_mps2
  double slip_speed_floor_mps = kDefaultSlipSpeedFloorMps;  // tire.slip_speed_floor_mps
  // tire.relaxation_*_m: the relaxed κ' and tan α' that take over below the floor
  // (tire/relaxation.h TireSlipRatio, TireSlipAngle), every wheel.
  RelaxationDef relaxation;
  DisturbanceDef disturbance;  // [disturbance]: the same ripple on each wheel's brake
};

// Wheel i's friction relative to the road's: rear_grip_scale at the rear, 1 at the front.
inline double GripScale(const CarDef& def, int i) {
  return IsFrontWheel(i) ? 1.0 : def.rear_grip_scale;
}

// Throws ConfigError naming the scene key: every value finite and positive, the CG strictly
// between the axles, the CG above the wheel centres, the wheels lighter than the car.
void ValidateCarDef(const CarDef& def);

// ½ ρ Cd A [kg/m]: the drag force is this times |v| v.
inline double DragFactorKgpm(const CarDef& def) {
  return 0.5 * def.air_density_kgpm3 * def.drag_coefficient * def.frontal_area_m2;
}

// What the plants derive from a CarDef, in one place so they agree by construction.
struct CarMassProperties {
  double a_m = 0.0, b_m = 0.0;   // CG to front / rear axle (whole car)
  double chassis_mass_kg = 0.0;  // mass_kg − 4 wheel_mass_kg
  // The chassis's own CG in the whole car's CG frame (x forward, z up): the wheels sit at the
  // axles at hub height R, so the chassis's CG is where the whole car's CG stays at (0, 0, 0).
  double chassis_cg_x_m = 0.0, chassis_cg_z_m = 0.0;
  // Hub positions at rest, in the whole car's CG frame (x forward, y left, z up).
  std::array<double, kCarWheels> hub_x_m{}, hub_y_m{}, hub_z_m{};
  // Static wheel loads m g b/(2L) front, m g a/(2L) rear [N] (docs/design.md §9).
  std::array<double, kCarWheels> static_fz_n{};
  // Yaw inertia of the whole car about its CG: chassis + wheel masses (parallel axis) + wheel
  // inertias about their vertical diameters (J/2 each).
  double total_yaw_inertia_kgm2 = 0.0;
};
CarMassProperties DeriveMassProperties(const CarDef& def);  // validates first

}  // namespace brakelab

#endif  // BRAKELAB_VEHICLE_CAR_DEF_H_
