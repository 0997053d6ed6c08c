#include "brakelab/sim/metrics.h"

#include <cmath>
#include <cstdio>

#include "brakelab/common/text_format.h"
#include "brakelab/sim/run.h"

namespace brakelab {
namespace {

constexpr unsigned kAll = kInSweep | kInComparison | kInText;

// The table (docs/design.md §6; sim/README.md explains each metric). Every metric counts
// from brake onset: t = 0, or the end of the car's pre-braking phase (docs/design.md §9, "Driving
// and steady state").
const MetricDef kMetricTable[] = {
    {"plant", "", "the plant that ran: bullet or analytic", &RunSummary::plant,
     kInComparison | kInText, "plant", 0},
    {"controller", "", "the controller's name (absmc_ndo, pid, ...)", &RunSummary::controller,
     kInText, "controller", 0},
    {"stopped", "", "reached sim.stop_speed_mps before sim.max_time_s", &RunSummary::stopped,
     kInSweep | kInText, "stopped", 0},
    {"end_reason", "", "why the run ended: stopped, max_time or overturned (the car)",
     &RunSummary::end_reason, kInSweep | kInComparison | kInText, "end reason", 0},
    {"stopping_distance_m", "m", "distance from brake onset to v = stop speed (interpolated)",
     &RunSummary::stopping_distance_m, kAll, "stopping distance", 3},
    {"stopping_time_s", "s", "time from brake onset to v = stop speed",
     &RunSummary::stopping_time_s, kAll, "stopping time", 3},
    {"ideal_distance_m", "m",
     "(v0² − v_stop²)/(2 g μmax), segment by segment, v0 the speed at brake onset: the physical "
     "limit",
     &RunSummary::ideal_distance_m, kInSweep | kInText, "ideal distance", 3},
    {"distance_ratio", "-",
     "stopping_distance_m / ideal_distance_m (1 is the limit); NaN if the run did not stop",
     &RunSummary::distance_ratio, kAll, "distance ratio", 4},
    {"wheel_locked", "",
     "ωR < 0.05 v for longer than metrics.lock_min_duration_s (0.1 s) while v > "
     "metrics.lock_min_speed_mps (15 km/h), from brake onset: FMVSS 135's and R13-H's lock; the "
     "car: any wheel",
     &RunSummary::wheel_locked, kAll, "wheel locked", 0},
    {"peak_brake_torque_nm", "N·m", "largest brake torque capacity commanded",
     &RunSummary::peak_brake_torque_nm, kAll, "peak brake torque", 1},
    {"slip_rms_error", "-", "RMS of λ − λd over the active window", &RunSummary::slip_rms_error,
     kAll, "slip RMS error", 4},
    {"slip_overshoot_pct", "%", "max(λ − λd)/λd · 100 over the active window",
     &RunSummary::slip_overshoot_pct, kAll, "slip overshoot", 2},
    {"settling_time_s", "s", "from when |λ − λd| ≤ 5 % λd to the window's end; NaN if never",
     &RunSummary::settling_time_s, kAll, "settling time", 4},
    {"brake_cycles_per_s", "1/s",
     "brake cycles per second over the active window: falls of the brake torque by 20 % of its "
     "running maximum, with as much rise between two (the car: the mean of its wheels)",
     &RunSummary::brake_cycles_per_s, kAll, "brake cycles", 2},
    {"valve_switches_per_s", "1/s",
     "changes of a hydraulic brake's valve mode (build, hold, dump) per second over the active "
     "window (the car: the mean of its wheels); NaN for a brake without valves",
     &RunSummary::valve_switches_per_s, kAll, "valve switches", 1},
    {"metrics_window_s", "s", "length of the active window: onset until v < metrics_end_speed",
     &RunSummary::metrics_window_s, kInText, "metrics window", 3},
    {"physics_steps", "", "physics steps the run took (the car: its pre-braking phase's too)",
     &RunSummary::physics_steps, kInText, "physics steps", 0},
    {"rejected_controller_outputs", "",
     "controller commands that were not a torque in [0, brake.max_torque_nm] (NaN, ±inf, "
     "negative, too large) and were replaced by the previous command",
     &RunSummary::rejected_controller_outputs, kInSweep | kInText, "rejected controller outputs",
     0},
    {"wall_time_s", "s", "wall-clock time of the run (not deterministic)", &RunSummary::wall_time_s,
     kInSweep | kInText | kNotDeterministic, "wall time", 3},
    {"heading_change_deg", "deg", "ψ at the stop − ψ at brake onset (> 0: turned left)",
     &RunSummary::heading_change_deg, kAll, "heading change", 2, kCarMetric},
    {"max_yaw_rate_degps", "deg/s", "largest |yaw rate| from brake onset",
     &RunSummary::max_yaw_rate_degps, kAll, "max yaw rate", 2, kCarMetric},
    {"lateral_offset_m", "m",
     "the CG at the stop, left of its heading line at brake onset (> 0: drifted left; the road y "
     "when the brakes come on at the start)",
     &RunSummary::lateral_offset_m, kAll, "lateral offset", 3, kCarMetric},
    {"max_pitch_deg", "deg", "largest |pitch| of the body from brake onset",
     &RunSummary::max_pitch_deg, kAll, "max pitch", 2, kCarMetric},
    {"max_roll_deg", "deg", "largest |roll| of the body from brake onset",
     &RunSummary::max_roll_deg, kAll, "max roll", 2, kCarMetric},
    {"max_air_time_s", "s",
     "longest time any wheel spent with Fz = 0 from brake onset (spells ≥ 5 ms)",
     &RunSummary::max_air_time_s, kAll, "max wheel air time", 3, kCarMetric},
};

const WheelMetricDef kWheelMetricTable[] = {
    {"name", "", "fl, fr, rl, rr", &WheelSummary::name},
    {"locked", "",
     "ωR < 0.05 v_hub for longer than metrics.lock_min_duration_s while the car's v > "
     "metrics.lock_min_speed_mps",
     &WheelSummary::locked},
    {"slip_rms_error", "-", "RMS of κ − λd over the active window", &WheelSummary::slip_rms_error},
    {"peak_brake_torque_nm", "N·m", "largest brake torque capacity commanded",
     &WheelSummary::peak_brake_torque_nm},
    {"mean_fz_n", "N", "mean normal load from brake onset", &WheelSummary::mean_fz_n},
    {"air_time_s", "s", "time with Fz = 0, in spells of at least 5 ms", &WheelSummary::air_time_s},
    {"brake_cycles_per_s", "1/s", "brake cycles per second over the active window",
     &WheelSummary::brake_cycles_per_s},
    {"valve_switches_per_s", "1/s",
     "valve mode changes per second over the active window; NaN without valves",
     &WheelSummary::valve_switches_per_s},
};

struct CsvVisitor {
  const RunSummary& s;
  std::string operator()(double RunSummary::*f) const { return FormatDouble(s.*f); }
  std::string operator()(bool RunSummary::*f) const { return s.*f ? "true" : "false"; }
  std::string operator()(long RunSummary::*f) const { return std::to_string(s.*f); }
  std::string operator()(std::string RunSummary::*f) const { return s.*f; }
};

}  // namespace

std::span<const MetricDef> Metrics() { return kMetricTable; }
std::span<const WheelMetricDef> WheelMetrics() { return kWheelMetricTable; }

std::string WheelJson(const WheelSummary& w) {
  JsonObject o;
  for (const WheelMetricDef& m : WheelMetrics()) {
    if (const auto* f = std::get_if<double WheelSummary::*>(&m.field)) {
      o.Number(m.name, w.**f);
    } else if (const auto* f = std::get_if<std::string WheelSummary::*>(&m.field)) {
      o.String(m.name, w.**f);
    } else {
      o.Raw(m.name, w.*std::get<bool WheelSummary::*>(m.field) ? "true" : "false");
    }
  }
  return o.str();
}

std::string MetricCsvValue(const MetricDef& m, const RunSummary& s) {
  return std::visit(CsvVisitor{s}, m.field);
}

std::string MetricJsonValue(const MetricDef& m, const RunSummary& s) {
  if (const auto* f = std::get_if<double RunSummary::*>(&m.field)) return JsonNumber(s.**f);
  if (const auto* f = std::get_if<std::string RunSummary::*>(&m.field)) return JsonString(s.**f);
  return MetricCsvValue(m, s);
}

std::string MetricText(const MetricDef& m, const RunSummary& s) {
  if (const auto* f = std::get_if<double RunSummary::*>(&m.field)) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", m.decimals, s.**f);
    return m.unit.empty() || m.unit == "-" ? buf : std::string(buf) + " " + std::string(m.unit);
  }
  if (const auto* f = std::get_if<bool RunSummary::*>(&m.field)) return s.**f ? "yes" : "no";
  return MetricCsvValue(m, s);
}

bool SameMetrics(const RunSummary& a, const RunSummary& b, std::string* which) {
  if (a.wheels.size() != b.wheels.size()) {
    if (which) *which = "wheels";
    return false;
  }
  for (size_t i = 0; i < a.wheels.size(); ++i) {
    if (WheelJson(a.wheels[i]) != WheelJson(b.wheels[i])) {
      if (which) *which = "wheels[" + std::to_string(i) + "]";
      return false;
    }
  }
  for (const MetricDef& m : Metrics()) {
    if (m.uses & kNotDeterministic) continue;
    bool same = true;
    if (const auto* f = std::get_if<double RunSummary::*>(&m.field)) {
      const double x = a.**f, y = b.**f;
      same = x == y || (std::isnan(x) && std::isnan(y));
    } else {
      same = MetricCsvValue(m, a) == MetricCsvValue(m, b);
    }
    if (!same) {
      if (which) *which = std::string(m.name);
      return false;
    }
  }
  return true;
}

std::string MetricColumns(unsigned use, bool is_car) {
  std::string out;
  for (const MetricDef& m : Metrics()) {
    if (!(m.uses & use) || !Reports(m, is_car)) continue;
    if (!out.empty()) out += ',';
    out += m.name;
  }
  return out;
}

}  // namespace brakelab
