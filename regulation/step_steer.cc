#include "brakelab/regulation/step_steer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "brakelab/common/config_error.h"
#include "brakelab/common/text_format.h"
#include "brakelab/regulation/sine_with_dwell.h"

namespace brakelab {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The first time from `from_s` on at which s·x reaches `level` (> 0), less t0; NaN if never.
double TimeTo(const std::vector<double>& t, const std::vector<double>& x, double s, double level,
              double from_s, double t0) {
  for (size_t i = 0; i < t.size(); ++i) {
    if (t[i] >= from_s && s * x[i] >= level) return t[i] - t0;
  }
  return kNaN;
}

}  // namespace

void ValidateStepSteerProcedure(const StepSteerProcedure& p) {
  RequirePositive(p.speed_kmh, "step_steer.speed_kmh");
  RequirePositive(p.lateral_accel_mps2, "step_steer.lateral_accel_mps2");
  RequireNonNegative(p.run_in_s, "step_steer.run_in_s");
  RequirePositive(p.steer_time_s, "step_steer.steer_time_s");
  RequirePositive(p.steady_window_s, "step_steer.steady_window_s");
  RequireInRange(p.hold_s, p.steady_window_s + 0.5, 60.0, "step_steer.hold_s");
}

StepSteerResponse EvaluateStepSteer(const TraceTable& trace, double t_start_s,
                                    const StepSteerProcedure& p) {
  StepSteerResponse out;
  const std::vector<double> t = trace.ColumnValues("t_s"), r = trace.ColumnValues("yaw_rate_degps"),
                            ay = LateralAcceleration(trace);
  if (t.empty() || !(t.back() - p.steady_window_s > t_start_s + p.steer_time_s)) return out;
  double sr = 0.0, sa = 0.0;
  int n = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    if (t[i] < t.back() - p.steady_window_s) continue;
    sr += r[i];
    sa += ay[i];
    ++n;
  }
  out.steady_yaw_rate_degps = sr / n;
  out.steady_lateral_accel_mps2 = sa / n;
  // ISO 7401 §9.2: times from 50 % of the steering input; the response's own sign.
  const double t50 = t_start_s + 0.5 * p.steer_time_s;
  const double s = out.steady_yaw_rate_degps >= 0.0 ? 1.0 : -1.0;
  const double rss = s * out.steady_yaw_rate_degps, ass = s * out.steady_lateral_accel_mps2;
  out.yaw_rate_response_time_s = TimeTo(t, r, s, 0.9 * rss, t_start_s, t50);
  out.lateral_accel_response_time_s = TimeTo(t, ay, s, 0.9 * ass, t_start_s, t50);
  double peak = -std::numeric_limits<double>::infinity(), peak_t = kNaN;
  for (size_t i = 0; i < t.size(); ++i) {
    if (t[i] >= t_start_s && s * r[i] > peak) {
      peak = s * r[i];
      peak_t = t[i];
    }
  }
  out.yaw_rate_peak_time_s = peak_t - t50;
  out.yaw_rate_overshoot_pct = rss > 0.0 ? std::max(0.0, (peak / rss - 1.0) * 100.0) : kNaN;
  return out;
}

std::vector<RegtestCheck> StepSteerChecks(const std::vector<StepSteerResponse>& runs,
                                          const StepSteerCriteria& c) {
  std::vector<RegtestCheck> out;
  auto check = [&](const char* name, const std::optional<double>& limit,
                   double StepSteerResponse::*field, int decimals, const std::string& unit) {
    if (!limit) return;
    double worst = runs.empty() ? kNaN : -std::numeric_limits<double>::infinity();
    for (const StepSteerResponse& r : runs) {
      worst = std::isnan(r.*field) || std::isnan(worst) ? kNaN : std::max(worst, r.*field);
    }
    RegtestCheck k{name, std::isnan(worst) ? "not reached" : FormatFixed(worst, decimals) + unit,
                   "≤ " + FormatFixed(*limit, decimals) + unit, false};
    k.pass = worst <= *limit;
    k.measured_value = worst;
    k.limit_value = *limit;
    out.push_back(k);
  };
  check("max_yaw_rate_response_time_s", c.max_yaw_rate_response_time_s,
        &StepSteerResponse::yaw_rate_response_time_s, 3, " s");
  check("max_yaw_rate_overshoot_pct", c.max_yaw_rate_overshoot_pct,
        &StepSteerResponse::yaw_rate_overshoot_pct, 1, " %");
  check("max_lateral_accel_response_time_s", c.max_lateral_accel_response_time_s,
        &StepSteerResponse::lateral_accel_response_time_s, 3, " s");
  return out;
}

}  // namespace brakelab
