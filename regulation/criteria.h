// A regulation test's pass criteria and their verdicts (docs/design.md §10, "Regulation tests"):
// no lock on the named wheels, a stopping distance, a lateral offset, an adhesion utilisation, and
// for the car four wheels on the road. Arithmetic on what a run measured: no I/O, no runs.
#ifndef BRAKELAB_REGULATION_CRITERIA_H_
#define BRAKELAB_REGULATION_CRITERIA_H_

#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "brakelab/sim/run.h"

namespace brakelab {

// A test's pass criteria; each one that is set is checked (at least one is).
struct RegtestCriteria {
  std::vector<std::string>
      no_lock_wheels;  // these wheels must not lock ("wheel" on the quarter car)
  std::optional<double> max_stopping_distance_m;
  std::optional<double> max_abs_lateral_offset_m;  // max |y| of the CG over the whole stop
  std::optional<double> min_adhesion_utilisation;  // ε ≥ this (kAdhesionUtilisation only)
};

// What a test measured (NaN or empty where the procedure does not measure it).
struct RegtestMeasurement {
  bool stopped = false;
  double stopping_distance_m = 0;
  double max_abs_lateral_offset_m = 0;
  std::vector<std::pair<std::string, bool>> wheel_locked;  // (name, locked) per wheel
  double adhesion_utilisation = 0;                         // ε
  // The car only (empty for the quarter car): how the run ended and which wheels left the road
  // (WheelSummary::air_time_s > 0), for the on-the-wheels check every car test makes.
  std::optional<std::string> end_reason;
  std::vector<std::pair<std::string, double>> air_time_s;  // (name, time in the air) per wheel
};

// One criterion's verdict.
struct RegtestCheck {
  std::string criterion;  // "no_lock", "max_stopping_distance_m", ...
  std::string measured;   // text: "35.69 m", "fl locked", "0.91"
  std::string limit;      // text: "≤ 70 m", "fl, fr unlocked", "≥ 0.75"
  bool pass = false;
  // The same as numbers, in the criterion's unit (results.csv's measured_value, limit_value):
  // metres, ε, or for no_lock the count of listed wheels that locked (or are missing) against 0.
  // NaN where nothing was measured (a run that did not stop, or failed).
  double measured_value = std::numeric_limits<double>::quiet_NaN();
  double limit_value = std::numeric_limits<double>::quiet_NaN();
};

// Checks every criterion that is set, in the order of RegtestCriteria's fields. A wheel named in
// no_lock_wheels that the run does not have fails (named in the measurement). A run that did not
// stop fails the distance criterion. A car run is also checked on its wheels ("on_wheels"): every
// car test here is a braking procedure that assumes four wheels on the road, so an overturn or a
// wheel in the air fails it (docs/design.md §9, "Lift-off and overturning").
std::vector<RegtestCheck> EvaluateCriteria(const RegtestCriteria& c, const RegtestMeasurement& m);

// max |y_m| over a car trace (0 for a trace without y_m, as the quarter car's).
double MaxAbsLateralOffset(const TraceTable& table);

}  // namespace brakelab

#endif  // BRAKELAB_REGULATION_CRITERIA_H_
