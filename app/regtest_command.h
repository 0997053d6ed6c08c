// `brakelab regtest`: regulation braking tests (docs/design.md §10). A suite file
// (scenes/regtests/README.md) lists tests; each test is a scene, a procedure and pass criteria.
// The command runs every test once per controller, prints a pass/fail table, writes
// DIR/results.csv, DIR/report.md (with figures) and each run's trace, and exits 1 if a test fails.
//
// The suite file is config/regtest_suite.h; the annex's arithmetic and the criteria are
// regulation/, tested there without running anything.
#ifndef BRAKELAB_APP_REGTEST_COMMAND_H_
#define BRAKELAB_APP_REGTEST_COMMAND_H_

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "brakelab/config/regtest_suite.h"

namespace brakelab {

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
