// Sweep files: a base scene and the runs to make from it, as scene-key overrides (scenes/README.md,
// "Sweeps"). Either a grid, [axes] (cartesian product, in the file's order, the last key varying
// fastest), or `samples = N` random draws from [distributions] with a seed. Errors are SceneErrors
// (`file:line:column: key: expected`), exactly like a scene's.
#ifndef BRAKELAB_CONFIG_SWEEP_H_
#define BRAKELAB_CONFIG_SWEEP_H_

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "brakelab/config/scene_loader.h"

namespace brakelab {

struct SweepRun {
  long id = 0;  // index in the whole sweep (shards keep the ids)
  // (scene key, TOML value text) per axis, in column order.
  std::vector<std::pair<std::string, std::string>> values;
  // Where the sweep file writes each value (the list element, the range or the distribution),
  // as (line, column), in the same order: errors in a run's values point there.
  std::vector<std::pair<int, int>> positions;
  // "key=value" overrides for LoadScene.
  std::vector<std::string> Overrides() const;
};

struct Sweep {
  std::string source;                       // the sweep file
  std::string base_path;                    // resolved base scene path
  std::vector<std::string> base_overrides;  // --set given to the sweep command: apply to every run
  std::vector<std::string> columns;         // axis keys, in order
  std::vector<SweepRun> runs;
  std::uint64_t fingerprint = 0;  // identifies the run list (resume and merge refuse a mismatch)
};

// Loads and checks the sweep: every axis key must be a scene key, and the base scene must load
// with the first value of each axis. A value that is out of range for one run is not an input
// error: that run fails and is recorded as such.
Sweep LoadSweep(const std::string& path, const std::vector<std::string>& overrides = {});
Sweep LoadSweepFromString(std::string_view text, const std::string& source_name,
                          const std::string& base_dir,
                          const std::vector<std::string>& overrides = {});

// Loads run `r`'s scene: the base scene, the sweep's own overrides, then the run's values. A
// run value the scene refuses is reported at its place in the sweep file (`sweep.toml:4:30:
// key: expected ... (run 7: value)`), not as an anonymous override.
Scene LoadSweepRunScene(const Sweep& sweep, const SweepRun& r);

// True if the TOML text has a top-level `base` key (a sweep, not a scene).
bool LooksLikeSweep(const std::string& path);

// Runs whose id % m == k − 1 (k in 1..m), for cluster job arrays.
std::vector<SweepRun> ShardRuns(const Sweep& sweep, int k, int m);

}  // namespace brakelab

#endif  // BRAKELAB_CONFIG_SWEEP_H_
