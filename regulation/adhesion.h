// ECE R13-H Annex 6, adhesion utilisation (docs/design.md §10, "Regulation tests"): the annex's
// constants, the crossing times and braking rates it reads off a stop, and the axle adhesion
// coefficients it derives from single-axle stops. Arithmetic only: no I/O, no runs (the command
// that runs the procedure is app/regtest_command.h).
#ifndef BRAKELAB_REGULATION_ADHESION_H_
#define BRAKELAB_REGULATION_ADHESION_H_

#include <vector>

namespace brakelab {

// The ECE R13-H Annex 6 constants of one adhesion-utilisation test (annex defaults).
struct AdhesionProcedure {
  double abs_start_kmh = 55.0, abs_from_kmh = 45.0, abs_to_kmh = 15.0, abs_constant_s = 0.849;
  double axle_start_kmh = 50.0, axle_from_kmh = 40.0, axle_to_kmh = 20.0, axle_constant_s = 0.566;
  // Rolling resistance of the unbraked axle, as a fraction of its static load (annex: 0.015 if it
  // is driven, 0.010 if not); the car is rear-driven (CommonRoad BMW 320i).
  double front_braked_resistance = 0.015;  // the rear (driven) axle rolls
  double rear_braked_resistance = 0.010;   // the front (undriven) axle rolls
  double torque_resolution = 1.0 / 64.0;   // bisection stops at (hi − lo) ≤ this · lo
  // The single-axle brake builds up at a constant rate over this time (brake.rate_limit_nmps), as
  // a driver's application does: a step torque overshoots the slip at onset, before the load has
  // moved to the front axle, and locks the wheel at a torque the settled stop would hold.
  double axle_apply_time_s = 0.3;
};

// The time at which `v` first falls through `speed` (linear interpolation between samples), or
// NaN if it never does. `t` and `v` are the same length.
double CrossingTime(const std::vector<double>& t, const std::vector<double>& v, double speed_mps);

// Annex 6 braking rate z = constant / (t_to − t_from), in units of g; NaN if a crossing is
// missing.
double BrakingRate(const std::vector<double>& t, const std::vector<double>& v, double from_kmh,
                   double to_kmh, double constant_s);

// The axle's adhesion from a single-axle stop at braking rate z_m (Annex 6, Appendix 2):
//   k_f = (z_m P g − c_r F_r) / (F_f + (h/E) z_m P g)
//   k_r = (z_m P g − c_f F_f) / (F_r − (h/E) z_m P g)
// F_f, F_r static axle loads [N], P mass [kg], h CG height, E wheelbase, c the unbraked axle's
// rolling-resistance fraction.
struct AxleLoads {
  double mass_kg = 0, gravity_mps2 = 9.81, front_n = 0, rear_n = 0, cg_height_m = 0,
         wheelbase_m = 1;
};
double FrontAxleAdhesion(double z_m, const AxleLoads& l, double rear_resistance);
double RearAxleAdhesion(double z_m, const AxleLoads& l, double front_resistance);
// k_M = (k_f F_f,dyn + k_r F_r,dyn) / (P g), F_f,dyn = F_f + (h/E) z_AL P g, F_r,dyn = F_r − ...
double WeightedAdhesion(double k_f, double k_r, double z_al, const AxleLoads& l);

}  // namespace brakelab

#endif  // BRAKELAB_REGULATION_ADHESION_H_
