// The car body's linear pitch-plane and roll-plane models and its lift-off thresholds, in closed
// form from a CarDef and the tire's vertical spring (docs/design.md §9, "Body pitch and roll:
// closed forms and the Bullet car"). Engine-neutral: the Bullet car's tests hold it to these.
//
// The model is the Bullet car's (plugin/bullet_car.h): a sprung body of mass m_s = m − 4 m_w with
// CarDef's principal inertias at its own CG, which sits at x_c, z_c from the whole car's CG
// (DeriveMassProperties): h_s = h + z_c above the road, a_s = a − x_c behind the front axle,
// b_s = b + x_c ahead of the rear one. Each corner is a sliding pillar along the body's z: the
// joint holds the hub's x and y and the camber, the spring k and damper c act along the pillar,
// and below the hub (mass m_w) a tire spring k_t (damper c_t) meets the road.
//
// 1. The corner. The wheel hop mode, √((k + k_t)/m_w) ≈ 15 Hz, is ten times the body's, so for
//    the body the wheel is massless: the corner is (k ∥ c) in series with (k_t ∥ c_t), the
//    complex stiffness Z(ω) = Z_s Z_t/(Z_s + Z_t), Z_s = k + iωc, Z_t = k_t + iωc_t. At ω = 0 it
//    is k_e = k k_t/(k + k_t) = 19 315 N/m for the defaults (12 % below k: the series tire
//    matters). At the body's ω ≈ 9 rad/s, Re Z = 20 360 N/m and Im Z/ω = 1300 N·s/m: the tire
//    takes part of the motion, so the damper sees less of it (to first order c (k_t/(k+k_t))²).
//    A mode's stiffness and damping are Z at its own frequency (a fixed point); steady values use
//    k_e.
// 2. The pitch moment. Braking at d, the wheel i's tire force Fx_i acts at the road. The joint
//    carries the wheel's horizontal force, Fx_i − m_w d, to the body at the hub (height R), and
//    the brake, on a wheel slowing at ω' = −d/R, passes T_b = R Fx_i + J d/R to the body as a
//    nose-down couple. About the sprung CG:
//       M = Σ (h_s − R)(Fx_i − m_w d) + Σ T_b = d (m_s h_s + 4 m_w R + 4 J/R) = d (m h + 4 J/R),
//    using Σ Fx_i = m d and m h = m_s h_s + 4 m_w R. So the arm is the whole car's h, not h_s, and
//    the wheels' spin-down adds 4J/R (3 % here): the brake reaction moves each tire force to the
//    road, as for a sliding-pillar (zero anti-dive) suspension. Per g: m h + 4J/R = 647.3 kg·m
//    against m_s h_s = 600.0 kg·m.
// 3. The pitch stiffness. A nose-down pitch θ of the body about its CG compresses the front
//    corners by a_s θ and extends the rear by b_s θ: with k the corner's (k_e, or Re Z of a
//    mode), K_θθ = 2 k(a_s² + b_s²), coupled to heave z by K_zθ = 2 k (b_s − a_s), K_zz = 4 k.
//    Tilting the pillars by θ makes the joint's hub rows carry the sprung weight's component
//    m_s g θ at the hubs, h_s − R below the sprung CG: a negative stiffness
//    G = m_s g (h_s − R), 2 % of K_θθ. The steady pitch under a pure moment lets heave settle:
//       θ_ss = M (K⁻¹)_θθ = M/(k_e L² − G),   since K_θθ − K_zθ²/K_zz = k L².
//    Defaults: 2.89° per g.
// 4. The pitch inertia. Pitching about the sprung CG drags the hubs fore and aft by (h_s − R) θ;
//    a rolling wheel moves with its mass m_w plus J/R² (its tire spins it), so the body pitches
//    about the height z* where that horizontal momentum cancels and
//       I_θ = I_yy + m_s (h_s − z*)² + 4 (m_w + J/R²)(z* − R)²   (1573 against 1565.8 kg·m²:
//    the chassis-CG offset and the wheels add 0.5 %).
// 5. Heave and pitch. For the defaults the uncoupled heave (1.43 Hz) and pitch (1.47 Hz)
//    frequencies are close, so the small coupling K_zθ mixes them: two modes, 1.36 and 1.54 Hz,
//    both in θ. The pitch response to a braking step is their modal sum (PitchStepResponseRad),
//    with each mode's ζ from the same corner (k and c are the same at every corner, so the
//    damping is proportional to the stiffness but for G).
// 6. Roll. The lateral force reaches the body the same way (the joint at the hub, the camber row
//    with the couple R Fy): the roll centre is on the ground and M = m h a_y; in a steady turn at
//    yaw rate r = a_y/v the spinning wheels (ω = v/R) add the gyroscopic roll moment
//    Σ J ω r = 4 J a_y/R (plugin/README.md, "Gyroscopic term on"), so M = (m h + 4 J/R) a_y, the
//    same arm as in pitch. Stiffness k_e t² − G (four corners at ±t/2, the same pillar tilt
//    term), so φ_ss = (m h + 4 J/R) a_y/(k_e t² − G) = 10.5° per g; no anti-roll bar.
//    What the body rolls about depends on what holds the hubs sideways, and the tires' lateral
//    force on the hubs' lateral speed, 4 C_α/v ≈ 16 kN·s/m at 20 m/s, is neither nothing nor
//    rigid against m_s ω. Free, the body rolls about the whole car's CG height,
//       I = I_xx + m_s (h_s − h)² + 4 m_w (h − R)² + 4 J/2 = 215 kg·m² (2.14 Hz);
//    held, about the hub height, I = I_xx + m_s (h_s − R)² + 4 J/2 = 273 kg·m² (1.88 Hz); the
//    wheels roll with the body (camber held). Driven by the lateral force the body is actually
//    given (its CG's measured lateral acceleration), it rolls about its own CG with
//    I_xx + 4 J/2 = 211 kg·m² (2.17 Hz, ζ = 0.43): `roll`, the mode the tests fit.
// 7. Jacking. The pillar tilts with the body, so a tire force along the road has a component
//    along it: the spring carries Fz cos φ − Fy sin φ, not Fz. When every tire's force is in
//    proportion to its load (the same slip on every wheel, as in a steady turn or under ABS),
//    Fy = μ_y Fz with μ_y = a_y/g, the springs' load difference is (1 − μ_y φ) times the tires',
//    and the corner stiffens, in tire load per unit roll, to 1/((1 − μ_y φ)/k + 1/k_t): a second
//    order term, 5 % at 0.6 g and 6° (SteadyRollRad solves it). Equal brake torques give equal
//    Fx and no jacking in pitch.
// 8. Lift-off, quasi-static. The rear axle load m g a/L − (m h + 4J/R) d/L reaches 0 at
//    d = g a/h (less the J term): with the deceleration at most μ g, the rear lifts when μ h > a.
//    The inner wheels lift at a_y = g t/(2h), the static stability factor. The body's own
//    compliance moves the CG towards the loaded wheels by (m_s/m)(h_s − R) θ and lowers the
//    thresholds; both are given. Dynamic: a step input overshoots the transfer by the step
//    overshoot, so the wheels lift at the threshold divided by (1 + overshoot).
// 9. Pitch-over. With the rear off the road, a car decelerating at μ g on its front wheels tips
//    once its CG passes the line of the resultant of gravity and the inertial force through the
//    front contact, μ z_cg = x_cg. A body pivoting about the contact (a sled) gets there after
//    atan((a − μ h)/(h + μ a)); a body on round wheels pivots about the front axle, the hub
//    staying R above the road with the contact below it, so x_cg = a cos θ − (h − R) sin θ and
//    z_cg = R + a sin θ + (h − R) cos θ: with A = a − μ (h − R), B = h − R + μ a,
//       θ* = acos(μ R/√(A² + B²)) − atan2(B, A),
//    which is the sled's for R → 0 and is 0 exactly when μ h = a. The sprung car gets there in
//    another shape: its rear wheels hang on their springs (spring force −m_w g, travel −Fz0_r/k),
//    its front corners carry m g/2 each (compressed by (m g/2 − Fz0_f)/k, tires by m g/(2 k_t)),
//    which lowers the CG; it tips when its body pitch puts the CG on that line, μ z_cg = x_cg, with
//    the body pivoting about the front hubs (PitchOverBodyPitchRad). Nothing below that pitch holds
//    it but gravity's small margin m g (x_cg − μ z_cg): a rear lifted with enough pitch rate
//    carries the body over.
#ifndef BRAKELAB_VEHICLE_BODY_MODES_H_
#define BRAKELAB_VEHICLE_BODY_MODES_H_

#include <array>

#include "brakelab/vehicle/car_def.h"

namespace brakelab {

// One corner's stiffness and damping at frequency ω: (k ∥ c) in series with (k_t ∥ c_t).
struct CornerImpedance {
  double stiffness_npm = 0.0;  // Re Z(ω)
  double damping_nspm = 0.0;   // Im Z(ω)/ω (the static series damping at ω = 0)
};
CornerImpedance CornerImpedanceAt(const CarDef& def, double omega_radps);

// A linear second-order mode: inertia x'' + damping x' + stiffness x = input.
struct SecondOrderMode {
  double inertia = 0.0;               // kg or kg·m² (modal: 1 for the coupled modes)
  double stiffness = 0.0;             // at the mode's frequency, the pillar-tilt term included
  double damping = 0.0;               // at the mode's frequency
  double natural_frequency_hz = 0.0;  // undamped, √(stiffness/inertia)/2π
  double damping_ratio = 0.0;
  double overshoot = 0.0;  // step overshoot exp(−π ζ/√(1 − ζ²)), 0 when ζ ≥ 1
};

struct BodyModes {
  // The sprung body (point 1 above): mass, CG height h_s, CG behind the front axle a_s and ahead
  // of the rear one b_s.
  double sprung_mass_kg = 0.0, sprung_cg_height_m = 0.0;
  double sprung_to_front_axle_m = 0.0, sprung_to_rear_axle_m = 0.0;
  double corner_static_stiffness_npm = 0.0;   // k_e = k k_t/(k + k_t)
  double pillar_tilt_stiffness_nmprad = 0.0;  // G = m_s g (h_s − R), subtracted in pitch and roll

  // Pitch (> 0 nose down) under a deceleration d > 0.
  double pitch_moment_per_decel_kgm = 0.0;     // M/d = m h + 4 J/R
  double pitch_static_stiffness_nmprad = 0.0;  // k_e L² − G (heave free)
  double pitch_per_decel_radpmps2 = 0.0;       // θ_ss/d
  double pitch_inertia_kgm2 = 0.0;             // I_θ (point 4)
  SecondOrderMode pitch;                       // pitch alone, heave held
  std::array<SecondOrderMode, 2> heave_pitch;  // the coupled modes, lower first (modal units)
  std::array<double, 2> pitch_share{};         // each mode's share of θ_ss (they sum to 1)
  double pitch_step_peak_time_s = 0.0;         // of PitchStepResponseRad
  double pitch_step_overshoot = 0.0;           // peak/θ_ss − 1 of it

  // Roll (> 0 right side down) under a lateral acceleration a_y > 0 (to the left).
  double roll_moment_per_lateral_kgm = 0.0;   // M/a_y = m h + 4 J/R (steady turn)
  double roll_static_stiffness_nmprad = 0.0;  // k_e t² − G
  double roll_per_lateral_radpmps2 = 0.0;     // φ_ss/a_y
  SecondOrderMode roll;                       // about the sprung CG, I_xx + 4 J/2 (point 6)
  SecondOrderMode roll_hubs_free;             // the hubs follow the body sideways (point 6)
  SecondOrderMode roll_hubs_held;             // the tires hold the hubs sideways
};

// Throws ConfigError (ValidateCarDef, which checks the tire's vertical spring too).
BodyModes ComputeBodyModes(const CarDef& def);

// θ(t) [rad] after a deceleration step of d at t = 0 from level, the two heave-pitch modes summed
// (point 5); → d pitch_per_decel_radpmps2.
double PitchStepResponseRad(const BodyModes& modes, double decel_mps2, double t_s);

// Steady pitch [rad] under a deceleration d and steady roll [rad] under a lateral acceleration
// a_y, with the jacking of point 7 when the tire forces are in proportion to the loads (fixed
// point; without it, d pitch_per_decel_radpmps2 and a_y roll_per_lateral_radpmps2).
double SteadyPitchRad(const CarDef& def, const BodyModes& modes, double decel_mps2,
                      bool forces_proportional_to_load);
double SteadyRollRad(const CarDef& def, const BodyModes& modes, double lateral_mps2,
                     bool forces_proportional_to_load);

struct LiftOffThresholds {
  // Straight braking: the deceleration at which the rear axle's load reaches 0.
  double rear_decel_rigid_mps2 = 0.0;    // m g a/(m h + 4 J/R): μ h > a, the J term kept
  double rear_decel_mps2 = 0.0;          // with the settled pitch's CG shift
  double rear_decel_dynamic_mps2 = 0.0;  // a step: the transfer overshoots by the pitch step's
  // Steady cornering: the lateral acceleration at which the inner wheels' load reaches 0.
  double inner_lateral_rigid_mps2 = 0.0;    // g t/(2h), the static stability factor times g
  double inner_lateral_mps2 = 0.0;          // with the settled roll's CG shift
  double inner_lateral_dynamic_mps2 = 0.0;  // a step, with roll_hubs_held's overshoot (the larger)
  // The first inner wheel to lift: with the same corners front and rear each axle takes half the
  // transfer, so the lighter axle's goes first, the rear's for a < b (static axle load
  // m g min(a, b)/L). Settled roll.
  double inner_first_lateral_mps2 = 0.0;
};
LiftOffThresholds ComputeLiftOffThresholds(const CarDef& def, const BodyModes& modes);

// Point 9: the body pitch [rad] at which a rigid car on round wheels, braking at μ g with its rear
// in the air, tips over about its front axle; ≤ 0 when μ h ≥ a (it tips from level).
double PitchOverAngleRad(const CarDef& def, double mu);
// Point 9 for the sprung car: the body pitch [rad, > 0 nose down] at which the car, braking at μ
// on its front wheels with its rear wheels hanging, tips over.
double PitchOverBodyPitchRad(const CarDef& def, double mu);

}  // namespace brakelab

#endif  // BRAKELAB_VEHICLE_BODY_MODES_H_
