// Running slip-tracking metrics over the active window (docs/design.md §6), shared by the
// quarter car's and the car's run loops.
#ifndef BRAKELAB_SIM_SLIP_METRICS_H_
#define BRAKELAB_SIM_SLIP_METRICS_H_

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "brakelab/controller/brake_controller.h"
#include "brakelab/sim/run.h"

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

// A brake cycle and the valves' activity over the active window (docs/design.md §6, "Brake
// cycles and valve activity"), shared by both run loops. A cycle is one release: the brake
// torque falls from a running maximum by kCycleDrop of it; the next cycle is counted only once
// the torque has risen again from its minimum by as much (a hysteresis, so that a ripple or a
// dither of a few per cent is no cycle). The valves (a hydraulic brake's modulator): each change
// of build / hold / dump is a switch.
class BrakeActivity {
 public:
  static constexpr double kCycleDrop = 0.2;
  // One physics step of `h` at `torque_nm`, the valves in `valve` (none: a brake without valves).
  void Add(double h, double torque_nm, std::optional<ValveMode> valve) {
    window_ += h;
    if (falling_) {
      low_nm_ = std::min(low_nm_, torque_nm);
      if (torque_nm - low_nm_ > kCycleDrop * high_nm_) {
        falling_ = false;
        high_nm_ = torque_nm;
      }
    } else {
      high_nm_ = std::max(high_nm_, torque_nm);
      if (high_nm_ > 0.0 && torque_nm < (1.0 - kCycleDrop) * high_nm_) {
        ++cycles_;
        falling_ = true;
        low_nm_ = torque_nm;
      }
    }
    if (valve && last_valve_ && *valve != *last_valve_) ++switches_;
    if (valve) last_valve_ = valve;
  }
  double cycles_per_s() const { return window_ > 0.0 ? cycles_ / window_ : 0.0; }
  // NaN for a brake without valves.
  double valve_switches_per_s() const {
    if (!last_valve_) return std::numeric_limits<double>::quiet_NaN();
    return window_ > 0.0 ? switches_ / window_ : 0.0;
  }

 private:
  double window_ = 0.0, high_nm_ = 0.0, low_nm_ = 0.0;
  bool falling_ = false;
  long cycles_ = 0, switches_ = 0;
  std::optional<ValveMode> last_valve_;  // none until a valve mode is seen
};

}  // namespace brakelab

#endif  // BRAKELAB_SIM_SLIP_METRICS_H_
