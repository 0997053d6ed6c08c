#include "brakelab/app/output.h"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "brakelab/app/publish.h"
#include "brakelab/app/version.h"
#include "brakelab/scenes/registry.h"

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

}  // namespace

std::string TraceCsv(const std::vector<TraceRow>& trace) {
  std::string out;
  for (const TraceColumn& c : kTraceColumns) {
    if (!out.empty()) out += ',';
    out += c.name;
  }
  out += '\n';
  out.reserve(out.size() + trace.size() * std::size(kTraceColumns) * kCsvCharsPerValue);
  for (const TraceRow& r : trace) {
    bool first = true;
    for (const TraceColumn& c : kTraceColumns) {
      if (!first) out += ',';
      first = false;
      AppendDouble(out, r.*c.member);
    }
    out += '\n';
  }
  return out;
}

std::string TraceCsv(const TraceTable& table) {
  std::string out;
  for (const std::string& c : table.columns) {
    if (!out.empty()) out += ',';
    out += c;
  }
  out += '\n';
  out.reserve(out.size() + table.values.size() * kCsvCharsPerValue);
  const size_t n = table.columns.size();
  for (size_t i = 0; i < table.values.size(); ++i) {
    AppendDouble(out, table.values[i]);
    out += (i + 1) % n == 0 ? '\n' : ',';
  }
  return out;
}

std::string TraceCsv(const RunResult& result) {
  return result.summary.is_car() ? TraceCsv(result.table) : TraceCsv(result.trace);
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
  }
  // The scene's context (what the metrics were measured under).
  o << "  \"reference\": " << JsonString(SlipReferenceName(scene.run.reference.type)) << ",\n";
  o << "  \"reference_slip\": " << JsonNumber(scene.run.reference.slip) << ",\n";
  o << "  \"controller_params\": " << ControllerParamsJson(scene) << ",\n";
  o << "  \"initial_speed_mps\": " << JsonNumber(InitialSpeed(scene)) << ",\n";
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
    std::snprintf(
        line, sizeof line,
        "wheel %s             locked %-3s  slip RMS %.4f  peak %.1f N·m  mean Fz %.1f N\n",
        w.name.c_str(), w.locked ? "yes" : "no", w.slip_rms_error, w.peak_brake_torque_nm,
        w.mean_fz_n);
    out += line;
  }
  return out;
}

}  // namespace brakelab
