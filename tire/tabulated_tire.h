// Tabulated friction curve for measured data: μ at given slip points on [0, 1], linearly
// interpolated, held flat beyond the last point, odd-extended for λ < 0, scaled by θ.
#ifndef BRAKELAB_TIRE_TABULATED_TIRE_H_
#define BRAKELAB_TIRE_TABULATED_TIRE_H_

#include <string>
#include <vector>

#include "brakelab/tire/tire_model.h"

namespace brakelab {

struct TabulatedDef {
  std::vector<double> slip;  // strictly increasing, first point 0, all in [0, 1]
  std::vector<double> mu;    // μ at each slip point, finite, mu[0] = 0
  double theta = 1.0;
  std::string label = "tabulated";
};

class TabulatedTire final : public TireModel {
 public:
  // Validates, including μ ≥ 0 at every knot and μmax ≤ kMaxPeakFriction (tire/README.md,
  // "Physical validity"); throws ConfigError.
  explicit TabulatedTire(const TabulatedDef& def);

  double Mu(double slip) const override;
  double MuSlope(double slip) const override;
  double MuMax() const override { return mu_max_; }
  double OptimalSlip() const override { return slip_opt_; }
  double theta() const override { return def_.theta; }
  std::string label() const override { return def_.label; }

 private:
  // Index i of the interval [slip[i], slip[i+1]] holding a ≥ 0 (a < slip.back()).
  size_t Interval(double a) const;

  TabulatedDef def_;
  double slip_opt_ = 0.0;
  double mu_max_ = 0.0;
};

}  // namespace brakelab

#endif  // BRAKELAB_TIRE_TABULATED_TIRE_H_
