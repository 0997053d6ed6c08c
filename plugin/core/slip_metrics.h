// Running slip-tracking metrics over the active window (docs/design.md §6), shared by the
// quarter car's and the car's run loops.
#ifndef BRAKELAB_PLUGIN_CORE_SLIP_METRICS_H_
#define BRAKELAB_PLUGIN_CORE_SLIP_METRICS_H_

#include <algorithm>
#include <cmath>
#include <limits>

#include "brakelab/plugin/core/run.h"

namespace brakelab {

inline constexpr double kSettlingBand = 0.05;  // docs/design.md §6: ±5 % of λd

// Running slip-tracking metrics (docs/design.md §6).
class SlipMetrics {
 public:
  void Add(double t, double h, double slip, double ref) {
    const double e = slip - ref;
    sum_sq_ += e * e * h;
    window_ += h;
    end_t_ = t;
    if (ref > 0.0) max_over_ = std::max(max_over_, e / ref);
    if (std::abs(e) > kSettlingBand * std::abs(ref)) last_outside_ = t;
  }
  double window_s() const { return window_; }
  double sum_sq() const { return sum_sq_; }
  double rms() const { return window_ > 0.0 ? std::sqrt(sum_sq_ / window_) : 0.0; }
  double overshoot_pct() const { return 100.0 * max_over_; }
  // Settled: inside the band from last_outside_ on, up to the window's end; NaN if never.
  double settling_time_s() const {
    return window_ > 0.0 && last_outside_ < end_t_ ? last_outside_
                                                   : std::numeric_limits<double>::quiet_NaN();
  }
  void Finish(RunSummary& s) const {
    s.metrics_window_s = window_;
    s.slip_rms_error = rms();
    s.slip_overshoot_pct = overshoot_pct();
    s.settling_time_s = settling_time_s();
  }

 private:
  double sum_sq_ = 0.0, window_ = 0.0, max_over_ = 0.0, last_outside_ = 0.0, end_t_ = 0.0;
};

}  // namespace brakelab

#endif  // BRAKELAB_PLUGIN_CORE_SLIP_METRICS_H_
