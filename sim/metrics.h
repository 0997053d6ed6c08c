// The one list of summary metrics (docs/design.md §6): each metric's name, unit, meaning and
// where it appears, written once. summary.json, the stdout summary, results.csv of a sweep,
// comparison.csv and the compare table, the worker-process encoding of parallel runs and its
// equality test all iterate this table; none of them names a metric itself.
#ifndef BRAKELAB_SIM_METRICS_H_
#define BRAKELAB_SIM_METRICS_H_

#include <span>
#include <string>
#include <string_view>
#include <variant>

namespace brakelab {

struct RunSummary;
struct WheelSummary;

// Where a metric appears besides summary.json and the worker encoding (which carry all).
enum MetricUse : unsigned {
  kInSweep = 1u << 0,           // a column of a sweep's results.csv
  kInComparison = 1u << 1,      // a column of comparison.csv and the compare table
  kInText = 1u << 2,            // a line of the stdout summary of `brakelab run`
  kNotDeterministic = 1u << 3,  // differs between identical runs (wall-clock time)
};

// Which vehicles report a metric.
enum MetricVehicle : unsigned {
  kQuarterCarMetric = 1u << 0,
  kCarMetric = 1u << 1,
  kEveryVehicle = kQuarterCarMetric | kCarMetric,
};

// A pointer to the RunSummary field the metric is stored in.
using MetricField = std::variant<double RunSummary::*, bool RunSummary::*, long RunSummary::*,
                                 std::string RunSummary::*>;

struct MetricDef {
  std::string_view name;     // the key in summary.json, the column in CSV files
  std::string_view unit;     // SI unit, "-" for a ratio, "" for flags and text
  std::string_view meaning;  // one line, as sim/README.md explains it
  MetricField field;
  unsigned uses = 0;                  // MetricUse bits
  std::string_view label;             // stdout summary / compare table label
  int decimals = 4;                   // digits shown on stdout and in the compare table
  unsigned vehicles = kEveryVehicle;  // MetricVehicle bits
};

// Whether metric `m` belongs to a run of the car (`is_car`) or of the quarter car.
inline bool Reports(const MetricDef& m, bool is_car) {
  return (m.vehicles & (is_car ? kCarMetric : kQuarterCarMetric)) != 0;
}

// The per-wheel records of a car run (summary.json "wheels"), written once like the metrics.
using WheelMetricField =
    std::variant<double WheelSummary::*, bool WheelSummary::*, std::string WheelSummary::*>;
struct WheelMetricDef {
  std::string_view name, unit, meaning;
  WheelMetricField field;
};
std::span<const WheelMetricDef> WheelMetrics();
// One wheel as a JSON object, its metrics in table order.
std::string WheelJson(const WheelSummary& w);

// Every metric, in output order.
std::span<const MetricDef> Metrics();

// The metric's value in `s` as CSV/JSON text: numbers in shortest round-trip form ("nan" and
// "inf" in CSV), flags as true/false, text unquoted.
std::string MetricCsvValue(const MetricDef& m, const RunSummary& s);
// The same for JSON: non-finite numbers as null, text as a JSON string.
std::string MetricJsonValue(const MetricDef& m, const RunSummary& s);
// For humans: fixed decimals, flags as yes/no.
std::string MetricText(const MetricDef& m, const RunSummary& s);

// Field-wise equality over every metric (NaN equals NaN): "the same run" for the parallel-run
// tests, with the first differing metric's name in `which`.
bool SameMetrics(const RunSummary& a, const RunSummary& b, std::string* which = nullptr);

// Comma-separated names of the metrics with `use` that a run of that vehicle reports (a CSV
// header fragment).
std::string MetricColumns(unsigned use, bool is_car = false);

}  // namespace brakelab

#endif  // BRAKELAB_SIM_METRICS_H_
