// The `brakelab` sub-commands as plain functions (main.cc only parses the command line), so the
// tests can drive them in-process.
#ifndef BRAKELAB_APP_COMMANDS_H_
#define BRAKELAB_APP_COMMANDS_H_

#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "brakelab/config/scene.h"
#include "brakelab/sim/run.h"

namespace brakelab {

// Exit codes shared by every sub-command.
inline constexpr int kExitOk = 0;
inline constexpr int kExitRunFailed = 1;  // the physics failed (e.g. non-finite state)
inline constexpr int kExitBadInput = 2;   // the scene or the command line was refused

struct RunOptions {
  std::string scene_path;
  std::vector<std::string> overrides;  // --set section.key=value, applied in order
  std::optional<std::string> plant;    // --plant bullet|analytic (overrides sim.plant)
  std::string out_dir = "out";
};

// Loads, validates, runs, and writes DIR/trace.csv (or DIR/trace.npy, sim.trace_format) and
// DIR/summary.json. Bad input is refused
// before anything runs and nothing is written. Messages go to `err`, the summary to `out`.
int RunCommand(const RunOptions& opts, std::ostream& out, std::ostream& err);

struct CompareOptions {
  std::string scene_path;
  std::vector<std::string> controllers;  // names from CompareNames(): ndo, rbf, none, lock, ...
  std::vector<std::string> overrides;
  std::optional<std::string> plant;
  std::string out_dir = "out/compare";
  bool figures = true;  // run gnuplot on the figure scripts
  int jobs = 0;         // --jobs: controllers run in parallel worker processes (0: one per core)
};

// Runs each controller on the same scene. Writes DIR/comparison.csv, DIR/NAME/{trace.csv or
// trace.npy, summary.json} per controller, the figures (app/figures.h: the paper's Figures 2–6 for
// the quarter car, DIR/figN_*.{dat,gp,png}; speed, slip per wheel, yaw rate and path for the car,
// DIR/car_*; the estimates where the trace has them), and prints the comparison table on `out`.
int CompareCommand(const CompareOptions& opts, std::ostream& out, std::ostream& err);

// The base scene once per `--controllers` name (WithController), each validated, before anything
// runs. On a bad name or parameter: prints the error (naming the controller) and returns nothing.
std::optional<std::vector<Scene>> ControllerVariants(const Scene& base,
                                                     const std::vector<std::string>& names,
                                                     std::ostream& err);

// The folder under --out (and the figure label) of each `--controllers` name, for compare, render
// and regtest: the name itself; for "plugin:PATH", "plugin:" and the library's file name, never
// a path, with -2, -3, ... appended to a later library of the same file name. On a controller
// given twice (the same name, or two spellings of one library's path): prints the error and
// returns nothing.
std::optional<std::vector<std::string>> RunFolders(const std::vector<std::string>& names,
                                                   std::ostream& err);

// --plant, for run, compare, render and regtest: `plant` is the plant it names, or nothing when
// the flag is not given. On a name that is not a plant's: prints the error and returns false.
bool ParsePlantFlag(const std::optional<std::string>& flag, std::optional<PlantKind>& plant,
                    std::ostream& err);

// Writes DIR/trace.csv (or trace.npy, the scene's sim.trace_format; the other format's file is
// removed) and DIR/summary.json of one run as one unit (app/publish.h): summary.json is renamed
// last.
void WriteRunOutputs(const std::filesystem::path& dir, const RunResult& result, const Scene& scene);

// Checks a scene without running it; prints "ok: PATH" or the error.
int ValidateCommand(const std::string& path, const std::vector<std::string>& overrides,
                    std::ostream& out, std::ostream& err);

}  // namespace brakelab

#endif  // BRAKELAB_APP_COMMANDS_H_
