#include "brakelab/app/parallel_runs.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <functional>
#include <iostream>
#include <optional>
#include <span>
#include <thread>
#include <type_traits>
#include <variant>

#include "brakelab/app/worker_pool.h"
#include "brakelab/common/text_format.h"
#include "brakelab/config/registry.h"
#include "brakelab/config/scene_session.h"
#include "brakelab/sim/car_run.h"
#include "brakelab/sim/metrics.h"

namespace brakelab {
namespace {

static_assert(std::is_trivially_copyable_v<PlantLedger>, "the ledger travels as raw bytes");

// A result as the bytes a worker returns to the parent (app/worker_pool.h): strings
// length-prefixed, plain fields and the trace rows as raw bytes (both ends are the same
// executable).
class Writer {
 public:
  void Bytes(const void* p, size_t n) {
    if (n == 0) return;  // an empty vector's data() may be null
    const auto* c = static_cast<const char*>(p);
    buf_.append(c, n);
  }
  template <typename T>
  void Pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    Bytes(&v, sizeof v);
  }
  void String(const std::string& s) {
    Pod(static_cast<std::uint64_t>(s.size()));
    Bytes(s.data(), s.size());
  }
  const std::string& data() const { return buf_; }

 private:
  std::string buf_;
};

class Reader {
 public:
  explicit Reader(const std::string& data) : data_(data) {}
  void Bytes(void* p, size_t n) {
    if (n > data_.size() - at_) throw std::runtime_error("truncated result from a worker");
    if (n == 0) return;  // an empty vector's data() may be null (memcpy's arguments must not be)
    std::memcpy(p, data_.data() + at_, n);
    at_ += n;
  }
  template <typename T>
  T Pod() {
    T v;
    Bytes(&v, sizeof v);
    return v;
  }
  std::string String() {
    std::string s(Pod<std::uint64_t>(), '\0');
    Bytes(s.data(), s.size());
    return s;
  }

 private:
  const std::string& data_;
  size_t at_ = 0;
};

// Every metric of the table travels, so a parallel run's summary is the sequential one's.
// (The summary's metrics and each wheel's, from their tables in sim/metrics.h.)
template <typename S>
struct EncodeField {
  Writer& w;
  const S& s;
  void operator()(std::string S::*f) const { w.String(s.*f); }
  template <typename T>
  void operator()(T S::*f) const {
    w.Pod(s.*f);
  }
};
template <typename S>
struct DecodeField {
  Reader& in;
  S& s;
  void operator()(std::string S::*f) const { s.*f = in.String(); }
  template <typename T>
  void operator()(T S::*f) const {
    s.*f = in.Pod<T>();
  }
};

std::string Encode(const RunResult& r) {
  Writer w;
  for (const MetricDef& m : Metrics()) std::visit(EncodeField<RunSummary>{w, r.summary}, m.field);
  w.Pod(static_cast<std::uint64_t>(r.summary.wheels.size()));
  for (const WheelSummary& ws : r.summary.wheels) {
    for (const WheelMetricDef& m : WheelMetrics())
      std::visit(EncodeField<WheelSummary>{w, ws}, m.field);
  }
  w.Pod(static_cast<std::uint64_t>(r.trace.columns.size()));
  for (const std::string& c : r.trace.columns) w.String(c);
  w.Pod(static_cast<std::uint64_t>(r.trace.values.size()));
  w.Bytes(r.trace.values.data(), r.trace.values.size() * sizeof(double));
  w.Pod(r.ledger);
  return w.data();
}

RunResult Decode(const std::string& data) {
  Reader in(data);
  RunResult r;
  for (const MetricDef& m : Metrics()) std::visit(DecodeField<RunSummary>{in, r.summary}, m.field);
  r.summary.wheels.resize(in.Pod<std::uint64_t>());
  for (WheelSummary& ws : r.summary.wheels) {
    for (const WheelMetricDef& m : WheelMetrics())
      std::visit(DecodeField<WheelSummary>{in, ws}, m.field);
  }
  r.trace.columns.resize(in.Pod<std::uint64_t>());
  for (std::string& c : r.trace.columns) c = in.String();
  r.trace.values.resize(in.Pod<std::uint64_t>());
  in.Bytes(r.trace.values.data(), r.trace.values.size() * sizeof(double));
  r.ledger = in.Pod<PlantLedger>();
  return r;
}

// Runs run(i) for every i < count, each in a fresh process forked from this one (`jobs` at a
// time), so that no run sees what an earlier one left in its process (a plug-in's globals). Each
// run's result lands in results[i], or why it has none in failures[i].
void RunEachInAWorker(size_t count, int jobs, const std::function<RunResult(size_t)>& run,
                      std::vector<RunResult>& results,
                      std::vector<std::optional<std::string>>& failures) {
  results.assign(count, RunResult{});
  failures.assign(count, std::nullopt);
  WorkerPoolDef pool;
  pool.workers = jobs;
  pool.process_per_job = true;
  RunInWorkers(
      count, pool, [&](size_t i) { return Encode(run(i)); },
      [&](size_t i, JobEnd end) {
        if (end.failure) {
          failures[i] = std::move(end.failure);
        } else {
          results[i] = Decode(end.bytes);
        }
      });
}

}  // namespace

RunResult RunInWorker(const std::function<RunResult()>& body) {
  std::vector<RunResult> results;
  std::vector<std::optional<std::string>> failures;
  RunEachInAWorker(
      1, 1, [&](size_t) { return body(); }, results, failures);
  if (failures[0]) throw std::runtime_error(*failures[0]);
  return std::move(results[0]);
}

std::vector<RunResult> RunScenesKeepGoing(const std::vector<Scene>& scenes, int jobs,
                                          std::vector<std::optional<std::string>>& failures) {
  std::vector<RunResult> results(scenes.size());
  failures.assign(scenes.size(), std::nullopt);
  if (jobs <= 0) jobs = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  // A C plug-in may crash, abort or exit: its runs always go to workers, even one at a time.
  const bool plugin = std::any_of(scenes.begin(), scenes.end(),
                                  [](const Scene& s) { return !PluginLibraryPath(s).empty(); });
  if (!plugin && (jobs == 1 || scenes.size() <= 1)) {
    for (size_t i = 0; i < scenes.size(); ++i) {
      try {
        results[i] = RunScene(scenes[i]);
      } catch (const std::exception& e) {
        failures[i] = e.what();
      }
    }
    return results;
  }
  RunEachInAWorker(
      scenes.size(), jobs, [&](size_t i) { return RunScene(scenes[i]); }, results, failures);
  return results;
}

std::vector<RunResult> RunScenes(const std::vector<Scene>& scenes, int jobs) {
  std::vector<std::optional<std::string>> failures;
  std::vector<RunResult> results = RunScenesKeepGoing(scenes, jobs, failures);
  for (size_t i = 0; i < scenes.size(); ++i) {
    if (failures[i]) throw RunFailure(i, *failures[i]);
  }
  return results;
}

}  // namespace brakelab
