#include "brakelab/app/output.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "brakelab/app/fd_io.h"
#include "brakelab/app/publish.h"
#include "brakelab/app/version.h"
#include "brakelab/config/registry.h"

namespace brakelab {

void WriteFileAtomic(const std::filesystem::path& path, const std::string& contents) {
  // app/publish.h: temporary file (removed on every exit path), fsync, rename, fsync the folder.
  TempFile tmp(path);
  tmp.Write(contents);
  tmp.Sync();
  tmp.RenameIntoPlace();
  SyncDir(path.parent_path());
}

namespace {

// Appends x as FormatDouble writes it, straight into `out` (no temporary string per value: a
// car trace has 150 000 of them).
void AppendDouble(std::string& out, double x) {
  if (!std::isfinite(x)) {
    out += FormatDouble(x);
    return;
  }
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof(buf), x);
  out.append(buf, res.ptr);
}

// A value takes at most 24 characters (shortest round-trip form) plus its separator.
constexpr size_t kCsvCharsPerValue = 25;

// The CSV's header and rows: the one formatting both the in-memory and the streamed trace use.
template <typename Names>
void AppendCsvHeader(std::string& out, const Names& names) {
  bool first = true;
  for (const auto& name : names) {
    if (!first) out += ',';
    first = false;
    out += name;
  }
  out += '\n';
}

void AppendCsvRow(std::string& out, std::span<const double> values) {
  for (size_t i = 0; i < values.size(); ++i) {
    if (i) out += ',';
    AppendDouble(out, values[i]);
  }
  out += '\n';
}

int CreateTraceFile(const std::filesystem::path& path) {
  const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw std::runtime_error("cannot write " + path.string() + ": " + std::strerror(errno));
  }
  return fd;
}

[[noreturn]] void WriteFailed(const std::filesystem::path& path) {
  throw std::runtime_error("write failed: " + path.string() + ": " + std::strerror(errno));
}

// The .npy field type of a double in this machine's byte order, which is how the values are
// written (their bytes as they are in memory).
constexpr const char* kNpyDouble = std::endian::native == std::endian::big ? ">f8" : "<f8";

// Appends the doubles' bytes, as they are in memory, to `out`.
void AppendNpyRow(std::string& out, std::span<const double> values) {
  out.append(reinterpret_cast<const char*>(values.data()), values.size_bytes());
}

// The header dict's text before the row count; kNpyDictTail follows the count (NpyHeader).
std::string NpyDictHead(const std::vector<std::string>& names) {
  std::string d = "{'descr': [";
  for (size_t i = 0; i < names.size(); ++i) {
    if (i) d += ", ";
    d += "('" + names[i] + "', '" + kNpyDouble + "')";
  }
  return d + "], 'fortran_order': False, 'shape': (";
}
constexpr std::string_view kNpyDictTail = ",), }";
constexpr std::string_view kNpyMagic("\x93NUMPY\x01\x00", 8);  // format version 1.0
constexpr size_t kNpyAlign = 64;  // the data starts on this boundary (NumPy's own alignment)
constexpr size_t kNpyMaxHeaderLen = 65535;  // version 1.0 stores the length in 2 bytes
constexpr size_t kMaxRowCountDigits = 20;   // of a 64-bit count

}  // namespace

std::string NpyHeader(const std::vector<std::string>& names, std::uint64_t rows) {
  for (const std::string& n : names) {
    if (n.find_first_of("'\\") != std::string::npos)
      throw std::runtime_error("trace column name '" + n + "' cannot be an .npy field name");
  }
  const std::string head = NpyDictHead(names);
  // Sized for the longest count, so that the count can be rewritten without moving the data.
  const size_t unpadded = kNpyMagic.size() + 2 + head.size() + kMaxRowCountDigits +
                          kNpyDictTail.size() + 1;  // + the closing newline
  const size_t total = (unpadded + kNpyAlign - 1) / kNpyAlign * kNpyAlign;
  const size_t header_len = total - kNpyMagic.size() - 2;
  if (header_len > kNpyMaxHeaderLen)
    throw std::runtime_error("trace of " + std::to_string(names.size()) +
                             " columns: its .npy header exceeds 65535 bytes");
  std::string out(kNpyMagic);
  out += static_cast<char>(header_len & 0xff);  // little-endian, as the format requires
  out += static_cast<char>(header_len >> 8);
  out += head;
  out += std::to_string(rows);
  out += kNpyDictTail;
  out.resize(total - 1, ' ');
  out += '\n';
  return out;
}

std::string TraceFileName(TraceFormat format) {
  return format == TraceFormat::kNpy ? "trace.npy" : "trace.csv";
}

std::vector<std::string> OtherTraceFileNames(TraceFormat format) {
  std::vector<std::string> names;
  for (const TraceFormat f : {TraceFormat::kCsv, TraceFormat::kNpy}) {
    if (f != format) names.push_back(TraceFileName(f));
  }
  return names;
}

std::unique_ptr<TraceFileWriter> MakeTraceWriter(TraceFormat format, std::filesystem::path path) {
  if (format == TraceFormat::kNpy) return std::make_unique<NpyTraceWriter>(std::move(path));
  return std::make_unique<CsvTraceWriter>(std::move(path));
}

NpyTraceWriter::NpyTraceWriter(std::filesystem::path path)
    : path_(std::move(path)), fd_(CreateTraceFile(path_)) {
  buffer_.reserve(kBufferBytes + 4096);
}

NpyTraceWriter::~NpyTraceWriter() {
  if (fd_ >= 0) close(fd_);
}

void NpyTraceWriter::Columns(const std::vector<std::string>& names) {
  names_ = names;
  buffer_ = NpyHeader(names_, 0);  // the count is rewritten by Close
}

void NpyTraceWriter::Row(std::span<const double> values) {
  if (names_.empty()) throw std::runtime_error("trace row before its columns: " + path_.string());
  if (values.size() != names_.size()) throw std::runtime_error("trace row of another width");
  AppendNpyRow(buffer_, values);
  ++rows_;
  if (buffer_.size() >= kBufferBytes) Flush();
}

void NpyTraceWriter::Flush() {
  if (fd_ < 0) throw std::runtime_error("write to a closed trace: " + path_.string());
  if (!WriteAll(fd_, buffer_.data(), buffer_.size())) WriteFailed(path_);
  buffer_.clear();
}

void NpyTraceWriter::Close() {
  if (names_.empty()) Columns({});
  Flush();
  const std::string header = NpyHeader(names_, rows_);
  if (pwrite(fd_, header.data(), header.size(), 0) != static_cast<ssize_t>(header.size()))
    WriteFailed(path_);
  const int fd = fd_;
  fd_ = -1;
  if (close(fd) != 0) WriteFailed(path_);
}

CsvTraceWriter::CsvTraceWriter(std::filesystem::path path)
    : path_(std::move(path)), fd_(CreateTraceFile(path_)) {
  filling_.reserve(kBlockValues);
  worker_ = std::thread([this] { Work(); });
}

CsvTraceWriter::~CsvTraceWriter() {
  Stop();
  if (fd_ >= 0) close(fd_);
}

void CsvTraceWriter::Columns(const std::vector<std::string>& names) {
  // Before any row, so the header is written here, ahead of everything the thread writes.
  std::string text;
  AppendCsvHeader(text, names);
  Flush(text);
  width_ = names.size();
}

void CsvTraceWriter::Row(std::span<const double> values) {
  if (width_ == 0) width_ = values.size();
  if (values.size() != width_) throw std::runtime_error("trace row of another width");
  filling_.insert(filling_.end(), values.begin(), values.end());
  if (filling_.size() + width_ > kBlockValues) {
    Hand(std::move(filling_));
    filling_ = {};
    filling_.reserve(kBlockValues);
  }
}

void CsvTraceWriter::Hand(std::vector<double> block) {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return queue_.size() < kMaxQueuedBlocks || error_; });
  if (error_) std::rethrow_exception(error_);
  queue_.push_back(std::move(block));
  changed_.notify_all();
}

void CsvTraceWriter::Work() {
  std::string text;
  text.reserve(kBufferBytes + kBlockValues * kCsvCharsPerValue);
  for (;;) {
    std::vector<double> block;
    {
      std::unique_lock lock(mutex_);
      changed_.wait(lock, [&] { return !queue_.empty() || done_; });
      if (queue_.empty()) break;  // done, and everything handed over is formatted
      block = std::move(queue_.front());
      queue_.pop_front();
    }
    changed_.notify_all();
    try {
      const size_t width = std::max<size_t>(width_, 1);
      for (size_t i = 0; i + width <= block.size(); i += width) {
        AppendCsvRow(text, std::span<const double>(block.data() + i, width));
        if (text.size() >= kBufferBytes) Flush(text);
      }
    } catch (...) {
      const std::lock_guard lock(mutex_);
      error_ = std::current_exception();
      changed_.notify_all();
      return;
    }
  }
  try {
    Flush(text);
  } catch (...) {
    const std::lock_guard lock(mutex_);
    error_ = std::current_exception();
  }
}

void CsvTraceWriter::Stop() {
  if (!worker_.joinable()) return;
  {
    const std::lock_guard lock(mutex_);
    done_ = true;
  }
  changed_.notify_all();
  worker_.join();
}

void CsvTraceWriter::Flush(std::string& text) {
  if (fd_ < 0) throw std::runtime_error("write to a closed trace: " + path_.string());
  if (!WriteAll(fd_, text.data(), text.size())) WriteFailed(path_);
  text.clear();
}

void CsvTraceWriter::Close() {
  if (!filling_.empty()) Hand(std::move(filling_));
  filling_ = {};
  Stop();
  if (error_) std::rethrow_exception(error_);
  const int fd = fd_;
  fd_ = -1;
  if (close(fd) != 0) WriteFailed(path_);
}

std::string TraceCsv(const TraceTable& table) {
  std::string out;
  AppendCsvHeader(out, table.columns);
  out.reserve(out.size() + table.values.size() * kCsvCharsPerValue);
  const size_t n = table.columns.size();
  if (n == 0) return out;
  for (size_t i = 0; i + n <= table.values.size(); i += n) {
    AppendCsvRow(out, std::span<const double>(table.values).subspan(i, n));
  }
  return out;
}

std::string TraceCsv(const RunResult& result) { return TraceCsv(result.trace); }

std::string TraceNpy(const RunResult& result) {
  const TraceTable& t = result.trace;
  std::string out = NpyHeader(t.columns, t.rows());
  AppendNpyRow(out, std::span<const double>(t.values).first(t.rows() * t.columns.size()));
  return out;
}

std::string TraceFile(const RunResult& result, TraceFormat format) {
  return format == TraceFormat::kNpy ? TraceNpy(result) : TraceCsv(result);
}

std::string ControllerParamsJson(const Scene& scene) {
  const ControllerSpec& c = scene.controller;
  JsonObject o;
  o.String("type", c.type);
  if (const ControllerType* type = FindControllerType(c.type)) {
    type->describe(c.params.find(type->name)->second, scene, o);
  }
  return o.str();
}

std::string SummaryJson(const RunResult& result, const Scene& scene) {
  const RunSummary& s = result.summary;
  std::ostringstream o;
  o << "{\n";
  o << "  \"brakelab_version\": " << JsonString(BrakelabVersion()) << ",\n";
  o << "  \"scene\": " << JsonString(scene.source) << ",\n";
  const bool car = s.is_car();
  o << "  \"vehicle\": " << JsonString(VehicleTypeName(scene.vehicle_type)) << ",\n";
  for (const MetricDef& m : Metrics()) {
    if (!Reports(m, car)) continue;
    o << "  \"" << m.name << "\": " << MetricJsonValue(m, s) << ",\n";
  }
  if (car) {
    o << "  \"wheels\": [";
    for (size_t i = 0; i < s.wheels.size(); ++i) o << (i ? ", " : "") << WheelJson(s.wheels[i]);
    o << "],\n";
    o << "  \"steering\": " << JsonString(SteeringTypeName(scene.steering.type)) << ",\n";
    o << "  \"driver\": " << JsonString(DriverTypeNames()[static_cast<size_t>(scene.driver.type)])
      << ",\n";
    o << "  \"abs_strategy\": " << JsonString(AxleStrategyName(scene.strategy.type)) << ",\n";
    if (s.onset.pre_braking) {
      // Only a run with a pre-braking phase has it, so every other summary keeps its bytes.
      const RunSummary::BrakeOnset& b = s.onset;
      JsonObject onset;
      onset.Raw("reached", b.reached ? "true" : "false");
      onset.Number("t_s", b.t_s);
      onset.Number("speed_mps", b.speed_mps);
      onset.Number("lateral_accel_mps2", b.lateral_accel_mps2);
      onset.Number("drive_torque_nm", b.drive_torque_nm);
      onset.Number("x_m", b.x_m);
      onset.Number("y_m", b.y_m);
      onset.Number("yaw_deg", b.yaw_deg);
      o << "  \"powertrain\": "
        << JsonString(DriveAxleNames()[static_cast<size_t>(scene.powertrain.drive)]) << ",\n";
      o << "  \"brake_onset\": " << onset.str() << ",\n";
    }
  }
  // The scene's context (what the metrics were measured under).
  o << "  \"reference\": " << JsonString(SlipReferenceName(scene.run.reference.type)) << ",\n";
  o << "  \"reference_slip\": " << JsonNumber(scene.run.reference.slip) << ",\n";
  o << "  \"controller_params\": " << ControllerParamsJson(scene) << ",\n";
  o << "  \"initial_speed_mps\": " << JsonNumber(scene.initial_speed_mps()) << ",\n";
  o << "  \"stop_speed_mps\": " << JsonNumber(scene.run.stop_speed_mps) << ",\n";
  o << "  \"physics_step_s\": " << JsonNumber(scene.physics_step_s) << ",\n";
  o << "  \"control_period_s\": " << JsonNumber(scene.control_period_s) << "\n";
  o << "}\n";
  return o.str();
}

std::string SummaryText(const RunResult& result) {
  std::string out;
  const RunSummary& s = result.summary;
  for (const MetricDef& m : Metrics()) {
    if (!(m.uses & kInText) || !Reports(m, s.is_car())) continue;
    std::string label(m.label);
    label.resize(std::max<size_t>(label.size() + 1, 21), ' ');
    out += label + MetricText(m, s) + "\n";
  }
  for (const WheelSummary& w : s.wheels) {
    char line[160];
    std::snprintf(line, sizeof line,
                  "wheel %s             locked %-3s  slip RMS %.4f  peak %.1f N·m  mean Fz %.1f N  "
                  "air %.3f s\n",
                  w.name.c_str(), w.locked ? "yes" : "no", w.slip_rms_error, w.peak_brake_torque_nm,
                  w.mean_fz_n, w.air_time_s);
    out += line;
  }
  if (s.onset.pre_braking) {
    const RunSummary::BrakeOnset& b = s.onset;
    char line[200];
    if (b.reached) {
      std::snprintf(line, sizeof line,
                    "brake onset          t %.3f s  v %.3f m/s  a_y %.3f m/s²  drive %.1f N·m\n",
                    b.t_s, b.speed_mps, b.lateral_accel_mps2, b.drive_torque_nm);
    } else {
      std::snprintf(line, sizeof line, "brake onset          not reached by sim.max_time_s\n");
    }
    out += line;
  }
  return out;
}

std::string EnvelopeWarnings(const RunSummary& s, std::string_view who) {
  std::string out;
  const std::string tag = who.empty() ? "warning: " : "warning: " + std::string(who) + ": ";
  char line[320];
  if (s.end_reason == EndReasonName(EndReason::kOverturned)) {
    std::snprintf(line, sizeof line,
                  "%sthe car overturned at t = %.3f s after %.2f m (%s); the run ended "
                  "there and is no stop (max |pitch| %.1f deg, max |roll| %.1f deg)\n",
                  tag.c_str(), s.stopping_time_s, s.stopping_distance_m,
                  "the body rolled or pitched past its static tipping angle, or the "
                  "quasi-static loads could not hold it on the wheels",
                  s.max_pitch_deg, s.max_roll_deg);
    out += line;
  }
  for (const WheelSummary& w : s.wheels) {
    if (w.air_time_s <= 0.0) continue;
    std::snprintf(line, sizeof line,
                  "%swheel %s left the road for %.3f s in all (Fz = 0); the run is outside "
                  "four-wheel contact\n",
                  tag.c_str(), w.name.c_str(), w.air_time_s);
    out += line;
  }
  return out;
}

}  // namespace brakelab
