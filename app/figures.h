// The paper's Figures 2–6 for a set of runs, as gnuplot data + script + PNG (pngcairo).
// Each figure FIG has FIG.dat (one data block per run, gnuplot `index`), FIG.gp (restyle and
// re-run with `gnuplot FIG.gp` inside DIR) and FIG.png.
#ifndef BRAKELAB_APP_FIGURES_H_
#define BRAKELAB_APP_FIGURES_H_

#include <filesystem>
#include <string>
#include <vector>

#include "brakelab/plugin/core/run.h"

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

// Runs gnuplot on each FIG.gp inside `dir`. Returns "" on success, else what failed.
std::string RenderFigures(const std::filesystem::path& dir,
                          const std::vector<std::string>& figures);

}  // namespace brakelab

#endif  // BRAKELAB_APP_FIGURES_H_
