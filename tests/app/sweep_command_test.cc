#include "brakelab/app/sweep_command.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "brakelab/app/commands.h"
#include "brakelab/app/out_dir.h"
#include "brakelab/tests/app/brakelab_process.h"

namespace brakelab {
namespace {

namespace fs = std::filesystem;

fs::path Fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("brakelab_sweep_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

fs::path WriteSweep(const fs::path& dir, const std::string& axes) {
  const fs::path p = dir / "sweep.toml";
  std::ofstream(p) << "base = \"" BRAKELAB_SOURCE_DIR "/scenes/ecu_1khz.toml\"\n[axes]\n" << axes;
  return p;
}

std::vector<std::string> Lines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

SweepOptions Options(const fs::path& sweep, const fs::path& out) {
  SweepOptions o;
  o.sweep_path = sweep.string();
  o.out_dir = out.string();
  o.overrides = {"sim.plant=\"analytic\"", "sim.max_time_s=1.0"};
  o.jobs = 2;
  return o;
}

// The worker that takes run 1 crashes before running it.
SweepOptions CrashingOnRunOne(SweepOptions o) {
  o.before_run = [](long run_id) {
    if (run_id == 1) raise(SIGSEGV);
  };
  return o;
}

int RunSweep(const SweepOptions& o) {
  std::ostringstream so, se;
  const int rc = SweepCommand(o, so, se);
  EXPECT_TRUE(rc == kExitOk || !se.str().empty()) << se.str();
  return rc;
}

TEST(SweepCommand, WritesOneRowPerRunWithItsAxisValues) {
  const fs::path d = Fresh("rows");
  const auto sweep =
      WriteSweep(d, "\"vehicle.initial_speed_mps\" = [10.0, 20.0]\n\"tire.theta\" = [0.5, 1.0]\n");
  ASSERT_EQ(RunSweep(Options(sweep, d / "out")), kExitOk);
  const auto lines = Lines(d / "out" / "results.csv");
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(lines[0].substr(0, 50), "run_id,vehicle.initial_speed_mps,tire.theta,status");
  EXPECT_EQ(lines[1].substr(0, 12), "0,10,0.5,ok,");
  EXPECT_EQ(lines[4].substr(0, 10), "3,20,1,ok,");
}

TEST(SweepCommand, RecordsAFailedRunWithItsErrorAndFinishesTheOthers) {
  const fs::path d = Fresh("failed");
  const auto sweep = WriteSweep(d, "\"vehicle.mass_kg\" = [342.0, -1.0, 300.0]\n");
  ASSERT_EQ(RunSweep(Options(sweep, d / "out")), kExitOk);
  const auto lines = Lines(d / "out" / "results.csv");
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_NE(lines[2].find(",failed,"), std::string::npos);
  EXPECT_NE(lines[2].find("vehicle.mass_kg: expected a finite number > 0"), std::string::npos);
  EXPECT_NE(lines[1].find(",ok,"), std::string::npos);
  EXPECT_NE(lines[3].find(",ok,"), std::string::npos);
}

TEST(SweepCommand, ExitsOneWhenEveryRunFailedAndStillWritesTheirRows) {
  const fs::path d = Fresh("all_failed");
  const auto sweep = WriteSweep(d, "\"vehicle.mass_kg\" = [-1.0, -2.0]\n");
  std::ostringstream so, se;
  EXPECT_EQ(SweepCommand(Options(sweep, d / "out"), so, se), kExitRunFailed);
  EXPECT_NE(se.str().find("error: every run of the sweep failed"), std::string::npos) << se.str();
  const auto lines = Lines(d / "out" / "results.csv");
  ASSERT_EQ(lines.size(), 3u);
  for (int i : {1, 2}) EXPECT_NE(lines[i].find(",failed,"), std::string::npos) << lines[i];
}

TEST(MergeCommand, ExitsOneWhenRunsAreMissing) {
  const fs::path d = Fresh("merge_missing");
  const auto sweep = WriteSweep(d, "\"tire.theta\" = [0.6, 0.7, 0.8]\n");
  SweepOptions o = Options(sweep, d / "shard1");
  o.shard_k = 1;
  o.shard_m = 2;
  ASSERT_EQ(RunSweep(o), kExitOk);
  std::ostringstream so, se;
  EXPECT_EQ(MergeCommand((d / "merged").string(), {o.out_dir}, so, se), kExitRunFailed);
  EXPECT_NE(se.str().find("error: merge: missing 1 runs"), std::string::npos) << se.str();
  EXPECT_EQ(Lines(d / "merged" / "results.csv").size(), 3u);  // what is there is merged
}

TEST(SweepCommand, CountsAFailedRunWhoseAxisValueHoldsACommaAndQuotes) {
  // The value is CSV-quoted in results.csv; the status after it must still be found.
  const fs::path d = Fresh("quoted");
  const auto sweep = WriteSweep(d, "\"road.surface\" = [\"ice\", \"dry, \\\"fast\\\" road\"]\n");
  std::ostringstream so, se;
  ASSERT_EQ(SweepCommand(Options(sweep, d / "out"), so, se), kExitOk) << se.str();
  EXPECT_NE(so.str().find("(1 failed this time)"), std::string::npos) << so.str();
  SweepOptions retry = Options(sweep, d / "out");
  retry.retry_failed = true;
  std::ostringstream so2, se2;
  ASSERT_EQ(SweepCommand(retry, so2, se2), kExitOk) << se2.str();
  EXPECT_NE(so2.str().find("1 already done"), std::string::npos) << so2.str();
}

TEST(SweepCommand, SurvivesAWorkerCrashAndRecordsItAsAFailedRun) {
  const fs::path d = Fresh("crash");
  const auto sweep = WriteSweep(d, "\"tire.theta\" = [0.6, 0.7, 0.8, 0.9]\n");
  const int rc = RunSweep(CrashingOnRunOne(Options(sweep, d / "out")));
  ASSERT_EQ(rc, kExitOk);
  const auto lines = Lines(d / "out" / "results.csv");
  ASSERT_EQ(lines.size(), 5u);
  // "worker crashed: signal 11 (Segmentation fault)"; under ASan its handler exits with code 1.
  EXPECT_NE(lines[2].find(",failed,worker "), std::string::npos) << lines[2];
  for (int i : {1, 3, 4}) EXPECT_NE(lines[i].find(",ok,"), std::string::npos) << lines[i];
}

TEST(SweepCommand, KillsARunPastItsTimeoutAndRecordsIt) {
  // Run 1 needs 1e7 physics steps (seconds of wall time); run 0 needs 1e4.
  const fs::path d = Fresh("timeout");
  const auto sweep = WriteSweep(d, "\"sim.physics_step_s\" = [1e-4, 1e-7]\n");
  SweepOptions o = Options(sweep, d / "out");
  o.run_timeout_s = 0.5;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(RunSweep(o), kExitOk);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
  const auto lines = Lines(d / "out" / "results.csv");
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_NE(lines[1].find(",ok,"), std::string::npos) << lines[1];
  EXPECT_NE(lines[2].find(",failed,timed out after 0.5 s (--run-timeout)"), std::string::npos)
      << lines[2];
}

TEST(SweepCommand, RetriesTheFailedRunsOnResumeWhenAsked) {
  const fs::path d = Fresh("retry");
  const auto sweep = WriteSweep(d, "\"tire.theta\" = [0.6, 0.7, 0.8]\n");
  ASSERT_EQ(RunSweep(CrashingOnRunOne(Options(sweep, d / "out"))), kExitOk);
  ASSERT_NE(Lines(d / "out" / "results.csv")[2].find(",failed,"), std::string::npos);
  // A plain resume keeps the failure; --retry-failed runs it again and keeps the new row only.
  ASSERT_EQ(RunSweep(Options(sweep, d / "out")), kExitOk);
  ASSERT_NE(Lines(d / "out" / "results.csv")[2].find(",failed,"), std::string::npos);
  SweepOptions o = Options(sweep, d / "out");
  o.retry_failed = true;
  std::ostringstream so, se;
  ASSERT_EQ(SweepCommand(o, so, se), kExitOk) << se.str();
  EXPECT_NE(so.str().find("2 already done"), std::string::npos) << so.str();
  const auto lines = Lines(d / "out" / "results.csv");
  ASSERT_EQ(lines.size(), 4u);
  for (int i : {1, 2, 3}) EXPECT_NE(lines[i].find(",ok,"), std::string::npos) << lines[i];
}

TEST(SweepCommand, ResumesAnInterruptedSweepWithoutDuplicateRows) {
  const fs::path d = Fresh("resume");
  const auto sweep = WriteSweep(d, "\"tire.theta\" = {from = 0.5, to = 1.0, steps = 6}\n");
  ASSERT_EQ(RunSweep(Options(sweep, d / "full")), kExitOk);
  const auto full = Lines(d / "full" / "results.csv");
  // An interrupted sweep: the manifest, the header, two rows and a torn third row.
  fs::create_directories(d / "out");
  fs::copy_file(d / "full" / "sweep.manifest", d / "out" / "sweep.manifest");
  std::ofstream(d / "out" / "results.csv") << full[0] << "\n"
                                           << full[1] << "\n"
                                           << full[4] << "\n"
                                           << full[2].substr(0, 7);
  std::ostringstream so, se;
  ASSERT_EQ(SweepCommand(Options(sweep, d / "out"), so, se), kExitOk) << se.str();
  EXPECT_NE(so.str().find("2 already done"), std::string::npos) << so.str();
  const auto resumed = Lines(d / "out" / "results.csv");
  ASSERT_EQ(resumed.size(), full.size());
  for (size_t i = 0; i < full.size(); ++i) {
    // Same run, same metrics (wall time, the last column, differs).
    EXPECT_EQ(resumed[i].substr(0, resumed[i].rfind(',')), full[i].substr(0, full[i].rfind(',')));
  }
}

TEST(SweepCommand, RefusesToResumeIntoTheFolderOfAnotherSweep) {
  const fs::path d = Fresh("other");
  ASSERT_EQ(RunSweep(Options(WriteSweep(d, "\"tire.theta\" = [0.5]\n"), d / "out")), kExitOk);
  std::ostringstream so, se;
  EXPECT_EQ(SweepCommand(Options(WriteSweep(d, "\"tire.theta\" = [0.6]\n"), d / "out"), so, se),
            kExitBadInput);
  EXPECT_NE(se.str().find("another sweep"), std::string::npos);
}

TEST(SweepCommand, ShardsMergeIntoTheSameResultsAsOneSweep) {
  const fs::path d = Fresh("shards");
  const auto sweep = WriteSweep(d, "\"tire.theta\" = {from = 0.3, to = 1.2, steps = 7}\n");
  ASSERT_EQ(RunSweep(Options(sweep, d / "full")), kExitOk);
  std::vector<std::string> shard_dirs;
  for (int k = 1; k <= 3; ++k) {
    SweepOptions o = Options(sweep, d / ("shard" + std::to_string(k)));
    o.shard_k = k;
    o.shard_m = 3;
    ASSERT_EQ(RunSweep(o), kExitOk);
    shard_dirs.push_back(o.out_dir);
  }
  std::ostringstream so, se;
  ASSERT_EQ(MergeCommand((d / "merged").string(), shard_dirs, so, se), kExitOk) << se.str();
  const auto full = Lines(d / "full" / "results.csv"), merged = Lines(d / "merged" / "results.csv");
  ASSERT_EQ(merged.size(), full.size());
  for (size_t i = 0; i < full.size(); ++i) {
    EXPECT_EQ(merged[i].substr(0, merged[i].rfind(',')), full[i].substr(0, full[i].rfind(',')));
  }
}

TEST(SweepCommand, ParsesShardsOneBased) {
  int k = 0, m = 0;
  EXPECT_TRUE(ParseShard("2/4", k, m));
  EXPECT_EQ(k, 2);
  EXPECT_EQ(m, 4);
  EXPECT_FALSE(ParseShard("0/4", k, m));
  EXPECT_FALSE(ParseShard("5/4", k, m));
  EXPECT_FALSE(ParseShard("2-4", k, m));
}

}  // namespace
}  // namespace brakelab

// Sweeps and merges that cannot lose data, and their messages.
namespace brakelab {
namespace {

// Two sweeps into one folder at the same moment. Each run takes about half a second
// (2e6 analytic steps), so the first sweep holds the folder for seconds while the second, started
// a few microseconds later, reaches the lock: exactly one is refused, naming the other's PID,
// and the other computes every run exactly once.
TEST(SweepCommand, RefusesOneOfTwoSweepsStartedAtOnceIntoOneFolderNamingTheOthersPid) {
  const fs::path d = Fresh("concurrent");
  const auto sweep = WriteSweep(d, "\"tire.theta\" = [0.6, 0.7, 0.8, 0.9]\n");
  const std::vector<std::string> args = {"sweep",  sweep.string(),
                                         "--set",  "sim.plant=analytic",
                                         "--set",  "sim.physics_step_s=1e-6",
                                         "--set",  "sim.control_period_s=1e-3",
                                         "--jobs", "1",
                                         "--out",  (d / "out").string()};
  const testing::BrakelabProcess a = testing::Start(args, d / "a");
  const testing::BrakelabProcess b = testing::Start(args, d / "b");
  const testing::Exited ea = testing::Wait(a), eb = testing::Wait(b);
  ASSERT_EQ((ea.code == kExitBadInput) + (eb.code == kExitBadInput), 1)
      << "a: " << ea.code << " " << ea.err << "\nb: " << eb.code << " " << eb.err;
  const bool a_refused = ea.code == kExitBadInput;
  const testing::Exited& refused = a_refused ? ea : eb;
  const testing::Exited& ran = a_refused ? eb : ea;
  const pid_t holder = a_refused ? b.pid : a.pid;
  EXPECT_EQ(ran.code, kExitOk) << ran.err;
  EXPECT_EQ(refused.err, "error: --out: " + (d / "out").string() +
                             " is in use by brakelab process " + std::to_string(holder) + " (" +
                             (d / "out" / ".brakelab.lock").string() +
                             "); wait for it to finish or use another --out\n");
  EXPECT_EQ(refused.out, "");  // it ran nothing
  const auto lines = Lines(d / "out" / "results.csv");
  ASSERT_EQ(lines.size(), 5u);
  for (int i = 1; i <= 4; ++i) {
    EXPECT_EQ(lines[i].substr(0, 2), std::to_string(i - 1) + ",") << lines[i];
    EXPECT_NE(lines[i].find(",ok,"), std::string::npos) << lines[i];
  }
  EXPECT_NE(ran.out.find("0 already done"), std::string::npos) << ran.out;
  EXPECT_FALSE(fs::exists(d / "out" / ".brakelab.lock"));  // released
}

// A sweep killed by SIGKILL (no code runs) leaves workers that finish their current run. They
// must not hold the folder under the dead sweep's PID: the resumed sweep starts at once.
TEST(SweepCommand, ASweepKilledWithSigkillDoesNotLeaveItsFolderLockedByItsWorkers) {
  const fs::path d = Fresh("killed");
  const auto sweep = WriteSweep(d, "\"tire.theta\" = [0.6, 0.7, 0.8, 0.9]\n");
  const std::vector<std::string> args = {"sweep",  sweep.string(),
                                         "--set",  "sim.plant=analytic",
                                         "--set",  "sim.physics_step_s=1e-6",
                                         "--set",  "sim.control_period_s=1e-3",
                                         "--jobs", "2",
                                         "--out",  (d / "out").string()};
  const testing::BrakelabProcess a = testing::Start(args, d / "a");
  const std::string children =
      "/proc/" + std::to_string(a.pid) + "/task/" + std::to_string(a.pid) + "/children";
  for (int i = 0; i < 2000 && testing::Slurp(children).empty(); ++i) usleep(10000);
  ASSERT_FALSE(testing::Slurp(children).empty()) << "the sweep started no worker";
  kill(a.pid, SIGKILL);
  testing::Wait(a);
  const testing::Exited b = testing::Run(args, d / "b");
  EXPECT_EQ(b.code, kExitOk) << b.err;
  EXPECT_EQ(b.err.find("in use"), std::string::npos) << b.err;
  const auto lines = Lines(d / "out" / "results.csv");
  ASSERT_EQ(lines.size(), 5u);
  for (int i = 1; i <= 4; ++i) EXPECT_NE(lines[i].find(",ok,"), std::string::npos) << lines[i];
}

TEST(SweepCommand, RefusesAnOutFolderInUseBeforeReadingOrWritingIt) {
  const fs::path d = Fresh("held");
  const auto sweep = WriteSweep(d, "\"tire.theta\" = [0.5]\n");
  std::string why;
  const auto lock = OutDirLock::Acquire(d / "out", why);
  ASSERT_TRUE(lock) << why;
  std::ostringstream so, se;
  EXPECT_EQ(SweepCommand(Options(sweep, d / "out"), so, se), kExitBadInput);
  EXPECT_NE(se.str().find("is in use by brakelab process " + std::to_string(getpid())),
            std::string::npos)
      << se.str();
  EXPECT_FALSE(fs::exists(d / "out" / "results.csv"));
  EXPECT_FALSE(fs::exists(d / "out" / "sweep.manifest"));
}

// Merging into a finished sweep's folder must not replace its rows (12 by 4).
TEST(MergeCommand, RefusesAnOutThatHoldsResultsAndLeavesThemAlone) {
  const fs::path d = Fresh("merge_full");
  const auto sweep = WriteSweep(d, "\"tire.theta\" = {from = 0.4, to = 1.0, steps = 4}\n");
  ASSERT_EQ(RunSweep(Options(sweep, d / "full")), kExitOk);
  SweepOptions shard = Options(sweep, d / "shard1");
  shard.shard_m = 2;
  ASSERT_EQ(RunSweep(shard), kExitOk);
  const auto before = Lines(d / "full" / "results.csv");
  ASSERT_EQ(before.size(), 5u);
  std::ostringstream so, se;
  EXPECT_EQ(MergeCommand((d / "full").string(), {(d / "shard1").string()}, so, se), kExitBadInput);
  EXPECT_EQ(se.str(), "error: merge: --out " + (d / "full").string() +
                          " already holds sweep results (" + (d / "full" / "results.csv").string() +
                          "); merge into a new folder\n");
  EXPECT_EQ(Lines(d / "full" / "results.csv"), before);
}

TEST(MergeCommand, RefusesAnOutThatIsOneOfItsInputsUnderAnotherName) {
  const fs::path d = Fresh("merge_self");
  const auto sweep = WriteSweep(d, "\"tire.theta\" = [0.5, 0.6]\n");
  for (int k = 1; k <= 2; ++k) {
    SweepOptions o = Options(sweep, d / ("shard" + std::to_string(k)));
    o.shard_k = k;
    o.shard_m = 2;
    ASSERT_EQ(RunSweep(o), kExitOk);
  }
  const auto before = Lines(d / "shard2" / "results.csv");
  const std::string alias = (d / "shard1" / ".." / "shard2").string();  // canonical: shard2
  std::ostringstream so, se;
  EXPECT_EQ(MergeCommand(alias, {(d / "shard1").string(), (d / "shard2").string()}, so, se),
            kExitBadInput);
  EXPECT_EQ(se.str(), "error: merge: --out " + alias + " is also an input (" +
                          (d / "shard2").string() + "); merge into a new folder\n");
  EXPECT_EQ(Lines(d / "shard2" / "results.csv"), before);
}

// A garbage line in place of run 0's row must not stand in for run 0 on resume.
TEST(SweepCommand, DropsARowThatIsNotThisSweepsWithAWarningAndRunsItsRunAgain) {
  const fs::path d = Fresh("garbage");
  const auto sweep = WriteSweep(d, "\"tire.theta\" = [0.6, 0.8, 1.0]\n");
  ASSERT_EQ(RunSweep(Options(sweep, d / "full")), kExitOk);
  const auto full = Lines(d / "full" / "results.csv");
  fs::create_directories(d / "out");
  fs::copy_file(d / "full" / "sweep.manifest", d / "out" / "sweep.manifest");
  std::string wrong_values = full[2];  // run 1's row with run 2's theta
  wrong_values.replace(0, wrong_values.find(",ok,"), "1,1");
  std::string bad_status = full[3];
  bad_status.replace(bad_status.find(",ok,"), 4, ",maybe,");
  std::ofstream(d / "out" / "results.csv") << full[0] << "\nGARBAGE,LINE,xx\n"
                                           << wrong_values << "\n"
                                           << bad_status << "\n";
  std::ostringstream so, se;
  ASSERT_EQ(SweepCommand(Options(sweep, d / "out"), so, se), kExitOk) << se.str();
  const std::string file = (d / "out" / "results.csv").string();
  const auto header_fields = std::count(full[0].begin(), full[0].end(), ',') + 1;
  EXPECT_NE(se.str().find("warning: " + file +
                          ":2: dropped a row that is not a row of this sweep (3 fields where the "
                          "header has " +
                          std::to_string(header_fields) + "); its run will be run again"),
            std::string::npos)
      << se.str();
  EXPECT_NE(se.str().find(file + ":3: dropped a row that is not a row of this sweep (its axis "
                                 "values are not those of run 1)"),
            std::string::npos)
      << se.str();
  EXPECT_NE(se.str().find(file + ":4: dropped a row that is not a row of this sweep (status "
                                 "'maybe' is neither ok nor failed)"),
            std::string::npos)
      << se.str();
  EXPECT_NE(so.str().find("0 already done"), std::string::npos) << so.str();
  const auto resumed = Lines(d / "out" / "results.csv");
  ASSERT_EQ(resumed.size(), full.size());
  for (size_t i = 0; i < full.size(); ++i) {  // the real runs, same metrics (not wall time)
    EXPECT_EQ(resumed[i].substr(0, resumed[i].rfind(',')), full[i].substr(0, full[i].rfind(',')));
  }
}

TEST(SweepCommand, SaysTheManifestIsMissingRatherThanAnotherSweep) {
  const fs::path d = Fresh("no_manifest");
  const auto sweep = WriteSweep(d, "\"tire.theta\" = [0.5, 0.6]\n");
  ASSERT_EQ(RunSweep(Options(sweep, d / "out")), kExitOk);
  fs::remove(d / "out" / "sweep.manifest");
  std::ostringstream so, se;
  EXPECT_EQ(SweepCommand(Options(sweep, d / "out"), so, se), kExitBadInput);
  const fs::path out = d / "out";
  EXPECT_EQ(se.str(), "error: " + (out / "results.csv").string() +
                          " has no sweep.manifest beside it (was it deleted?), so which sweep "
                          "wrote it cannot be checked; restore " +
                          (out / "sweep.manifest").string() + " or use a new --out\n");
}

// An --out that is a regular file is found before any run.
TEST(SweepCommand, RefusesAnOutThatIsARegularFileBeforeRunning) {
  const fs::path d = Fresh("out_file");
  const auto sweep = WriteSweep(d, "\"tire.theta\" = [0.5]\n");
  std::ofstream(d / "taken") << "mine\n";
  std::ostringstream so, se;
  EXPECT_EQ(SweepCommand(Options(sweep, d / "taken"), so, se), kExitBadInput);
  EXPECT_EQ(se.str(), "error: --out: " + (d / "taken").string() + " exists and is not a folder\n");
  EXPECT_EQ(so.str(), "");
}

// --run-timeout nan and 0 are refused with a plain message (not accepted, not printed as
// DBL_MAX).
TEST(BrakelabBinary, RefusesARunTimeoutOfNanOrZeroWithAPlainMessage) {
  const fs::path d = Fresh("timeout_arg");
  const auto sweep = WriteSweep(d, "\"tire.theta\" = [0.5]\n");
  for (const char* value : {"nan", "0", "inf"}) {
    const testing::Exited e = testing::Run(
        {"sweep", sweep.string(), "--run-timeout", value, "--out", (d / "out").string()},
        d / "log");
    EXPECT_EQ(e.code, kExitBadInput) << value;
    EXPECT_EQ(e.err, std::string("error: --run-timeout: expected a finite number of seconds > 0, "
                                 "got '") +
                         value + "'\n");
    EXPECT_FALSE(fs::exists(d / "out"));
  }
}

TEST(BrakelabBinary, SaysWhyAShardIsRefused) {
  const fs::path d = Fresh("shard_arg");
  const auto sweep = WriteSweep(d, "\"tire.theta\" = [0.5]\n");
  const testing::Exited big =
      testing::Run({"sweep", sweep.string(), "--shard", "1/1000001"}, d / "log");
  EXPECT_EQ(big.code, kExitBadInput);
  EXPECT_EQ(big.err,
            "error: --shard: expected at most 1000000 shards (a sweep has at most that many "
            "runs), got '1/1000001'\n");
  const testing::Exited order = testing::Run({"sweep", sweep.string(), "--shard", "3/2"}, d / "l2");
  EXPECT_EQ(order.err, "error: --shard: expected K/M with 1 <= K <= M, got '3/2'\n");
}

TEST(BrakelabBinary, NamesAnUnknownCommandAndListsTheCommands) {
  const fs::path d = Fresh("command");
  const testing::Exited e = testing::Run({"frobnicate"}, d / "log");
  EXPECT_EQ(e.code, kExitBadInput);
  EXPECT_EQ(e.err,
            "error: unknown command 'frobnicate' (commands: run, compare, sweep, merge, render, "
            "regtest, validate)\n");
  const testing::Exited near = testing::Run({"swep"}, d / "log2");
  EXPECT_EQ(near.err,
            "error: unknown command 'swep'; did you mean 'sweep'? (commands: run, compare, sweep, "
            "merge, render, regtest, validate)\n");
}

TEST(SweepCommand, ParsesTimeoutsAsFinitePositiveSeconds) {
  double s = 0;
  EXPECT_TRUE(ParseRunTimeout("2.5", s));
  EXPECT_EQ(s, 2.5);
  std::string why;
  for (const char* bad : {"nan", "0", "-3", "inf", "1e999", "2s", ""}) {
    EXPECT_FALSE(ParseRunTimeout(bad, s, &why)) << bad;
  }
  EXPECT_EQ(why, "expected a finite number of seconds > 0, got ''");
}

}  // namespace
}  // namespace brakelab
