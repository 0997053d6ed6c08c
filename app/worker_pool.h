// Jobs in forked worker processes, for the sweep (one persistent worker per slot, fed run after
// run) and for parallel runs (a fresh process per run). Processes, not threads: Bullet keeps
// global counters that are not thread-safe, and a run that crashes, aborts or calls exit() (a C
// plug-in may) must cost that run only.
#ifndef BRAKELAB_APP_WORKER_POOL_H_
#define BRAKELAB_APP_WORKER_POOL_H_

#include <cstddef>
#include <functional>
#include <optional>
#include <string>

namespace brakelab {

struct WorkerPoolDef {
  int workers = 1;  // processes at once (at least one)
  // A fresh process for every job, so that nothing one job leaves in its process (a plug-in's
  // globals) reaches the next; otherwise a worker runs job after job until none is left.
  bool process_per_job = false;
  double job_timeout_s = 0.0;  // wall seconds a job may take before its worker is killed (0: none)
};

// How one job ended: its bytes, or why there are none.
struct JobEnd {
  std::string bytes;  // what the job returned
  // The job's exception's text, how its worker died ("worker crashed: signal 11 (Segmentation
  // fault)", "worker exited with code 3", "worker exited with code 0 before its run ended"), or
  // "timed out after S s"; nothing when the job returned.
  std::optional<std::string> failure;
  bool timed_out = false;  // killed after job_timeout_s
};

// Runs jobs 0 … count-1: `work(job)` in a worker process, `done(job, end)` in this one as each job
// ends, in the order they end. A worker that dies takes its own job only; it is replaced while
// jobs are left. Workers end with this thread (PR_SET_PDEATHSIG), and stdio's buffers are flushed
// before each fork, so that a worker that calls exit() prints nothing of this process twice.
// Throws std::runtime_error when a pipe, a fork or poll fails, and what `done` throws, after
// killing and reaping every worker.
void RunInWorkers(size_t count, const WorkerPoolDef& def,
                  const std::function<std::string(size_t job)>& work,
                  const std::function<void(size_t job, JobEnd end)>& done);

}  // namespace brakelab

#endif  // BRAKELAB_APP_WORKER_POOL_H_
