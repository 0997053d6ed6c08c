// A step response's features, read the same way off a plant's trace and off a closed form
// (tests/plugin/bullet_car_body_test.cc, tests/vehicle/double_track_plant_test.cc).
#ifndef BRAKELAB_TESTS_SUPPORT_STEP_FEATURES_H_
#define BRAKELAB_TESTS_SUPPORT_STEP_FEATURES_H_

#include <cmath>
#include <numbers>
#include <vector>

namespace brakelab::testing {

// The first extrema of a step response: the peak after the rise, then the trough.
struct Extrema {
  double peak_t = 0.0, peak = 0.0, trough_t = 0.0, trough = 0.0;
};
inline Extrema FirstExtrema(const std::vector<double>& t, const std::vector<double>& x) {
  Extrema e;
  size_t i = 1;
  while (i + 1 < x.size() && !(x[i] >= x[i - 1] && x[i] > x[i + 1])) ++i;
  e.peak_t = t[i];
  e.peak = x[i];
  while (i + 1 < x.size() && !(x[i] <= x[i - 1] && x[i] < x[i + 1])) ++i;
  e.trough_t = t[i];
  e.trough = x[i];
  return e;
}

// What a step response shows, read the same way off the Bullet trace and off the closed form:
// the damped frequency from the half period between the first peak and trough, the damping ratio
// from the half-cycle decrement ln(x1/x2) = π ζ/√(1 − ζ²), the overshoot and the steady value.
struct StepFeatures {
  double steady = 0.0, overshoot = 0.0, peak_t = 0.0;
  double damped_frequency_hz = 0.0, damping_ratio = 0.0;
};
inline StepFeatures Features(const std::vector<double>& t, const std::vector<double>& x,
                             double steady) {
  const Extrema e = FirstExtrema(t, x);
  StepFeatures f;
  f.steady = steady;
  f.overshoot = e.peak / steady - 1.0;
  f.peak_t = e.peak_t;
  f.damped_frequency_hz = 0.5 / (e.trough_t - e.peak_t);
  const double dec = std::log((e.peak - steady) / (steady - e.trough));
  f.damping_ratio = dec / std::hypot(std::numbers::pi, dec);
  return f;
}

}  // namespace brakelab::testing

#endif  // BRAKELAB_TESTS_SUPPORT_STEP_FEATURES_H_
