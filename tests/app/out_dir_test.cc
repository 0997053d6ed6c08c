// The --out folder lock and crash-safe publication (app/out_dir.h, app/publish.h; README
// "Hardening").
#include "brakelab/app/out_dir.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "brakelab/app/publish.h"

namespace brakelab {
namespace {

namespace fs = std::filesystem;

fs::path Fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("brakelab_out_dir_test_" + name);
  fs::remove_all(d);
  return d;
}

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

int TempFilesIn(const fs::path& dir) {
  int n = 0;
  for (const auto& f : fs::directory_iterator(dir)) {
    n += f.path().filename().string().find(".tmp.") != std::string::npos;
  }
  return n;
}

TEST(OutDirLock, RefusesASecondHolderAndNamesTheFirstHoldersPid) {
  const fs::path d = Fresh("second");
  std::string why;
  const auto first = OutDirLock::Acquire(d, why);
  ASSERT_TRUE(first) << why;
  // A second open file description is a second holder, even in this process.
  const auto second = OutDirLock::Acquire(d, why);
  EXPECT_FALSE(second);
  EXPECT_NE(why.find("in use by brakelab process " + std::to_string(getpid()) + " "),
            std::string::npos)
      << why;
  EXPECT_NE(why.find(".brakelab.lock"), std::string::npos) << why;
}

TEST(OutDirLock, IsFreeAgainOnceReleasedAndRemovesAFolderItCreatedIfNothingWasWritten) {
  const fs::path d = Fresh("release");
  std::string why;
  {
    const auto lock = OutDirLock::Acquire(d, why);
    ASSERT_TRUE(lock) << why;
    EXPECT_TRUE(fs::exists(d / kLockFileName));
  }
  EXPECT_FALSE(fs::exists(d));  // created by the lock, nothing written: gone
  fs::create_directories(d);
  {
    const auto lock = OutDirLock::Acquire(d, why);
    ASSERT_TRUE(lock) << why;
  }
  EXPECT_TRUE(fs::exists(d));  // not the lock's to remove
  EXPECT_FALSE(fs::exists(d / kLockFileName));
  EXPECT_TRUE(OutDirLock::Acquire(d, why)) << why;
}

TEST(OutDirProblem, NamesARegularFileAndAParentThatIsNotAFolder) {
  const fs::path d = Fresh("problem");
  fs::create_directories(d);
  std::ofstream(d / "file") << "x";
  EXPECT_EQ(OutDirProblem(d / "file"), (d / "file").string() + " exists and is not a folder");
  EXPECT_EQ(OutDirProblem(d / "file" / "sub"), "cannot create " + (d / "file" / "sub").string() +
                                                   ": " + (d / "file").string() +
                                                   " is not a folder");
  EXPECT_EQ(OutDirProblem(d / "new" / "deeper"), "");
  EXPECT_EQ(OutDirProblem(d), "");
  EXPECT_EQ(OutDirProblem(""), "expected a folder name, got ''");
}

TEST(Publication, ReplacesBothFilesAndLeavesNoTemporaryFile) {
  const fs::path d = Fresh("publish");
  fs::create_directories(d);
  std::ofstream(d / "trace.csv") << "old trace\n";
  std::ofstream(d / "summary.json") << "old summary\n";
  {
    Publication pub(d, "summary.json");
    // Written progressively through the path, as a streamed trace is.
    std::ofstream(pub.TempPath("trace.csv")) << "new trace\n"
                                             << "row 2\n";
    pub.Write("summary.json", "new summary\n");
    EXPECT_EQ(RegisteredTempPaths(), 2);
    pub.Commit();
  }
  EXPECT_EQ(Read(d / "trace.csv"), "new trace\nrow 2\n");
  EXPECT_EQ(Read(d / "summary.json"), "new summary\n");
  EXPECT_EQ(TempFilesIn(d), 0);
  EXPECT_EQ(RegisteredTempPaths(), 0);
}

TEST(Publication, RemovesItsTemporaryFilesAndKeepsTheOldOutputsWhenNotCommitted) {
  const fs::path d = Fresh("abandon");
  fs::create_directories(d);
  std::ofstream(d / "summary.json") << "old summary\n";
  {
    Publication pub(d, "summary.json");
    pub.Write("trace.csv", "new trace\n");
    pub.Write("summary.json", "new summary\n");
    EXPECT_EQ(TempFilesIn(d), 2);
  }  // an exception or early return: no Commit
  EXPECT_EQ(TempFilesIn(d), 0);
  EXPECT_EQ(Read(d / "summary.json"), "old summary\n");
  EXPECT_FALSE(fs::exists(d / "trace.csv"));
  EXPECT_EQ(RegisteredTempPaths(), 0);
}

// A process stopped in the middle of publishing must never leave a summary
// beside a trace that is not its own, nor a temporary file. A child publishes generation after
// generation (each file says its generation) and is stopped by SIGINT or SIGTERM at 40 moments;
// after each, a summary.json that exists names the generation of the trace.csv beside it.
TEST(Publication, ASignalMidPublicationNeverPairsANewTraceWithAnOldSummary) {
  const fs::path d = Fresh("sigterm");
  fs::create_directories(d);
  int stopped_between = 0;  // stops that left the folder without a summary (mid-commit)
  for (int k = 0; k < 40; ++k) {
    int ready[2];
    ASSERT_EQ(pipe(ready), 0);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive the test
      // The handlers must be ours even where SIGINT is ignored (a background job): back to the
      // default, then install; only then may the parent signal.
      signal(SIGINT, SIG_DFL);
      signal(SIGTERM, SIG_DFL);
      InstallTempFileCleanup();
      close(ready[0]);
      const char one = 1;
      if (write(ready[1], &one, 1) != 1) _exit(4);
      try {
        for (long g = 0;; ++g) {
          Publication pub(d, "summary.json");
          const std::string big(4096 * (1 + g % 8), 'x');  // trace sizes vary the timing
          pub.Write("trace.csv", std::to_string(g) + "\n" + big);
          pub.Write("summary.json", std::to_string(g) + "\n");
          pub.Commit();
        }
      } catch (...) {
        _exit(3);  // never back into the test runner
      }
    }
    close(ready[1]);
    char one = 0;
    ASSERT_EQ(read(ready[0], &one, 1), 1);
    close(ready[0]);
    usleep(static_cast<useconds_t>(2000 + 997 * k % 20000));
    const int sig = k % 2 ? SIGINT : SIGTERM;
    kill(child, sig);
    int status = 0;
    pid_t got = 0;
    for (int wait_ms = 0; (got = waitpid(child, &status, WNOHANG)) == 0 && wait_ms < 10000;
         wait_ms += 10) {
      usleep(10000);
    }
    if (got == 0) {
      kill(child, SIGKILL);
      waitpid(child, &status, 0);
      FAIL() << "the child survived signal " << sig;
    }
    ASSERT_TRUE(WIFSIGNALED(status)) << "exit code " << WEXITSTATUS(status);
    EXPECT_EQ(WTERMSIG(status), sig);  // the handler cleans up, then dies of the signal
    EXPECT_EQ(TempFilesIn(d), 0) << "stop " << k;
    if (fs::exists(d / "summary.json")) {
      const std::string summary = Read(d / "summary.json"), trace = Read(d / "trace.csv");
      EXPECT_EQ(trace.substr(0, trace.find('\n')), summary.substr(0, summary.find('\n')))
          << "stop " << k;
    } else {
      ++stopped_between;
    }
  }
  RecordProperty("stops_between_marker_removal_and_rename", stopped_between);
}

}  // namespace
}  // namespace brakelab
