// Burckhardt tire-road friction (paper eq. 4; Kiencke & Nielsen, Automotive Control Systems):
//   μ(λ) = θ [c1 (1 − e^(−c2 λ)) − c3 λ],  λ ≥ 0,  odd-extended for λ < 0.
//   λ* = ln(c1 c2 / c3) / c2,  μmax = μ(λ*).
#ifndef BRAKELAB_TIRE_BURCKHARDT_TIRE_H_
#define BRAKELAB_TIRE_BURCKHARDT_TIRE_H_

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "brakelab/tire/tire_model.h"

namespace brakelab {

struct BurckhardtCoefficients {
  double c1 = 1.2801;  // [-]  dry asphalt by default
  double c2 = 23.99;   // [-]
  double c3 = 0.52;    // [-]
};

struct BurckhardtDef {
  BurckhardtCoefficients c;
  double theta = 1.0;  // tire.theta: friction scale, the controller's unknown
  std::string label = "custom";
};

// The seven presets of docs/design.md §2, by name ("dry_asphalt", ..., "ice").
std::optional<BurckhardtCoefficients> BurckhardtPreset(std::string_view name);
const std::vector<std::string>& BurckhardtPresetNames();

class BurckhardtTire final : public TireModel {
 public:
  // Validates, including μ ≥ 0 on [0, 1] and μmax ≤ kMaxPeakFriction (tire/README.md,
  // "Physical validity"); throws ConfigError.
  explicit BurckhardtTire(const BurckhardtDef& def);

  double Mu(double slip) const override;
  double MuSlope(double slip) const override;
  // θ c1 c2 e^{−c2 λ} − θ c3 with θ c1 e^{−c2 λ} = θ c1 − θ c3 λ − μ: no exponential.
  double MuSlopeGivenMu(double slip, double mu) const override;
  double MuMax() const override { return mu_max_; }
  double OptimalSlip() const override { return slip_opt_; }
  double theta() const override { return def_.theta; }
  std::string label() const override { return def_.label; }
  const BurckhardtCoefficients& coefficients() const { return def_.c; }

 private:
  BurckhardtDef def_;
  double slip_opt_ = 0.0;
  double mu_max_ = 0.0;
};

}  // namespace brakelab

#endif  // BRAKELAB_TIRE_BURCKHARDT_TIRE_H_
