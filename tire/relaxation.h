// First-order tire relaxation (tire/README.md, "Relaxation"; Pacejka, Tire and Vehicle
// Dynamics, ch. 8): the slip the tire force sees lags the kinematic slip by a rolled distance σ,
//   σκ dκ'/dt + |vx| κ'      = vx − ωR      (braking-positive, as TireSlip::slip_ratio)
//   σα dz/dt  + |vx| z       = vy,  α' = atan z  (z = tan α': the lateral deflection over σα)
// Steady state: κ' = (vx − ωR)/|vx| and α' = atan(vy/|vx|), the TireSlip definitions. No speed
// floor: a locked wheel relaxes to κ' = 1 at every speed > 0, where controller/slip.h's floored
// slip reads v/v_floor < 1 below the floor.
#ifndef BRAKELAB_TIRE_RELAXATION_H_
#define BRAKELAB_TIRE_RELAXATION_H_

#include <cmath>

#include "brakelab/tire/tire_model.h"

namespace brakelab {

// The smallest σ_eff/σ0 of SlipRelaxation::Track (a sliding tire: σ_eff = 2 mm for σ0 = 0.2 m).
inline constexpr double kMinRelaxationRatio = 0.01;

// Below the floor the states saturate at full sliding: |κ'| ≤ 1 and |tan α'| ≤ this (45°).
inline constexpr double kMaxRelaxedTanSlipAngle = 1.0;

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

void ValidateRelaxationDef(const RelaxationDef& def);  // throws ConfigError naming the tire.* key

// The slip the tire force sees in every plant (tire/README.md, "Relaxation in the plants";
// docs/design.md §9): the relaxed state x' (κ' or z = tan α') blended with the kinematic slip,
// with d = max(|vx|, v_floor),
//   κ_t     = (vx − ωR + (d − |vx|) κ') / d  = κ' + σκ dκ'/dt / d
//   tan α_t = (vy      + (d − |vx|) z ) / d  = z  + σα dz/dt  / d
// At or above the floor (d = |vx|) the state's weight is exactly 0 and this is the instantaneous
// slip of controller/slip.h bit for bit; below it, a spring (x') in parallel with the plain floored
// damper ((vx − ωR)/v_floor), which in steady state (x' = its steady value) equals the kinematic
// slip (vx − ωR)/|vx| at any speed > 0: a locked wheel (κ' = 1) reads κ_t = 1 down to the stop.
inline double TireSlipRatio(double vx_mps, double rolling_speed_mps, double kappa_state,
                            double speed_floor_mps) {
  const double v = vx_mps < 0.0 ? -vx_mps : vx_mps;
  const double d = v > speed_floor_mps ? v : speed_floor_mps;
  return (vx_mps - rolling_speed_mps + (d - v) * kappa_state) / d;
}
double TireSlipAngle(double vx_mps, double vy_mps, double tan_alpha_state,
                     double speed_floor_mps);  // α_t = atan2(vy + (d − |vx|) z, d)

// cos α_t and sin α_t of TireSlipAngle's α_t in exact form, tan α_t = (vy + (d − |vx|) z) / d
// with d > 0, for TireSlip::has_trig: a square root instead of an arctangent and its sine and
// cosine. The same to rounding as the trigonometric functions of TireSlipAngle.
struct SlipAngleTrig {
  double cos = 1.0, sin = 0.0;
};
inline SlipAngleTrig TireSlipAngleTrig(double vx_mps, double vy_mps, double tan_alpha_state,
                                       double speed_floor_mps) {
  const double v = vx_mps < 0.0 ? -vx_mps : vx_mps;
  const double d = v > speed_floor_mps ? v : speed_floor_mps;
  const double lateral = vy_mps + (d - v) * tan_alpha_state;
  if (lateral == 0.0) return {1.0, lateral};  // α = ±0, as TireSlipAngle
  // Speeds of a car: their squares cannot overflow, so hypot's scaling is not needed.
  const double n = std::sqrt(lateral * lateral + d * d);
  return {d / n, lateral / n};
}

class SlipRelaxation {
 public:
  explicit SlipRelaxation(const RelaxationDef& def = {});  // validates; throws ConfigError

  // Advances the states over step_s ≥ 0 with the velocities held over the step, by the exact
  // solution of the linear ODEs: unconditionally stable, monotone (never overshoots the steady
  // state) for any step_s·|vx|/σ, and exact at vx = 0 (where the states integrate, undamped).
  // Throws std::invalid_argument for a negative or non-finite step.
  void Step(const WheelVelocity& v, double step_s);
  // The same with both lengths scaled by stiffness_ratio in (0, 1].
  void Step(const WheelVelocity& v, double step_s, double stiffness_ratio);

  // What the plants call every (wheel) step, with the velocities at its start: at or above the
  // speed floor the states follow the kinematic slip, (vx − ωR)/|vx| and vy/|vx| (their steady
  // state; TireSlipRatio and TireSlipAngle give them no weight there), so below it they start
  // from the slip the tire is at; below the floor they relax by Step. Costs no exponential above.
  // Below the floor the relaxation lengths shrink with the tire's slip stiffness at the relaxed
  // resultant slip s' (Pacejka ch. 7–8, the non-linear transient: σ = σ0 F'(s')/F'(0), i.e. the
  // carcass deflects only while the patch still adheres): σ_eff = σ0 clamp(μ'(s')/μ'(0), r, 1)
  // with r = kMinRelaxationRatio. A sliding tire (a locked wheel, a car sliding sideways) then
  // follows its kinematic slip within a few mm of travel and stores no carcass energy to give back.
  void Track(const WheelVelocity& v, double step_s, double speed_floor_mps, const TireModel& tire);

  // Sets the states, e.g. to the kinematic slip at the start of a run.
  void Reset(double slip_ratio = 0.0, double slip_angle_rad = 0.0);

  double slip_ratio() const { return kappa_; }  // κ'
  double slip_angle_rad() const;                // α' in (−π/2, π/2)

  // The relaxed slip with a normal load, for TireModel::Force.
  TireSlip Slip(double fz_n) const { return {slip_ratio(), slip_angle_rad(), fz_n}; }

  // The slip the tire sees now (TireSlipRatio, TireSlipAngle) at the velocities v.
  double TireSlipRatioAt(const WheelVelocity& v, double speed_floor_mps) const {
    return TireSlipRatio(v.vx_mps, v.rolling_speed_mps, kappa_, speed_floor_mps);
  }
  double TireSlipAngleAt(const WheelVelocity& v, double speed_floor_mps) const {
    return TireSlipAngle(v.vx_mps, v.vy_mps, tan_alpha_, speed_floor_mps);
  }
  double tan_slip_angle() const { return tan_alpha_; }  // z

  const RelaxationDef& def() const { return def_; }

 private:
  RelaxationDef def_;
  double kappa_ = 0.0;      // κ'
  double tan_alpha_ = 0.0;  // z = tan α'
};

}  // namespace brakelab

#endif  // BRAKELAB_TIRE_RELAXATION_H_
