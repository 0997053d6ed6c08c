// `brakelab sweep` and `brakelab merge` (docs/running.md "Sweeps").
#ifndef BRAKELAB_APP_SWEEP_COMMAND_H_
#define BRAKELAB_APP_SWEEP_COMMAND_H_

#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

namespace brakelab {

struct SweepOptions {
  std::string sweep_path;
  std::vector<std::string> overrides;  // --set: applied to the base scene of every run
  int jobs = 0;                        // 0: one worker per core
  int shard_k = 1, shard_m = 1;        // --shard K/M
  std::string out_dir = "out/sweep";
  double run_timeout_s = 0.0;  // --run-timeout: wall seconds per run, then it is killed (0: none)
  bool retry_failed = false;   // --retry-failed: on resume, run the failed runs again
  // Called in the worker before each run, with the run's id: tests crash a worker on the run of
  // their choice, to show that a crash costs that run only.
  std::function<void(long run_id)> before_run;
};

// The most shards a sweep may be cut into: a sweep has at most 1 000 000 runs (config/sweep.cc).
inline constexpr long kMaxShards = 1000000;

// Parses "K/M" with 1 <= K <= M <= kMaxShards; on a malformed value returns false and says why.
bool ParseShard(const std::string& text, int& k, int& m, std::string* why = nullptr);

// Parses --run-timeout: a finite number of seconds > 0 (not nan, inf or 0).
bool ParseRunTimeout(const std::string& text, double& seconds, std::string* why = nullptr);

// Runs every run of the shard not yet in DIR/results.csv, in worker processes. Each row is
// appended as its run completes; a failed, crashed or timed-out run is recorded with its error.
// When all runs are in, results.csv is rewritten sorted by run_id (atomically), keeping the
// latest row of a run that was retried.
int SweepCommand(const SweepOptions& opts, std::ostream& out, std::ostream& err);

// Joins shard folders into OUT: same sweep (fingerprint) required, one row per run_id.
int MergeCommand(const std::string& out_dir, const std::vector<std::string>& shard_dirs,
                 std::ostream& out, std::ostream& err);

}  // namespace brakelab

#endif  // BRAKELAB_APP_SWEEP_COMMAND_H_
