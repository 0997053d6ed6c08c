// Figures for a set of runs, as gnuplot data + script + PNG (pngcairo): the paper's Figures 2–6
// for the quarter car, the car's speed, slip per wheel, yaw rate and path, and the ECU's
// estimates against the truth where the trace has them. Each figure FIG has FIG.dat (one data
// block per series, gnuplot `index`), FIG.gp (restyle and re-run with `gnuplot FIG.gp` inside DIR)
// and FIG.png.
#ifndef BRAKELAB_APP_FIGURES_H_
#define BRAKELAB_APP_FIGURES_H_

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "brakelab/sim/run.h"

namespace brakelab {

struct NamedRun {
  std::string name;
  const RunResult* result;
  double wheel_radius_m;
};

// Writes every .dat and .gp; returns the figure names (without extension).
std::vector<std::string> WriteFigureSources(const std::filesystem::path& dir,
                                            const std::vector<NamedRun>& runs,
                                            const std::string& title);

// The car's figures from each run's TraceTable: vehicle speed, slip and λd per wheel (2×2), yaw
// rate and path (road y over x). Returns the figure names.
std::vector<std::string> WriteCarFigureSources(const std::filesystem::path& dir,
                                               const std::vector<NamedRun>& runs,
                                               const std::string& title);

// The ECU's estimates against the truth, for the runs whose trace has the columns (quarter car:
// v_est_mps, slip_opt_true; car: v_est_mps, <wheel>_slip_opt_true): the estimated against the
// true vehicle speed (speed_estimate) and the reference λd against the surface's true λ*
// (slip_optimum). A figure no run has columns for is not written. Returns the figure names.
std::vector<std::string> WriteEstimateFigureSources(const std::filesystem::path& dir,
                                                    const std::vector<NamedRun>& runs,
                                                    const std::string& title);

// A run's trace column by name (RunResult::trace, either vehicle's), or
// nothing if the trace has no such column.
std::optional<std::vector<double>> TraceColumnValues(const RunResult& run, const std::string& name);

// Runs gnuplot on each FIG.gp inside `dir`. Returns "" on success, else what failed.
std::string RenderFigures(const std::filesystem::path& dir,
                          const std::vector<std::string>& figures);

}  // namespace brakelab

#endif  // BRAKELAB_APP_FIGURES_H_
