// The binary trace (sim.trace_format = "npy", app/output.h): NumPy's .npy format 1.0, one '<f8'
// field per trace column. Read back here by the format's rules, it holds exactly the doubles the
// CSV spells, under the CSV's column names; streamed by `run`, it is the in-memory trace byte
// for byte; a folder's new trace replaces the other format's.
#include <gtest/gtest.h>

#include <bit>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "brakelab/app/commands.h"
#include "brakelab/app/output.h"
#include "brakelab/app/parallel_runs.h"
#include "brakelab/config/scene_loader.h"
#include "brakelab/tests/app/brakelab_process.h"

namespace brakelab {
namespace {

namespace fs = std::filesystem;
using testing::Slurp;

fs::path FreshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("brakelab_npy_test_" + name);
  fs::remove_all(d);
  return d;
}

// A .npy file as the format defines it: magic, version, little-endian header length, a Python
// dict literal, then the rows. Only what a structured array of doubles needs is parsed.
struct Npy {
  int major = 0, minor = 0;
  size_t data_offset = 0;
  std::vector<std::string> names, types;
  bool fortran_order = true;
  std::uint64_t rows = 0;
  std::vector<std::uint64_t> bits;  // the values' bit patterns, row after row
};

// A double's bits, every NaN as one: the CSV spells each NaN "nan", which reads back as the
// default NaN whatever payload the run's NaN had.
std::uint64_t Bits(double x) {
  return x != x ? std::bit_cast<std::uint64_t>(std::numeric_limits<double>::quiet_NaN())
                : std::bit_cast<std::uint64_t>(x);
}

Npy ParseNpy(const std::string& f) {
  Npy n;
  EXPECT_EQ(f.substr(0, 6), "\x93NUMPY");
  n.major = f[6];
  n.minor = f[7];
  const size_t header_len =
      static_cast<unsigned char>(f[8]) | static_cast<size_t>(static_cast<unsigned char>(f[9])) << 8;
  n.data_offset = 10 + header_len;
  const std::string dict = f.substr(10, header_len);
  EXPECT_EQ(dict.back(), '\n');
  const size_t descr = dict.find("'descr': [");
  const size_t descr_end = dict.find(']', descr);
  for (size_t p = dict.find("('", descr); p < descr_end; p = dict.find("('", p)) {
    const size_t name_end = dict.find('\'', p + 2);
    n.names.push_back(dict.substr(p + 2, name_end - p - 2));
    const size_t type = dict.find('\'', name_end + 1) + 1;
    n.types.push_back(dict.substr(type, dict.find('\'', type) - type));
    p = name_end;
  }
  n.fortran_order = dict.find("'fortran_order': False") == std::string::npos;
  const size_t shape = dict.find("'shape': (") + 10;
  std::from_chars(dict.data() + shape, dict.data() + dict.size(), n.rows);
  EXPECT_EQ(dict.substr(dict.find(',', shape), 3), ",),") << "a one-dimensional shape";
  for (size_t p = n.data_offset; p + 8 <= f.size(); p += 8) {
    double v;
    std::memcpy(&v, f.data() + p, 8);  // '<f8' on this little-endian machine
    n.bits.push_back(Bits(v));
  }
  return n;
}

// The CSV's header and its values as doubles (from_chars reads the shortest round-trip text
// back to the very double; "nan" is a NaN).
struct Csv {
  std::vector<std::string> names;
  std::vector<std::uint64_t> bits;
};

Csv ParseCsv(const std::string& text) {
  Csv c;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  for (size_t p = 0;;) {
    const size_t q = line.find(',', p);
    c.names.push_back(line.substr(p, q - p));
    if (q == std::string::npos) break;
    p = q + 1;
  }
  while (std::getline(in, line)) {
    const char* p = line.data();
    const char* end = line.data() + line.size();
    while (p < end) {
      double x = 0;
      const auto r = std::from_chars(p, end, x);
      EXPECT_EQ(r.ec, std::errc()) << line;
      c.bits.push_back(Bits(x));
      p = r.ptr + (r.ptr < end);  // past the comma
    }
  }
  return c;
}

RunResult RunInMemory(const char* scene, const std::vector<std::string>& overrides) {
  const Scene s = LoadScene(std::string(BRAKELAB_SOURCE_DIR "/scenes/") + scene, overrides);
  return RunScene(s);
}

struct NpyCase {
  const char* name;
  const char* scene;
  std::vector<std::string> overrides;
};

class NpyTrace : public ::testing::TestWithParam<NpyCase> {};

TEST_P(NpyTrace, HoldsTheCsvValuesBitForBitUnderTheCsvColumnNames) {
  const RunResult r = RunInMemory(GetParam().scene, GetParam().overrides);
  const Npy npy = ParseNpy(TraceNpy(r));
  const Csv csv = ParseCsv(TraceCsv(r));
  EXPECT_EQ(npy.major, 1);
  EXPECT_EQ(npy.minor, 0);
  EXPECT_FALSE(npy.fortran_order);
  EXPECT_EQ(npy.names, csv.names);
  EXPECT_EQ(npy.types, std::vector<std::string>(csv.names.size(), "<f8"));
  EXPECT_EQ(npy.rows * npy.names.size(), npy.bits.size());
  EXPECT_GT(npy.rows, 1000u);
  EXPECT_TRUE(npy.bits == csv.bits);  // (not EXPECT_EQ: no 160 000 values in the log)
}

TEST_P(NpyTrace, StreamedByRunIsTheInMemoryTraceByteForByte) {
  const fs::path out = FreshDir(GetParam().name);
  RunOptions o;
  o.scene_path = std::string(BRAKELAB_SOURCE_DIR "/scenes/") + GetParam().scene;
  o.overrides = GetParam().overrides;
  o.overrides.push_back("sim.trace_format=npy");
  o.out_dir = out.string();
  std::ostringstream so, se;
  ASSERT_EQ(RunCommand(o, so, se), kExitOk) << se.str();
  const std::string expected = TraceNpy(RunInMemory(GetParam().scene, GetParam().overrides));
  ASSERT_GT(expected.size(), NpyTraceWriter::kBufferBytes);  // written in several blocks
  EXPECT_TRUE(Slurp(out / "trace.npy") == expected);
  EXPECT_FALSE(fs::exists(out / "trace.csv"));
  EXPECT_NE(so.str().find("trace.npy"), std::string::npos) << so.str();
}

INSTANTIATE_TEST_SUITE_P(
    Cases, NpyTrace,
    ::testing::Values(NpyCase{"quarter_car", "ecu_1khz.toml", {"sim.output_period_s=1e-4"}},
                      NpyCase{"car", "car_split_mu.toml", {"sim.plant=analytic"}}),
    [](const ::testing::TestParamInfo<NpyCase>& i) { return std::string(i.param.name); });

TEST(NpyHeader, StartsTheDataOnA64ByteBoundaryAtTheSameOffsetForAnyRowCount) {
  const std::vector<std::string> names = {"t_s", "v_mps"};
  const std::string few = NpyHeader(names, 0), many = NpyHeader(names, UINT64_MAX);
  EXPECT_EQ(few.size() % 64, 0u);
  EXPECT_EQ(few.size(), many.size());
  EXPECT_EQ(ParseNpy(many).rows, UINT64_MAX);
  EXPECT_EQ(ParseNpy(few).data_offset, few.size());
}

TEST(NpyHeader, RefusesAColumnNameThatWouldEndItsQuotedField) {
  EXPECT_THROW(NpyHeader({"it's"}, 1), std::runtime_error);
}

TEST(RunCommandTraceFormat, ANewTraceRemovesTheOtherFormatsFileFromTheFolder) {
  const fs::path out = FreshDir("replace");
  RunOptions o;
  o.scene_path = BRAKELAB_SOURCE_DIR "/scenes/paper_dry_asphalt_constant.toml";
  o.out_dir = out.string();
  std::ostringstream so, se;
  ASSERT_EQ(RunCommand(o, so, se), kExitOk) << se.str();
  ASSERT_TRUE(fs::exists(out / "trace.csv"));
  o.overrides = {"sim.trace_format=npy"};
  ASSERT_EQ(RunCommand(o, so, se), kExitOk) << se.str();
  EXPECT_TRUE(fs::exists(out / "trace.npy"));
  EXPECT_FALSE(fs::exists(out / "trace.csv"));  // a summary.json describes only its own trace
  o.overrides = {};
  ASSERT_EQ(RunCommand(o, so, se), kExitOk) << se.str();
  EXPECT_TRUE(fs::exists(out / "trace.csv"));
  EXPECT_FALSE(fs::exists(out / "trace.npy"));
}

}  // namespace
}  // namespace brakelab
