// A regtest suite file (scenes/regtests/README.md): tests, each a scene, a procedure and pass
// criteria, read and checked with every test's scene loaded (nothing runs), and the scenes of
// the adhesion procedure's runs. `brakelab regtest` (app/regtest_command.h) runs them; the
// arithmetic of the procedure and the criteria is regulation/.
#ifndef BRAKELAB_CONFIG_REGTEST_SUITE_H_
#define BRAKELAB_CONFIG_REGTEST_SUITE_H_

#include <string>
#include <vector>

#include "brakelab/config/scene.h"
#include "brakelab/regulation/adhesion.h"
#include "brakelab/regulation/criteria.h"
#include "brakelab/regulation/sine_with_dwell.h"
#include "brakelab/regulation/step_steer.h"

namespace brakelab {

// What a test runs.
enum class RegtestProcedure {
  kStop,                 // one stop of the scene with the controller under test
  kAdhesionUtilisation,  // ECE R13-H Annex 6: ε = z_AL / k_M (an ABS stop + single-axle stops)
  kSineWithDwell,        // FMVSS 126: A from slowly increasing steers, then the series (the car)
  kStepSteer,            // ISO 7401: the step's amplitude from slowly increasing steers, then
                         // a step each way (the car)
};
// The names of the `procedure` key, in enum order.
inline constexpr const char* kRegtestProcedureNames[] = {"stop", "adhesion_utilisation",
                                                         "sine_with_dwell", "step_steer"};

struct RegtestCase {
  std::string name;        // tests[i].name: a folder name and the table's row
  std::string regulation;  // tests[i].regulation: the clause it paraphrases, for the report
  std::string scene_path;  // resolved against the suite file's folder
  std::vector<std::string> overrides;  // the suite's `set`, then the test's own
  RegtestProcedure procedure = RegtestProcedure::kStop;
  AdhesionProcedure adhesion;
  SineWithDwellProcedure sine_with_dwell;
  StepSteerProcedure step_steer;
  StepSteerCriteria step_criteria;  // step_steer: tests[i].max_yaw_rate_response_time_s, ...
  // tests[i].esc_off (sine_with_dwell): the series is run again with esc.enabled = false beside
  // the judged one, its verdict reported but not judged.
  bool esc_off = false;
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

// The ABS (or controller-under-test) stop of a test: the adhesion procedure starts it at
// 55 km/h and ends it just below 15 km/h (lock is judged above the stop speed, docs/design.md §6);
// a plain stop is the scene as it is.
Scene AbsStopScene(Scene scene, const RegtestCase& t);

// The sine with dwell's runs (FMVSS 126 S7.6, S7.9; docs/design.md §11): the scene at the
// procedure's entry speed, coasting (no brake onset, no drive), steering with the
// steering-wheel amplitude `amplitude_deg` (road wheel: / steering.ratio) to the left
// (direction +1) or the right (−1) from coast_s, to after_cos_s past the completion of steer.
Scene SineWithDwellScene(Scene scene, const RegtestCase& t, double amplitude_deg, int direction);
// The slowly increasing steer: the steering wheel ramps at sis_rate_degps from coast_s to 270°
// while the powertrain (the rear axle unless the scene drives one) holds the entry speed (the
// step steer's speed for a step_steer test).
Scene SlowlyIncreasingSteerScene(Scene scene, const RegtestCase& t, int direction);
// The slowly increasing steer's reading for a test: the steering-wheel angle at the sine with
// dwell's 0.3 g, or at the step steer's lateral acceleration.
SineWithDwellProcedure SteerReadingOf(const RegtestCase& t, double gravity_mps2);
// ISO 7401's step (docs/design.md §11, "Step steer"): from the step steer's speed, held by the
// powertrain, the steering wheel ramps to `amplitude_deg` (road wheel: / steering.ratio) to the
// left (+1) or the right (−1) over steer_time_s at run_in_s, and holds it for hold_s.
Scene StepSteerScene(Scene scene, const RegtestCase& t, double amplitude_deg, int direction);

// A single-axle stop without ABS (Annex 6: one axle braked, 50 km/h, ended below 20 km/h): the
// constant brake at `torque_nm` per wheel on `axle` (0 front, 1 rear; the quarter car: its wheel).
Scene AxleStopScene(Scene scene, const RegtestCase& t, int axle, double torque_nm);

}  // namespace brakelab

#endif  // BRAKELAB_CONFIG_REGTEST_SUITE_H_
