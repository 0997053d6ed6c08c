// A friction curve that fails: μ(λ) is NaN at every slip. The plug-in must stop applying forces
// and say why (plugin/README.md), on the quarter car and on the car alike.
#ifndef BRAKELAB_TESTS_SUPPORT_NAN_TIRE_H_
#define BRAKELAB_TESTS_SUPPORT_NAN_TIRE_H_

#include <limits>
#include <string>

#include "brakelab/tire/tire_model.h"

namespace brakelab::testing {

class NanTire final : public TireModel {
 public:
  double Mu(double) const override { return std::numeric_limits<double>::quiet_NaN(); }
  double MuSlope(double) const override { return 0.0; }
  double MuMax() const override { return 1.0; }
  double OptimalSlip() const override { return 0.1; }
  double theta() const override { return 1.0; }
  std::string label() const override { return "nan"; }
};

}  // namespace brakelab::testing

#endif  // BRAKELAB_TESTS_SUPPORT_NAN_TIRE_H_
