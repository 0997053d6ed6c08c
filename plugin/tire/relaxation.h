// First-order tire relaxation (plugin/tire/README.md, "Relaxation"; Pacejka, Tire and Vehicle
// Dynamics, ch. 8): the slip the tire force sees lags the kinematic slip by a rolled distance σ,
//   σκ dκ'/dt + |vx| κ'      = vx − ωR      (braking-positive, as TireSlip::slip_ratio)
//   σα dz/dt  + |vx| z       = vy,  α' = atan z  (z = tan α': the lateral deflection over σα)
// Steady state: κ' = (vx − ωR)/|vx| and α' = atan(vy/|vx|), the TireSlip definitions. No speed
// floor: a locked wheel relaxes to κ' = 1 at every speed > 0, where controller/slip.h's floored
// slip reads v/v_floor < 1 below the floor.
#ifndef BRAKELAB_PLUGIN_TIRE_RELAXATION_H_
#define BRAKELAB_PLUGIN_TIRE_RELAXATION_H_

#include "brakelab/plugin/tire/tire_model.h"

namespace brakelab {

struct RelaxationDef {
  double longitudinal_m = 0.2;  // tire.relaxation_longitudinal_m: σκ
  double lateral_m = 0.3;       // tire.relaxation_lateral_m: σα
};

// Velocities of one wheel over a step, in its heading frame (as TireSlip).
struct WheelVelocity {
  double vx_mps = 0.0;             // wheel-centre speed along the heading
  double vy_mps = 0.0;             // wheel-centre speed to the left
  double rolling_speed_mps = 0.0;  // ωR: the tread's speed relative to the hub
};

class SlipRelaxation {
 public:
  explicit SlipRelaxation(const RelaxationDef& def = {});  // validates; throws ConfigError

  // Advances the states over step_s ≥ 0 with the velocities held over the step, by the exact
  // solution of the linear ODEs: unconditionally stable, monotone (never overshoots the steady
  // state) for any step_s·|vx|/σ, and exact at vx = 0 (where the states integrate, undamped).
  // Throws std::invalid_argument for a negative or non-finite step.
  void Step(const WheelVelocity& v, double step_s);

  // Sets the states, e.g. to the kinematic slip at the start of a run.
  void Reset(double slip_ratio = 0.0, double slip_angle_rad = 0.0);

  double slip_ratio() const { return kappa_; }  // κ'
  double slip_angle_rad() const;                // α' in (−π/2, π/2)

  // The relaxed slip with a normal load, for TireModel::Force.
  TireSlip Slip(double fz_n) const { return {slip_ratio(), slip_angle_rad(), fz_n}; }

  const RelaxationDef& def() const { return def_; }

 private:
  RelaxationDef def_;
  double kappa_ = 0.0;      // κ'
  double tan_alpha_ = 0.0;  // z = tan α'
};

}  // namespace brakelab

#endif  // BRAKELAB_PLUGIN_TIRE_RELAXATION_H_
