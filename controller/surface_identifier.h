// Online estimate of the μ–slip peak for reference.type = "identified" (docs/design.md §10;
// controller/README.md, "Surface identification"). The ECU is never told the surface and holds
// no list of surfaces: it fits a curve of Burckhardt's shape to its own friction estimate and
// tracks that curve's peak.
//
// Per control period, from the ECU's own signals (delivered torque Tb, measured ω, estimated v̂):
//   λ = (v̂ − ω R) / max(v̂, v_floor)                 the slip
//   y = F[Tb + J ω'] / (R F̂z)                         F[μ], from J ω' = R Fx − Tb (eq. 1)
//   φ_c = (F[1 − e^(−c λ)], −F[λ], F[ω']/(R F̂z))      the regressors, through the same filter
// F(s) = 1/(τ s + 1), fed each period's means of Tb, ω' and φ (so that eq. 1 holds between
// them). Filtering both sides of μ = φᵀθ keeps the fit unbiased while λ moves; filtering λ
// first would pair μ̂ with a smeared slip.
// The family y = a (1 − e^(−c λ)) − b λ + e ω'/(R F̂z) (e: the nominal J's error) is linear in
// θ = (a, b, e) for each c of a log-spaced grid; each c keeps exponentially forgotten, weighted
// normal equations (ρ = e^(−Ts/T_mem), w_j smaller where J ω' outweighs the tyre's term) with
// weak ridges that pull b toward 0 (no fall seen: the peak lies beyond the data) and e toward 0:
//   (S_c + P) θ = r_c,  S_c = Σ ρ^j w_j φφᵀ,  r_c = Σ ρ^j w_j φ y,  J_c = Σ ρ^j w_j y² − r_cᵀ θ
// The best c (argmin J_c, interpolated between grid points) gives the target, the slip where
// the fitted slope a c e^(−c λ) − b has fallen to κ a:
//   λ̂* = ln(a c / (max(b, 0) + κ a)) / c,   clamped to [slip_min, slip_max]
// κ > 0 puts it at the peak on a curve that falls after it and at the knee of a plateau (ice),
// whose peak the data cannot locate. A slope-sign test on the local regression line of y on λ
// overrides a fit that puts λ̂* below a slip where μ still rises steeply. λd moves toward λ̂* at
// most slip_rate_ps · λd per second, with a small sinusoidal dither that keeps the data showing
// the curve around the operating slip. A μ-jump (the fit mispredicting y for jump_periods
// periods) drops the old surface's data.
#ifndef BRAKELAB_CONTROLLER_SURFACE_IDENTIFIER_H_
#define BRAKELAB_CONTROLLER_SURFACE_IDENTIFIER_H_

#include <array>
#include <vector>

#include "brakelab/controller/wheel_load_estimator.h"

namespace brakelab {

struct SurfaceIdentifierDef {
  double memory_s = 0.04;      // reference.memory_s: T_mem
  double filter_s = 0.005;     // reference.filter_s: τ
  double min_speed_mps = 2.0;  // reference.min_speed_mps: no update below this v̂
  double slip_min = 0.03;      // reference.slip_min: λ̂* clamped to [slip_min, slip_max]
  // reference.start_slip: λd at brake onset, held until the slip first reaches it (the minimax of
  // μ(λ)/μ* over the presets' curves, docs/design.md §10, "Surface identification")
  double start_slip = 0.25;
  double slip_max = 0.5;        // reference.slip_max
  double slip_rate_ps = 100.0;  // reference.slip_rate_ps: |λd'| ≤ slip_rate_ps · λd
  double dither = 0.04;         // reference.dither: probing amplitude, × λd
  double dither_hz = 25.0;      // reference.dither_hz
  double prior = 1e-3;          // reference.prior: ridge weight on b, per unit of W
  double flat_slope = 0.05;     // reference.flat_slope: κ, the fitted slope μ'/a at the target
  double rise_slope = 1.0;      // reference.rise_slope: the slope-sign test's threshold, μ'/μ̄
  double jump_error = 0.3;      // reference.jump_error: relative misprediction of a μ-jump
  int jump_periods = 3;         // reference.jump_periods: for that many periods in a row
  // The ECU's nominal wheel (the scene fills them from controller.model_* or the vehicle).
  double wheel_inertia_kgm2 = 0.65;
  double wheel_radius_m = 0.33;
  double slip_speed_floor_mps = 1.0;
  // The tone wheel's teeth when the ECU reads its own wheel sensors (sensors.wheel_teeth), 0 with
  // oracle sensors. The identifier then also stops where the wheel gives fewer than
  // kEdgesPerMemory edges per T_mem (SurfaceIdentifier::gate_speed_mps).
  int wheel_teeth = 0;
  std::vector<double> normal_load_n{342.0 * 9.8};  // F̂z per wheel at rest (car_def.h order)
  WheelLoadDef load_transfer;                      // F̂z while braking (the car's; none: static)
};

void ValidateSurfaceIdentifierDef(const SurfaceIdentifierDef& def);  // throws ConfigError

class SurfaceIdentifier {
 public:
  static constexpr int kShapes = 32;  // the c grid, log-spaced over [kShapeMin, kShapeMax]
  static constexpr double kShapeMin = 3.0, kShapeMax = 400.0;

  // `wheel` picks F̂z from def.normal_load_n; λd starts at def.start_slip.
  SurfaceIdentifier(const SurfaceIdentifierDef& def, int wheel);
  void Reset();
  // One control period: `brake_torque_nm` is the brake's mean torque over it, ω and v the
  // readings at its end. Returns λd, the reference the slip loop tracks. `held`: the ECU has
  // this wheel's brake released or re-applying (control_loop.h, Release), a transient it caused
  // and not the tyre's curve: the filters follow it, so that they are consistent when it ends,
  // but the fit, the slope-sign test and λd wait for it to end.
  double Update(double brake_torque_nm, double omega_radps, double v_mps, double period_s,
                bool held = false);
  // F̂z for the next updates (WheelLoadEstimator); the last fits' data keep the loads they had.
  void SetNormalLoad(double normal_load_n) { fz_n_ = normal_load_n; }
  // The tyre's braking force the last update read, F[Tb + J ω']/R [N].
  double tyre_force_n() const { return mu_hat_ * fz_n_; }

  // The v̂ below which the fit stops: reference.min_speed_mps, or with the ECU's own wheel sensors
  // the speed at which a wheel near λ* = 0.3 gives kEdgesPerMemory edges per T_mem, if higher.
  // Below it the tone wheel's edges are too sparse for ω' within the filter's τ, and the fit
  // would learn the observer's interpolation instead of the tyre.
  static constexpr double kEdgesPerMemory = 5.0;
  double gate_speed_mps() const { return gate_mps_; }

  double optimal_slip() const { return slip_; }                     // λd (centre + dither)
  double peak_estimate() const { return peak_; }                    // λ̂* of the best fit
  double centre_slip() const { return centre_; }                    // λd without the dither
  double mu_estimate() const { return mu_hat_; }                    // y = F[μ]
  double slip_estimate() const { return slip_hat_; }                // F[λ]
  double shape() const { return best_ < 0 ? 0.0 : shape_[best_]; }  // c* (0 before a fit)

 private:
  struct Fit {
    double s11 = 0.0, s12 = 0.0, s13 = 0.0, s22 = 0.0, s23 = 0.0, s33 = 0.0;  // S_c
    double r1 = 0.0, r2 = 0.0, r3 = 0.0;                                      // r_c
    double f1 = 0.0;                   // F[1 − e^(−c λ)]
    double g_prev = 0.0;               // 1 − e^(−c λ) at the last period's end
    double a = 0.0, b = 0.0, e = 0.0;  // the fit (e: the nominal J's error)
  };

  double Knee(double a, double b, double c) const;

  struct Local {
    // Σ ρ^j w_j (1, λ, y, λ², λ y, y²), y = μ̂ less the last fit's inertia term
    double w = 0.0, x = 0.0, y = 0.0, xx = 0.0, xy = 0.0, yy = 0.0;
  };

  SurfaceIdentifierDef def_;
  double static_fz_n_;  // F̂z at rest, def.normal_load_n's
  double fz_n_ = 0.0;   // F̂z now
  std::array<double, kShapes> shape_{};
  std::array<Fit, kShapes> fit_{};
  Local local_;
  bool primed_ = false;
  double gate_mps_ = 0.0;
  // λd's centre, exponentially averaged (τ = kSettleMemories T_mem) from when the memory first
  // filled: Σ and the weights' Σ, so that the mean carries no start value
  double settled_sum_ = 0.0, settled_weight_ = 0.0;
  double hold_left_s_ = 0.0;  // how long the fit still waits after a held period
  double tb_f_ = 0.0, omega_dot_f_ = 0.0, lambda_f_ = 0.0;  // F[Tb], F[ω'], F[λ]
  double omega_prev_ = 0.0, lambda_prev_ = 0.0;             // ω and λ at the last period's end
  double mu_hat_ = 0.0, slip_hat_ = 0.0;
  double y_sq_ = 0.0;     // Σ ρ^j w_j y² (W = Σ ρ^j w_j is local_.w)
  double samples_ = 0.0;  // Σ ρ^j, whatever the weights: the memory's fill
  int best_ = -1;
  int misses_ = 0;
  double rise_wait_s_ = 0.0;
  double rise_floor_ = 0.0;
  double reached_ = 0.0;  // the largest F[λ] the data reached
  double peak_ = 0.0, centre_ = 0.0, slip_ = 0.0, phase_ = 0.0;
};

}  // namespace brakelab

#endif  // BRAKELAB_CONTROLLER_SURFACE_IDENTIFIER_H_
