// Online road-surface identification for reference.type = "identified" (docs/design.md §10;
// controller/README.md, "Surface identification"): the ECU matches its own friction estimate
// against a bank of candidate μ(λ) curves and tracks the best match's λ*. It is never told the
// surface under the wheel.
//
// Per control period, from the ECU's own signals (delivered torque Tb, measured ω, estimated v̂),
// all low-passed by the same first-order filter F(s) = 1/(τ s + 1):
//   ω_f' = (ω − ω_f)/τ                       (the exact derivative of the filtered signal)
//   F̂x = (Tb_f − J ω_f') / R                 (wheel spin equation J ω' = R Fx − Tb)
//   μ̂ = F̂x / F̂z,   λ̂ = (v̂_f − ω_f R) / max(v̂_f, v_floor)
// Each candidate p is fitted with its own friction scale s (the road's θ, unknown as well), pulled
// toward s = 1 by a prior of weight P = scale_prior · Σ ρ^j, over exponentially forgotten data:
//   J_p = min_s Σ_j ρ^j (μ̂_j − s μ_p(λ̂_j))² + P (s − 1)²  =  A + P − (B_p + P)² / (C_p + P)
//   A = Σ ρ^j μ̂²,  B_p = Σ ρ^j μ̂ μ_p,  C_p = Σ ρ^j μ_p²,  ρ = e^(−Ts/T_mem),
// updated only while the wheel brakes (Tb_f > 0, v̂ above the gate speed). The reference is λ* of
// the match (θ scales μ, not λ*), and λd = reference.slip until the first update. The match is
// argmin_p J_p, with hysteresis: a challenger replaces it only when J_new < switch_ratio · J_match.
#ifndef BRAKELAB_CONTROLLER_SURFACE_IDENTIFIER_H_
#define BRAKELAB_CONTROLLER_SURFACE_IDENTIFIER_H_

#include <functional>
#include <string>
#include <vector>

namespace brakelab {

struct SurfaceCandidate {
  std::string name;
  std::function<double(double)> mu;  // μ(λ) at θ = 1
  double optimal_slip = 0.1;         // its λ*
};

struct SurfaceIdentifierDef {
  std::vector<SurfaceCandidate> candidates;  // the scene fills the presets; none: λd stays `slip`
  double memory_s = 0.03;                    // reference.memory_s: T_mem
  double filter_s = 0.02;                    // reference.filter_s: τ
  double min_speed_mps = 2.0;                // reference.min_speed_mps: gate
  double scale_prior = 1.0;   // reference.scale_prior: P / Σ ρ^j, the pull to s = 1
  double switch_ratio = 0.5;  // reference.switch_ratio: hysteresis, J_new < ratio · J_current
  // The ECU's nominal wheel (the scene fills them from controller.model_* or the vehicle).
  double wheel_inertia_kgm2 = 0.65;
  double wheel_radius_m = 0.33;
  double slip_speed_floor_mps = 1.0;
  std::vector<double> normal_load_n{342.0 * 9.8};  // F̂z per wheel (car_def.h order)
};

void ValidateSurfaceIdentifierDef(const SurfaceIdentifierDef& def);  // throws ConfigError

class SurfaceIdentifier {
 public:
  // `wheel` picks F̂z from def.normal_load_n; `initial_slip` is λd before the first match.
  SurfaceIdentifier(const SurfaceIdentifierDef& def, int wheel, double initial_slip);
  void Reset();
  // One control period: returns the identified λ*.
  double Update(double brake_torque_nm, double omega_radps, double v_mps, double period_s);

  double optimal_slip() const { return slip_; }
  int best() const { return best_; }  // index into def.candidates, −1 before the first match
  double mu_estimate() const { return mu_hat_; }
  double slip_estimate() const { return slip_hat_; }

 private:
  SurfaceIdentifierDef def_;
  double fz_n_;
  double initial_slip_;
  bool primed_ = false;
  double tb_f_ = 0.0, omega_f_ = 0.0, v_f_ = 0.0;
  double mu_hat_ = 0.0, slip_hat_ = 0.0;
  double weight_ = 0.0, mu_sq_ = 0.0;     // Σ ρ^j, Σ ρ^j μ̂²
  std::vector<double> cross_, model_sq_;  // Σ ρ^j μ̂ μ_p, Σ ρ^j μ_p²
  int best_ = -1;
  double slip_ = 0.0;
};

}  // namespace brakelab

#endif  // BRAKELAB_CONTROLLER_SURFACE_IDENTIFIER_H_
