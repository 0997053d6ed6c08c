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

namespace brakelab {

// What a test runs.
enum class RegtestProcedure {
  kStop,                 // one stop of the scene with the controller under test
  kAdhesionUtilisation,  // ECE R13-H Annex 6: ε = z_AL / k_M (an ABS stop + single-axle stops)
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

// The ABS (or controller-under-test) stop of a test: the adhesion procedure starts it at
// 55 km/h and ends it just below 15 km/h (lock is judged above the stop speed, docs/design.md §6);
// a plain stop is the scene as it is.
Scene AbsStopScene(Scene scene, const RegtestCase& t);

// A single-axle stop without ABS (Annex 6: one axle braked, 50 km/h, ended below 20 km/h): the
// constant brake at `torque_nm` per wheel on `axle` (0 front, 1 rear; the quarter car: its wheel).
Scene AxleStopScene(Scene scene, const RegtestCase& t, int axle, double torque_nm);

}  // namespace brakelab

#endif  // BRAKELAB_CONFIG_REGTEST_SUITE_H_
