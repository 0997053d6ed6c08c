// Runs several scenes at once, one forked worker process per scene (up to `jobs` at a time), for
// `compare` and multi-lane `render`. Processes, not threads, because Bullet keeps global counters
// that are not thread-safe, and a crash in one run must not take the others with it (the worker
// pool, app/worker_pool.h, as in the sweep). The result is the same bit for bit as running the
// scenes one after another (tested).
#ifndef BRAKELAB_APP_PARALLEL_RUNS_H_
#define BRAKELAB_APP_PARALLEL_RUNS_H_

#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "brakelab/config/scene.h"
#include "brakelab/config/scene_session.h"  // RunScene, which every run here calls
#include "brakelab/sim/run.h"

namespace brakelab {

// A run that failed: its index in the scenes and why (the run's exception, or how it died).
class RunFailure : public std::runtime_error {
 public:
  RunFailure(size_t index, const std::string& why) : std::runtime_error(why), index_(index) {}
  size_t index() const { return index_; }

 private:
  size_t index_;
};

// Runs `body` in one forked worker process and returns what it returned, for a run whose code
// may take the process down (a C plug-in that crashes, aborts or calls exit()). Throws
// std::runtime_error with the run's own error, or how the worker ended: "worker crashed: signal
// 11 (Segmentation fault)", "worker exited with code 0 before its run ended".
RunResult RunInWorker(const std::function<RunResult()>& body);

// Builds and runs every scene; `jobs` ≤ 0 means one per core, 1 runs them in this process
// (unless a scene runs a C plug-in: those always run in worker processes, `jobs` at a time).
// A run that fails does not stop the others: failures[i] holds run i's error (as RunFailure's
// text), and is empty for a run whose result is in the returned vector.
std::vector<RunResult> RunScenesKeepGoing(const std::vector<Scene>& scenes, int jobs,
                                          std::vector<std::optional<std::string>>& failures);

// RunScenesKeepGoing, then throws RunFailure for the first (lowest-index) run that failed.
std::vector<RunResult> RunScenes(const std::vector<Scene>& scenes, int jobs = 0);

}  // namespace brakelab

#endif  // BRAKELAB_APP_PARALLEL_RUNS_H_
