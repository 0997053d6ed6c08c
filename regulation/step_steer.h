// ISO 7401 step steer (docs/design.md §11, "Step steer"): the transient yaw and lateral response
// to a quick steering step at constant speed, read off one run. Arithmetic only: no I/O, no runs
// (app/regtest_command.cc runs the procedure).
#ifndef BRAKELAB_REGULATION_STEP_STEER_H_
#define BRAKELAB_REGULATION_STEP_STEER_H_

#include <limits>
#include <optional>
#include <vector>

#include "brakelab/regulation/criteria.h"
#include "brakelab/sim/run.h"

namespace brakelab {

// The procedure's constants (ISO 7401 §7.2, paraphrased).
struct StepSteerProcedure {
  double speed_kmh = 80.0;          // the test speed, held by the powertrain
  double lateral_accel_mps2 = 4.0;  // the steady-state a_y the step's amplitude is set for
  double run_in_s = 1.0;            // straight running before the step
  double steer_time_s = 0.1;        // the step's ramp, 0 to 100 % (ISO: 10–90 % ≤ 0.15 s)
  double hold_s = 4.0;              // the steering held after the step
  double steady_window_s = 1.0;     // the steady state: the mean over the run's last this long
};

void ValidateStepSteerProcedure(const StepSteerProcedure& p);  // ConfigError: step_steer.<key>

// One run's response (ISO 7401 §9): t = 0 at 50 % of the steering input. Default-constructed
// it is unmeasured: every field NaN.
struct StepSteerResponse {
  static constexpr double kUnmeasured = std::numeric_limits<double>::quiet_NaN();
  double steady_yaw_rate_degps = kUnmeasured;  // the mean yaw rate over the steady window
  double steady_lateral_accel_mps2 = kUnmeasured;
  double yaw_rate_response_time_s = kUnmeasured;  // to 90 % of the steady yaw rate
  double yaw_rate_peak_time_s = kUnmeasured;      // to the yaw rate's peak
  double yaw_rate_overshoot_pct = kUnmeasured;  // (peak / steady − 1) · 100, 0 without a peak above
  double lateral_accel_response_time_s = kUnmeasured;  // to 90 % of the steady a_y
};

// The response of a car trace whose steer ramps from t_start_s over steer_time_s (signs follow the
// steer: a step to the right reads as a step to the left). NaN fields where the response never
// reaches 90 % or the trace is shorter than the window.
StepSteerResponse EvaluateStepSteer(const TraceTable& trace, double t_start_s,
                                    const StepSteerProcedure& p);

// A test's limits on the response (each optional; suite keys of the same names).
struct StepSteerCriteria {
  std::optional<double> max_yaw_rate_response_time_s;
  std::optional<double> max_yaw_rate_overshoot_pct;
  std::optional<double> max_lateral_accel_response_time_s;
};

// The verdicts over the runs (both directions): each set limit against the worst run; a response
// that was not measured fails.
std::vector<RegtestCheck> StepSteerChecks(const std::vector<StepSteerResponse>& runs,
                                          const StepSteerCriteria& c);

}  // namespace brakelab

#endif  // BRAKELAB_REGULATION_STEP_STEER_H_
