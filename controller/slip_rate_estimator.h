// Slip-rate estimate x2 ≈ λ' from sampled slip: a backward difference over the control period,
// then an optional first-order low-pass with time constant τ (exact discretisation):
//   x2_raw[k] = (λ[k] − λ[k−1]) / Ts,   x2[k] = x2_raw[k] + (x2[k−1] − x2_raw[k]) e^(−Ts/τ)
// The first sample returns 0. τ = 0 disables the filter (the difference alone lags by Ts/2).
#ifndef BRAKELAB_CONTROLLER_SLIP_RATE_ESTIMATOR_H_
#define BRAKELAB_CONTROLLER_SLIP_RATE_ESTIMATOR_H_

namespace brakelab {

class SlipRateEstimator {
 public:
  explicit SlipRateEstimator(double filter_time_constant_s = 0.0) : tau_(filter_time_constant_s) {}
  void Reset() {
    primed_ = false;
    rate_ = 0.0;
  }
  double Update(double slip, double period_s);

 private:
  double tau_;
  bool primed_ = false;
  double last_slip_ = 0.0;
  double rate_ = 0.0;
};

}  // namespace brakelab

#endif  // BRAKELAB_CONTROLLER_SLIP_RATE_ESTIMATOR_H_
