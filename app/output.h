// Run outputs: trace.csv and summary.json, each written to a temporary file and renamed into
// place, so an interrupted run never leaves a half-written file.
#ifndef BRAKELAB_APP_OUTPUT_H_
#define BRAKELAB_APP_OUTPUT_H_

#include <filesystem>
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
