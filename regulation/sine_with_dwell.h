// FMVSS 126 / UN R140 sine with dwell (docs/design.md §11, "Sine with dwell"): the constants of
// the procedure, the steering amplitudes of a series, the amplitude A read off a slowly
// increasing steer, and one run's yaw-rate ratios and lateral displacement. Arithmetic only: no
// I/O, no runs (app/regtest_command.cc runs the procedure).
#ifndef BRAKELAB_REGULATION_SINE_WITH_DWELL_H_
#define BRAKELAB_REGULATION_SINE_WITH_DWELL_H_

#include <vector>

#include "brakelab/regulation/criteria.h"
#include "brakelab/sim/run.h"

namespace brakelab {

// The standard's constants (FMVSS 126 S7, paraphrased); steering angles are the steering wheel's.
struct SineWithDwellProcedure {
  double speed_kmh = 80.0;       // S7.6.1, S7.9.1: the manoeuvre's entry speed, coasting
  double coast_s = 1.0;          // the car coasts straight this long before steering begins
  double sis_rate_degps = 13.5;  // S7.6: the slowly increasing steer's steering-wheel rate
  double sis_target_g = 0.3;     // A: the steering-wheel angle at this lateral acceleration
  // The regression window of the slowly increasing steer: |a_y| between these (units of g).
  double sis_fit_min_g = 0.1, sis_fit_max_g = 0.5;
  double frequency_hz = 0.7;  // S7.9: the sine's frequency
  double dwell_s = 0.5;       // S7.9: the dwell at the second peak
  // S7.9.4: amplitudes from first · A in steps of step · A; the last the greater of last · A and
  // min_last_deg, but never above max_deg.
  double first_a = 1.5, step_a = 0.5, last_a = 6.5;
  double min_last_deg = 270.0, max_deg = 300.0;
  // S5.2.1, S5.2.2: yaw rate at COS + 1.0 s and COS + 1.75 s at most these fractions of its peak.
  double max_ratio_1s = 0.35, max_ratio_1_75s = 0.20;
  // S5.2.3: lateral displacement of the CG at BOS + 1.07 s at least this, at amplitudes of 5 A and
  // above (a vehicle of at most 3 500 kg).
  double min_displacement_m = 1.83, displacement_time_s = 1.07, displacement_from_a = 5.0;
  double after_cos_s = 2.0;  // a run ends this long after the completion of steer
};

// Throws ConfigError naming sine_with_dwell.<key>.
void ValidateSineWithDwellProcedure(const SineWithDwellProcedure& p);

// A series' steering-wheel amplitudes [deg, > 0] for A = `a_deg` (S7.9.4): first · A, then in
// steps of step · A while below the last, then the last.
std::vector<double> SineWithDwellAmplitudes(double a_deg, const SineWithDwellProcedure& p);

// The CG's lateral acceleration along the body's y (ISO 8855) at each row of a car trace,
// a_y = dv_y/dt + r v_x, the derivative by central differences (one-sided at the ends).
std::vector<double> LateralAcceleration(const TraceTable& trace);

// A from a slowly increasing steer (S7.6): the steering-wheel angle [deg] of the straight line
// fitted (least squares) to steering-wheel angle against |a_y| over the rows whose |a_y| lies in
// the fit window, up to the first row above it, at |a_y| = sis_target_g · g. NaN with fewer than
// 10 rows in the window.
double SteeringAmplitudeAtTarget(const TraceTable& trace, double steering_ratio,
                                 double gravity_mps2, const SineWithDwellProcedure& p);

// One run's numbers (S5.2): the peak is the largest yaw rate of the second lobe (its sign
// opposite the first steer's) from the steering's first reversal (BOS + T/2) to the completion
// of steer; the ratios are the signed yaw rate at COS + 1.0 s and COS + 1.75 s over it; the
// displacement is the CG's road y at BOS + 1.07 s less its y at BOS, in the first steer's
// direction.
struct SineWithDwellRun {
  double amplitude_deg = 0.0;  // steering wheel
  int direction = 1;           // +1 the first steer to the left, −1 to the right
  double peak_yaw_rate_degps = 0.0;
  double ratio_1s = 0.0, ratio_1_75s = 0.0;
  double displacement_m = 0.0;
  bool displacement_judged = false;  // amplitude ≥ displacement_from_a · A
  bool pass = false;
};
SineWithDwellRun EvaluateSineWithDwellRun(const TraceTable& trace, double bos_s, double cos_s,
                                          double amplitude_deg, int direction, double a_deg,
                                          const SineWithDwellProcedure& p);

// A series' verdicts: "yaw_rate_ratio_1s" and "yaw_rate_ratio_1_75s", the largest ratio of
// every run against its limit, and "lateral_displacement_m", the smallest displacement of the
// judged runs against its bound. A series with no A or no runs, or with a run that had no peak
// (the car never yawed into the second lobe), fails every check.
std::vector<RegtestCheck> SineWithDwellChecks(const std::vector<SineWithDwellRun>& runs,
                                              double a_deg, const SineWithDwellProcedure& p);

}  // namespace brakelab

#endif  // BRAKELAB_REGULATION_SINE_WITH_DWELL_H_
