// Run outputs: trace.csv and summary.json, each written to a temporary file and renamed into
// place, so an interrupted run never leaves a half-written file. `brakelab run` streams its
// trace into the temporary file as the run goes (CsvTraceWriter); the other commands keep their
// traces in memory and write them whole (TraceCsv).
#ifndef BRAKELAB_APP_OUTPUT_H_
#define BRAKELAB_APP_OUTPUT_H_

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "brakelab/plugin/core/metrics.h"
#include "brakelab/plugin/core/run.h"
#include "brakelab/plugin/core/text_format.h"
#include "brakelab/scenes/scene.h"

namespace brakelab {

// Writes `contents` to `path` atomically and durably (app/publish.h: temporary file in the same
// folder, fsync, rename, fsync of the folder).
void WriteFileAtomic(const std::filesystem::path& path, const std::string& contents);

// A trace streamed to `path` as the run produces it (TraceSink, plugin/core/run.h): each row is
// formatted as TraceCsv formats it, so the file is byte for byte what TraceCsv would return, and
// written out once kBufferBytes have gathered, so memory stays bounded however long the run.
class CsvTraceWriter : public TraceSink {
 public:
  static constexpr size_t kBufferBytes = 1 << 20;

  // Creates (or truncates) `path`. Throws std::runtime_error.
  explicit CsvTraceWriter(std::filesystem::path path);
  CsvTraceWriter(const CsvTraceWriter&) = delete;
  CsvTraceWriter& operator=(const CsvTraceWriter&) = delete;
  ~CsvTraceWriter() override;  // closes the file (without reporting errors: call Close)

  void Columns(const std::vector<std::string>& names) override;
  void Row(std::span<const double> values) override;  // throws std::runtime_error
  // Writes what is buffered and closes the file. Throws std::runtime_error.
  void Close();

 private:
  void Flush();
  std::filesystem::path path_;
  int fd_ = -1;
  std::string buf_;
};

std::string TraceCsv(const std::vector<TraceRow>& trace);  // the quarter car's
std::string TraceCsv(const TraceTable& table);             // the car's
std::string TraceCsv(const RunResult& result);             // whichever the run has
std::string SummaryJson(const RunResult& result, const Scene& scene);

// The running controller's parameters as a JSON object.
std::string ControllerParamsJson(const Scene& scene);

// Human-readable summary for stdout.
std::string SummaryText(const RunResult& result);

}  // namespace brakelab

#endif  // BRAKELAB_APP_OUTPUT_H_
