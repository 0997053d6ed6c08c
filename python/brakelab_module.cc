// The `brakelab` Python module (python/README.md): run, sweep and validate scenes in-process with
// the same code paths as the CLI (app/commands.h, app/sweep_command.h), the summary built from
// the metrics table (sim/metrics.h) and the trace handed to NumPy without a copy.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "brakelab/app/commands.h"
#include "brakelab/app/parallel_runs.h"
#include "brakelab/app/sweep_command.h"
#include "brakelab/app/version.h"
#include "brakelab/config/registry.h"
#include "brakelab/config/scene.h"
#include "brakelab/config/scene_loader.h"
#include "brakelab/config/sweep.h"
#include "brakelab/python/module.h"
#include "brakelab/sim/metrics.h"
#include "brakelab/sim/run.h"

namespace py = pybind11;

namespace brakelab {

std::mutex& BulletMutex() {
  static std::mutex m;
  return m;
}

namespace {

// A Python value as TOML text for a `--set key=value` override: bool before int (a Python bool
// is an int), floats in repr's shortest round-trip form, strings quoted and escaped, lists and
// tuples as TOML arrays, dicts as inline tables.
std::string TomlValue(const py::handle& v, const std::string& key) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(v)) return py::str(v).cast<std::string>();
  if (py::isinstance<py::float_>(v)) return py::repr(v).cast<std::string>();  // nan, inf, -inf
  // NumPy scalars and other numbers: a boolean dtype as a bool, an integer type by its __index__,
  // a real one by __float__.
  if (py::hasattr(v, "dtype") && py::str(v.attr("dtype").attr("kind")).cast<std::string>() == "b")
    return py::bool_(v.attr("__bool__")()).cast<bool>() ? "true" : "false";
  if (py::hasattr(v, "__index__"))
    return py::str(py::int_(py::reinterpret_borrow<py::object>(v))).cast<std::string>();
  if (py::hasattr(v, "__float__"))
    return py::repr(py::float_(py::reinterpret_borrow<py::object>(v))).cast<std::string>();
  if (py::isinstance<py::str>(v)) {
    const std::string s = v.cast<std::string>();
    std::string out = "\"";
    for (const char c : s) {
      const auto u = static_cast<unsigned char>(c);
      if (c == '"' || c == '\\') {
        out += '\\';
        out += c;
      } else if (u < 0x20 || u == 0x7f) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\u%04x", u);
        out += buf;
      } else {
        out += c;  // UTF-8 passes through
      }
    }
    return out + "\"";
  }
  if (py::isinstance<py::dict>(v)) {
    // A table (road.patches' entries, controller.params): an inline table, keys quoted.
    std::string out = "{";
    bool first = true;
    for (const auto& [k, item] : v.cast<py::dict>()) {
      if (!py::isinstance<py::str>(k)) {
        throw py::type_error("set['" + key + "']: a table's keys must be str");
      }
      const std::string name = k.cast<std::string>();
      if (!first) out += ", ";
      first = false;
      out += TomlValue(py::str(name), key) + " = " + TomlValue(item, key + "." + name);
    }
    return out + "}";
  }
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    std::string out = "[";
    bool first = true;
    for (const py::handle item : v) {
      if (!first) out += ", ";
      first = false;
      out += TomlValue(item, key);
    }
    return out + "]";
  }
  throw py::type_error("set['" + key +
                       "']: expected a bool, int, float, str, dict or a list of them, got " +
                       py::str(py::type::of(v).attr("__name__")).cast<std::string>());
}

}  // namespace

std::vector<std::string> Overrides(const py::object& set) {
  std::vector<std::string> out;
  if (set.is_none()) return out;
  if (!py::isinstance<py::dict>(set)) throw py::type_error("set: expected a dict of key: value");
  for (const auto& [k, v] : set.cast<py::dict>()) {
    if (!py::isinstance<py::str>(k)) throw py::type_error("set: keys must be dotted scene keys");
    const std::string key = k.cast<std::string>();
    out.push_back(key + "=" + TomlValue(v, key));
  }
  return out;
}

std::optional<PlantKind> ParsePlant(const std::optional<std::string>& plant) {
  if (!plant) return std::nullopt;
  if (const std::optional<PlantKind> kind = ParsePlantName(*plant)) return kind;
  throw py::value_error("plant: expected " + PlantNamesText() + ", got '" + *plant + "'");
}

namespace {

template <typename Struct, typename Field>
py::object FieldValue(const Struct& s, const Field& field) {
  return std::visit([&](auto member) { return py::cast(s.*member); }, field);
}

py::array ReadOnly(py::array a) {
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

}  // namespace

py::dict SummaryDict(const RunSummary& s, const Scene& scene) {
  py::dict d;
  d["scene"] = scene.source;
  d["vehicle"] = VehicleTypeName(scene.vehicle_type);
  for (const MetricDef& m : Metrics()) {
    if (Reports(m, s.is_car())) d[py::str(std::string(m.name))] = FieldValue(s, m.field);
  }
  if (s.is_car()) {
    py::list wheels;
    for (const WheelSummary& w : s.wheels) {
      py::dict wd;
      for (const WheelMetricDef& m : WheelMetrics()) {
        wd[py::str(std::string(m.name))] = FieldValue(w, m.field);
      }
      wheels.append(wd);
    }
    d["wheels"] = wheels;
    if (s.onset.pre_braking) {  // as summary.json's "brake_onset" (scenes/README.md)
      const RunSummary::BrakeOnset& b = s.onset;
      py::dict o;
      o["reached"] = b.reached;
      o["t_s"] = b.t_s;
      o["speed_mps"] = b.speed_mps;
      o["lateral_accel_mps2"] = b.lateral_accel_mps2;
      o["drive_torque_nm"] = b.drive_torque_nm;
      o["x_m"] = b.x_m;
      o["y_m"] = b.y_m;
      o["yaw_deg"] = b.yaw_deg;
      d["brake_onset"] = o;
    }
  }
  return d;
}

TraceView ViewTrace(const std::shared_ptr<const RunResult>& result) {
  auto keep = std::make_unique<std::shared_ptr<const RunResult>>(result);
  py::capsule owner(keep.get(),
                    [](void* p) { delete static_cast<std::shared_ptr<const RunResult>*>(p); });
  keep.release();  // the capsule owns it now
  const auto f64 = py::dtype::of<double>();
  constexpr auto kD = static_cast<py::ssize_t>(sizeof(double));
  TraceView v;
  const TraceTable& t = result->trace;
  const auto rows = static_cast<py::ssize_t>(t.rows());
  const auto cols = static_cast<py::ssize_t>(t.columns.size());
  v.block = ReadOnly(py::array(f64, {rows, cols}, {cols * kD, kD}, t.values.data(), owner));
  for (size_t j = 0; j < t.columns.size(); ++j) {
    v.columns.push_back(t.columns[j]);
    v.by_name[py::str(t.columns[j])] =
        py::array(f64, {rows}, {cols * kD}, t.values.data() + j, v.block);
  }
  return v;
}

PyRunResult::PyRunResult(const std::shared_ptr<const RunResult>& result, const Scene& scene)
    : summary_(SummaryDict(result->summary, scene)), trace_(ViewTrace(result)) {}

py::object PyRunResult::TraceFrame() const {
  py::module_ pandas;
  try {
    pandas = py::module_::import("pandas");
  } catch (py::error_already_set& e) {
    if (!e.matches(PyExc_ImportError)) throw;
    PyErr_SetString(PyExc_ImportError,
                    "Result.trace_frame() needs pandas (Debian: python3-pandas); Result.trace "
                    "holds the same columns as NumPy arrays");
    throw py::error_already_set();
  }
  return pandas.attr("DataFrame")(trace_.by_name, py::arg("columns") = trace_.columns);
}

namespace {

PyRunResult Run(const std::string& path, const std::optional<std::string>& plant,
                const py::object& set, const py::object& controller) {
  if (!controller.is_none()) return RunWithController(path, plant, set, controller);
  const std::optional<PlantKind> kind = ParsePlant(plant);
  const std::vector<std::string> overrides = Overrides(set);
  Scene scene;
  std::shared_ptr<const RunResult> result;
  {
    // Neither the load nor the run touches Python: other threads run meanwhile. (A SceneError
    // leaves this scope, and so takes the GIL back, before pybind11 translates it.)
    py::gil_scoped_release release;
    scene = LoadScene(path, overrides);  // SceneError before anything runs
    // As `brakelab run --plant`: chosen after the scene, its own sim.plant included, was checked.
    if (kind) scene.plant = *kind;
    std::unique_lock<std::mutex> turn(BulletMutex(), std::defer_lock);
    if (scene.plant == PlantKind::kBullet) turn.lock();
    // A C plug-in runs in a forked worker (app/parallel_runs.h), as `brakelab run` runs it: one
    // that crashes or calls exit() raises RuntimeError instead of ending the interpreter.
    const std::string plugin = PluginLibraryPath(scene);
    if (plugin.empty()) {
      result = std::make_shared<const RunResult>(RunScene(scene));
    } else {
      try {
        result = std::make_shared<const RunResult>(RunInWorker([&] { return RunScene(scene); }));
      } catch (const std::runtime_error& e) {
        throw std::runtime_error("controller plug-in " + plugin + ": " + e.what());
      }
    }
  }
  return PyRunResult(result, scene);
}

// Splits a results.csv line as the sweep writes it (a quoted field doubles its quotes).
std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

// A whole cell as a double ("nan", "inf" included); nothing if it is not one.
std::optional<double> ParseNumber(const std::string& s) {
  double x = 0;
  const char* begin = s.data() + (s.size() > 1 && s[0] == '+' ? 1 : 0);
  const auto res = std::from_chars(begin, s.data() + s.size(), x);
  if (s.empty() || res.ec != std::errc() || res.ptr != s.data() + s.size()) return std::nullopt;
  return x;
}

const MetricDef* FindMetric(const std::string& name) {
  for (const MetricDef& m : Metrics()) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

// results.csv as a dict of columns in file order (python/README.md, "Sweep"): run_id as int64,
// numeric metrics as float64 (NaN where a run failed), flag metrics as lists of bool (None where
// a run failed), status, error and text metrics as lists of str, and each axis as float64 when
// all its values are numbers, else as a list of str.
py::dict ResultsTable(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + " is empty");
  const std::vector<std::string> header = SplitCsvLine(line);
  std::vector<std::vector<std::string>> cells(header.size());
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<std::string> f = SplitCsvLine(line);
    if (f.size() != header.size()) throw std::runtime_error(path + ": malformed row: " + line);
    for (size_t j = 0; j < f.size(); ++j) cells[j].push_back(std::move(f[j]));
  }
  py::dict table;
  for (size_t j = 0; j < header.size(); ++j) {
    const std::vector<std::string>& col = cells[j];
    const std::string& name = header[j];
    const MetricDef* m = FindMetric(name);
    const bool text = name == "status" || name == "error" ||
                      (m && std::holds_alternative<std::string RunSummary::*>(m->field));
    const bool flag = m && std::holds_alternative<bool RunSummary::*>(m->field);
    if (name == "run_id") {
      py::array_t<std::int64_t> a(static_cast<py::ssize_t>(col.size()));
      for (size_t i = 0; i < col.size(); ++i) a.mutable_at(i) = std::stoll(col[i]);
      table[py::str(name)] = a;
    } else if (text) {
      table[py::str(name)] = py::cast(col);
    } else if (flag) {
      py::list l;
      for (const std::string& c : col) {
        l.append(c == "true"    ? py::object(py::bool_(true))
                 : c == "false" ? py::object(py::bool_(false))
                                : py::none());
      }
      table[py::str(name)] = l;
    } else {
      std::vector<double> values;
      bool numeric = true;
      for (const std::string& c : col) {
        const std::optional<double> x = ParseNumber(c);
        if (!x && !(m && c.empty())) numeric = false;  // a metric is empty where a run failed
        values.push_back(x.value_or(std::nan("")));
      }
      if (numeric) {
        table[py::str(name)] =
            py::array_t<double>(static_cast<py::ssize_t>(values.size()), values.data());
      } else {
        table[py::str(name)] = py::cast(col);
      }
    }
  }
  return table;
}

py::dict RunSweep(const std::string& path, int jobs, const std::string& out, const py::object& set,
                  double run_timeout_s, bool retry_failed) {
  if (jobs < 0 || jobs > 1024) {
    throw py::value_error(
        "jobs: expected 0 (one worker per core) or 1 to 1024 worker processes, "
        "got " +
        std::to_string(jobs));
  }
  SweepOptions opts;
  opts.sweep_path = path;
  opts.overrides = Overrides(set);
  opts.jobs = jobs;
  opts.out_dir = out;
  opts.run_timeout_s = run_timeout_s;
  opts.retry_failed = retry_failed;
  LoadSweep(path, opts.overrides);  // a bad sweep file raises SceneError, with its position
  std::ostringstream sout, serr;
  int rc = kExitOk;
  {
    // The workers are forked processes (Bullet's globals, crash isolation: app/parallel_runs.h).
    py::gil_scoped_release release;
    rc = SweepCommand(opts, sout, serr);
  }
  std::string why = serr.str();
  while (!why.empty() && why.back() == '\n') why.pop_back();
  if (rc == kExitBadInput) throw py::value_error(why);
  if (rc != kExitOk) throw std::runtime_error(why);
  return ResultsTable(out + "/results.csv");
}

void Validate(const std::string& path, const py::object& set) {
  const std::vector<std::string> overrides = Overrides(set);
  if (!LooksLikeSweep(path)) {
    LoadScene(path, overrides);
    return;
  }
  // As `brakelab validate`: the sweep file must load; a run that will fail is a warning.
  const Sweep sw = LoadSweep(path, overrides);
  for (const SweepRun& r : sw.runs) {
    try {
      LoadSweepRunScene(sw, r);
    } catch (const SceneError& e) {
      const std::string msg = "run " + std::to_string(r.id) + " will fail: " + e.what();
      if (PyErr_WarnEx(PyExc_UserWarning, msg.c_str(), 1) != 0) throw py::error_already_set();
    }
  }
}

py::list MetricsList() {
  py::list out;
  for (const MetricDef& m : Metrics()) {
    py::dict d;
    d["name"] = std::string(m.name);
    d["unit"] = std::string(m.unit);
    d["meaning"] = std::string(m.meaning);
    d["deterministic"] = (m.uses & kNotDeterministic) == 0;
    d["quarter_car"] = Reports(m, false);
    d["car"] = Reports(m, true);
    out.append(d);
  }
  return out;
}

}  // namespace
}  // namespace brakelab

PYBIND11_MODULE(brakelab, m) {
  using namespace brakelab;
  // pybind11 loads NumPy's C API on first use, into a function-local static whose initialiser
  // imports numpy. A thread that holds the GIL and waits on that static's guard, while the thread
  // inside the initialiser waits for the GIL in the import, deadlocks them both. Done here, at
  // import (one thread, under the import lock), it is done before any run can race for it.
  py::module_::import("numpy");
  (void)py::dtype::of<double>();
  // The module's other lazy statics (the registries, the metrics table, BulletMutex) call no
  // Python, and C++ makes their initialisation thread-safe: a thread waiting on one holds no
  // GIL, since every load and run releases it.
  m.doc() = "brakelab: emergency braking with ABS slip control on Bullet (python/README.md)";
  m.attr("__version__") = BrakelabVersion();  // summary.json's brakelab_version

  // SceneError(ValueError) with the position and key of the refusal; str(e) is the full message.
  static py::exception<SceneError> scene_error(m, "SceneError", PyExc_ValueError);
  for (const char* attr : {"file", "line", "column", "key"}) scene_error.attr(attr) = py::none();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const SceneError& e) {
      py::object err = py::handle(scene_error.ptr())(e.what());  // an instance, not raised yet
      err.attr("file") = e.file();
      err.attr("line") = e.line();
      err.attr("column") = e.column();
      err.attr("key") = e.key();
      PyErr_SetObject(scene_error.ptr(), err.ptr());
    }
  });

  py::class_<PyRunResult>(m, "Result", "One run: summary, trace and trace_frame()")
      .def_property_readonly("summary", &PyRunResult::summary,
                             "summary.json as a dict: the metrics, wheels (car), scene, vehicle")
      .def_property_readonly("trace", &PyRunResult::trace,
                             "column name -> read-only float64 view into the trace block")
      .def_property_readonly("trace_block", &PyRunResult::block,
                             "the whole trace, rows x columns, viewing the run's own storage")
      .def_property_readonly("columns", &PyRunResult::columns, "trace column names, file order")
      .def("trace_frame", &PyRunResult::TraceFrame,
           "the trace as a pandas.DataFrame (ImportError without pandas)");

  m.def("run", &Run, py::arg("path"), py::kw_only(), py::arg("plant") = py::none(),
        py::arg("set") = py::none(), py::arg("controller") = py::none(),
        "Loads, validates and runs a scene, as `brakelab run`; the GIL is released while it "
        "steps. With controller=f, f(observation) gives the brake torque per wheel at every "
        "control period instead of the scene's controller (Simulation.step's command).");
  RegisterSimulation(m);
  m.def("sweep", &RunSweep, py::arg("path"), py::kw_only(), py::arg("jobs") = 0,
        py::arg("out") = "out/sweep", py::arg("set") = py::none(), py::arg("run_timeout_s") = 0.0,
        py::arg("retry_failed") = false,
        "Runs a sweep as `brakelab sweep` (resumable in `out`) and returns results.csv as a dict "
        "of columns.");
  m.def("validate", &Validate, py::arg("path"), py::kw_only(), py::arg("set") = py::none(),
        "Checks a scene or sweep file without running it: returns None or raises SceneError.");
  m.def("metrics", &MetricsList,
        "The metrics table: name, unit, meaning, deterministic, vehicles.");
}
