#include "brakelab/regulation/sine_with_dwell.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "brakelab/common/config_error.h"
#include "brakelab/common/text_format.h"

namespace brakelab {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// The column's value at time t, linearly interpolated between rows; NaN outside the trace.
double ValueAt(const std::vector<double>& t, const std::vector<double>& v, double t_s) {
  if (t.empty() || t_s < t.front() || t_s > t.back()) return kNaN;
  const auto it = std::lower_bound(t.begin(), t.end(), t_s);
  const size_t j = static_cast<size_t>(it - t.begin());
  if (j == 0 || t[j] == t_s) return v[j];
  const double w = (t_s - t[j - 1]) / (t[j] - t[j - 1]);
  return v[j - 1] + w * (v[j] - v[j - 1]);
}

}  // namespace

void ValidateSineWithDwellProcedure(const SineWithDwellProcedure& p) {
  RequirePositive(p.speed_kmh, "sine_with_dwell.speed_kmh");
  RequireNonNegative(p.coast_s, "sine_with_dwell.coast_s");
  RequirePositive(p.sis_rate_degps, "sine_with_dwell.sis_rate_degps");
  RequirePositive(p.sis_target_g, "sine_with_dwell.sis_target_g");
  RequireInRange(p.sis_fit_min_g, 0.0, p.sis_target_g, "sine_with_dwell.sis_fit_min_g");
  RequireInRange(p.sis_fit_max_g, p.sis_target_g, 2.0, "sine_with_dwell.sis_fit_max_g");
  RequirePositive(p.frequency_hz, "sine_with_dwell.frequency_hz");
  RequireNonNegative(p.dwell_s, "sine_with_dwell.dwell_s");
  RequirePositive(p.first_a, "sine_with_dwell.first_a");
  RequirePositive(p.step_a, "sine_with_dwell.step_a");
  RequireInRange(p.last_a, p.first_a, 100.0, "sine_with_dwell.last_a");
  RequirePositive(p.min_last_deg, "sine_with_dwell.min_last_deg");
  RequireInRange(p.max_deg, p.min_last_deg, 1000.0, "sine_with_dwell.max_deg");
  RequireInRange(p.max_ratio_1s, 0.0, 1.0, "sine_with_dwell.max_ratio_1s");
  RequireInRange(p.max_ratio_1_75s, 0.0, 1.0, "sine_with_dwell.max_ratio_1_75s");
  RequireNonNegative(p.min_displacement_m, "sine_with_dwell.min_displacement_m");
  RequirePositive(p.displacement_time_s, "sine_with_dwell.displacement_time_s");
  RequireNonNegative(p.displacement_from_a, "sine_with_dwell.displacement_from_a");
  RequireInRange(p.after_cos_s, 1.75, 60.0, "sine_with_dwell.after_cos_s");
}

std::vector<double> SineWithDwellAmplitudes(double a_deg, const SineWithDwellProcedure& p) {
  std::vector<double> out;
  if (!(a_deg > 0.0)) return out;
  // S7.9.4: the last run is the greater of last_a · A and min_last_deg, unless an increment up to
  // last_a · A passes max_deg: then it is max_deg.
  const double last =
      p.last_a * a_deg <= p.max_deg ? std::max(p.last_a * a_deg, p.min_last_deg) : p.max_deg;
  for (int k = 0;; ++k) {
    const double amp = (p.first_a + k * p.step_a) * a_deg;
    if (amp >= last - 1e-9 * last) break;
    out.push_back(amp);
  }
  out.push_back(last);
  return out;
}

std::vector<double> LateralAcceleration(const TraceTable& trace) {
  const std::vector<double> t = trace.ColumnValues("t_s"), vx = trace.ColumnValues("vx_mps"),
                            vy = trace.ColumnValues("vy_mps"),
                            r = trace.ColumnValues("yaw_rate_degps");
  const size_t n = t.size();
  std::vector<double> ay(n, 0.0);
  if (n < 2) return ay;
  for (size_t i = 0; i < n; ++i) {
    const size_t lo = i == 0 ? 0 : i - 1, hi = i + 1 == n ? i : i + 1;
    const double dvy = t[hi] > t[lo] ? (vy[hi] - vy[lo]) / (t[hi] - t[lo]) : 0.0;
    ay[i] = dvy + r[i] / kRadToDeg * vx[i];
  }
  return ay;
}

double SteeringAmplitudeAtTarget(const TraceTable& trace, double steering_ratio,
                                 double gravity_mps2, const SineWithDwellProcedure& p) {
  const std::vector<double> ay = LateralAcceleration(trace);
  const std::vector<double> steer = trace.ColumnValues("steer_deg");
  // Least squares of steering-wheel angle on |a_y| in the window (S7.6.3: A is read at 0.3 g off
  // the line fitted to the data, which averages out the trace's ripple).
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = 0; i < ay.size(); ++i) {
    const double x = std::abs(ay[i]) / gravity_mps2;
    // Past the window's top the car may be at its limit or sliding: nothing after it is read.
    if (x > p.sis_fit_max_g) break;
    if (x < p.sis_fit_min_g) continue;
    const double y = std::abs(steer[i]) * steering_ratio;
    n += 1;
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  const double det = n * sxx - sx * sx;
  if (n < 10 || !(det > 0.0)) return kNaN;
  const double slope = (n * sxy - sx * sy) / det, intercept = (sy - slope * sx) / n;
  return intercept + slope * p.sis_target_g;
}

SineWithDwellRun EvaluateSineWithDwellRun(const TraceTable& trace, double bos_s, double cos_s,
                                          double amplitude_deg, int direction, double a_deg,
                                          const SineWithDwellProcedure& p) {
  SineWithDwellRun run;
  run.amplitude_deg = amplitude_deg;
  run.direction = direction;
  const std::vector<double> t = trace.ColumnValues("t_s"), r = trace.ColumnValues("yaw_rate_degps"),
                            y = trace.ColumnValues("y_m");
  const double reversal_s = bos_s + 0.5 / p.frequency_hz;
  double peak = 0.0;
  for (size_t i = 0; i < t.size(); ++i) {
    if (t[i] >= reversal_s && t[i] <= cos_s) peak = std::max(peak, -direction * r[i]);
  }
  run.peak_yaw_rate_degps = peak;
  const double r1 = ValueAt(t, r, cos_s + 1.0), r2 = ValueAt(t, r, cos_s + 1.75);
  run.ratio_1s = peak > 0.0 ? -direction * r1 / peak : kNaN;
  run.ratio_1_75s = peak > 0.0 ? -direction * r2 / peak : kNaN;
  run.displacement_m =
      direction * (ValueAt(t, y, bos_s + p.displacement_time_s) - ValueAt(t, y, bos_s));
  run.displacement_judged = amplitude_deg >= p.displacement_from_a * a_deg * (1.0 - 1e-9);
  // A NaN (a trace that ended early) fails every comparison.
  run.pass = run.ratio_1s <= p.max_ratio_1s && run.ratio_1_75s <= p.max_ratio_1_75s &&
             (!run.displacement_judged || run.displacement_m >= p.min_displacement_m);
  return run;
}

std::vector<RegtestCheck> SineWithDwellChecks(const std::vector<SineWithDwellRun>& runs,
                                              double a_deg, const SineWithDwellProcedure& p) {
  const bool measured = std::isfinite(a_deg) && !runs.empty();
  double r1 = -std::numeric_limits<double>::infinity(), r2 = r1;
  double disp = std::numeric_limits<double>::infinity();
  int no_peak = 0;
  for (const SineWithDwellRun& r : runs) {
    no_peak += !std::isfinite(r.ratio_1s) || !std::isfinite(r.ratio_1_75s);
    r1 = std::max(r1, r.ratio_1s);
    r2 = std::max(r2, r.ratio_1_75s);
    // A judged run without a displacement (a trace that ended early) counts as none.
    if (r.displacement_judged) {
      disp = std::isfinite(r.displacement_m) ? std::min(disp, r.displacement_m) : -kInf;
    }
  }
  const bool ok = measured && no_peak == 0;
  const std::string why = !measured ? "no A"
                                    : "no yaw-rate peak in " + std::to_string(no_peak) + " of " +
                                          std::to_string(runs.size()) + " runs";
  auto ratio = [&](const char* name, double worst, double limit) {
    RegtestCheck k{name, ok ? FormatFixed(worst, 3) : why, "≤ " + FormatFixed(limit, 2), false};
    k.pass = ok && worst <= limit;
    k.measured_value = ok ? worst : kNaN;
    k.limit_value = limit;
    return k;
  };
  std::vector<RegtestCheck> out;
  out.push_back(ratio("yaw_rate_ratio_1s", r1, p.max_ratio_1s));
  out.push_back(ratio("yaw_rate_ratio_1_75s", r2, p.max_ratio_1_75s));
  const bool judged = disp < kInf;
  RegtestCheck d{"lateral_displacement_m",
                 measured ? (!judged         ? "no run from 5 A"
                             : disp == -kInf ? "a run ended early"
                                             : FormatFixed(disp, 2) + " m")
                          : why,
                 "≥ " + FormatFixed(p.min_displacement_m, 2) + " m", false};
  d.pass = measured && judged && disp >= p.min_displacement_m;
  d.measured_value = measured && judged && std::isfinite(disp) ? disp : kNaN;
  d.limit_value = p.min_displacement_m;
  out.push_back(d);
  return out;
}

}  // namespace brakelab
