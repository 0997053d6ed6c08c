#include "brakelab/regulation/criteria.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "brakelab/common/text_format.h"

namespace brakelab {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

double MaxAbsLateralOffset(const TraceTable& table) {
  const auto c = table.FindColumn("y_m");
  if (!c) return 0.0;
  double m = 0.0;
  for (size_t i = 0; i < table.rows(); ++i) m = std::max(m, std::abs(table.at(i, *c)));
  return m;
}

std::vector<RegtestCheck> EvaluateCriteria(const RegtestCriteria& c, const RegtestMeasurement& m) {
  std::vector<RegtestCheck> out;
  if (!c.no_lock_wheels.empty()) {
    RegtestCheck k{"no_lock", "", "", true, 0.0, 0.0};
    std::string locked, missing, names;
    for (const std::string& w : c.no_lock_wheels) {
      names += (names.empty() ? "" : ", ") + w;
      const auto it = std::find_if(m.wheel_locked.begin(), m.wheel_locked.end(),
                                   [&](const auto& p) { return p.first == w; });
      if (it == m.wheel_locked.end()) {
        missing += (missing.empty() ? "" : ", ") + w;
      } else if (it->second) {
        locked += (locked.empty() ? "" : ", ") + w;
      }
      k.measured_value += it == m.wheel_locked.end() || it->second;  // failing wheels, against 0
    }
    k.pass = locked.empty() && missing.empty();
    k.measured = !missing.empty() ? "no wheel " + missing
                 : locked.empty() ? "none locked"
                                  : locked + " locked";
    k.limit = names + " unlocked";
    out.push_back(k);
  }
  if (c.max_stopping_distance_m) {
    RegtestCheck k{"max_stopping_distance_m", "",
                   "≤ " + FormatFixed(*c.max_stopping_distance_m, 2) + " m", false};
    k.pass = m.stopped && m.stopping_distance_m <= *c.max_stopping_distance_m;
    k.measured = m.stopped ? FormatFixed(m.stopping_distance_m, 2) + " m" : "did not stop";
    k.measured_value = m.stopped ? m.stopping_distance_m : kNaN;
    k.limit_value = *c.max_stopping_distance_m;
    out.push_back(k);
  }
  if (c.max_abs_lateral_offset_m) {
    RegtestCheck k{"max_abs_lateral_offset_m", FormatFixed(m.max_abs_lateral_offset_m, 2) + " m",
                   "≤ " + FormatFixed(*c.max_abs_lateral_offset_m, 2) + " m", false};
    k.pass = m.max_abs_lateral_offset_m <= *c.max_abs_lateral_offset_m;
    k.measured_value = m.max_abs_lateral_offset_m;
    k.limit_value = *c.max_abs_lateral_offset_m;
    out.push_back(k);
  }
  if (c.min_adhesion_utilisation) {
    RegtestCheck k{"min_adhesion_utilisation", "",
                   "ε ≥ " + FormatFixed(*c.min_adhesion_utilisation, 2), false};
    k.pass = m.adhesion_utilisation >= *c.min_adhesion_utilisation;  // NaN fails
    k.measured = std::isfinite(m.adhesion_utilisation)
                     ? "ε = " + FormatFixed(m.adhesion_utilisation, 3)
                     : "ε not measured";
    k.measured_value = m.adhesion_utilisation;
    k.limit_value = *c.min_adhesion_utilisation;
    out.push_back(k);
  }
  if (m.end_reason) {
    RegtestCheck k{"on_wheels", "", "upright, on 4 wheels", true};
    std::string lifted;
    double longest = 0.0;
    for (const auto& [name, t] : m.air_time_s) {
      if (t <= 0.0) continue;
      lifted += (lifted.empty() ? "" : ", ") + name;
      longest = std::max(longest, t);
    }
    const bool overturned = *m.end_reason == EndReasonName(EndReason::kOverturned);
    k.pass = !overturned && lifted.empty();
    k.measured = overturned       ? "overturned"
                 : lifted.empty() ? "on 4 wheels"
                                  : lifted + " lifted (" + FormatFixed(longest, 2) + " s)";
    out.push_back(k);
  }
  return out;
}

}  // namespace brakelab
