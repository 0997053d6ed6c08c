// `brakelab regtest`: regulation braking tests (docs/design.md §10). A suite file
// (scenes/regtests/README.md) lists tests; each test is a scene, a procedure and pass criteria.
// The command runs every test once per controller, prints a pass/fail table, writes
// DIR/results.csv, DIR/report.md (with figures) and each run's trace, and exits 1 if a test fails.
//
// The pure parts (crossing times, the annex's braking rates and adhesion coefficients, the
// criteria) are functions here so tests/app/regtest_test.cc checks them without running anything.
#ifndef BRAKELAB_APP_REGTEST_COMMAND_H_
#define BRAKELAB_APP_REGTEST_COMMAND_H_

#include <iosfwd>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "brakelab/sim/run.h"

namespace brakelab {

// What a test runs.
enum class RegtestProcedure {
  kStop,                 // one stop of the scene with the controller under test
  kAdhesionUtilisation,  // ECE R13-H Annex 6: ε = z_AL / k_M (an ABS stop + single-axle stops)
};

// A test's pass criteria; each one that is set is checked (at least one is).
struct RegtestCriteria {
  std::vector<std::string>
      no_lock_wheels;  // these wheels must not lock ("wheel" on the quarter car)
  std::optional<double> max_stopping_distance_m;
  std::optional<double> max_abs_lateral_offset_m;  // max |y| of the CG over the whole stop
  std::optional<double> min_adhesion_utilisation;  // ε ≥ this (kAdhesionUtilisation only)
};

// The ECE R13-H Annex 6 constants of one adhesion-utilisation test (annex defaults).
struct AdhesionProcedure {
  double abs_start_kmh = 55.0, abs_from_kmh = 45.0, abs_to_kmh = 15.0, abs_constant_s = 0.849;
  double axle_start_kmh = 50.0, axle_from_kmh = 40.0, axle_to_kmh = 20.0, axle_constant_s = 0.566;
  // Rolling resistance of the unbraked axle, as a fraction of its static load (annex: 0.015 if it
  // is driven, 0.010 if not); the car is rear-driven (CommonRoad BMW 320i).
  double front_braked_resistance = 0.015;  // the rear (driven) axle rolls
  double rear_braked_resistance = 0.010;   // the front (undriven) axle rolls
  double torque_resolution = 1.0 / 64.0;   // bisection stops at (hi − lo) ≤ this · lo
  // The single-axle brake builds up at a constant rate over this time (brake.rate_limit_nmps), as
  // a driver's application does: a step torque overshoots the slip at onset, before the load has
  // moved to the front axle, and locks the wheel at a torque the settled stop would hold.
  double axle_apply_time_s = 0.3;
};

struct RegtestCase {
  std::string name;        // tests[i].name: a folder name and the table's row
  std::string regulation;  // tests[i].regulation: the clause it paraphrases, for the report
  std::string scene_path;  // resolved against the suite file's folder
  std::vector<std::string> overrides;  // the suite's `set`, then the test's own
  RegtestProcedure procedure = RegtestProcedure::kStop;
  AdhesionProcedure adhesion;
  RegtestCriteria criteria;
  // tests[i].strategies: abs.strategy values run beside the test (car only), not judged: their
  // yaw rate, heading and offset go into the figures and a table of the report.
  std::vector<std::string> strategies;
};

struct RegtestSuite {
  std::string source;  // the suite file
  std::string description;
  std::vector<RegtestCase> tests;
};

// Reads and checks a suite: every key, and every test's scene with its overrides (loaded once,
// nothing runs). Throws SceneError (`file:line:column: key: expected ...`).
RegtestSuite LoadRegtestSuite(const std::string& path);

// Whether `path` reads as a regtest suite (a TOML file with [[tests]]), for `brakelab validate`.
bool LooksLikeRegtestSuite(const std::string& path);

// SUITE as given on the command line: an existing file, else scenes/regtests/SUITE.toml.
std::string ResolveSuitePath(const std::string& suite);

// The time at which `v` first falls through `speed` (linear interpolation between samples), or
// NaN if it never does. `t` and `v` are the same length.
double CrossingTime(const std::vector<double>& t, const std::vector<double>& v, double speed_mps);

// Annex 6 braking rate z = constant / (t_to − t_from), in units of g; NaN if a crossing is
// missing.
double BrakingRate(const std::vector<double>& t, const std::vector<double>& v, double from_kmh,
                   double to_kmh, double constant_s);

// The axle's adhesion from a single-axle stop at braking rate z_m (Annex 6, Appendix 2):
//   k_f = (z_m P g − c_r F_r) / (F_f + (h/E) z_m P g)
//   k_r = (z_m P g − c_f F_f) / (F_r − (h/E) z_m P g)
// F_f, F_r static axle loads [N], P mass [kg], h CG height, E wheelbase, c the unbraked axle's
// rolling-resistance fraction.
struct AxleLoads {
  double mass_kg = 0, gravity_mps2 = 9.81, front_n = 0, rear_n = 0, cg_height_m = 0,
         wheelbase_m = 1;
};
double FrontAxleAdhesion(double z_m, const AxleLoads& l, double rear_resistance);
double RearAxleAdhesion(double z_m, const AxleLoads& l, double front_resistance);
// k_M = (k_f F_f,dyn + k_r F_r,dyn) / (P g), F_f,dyn = F_f + (h/E) z_AL P g, F_r,dyn = F_r − ...
double WeightedAdhesion(double k_f, double k_r, double z_al, const AxleLoads& l);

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

struct RegtestOptions {
  std::string suite = "car";             // a suite name or path
  std::vector<std::string> controllers;  // names as `compare` takes them (default: ndo)
  std::optional<std::string> plant;
  std::string out_dir = "out/regtest";
  bool figures = true;
  int jobs = 0;
};

// Runs the suite. A run that fails does not stop the others: its test and controller are marked
// FAILED (run error) with the run's message, on stderr and in results.csv and report.md.
// Exit: 0 every test passed, 1 a test failed (or a run failed), 2 bad input.
int RegtestCommand(const RegtestOptions& opts, std::ostream& out, std::ostream& err);

}  // namespace brakelab

#endif  // BRAKELAB_APP_REGTEST_COMMAND_H_
