#include "app/sweep_command.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "app/commands.h"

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
  setenv("BRAKELAB_TEST_CRASH_RUN", "1", 1);
  const int rc = RunSweep(Options(sweep, d / "out"));
  unsetenv("BRAKELAB_TEST_CRASH_RUN");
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
  setenv("BRAKELAB_TEST_CRASH_RUN", "1", 1);
  ASSERT_EQ(RunSweep(Options(sweep, d / "out")), kExitOk);
  unsetenv("BRAKELAB_TEST_CRASH_RUN");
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
