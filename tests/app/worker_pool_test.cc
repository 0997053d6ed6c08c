#include "brakelab/app/worker_pool.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>

namespace brakelab {
namespace {

// Every job's end, by job.
std::map<size_t, JobEnd> RunAll(size_t count, const WorkerPoolDef& def,
                                const std::function<std::string(size_t)>& work) {
  std::map<size_t, JobEnd> ends;
  RunInWorkers(count, def, work, [&](size_t job, JobEnd end) {
    EXPECT_TRUE(ends.emplace(job, std::move(end)).second) << "job " << job << " ended twice";
  });
  return ends;
}

WorkerPoolDef Pool(int workers, bool process_per_job) {
  WorkerPoolDef def;
  def.workers = workers;
  def.process_per_job = process_per_job;
  return def;
}

class WorkerPoolInBothModes : public ::testing::TestWithParam<bool> {};

TEST_P(WorkerPoolInBothModes, ReturnsEveryJobsBytesForThatJob) {
  const auto ends =
      RunAll(7, Pool(3, GetParam()), [](size_t job) { return std::string(job, 'x') + "!"; });
  ASSERT_EQ(ends.size(), 7u);
  for (const auto& [job, end] : ends) {
    EXPECT_FALSE(end.failure) << *end.failure;
    EXPECT_EQ(end.bytes, std::string(job, 'x') + "!");
  }
}

TEST_P(WorkerPoolInBothModes, ACrashCostsItsOwnJobOnly) {
  const auto ends = RunAll(5, Pool(2, GetParam()), [](size_t job) {
    if (job == 2) raise(SIGSEGV);
    return std::to_string(job);
  });
  ASSERT_EQ(ends.size(), 5u);
  // "worker crashed: signal 11 (Segmentation fault)"; under ASan its handler exits with code 1.
  ASSERT_TRUE(ends.at(2).failure);
  EXPECT_EQ(ends.at(2).failure->rfind("worker ", 0), 0u) << *ends.at(2).failure;
  EXPECT_FALSE(ends.at(2).timed_out);
  for (size_t job : {0, 1, 3, 4}) EXPECT_EQ(ends.at(job).bytes, std::to_string(job));
}

TEST_P(WorkerPoolInBothModes, ReportsAJobsExceptionAsItsFailure) {
  const auto ends = RunAll(3, Pool(2, GetParam()), [](size_t job) -> std::string {
    if (job == 1) throw std::runtime_error("no road under the wheel");
    return "ok";
  });
  EXPECT_EQ(ends.at(1).failure, "no road under the wheel");
  EXPECT_EQ(ends.at(0).bytes, "ok");
  EXPECT_EQ(ends.at(2).bytes, "ok");
}

TEST_P(WorkerPoolInBothModes, SaysAWorkerThatExitedDuringItsJobEndedBeforeIt) {
  const auto ends = RunAll(3, Pool(1, GetParam()), [](size_t job) {
    if (job == 0) std::exit(0);
    if (job == 1) _exit(4);
    return std::string("ok");
  });
  EXPECT_EQ(ends.at(0).failure, "worker exited with code 0 before its run ended");
  EXPECT_EQ(ends.at(1).failure, "worker exited with code 4");
  EXPECT_EQ(ends.at(2).bytes, "ok");
}

TEST_P(WorkerPoolInBothModes, KillsAJobPastItsTimeoutAndRunsTheOthers) {
  WorkerPoolDef def = Pool(2, GetParam());
  def.job_timeout_s = 0.25;
  const auto t0 = std::chrono::steady_clock::now();
  const auto ends = RunAll(4, def, [](size_t job) {
    if (job == 1) std::this_thread::sleep_for(std::chrono::seconds(30));
    return std::to_string(job);
  });
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
  EXPECT_EQ(ends.at(1).failure, "timed out after 0.25 s");
  EXPECT_TRUE(ends.at(1).timed_out);
  for (size_t job : {0, 2, 3}) {
    EXPECT_EQ(ends.at(job).bytes, std::to_string(job));
    EXPECT_FALSE(ends.at(job).timed_out);
  }
}

TEST_P(WorkerPoolInBothModes, KillsAndReapsEveryWorkerWhenRecordingAJobThrows) {
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THROW(RunInWorkers(
                   3, Pool(3, GetParam()),
                   [](size_t job) {
                     if (job > 0) std::this_thread::sleep_for(std::chrono::seconds(30));
                     return std::string("done");
                   },
                   [](size_t, JobEnd) { throw std::runtime_error("disk full"); }),
               std::runtime_error);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
  errno = 0;
  EXPECT_EQ(waitpid(-1, nullptr, WNOHANG), -1);
  EXPECT_EQ(errno, ECHILD);
}

INSTANTIATE_TEST_SUITE_P(PersistentAndProcessPerJob, WorkerPoolInBothModes,
                         ::testing::Values(false, true));

TEST(WorkerPool, RunsJobAfterJobInOneProcessUnlessAskedForAFreshOneEach) {
  const auto pid = [](size_t) { return std::to_string(getpid()); };
  std::set<std::string> persistent, fresh;
  for (const auto& [job, end] : RunAll(4, Pool(1, false), pid)) persistent.insert(end.bytes);
  for (const auto& [job, end] : RunAll(4, Pool(1, true), pid)) fresh.insert(end.bytes);
  EXPECT_EQ(persistent.size(), 1u);
  EXPECT_EQ(fresh.size(), 4u);
  EXPECT_EQ(persistent.count(std::to_string(getpid())), 0u) << "a job ran in the test itself";
}

TEST(WorkerPool, NeverRunsMoreWorkersAtOnceThanAsked) {
  // Each job returns how many of the pool's workers were alive when it ran (this process's
  // children, counted in /proc).
  const pid_t parent = getpid();
  const auto ends = RunAll(6, Pool(2, true), [parent](size_t) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const std::string path =
        "/proc/" + std::to_string(parent) + "/task/" + std::to_string(parent) + "/children";
    std::FILE* f = std::fopen(path.c_str(), "r");
    int n = 0;
    for (int pid; f && std::fscanf(f, "%d", &pid) == 1;) ++n;
    if (f) std::fclose(f);
    return std::to_string(n);
  });
  for (const auto& [job, end] : ends) EXPECT_LE(std::stoi(end.bytes), 2) << "job " << job;
}

}  // namespace
}  // namespace brakelab
