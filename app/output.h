// Run outputs: the trace (trace.csv or trace.npy, the scene's sim.trace_format) and
// summary.json, each written to a temporary file and renamed into place, so an interrupted run
// never leaves a half-written file. `brakelab run` streams its trace into the temporary file as
// the run goes (MakeTraceWriter); the other commands keep their traces in memory and write them
// whole (TraceFile).
#ifndef BRAKELAB_APP_OUTPUT_H_
#define BRAKELAB_APP_OUTPUT_H_

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <filesystem>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "brakelab/common/text_format.h"
#include "brakelab/config/scene.h"
#include "brakelab/sim/metrics.h"
#include "brakelab/sim/run.h"

namespace brakelab {

// Writes `contents` to `path` atomically and durably (app/publish.h: temporary file in the same
// folder, fsync, rename, fsync of the folder).
void WriteFileAtomic(const std::filesystem::path& path, const std::string& contents);

// The trace's file name in a run folder: trace.csv or trace.npy.
std::string TraceFileName(TraceFormat format);
// The trace file names of the other formats, which a run folder's new outputs remove (one
// trace beside each summary.json, app/publish.h).
std::vector<std::string> OtherTraceFileNames(TraceFormat format);

// A trace written to its file as the run produces it (TraceSink, sim/run.h).
class TraceFileWriter : public TraceSink {
 public:
  // Writes everything handed over and closes the file. Throws std::runtime_error.
  virtual void Close() = 0;
};

// The streaming writer of `format` (CsvTraceWriter or NpyTraceWriter) to `path`.
std::unique_ptr<TraceFileWriter> MakeTraceWriter(TraceFormat format, std::filesystem::path path);

// A trace streamed to `path` as the run produces it (TraceSink, sim/run.h): each row is
// formatted as TraceCsv formats it, so the file is byte for byte what TraceCsv would return, and
// written out once kBufferBytes have gathered, so memory stays bounded however long the run.
// The formatting (shortest round-trip text, a quarter of a car run's instructions) runs on its
// own thread, beside the simulation: rows go over in blocks, in order, through a bounded queue.
class CsvTraceWriter final : public TraceFileWriter {
 public:
  // Text is written to the file in blocks of about kBufferBytes.
  static constexpr size_t kBufferBytes = 1 << 20;
  // Rows are handed to the formatting thread in blocks of kBlockValues doubles, at most
  // kMaxQueuedBlocks of them waiting (Row blocks while the queue is full).
  static constexpr size_t kBlockValues = 1 << 15;
  static constexpr size_t kMaxQueuedBlocks = 4;
  // The most CSV text handed to the writer that may not be in the file yet, at any moment
  // between calls: the text buffer (and the row that tips it over) plus the raw blocks (queued,
  // being formatted, being filled) at the longest shortest-round-trip form, 25 characters a value.
  static constexpr size_t kMaxHeldBytes = kBufferBytes + (kMaxQueuedBlocks + 3) * kBlockValues * 25;

  // Creates (or truncates) `path` and starts the formatting thread. Throws std::runtime_error.
  explicit CsvTraceWriter(std::filesystem::path path);
  CsvTraceWriter(const CsvTraceWriter&) = delete;
  CsvTraceWriter& operator=(const CsvTraceWriter&) = delete;
  ~CsvTraceWriter() override;  // stops the thread, closes the file (errors unreported: Close)

  void Columns(const std::vector<std::string>& names) override;
  void Row(std::span<const double> values) override;  // throws std::runtime_error
  // Writes everything handed over and closes the file. Throws std::runtime_error, also for a
  // write error the formatting thread met earlier.
  void Close() override;

 private:
  void Hand(std::vector<double> block);  // to the formatting thread; rethrows its error
  void Work();                           // the formatting thread
  void Stop();                           // ends and joins the thread
  void Flush(std::string& text);         // writes text to the file; throws
  std::filesystem::path path_;
  int fd_ = -1;
  size_t width_ = 0;             // values per row
  std::vector<double> filling_;  // rows not yet handed over
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::vector<double>> queue_;
  bool done_ = false;
  std::exception_ptr error_;
  std::thread worker_;
};

// A trace streamed to `path` in NumPy's .npy format, version 1.0: a one-dimensional array of a
// structured dtype with one little-endian double ('<f8') field per column, named as the CSV's
// header names it, so `np.load("trace.npy")["v_mps"]` is that column. The rows are the values'
// bytes, exactly the doubles of the run (NaN included); the header's row count is rewritten on
// Close. Memory stays bounded: rows are written out once kBufferBytes have gathered.
class NpyTraceWriter final : public TraceFileWriter {
 public:
  static constexpr size_t kBufferBytes = 1 << 20;

  // Creates (or truncates) `path`. Throws std::runtime_error.
  explicit NpyTraceWriter(std::filesystem::path path);
  NpyTraceWriter(const NpyTraceWriter&) = delete;
  NpyTraceWriter& operator=(const NpyTraceWriter&) = delete;
  ~NpyTraceWriter() override;  // closes the file (errors unreported: Close)

  void Columns(const std::vector<std::string>& names) override;  // before any row
  void Row(std::span<const double> values) override;             // throws std::runtime_error
  void Close() override;

 private:
  void Flush();
  std::filesystem::path path_;
  int fd_ = -1;
  std::vector<std::string> names_;
  std::uint64_t rows_ = 0;
  std::string buffer_;
};

// The .npy header NpyTraceWriter writes for `rows` rows of `names` (magic, version 1.0, length,
// the dict padded so the data starts on a 64-byte boundary). Its length depends on the names
// only, so the row count can be rewritten in place. Throws std::runtime_error past the format's
// 65 535-byte header.
std::string NpyHeader(const std::vector<std::string>& names, std::uint64_t rows);

std::string TraceCsv(const TraceTable& trace);
std::string TraceCsv(const RunResult& result);  // TraceCsv(result.trace)
std::string TraceNpy(const RunResult& result);  // NpyTraceWriter's file, whole
// The trace file's contents in `format` (TraceCsv or TraceNpy).
std::string TraceFile(const RunResult& result, TraceFormat format);
std::string SummaryJson(const RunResult& result, const Scene& scene);

// The running controller's parameters as a JSON object.
std::string ControllerParamsJson(const Scene& scene);

// Human-readable summary for stdout.
std::string SummaryText(const RunResult& result);
// stderr lines for a car run that left its envelope: overturned, or a wheel in the air (empty
// otherwise; docs/design.md §9, "Lift-off and overturning").
// `who` (a controller's name) prefixes each line when several runs report.
std::string EnvelopeWarnings(const RunSummary& summary, std::string_view who = "");

}  // namespace brakelab

#endif  // BRAKELAB_APP_OUTPUT_H_
