// `brakelab run` streams its trace (docs/design.md "Metrics", "Trace"): the rows go to
// the temporary trace.csv as the run produces them, in bounded memory, and the published files
// are byte for byte those of the in-memory run that compare, render and the Python module use.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "brakelab/app/commands.h"
#include "brakelab/app/output.h"
#include "brakelab/app/parallel_runs.h"
#include "brakelab/app/publish.h"
#include "brakelab/config/scene_loader.h"
#include "brakelab/tests/app/brakelab_process.h"

namespace brakelab {
namespace {

namespace fs = std::filesystem;
using testing::Slurp;

fs::path FreshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("brakelab_stream_test_" + name);
  fs::remove_all(d);
  return d;
}

// summary.json without its one non-deterministic line (wall_time_s, sim/metrics.cc).
std::string WithoutWallTime(const std::string& json) {
  std::istringstream in(json);
  std::string out, line;
  while (std::getline(in, line)) {
    if (line.find("\"wall_time_s\"") == std::string::npos) out += line + "\n";
  }
  return out;
}

struct StreamCase {
  const char* name;
  const char* scene;
  const char* plant;
  std::vector<std::string> overrides;
  bool stops;  // or ends at max_time_s
};

class StreamedRun : public ::testing::TestWithParam<StreamCase> {};

// The streamed files against TraceCsv and SummaryJson of the same scene run in memory. The cases
// cover both vehicles, both plants, a run that stops (its last row interpolated) and one that
// ends at max_time_s with an output period of several steps (its last row appended after the
// loop), so every place a row is emitted is compared.
TEST_P(StreamedRun, PublishesTheTraceAndSummaryBytesOfTheInMemoryRun) {
  const StreamCase& c = GetParam();
  const fs::path out = FreshDir(c.name);
  RunOptions o;
  o.scene_path = std::string(BRAKELAB_SOURCE_DIR "/scenes/") + c.scene;
  o.overrides = c.overrides;
  o.plant = c.plant;
  o.out_dir = out.string();
  std::ostringstream so, se;
  ASSERT_EQ(RunCommand(o, so, se), kExitOk) << se.str();

  Scene scene = LoadScene(o.scene_path, o.overrides);
  scene.plant = std::string(c.plant) == "analytic" ? PlantKind::kAnalytic : PlantKind::kBullet;
  const RunResult kept = RunScene(scene);
  ASSERT_EQ(kept.summary.stopped, c.stops);
  const std::string csv = TraceCsv(kept);
  ASSERT_GT(csv.size(), CsvTraceWriter::kBufferBytes);  // written in several blocks
  EXPECT_TRUE(Slurp(out / "trace.csv") == csv);         // (not EXPECT_EQ: no megabytes in the log)
  EXPECT_EQ(WithoutWallTime(Slurp(out / "summary.json")),
            WithoutWallTime(SummaryJson(kept, scene)));
}

INSTANTIATE_TEST_SUITE_P(
    Cases, StreamedRun,
    ::testing::Values(StreamCase{"quarter_analytic_stops",
                                 "paper_dry_asphalt.toml",
                                 "analytic",
                                 {"sim.output_period_s=1e-4"},
                                 true},
                      StreamCase{"quarter_bullet_max_time",
                                 "ndo_ice_20.toml",
                                 "bullet",
                                 {"sim.max_time_s=1.5", "sim.output_period_s=3e-4"},
                                 false},
                      StreamCase{"car_analytic_stops", "car_dry_100kmh.toml", "analytic", {}, true},
                      StreamCase{"car_bullet_max_time",
                                 "car_split_mu.toml",
                                 "bullet",
                                 {"sim.max_time_s=2.5", "sim.output_period_s=2e-3"},
                                 false}),
    [](const ::testing::TestParamInfo<StreamCase>& i) { return std::string(i.param.name); });

std::vector<double> Row(size_t i, size_t columns) {
  std::vector<double> r(columns);
  for (size_t c = 0; c < columns; ++c) r[c] = 1.0 / 3.0 * static_cast<double>(i) + c;
  return r;
}

// Bounded memory: at any moment the writer holds at most kMaxHeldBytes of text (its buffer and
// its bounded queue of raw rows); the rest is in the file already.
TEST(CsvTraceWriter, HoldsABoundedAmountOfRowsAndWritesTheRestToTheFile) {
  const fs::path d = FreshDir("writer");
  fs::create_directories(d);
  const fs::path file = d / "trace.csv";
  TraceTable table;
  table.columns = {"a", "b", "c", "d"};
  CsvTraceWriter w(file);
  w.Columns(table.columns);
  size_t produced = 0;  // bytes of CSV handed to the writer
  const size_t header = std::string("a,b,c,d\n").size();
  for (size_t i = 0; i < 400000; ++i) {
    const std::vector<double> r = Row(i, table.columns.size());
    w.Row(r);
    table.values.insert(table.values.end(), r.begin(), r.end());
    produced += TraceCsv(TraceTable{table.columns, r}).size() - header;
    // Everything but at most kMaxHeldBytes is in the file.
    ASSERT_LE(produced + header - fs::file_size(file), CsvTraceWriter::kMaxHeldBytes)
        << "after row " << i;
  }
  ASSERT_GT(produced, 2 * CsvTraceWriter::kMaxHeldBytes);
  w.Close();
  EXPECT_TRUE(Slurp(file) == TraceCsv(table));
}

// SIGINT while the trace streams: the temporary trace is removed, and the previous run's
// trace.csv and summary.json stay in place, unchanged and together.
TEST(StreamedRunSignals, AnInterruptedRunRemovesItsTemporaryTraceAndKeepsThePreviousOutputs) {
  const fs::path d = FreshDir("sigint");
  const std::string scene = BRAKELAB_SOURCE_DIR "/scenes/ndo_ice_20.toml";
  ASSERT_EQ(testing::Run({"run", scene, "--plant", "analytic", "--set", "sim.max_time_s=0.2",
                          "--out", d.string()},
                         d.string() + "_first")
                .code,
            0);
  const std::string old_csv = Slurp(d / "trace.csv"), old_json = Slurp(d / "summary.json");
  for (const int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(sig == SIGINT ? "SIGINT" : "SIGTERM");
    // Every period 1e-6 s: 3e7 rows, far more than the run lives before the signal.
    const auto p =
        testing::Start({"run", scene, "--plant", "analytic", "--set", "sim.physics_step_s=1e-6",
                        "--set", "sim.control_period_s=1e-6", "--set", "sim.output_period_s=1e-6",
                        "--set", "sim.max_time_s=30", "--out", d.string()},
                       d.string() + "_long");
    const fs::path tmp = d / (".trace.csv.tmp." + std::to_string(p.pid));
    // Signalled once the trace is streaming: its temporary file has grown past one buffer.
    for (int i = 0; i < 6000; ++i) {
      std::error_code ec;
      if (fs::file_size(tmp, ec) > CsvTraceWriter::kBufferBytes && !ec) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ASSERT_GT(fs::file_size(tmp), CsvTraceWriter::kBufferBytes);
    kill(p.pid, sig);
    const testing::Exited e = testing::Wait(p);
    EXPECT_EQ(e.signal, sig) << e.err;
    EXPECT_FALSE(fs::exists(tmp));
    EXPECT_TRUE(Slurp(d / "trace.csv") == old_csv);
    EXPECT_EQ(Slurp(d / "summary.json"), old_json);
    for (const auto& f : fs::directory_iterator(d)) {
      EXPECT_EQ(f.path().filename().string().find(".tmp"), std::string::npos) << f.path();
    }
  }
}

}  // namespace
}  // namespace brakelab
