#include "brakelab/controller/slip_rate_estimator.h"

#include <cmath>

namespace brakelab {

double SlipRateEstimator::Update(double slip, double period_s) {
  if (!primed_) {
    primed_ = true;
    last_slip_ = slip;
    rate_ = 0.0;
    return rate_;
  }
  const double raw = (slip - last_slip_) / period_s;
  last_slip_ = slip;
  if (tau_ > 0.0) {
    rate_ = raw + (rate_ - raw) * std::exp(-period_s / tau_);
  } else {
    rate_ = raw;
  }
  return rate_;
}

}  // namespace brakelab
