// What the `brakelab` module's two files share (python/README.md): brakelab_module.cc (run,
// sweep, validate, the Result) and simulation.cc (Simulation, run with a Python controller).
#ifndef BRAKELAB_PYTHON_MODULE_H_
#define BRAKELAB_PYTHON_MODULE_H_

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "brakelab/config/scene.h"
#include "brakelab/sim/run.h"

namespace brakelab {

namespace py = pybind11;

// Bullet keeps process-wide counters that are not thread-safe (app/parallel_runs.h), so runs on
// the Bullet plant take turns; the analytic plants touch no Bullet state and run concurrently.
std::mutex& BulletMutex();

// `set={"tire.theta": 0.9, ...}` → {"tire.theta=0.9", ...}, in the dict's order (TypeError
// naming the key for a value of another type).
std::vector<std::string> Overrides(const py::object& set);

// "bullet" or "analytic" (ValueError otherwise); nothing for None.
std::optional<PlantKind> ParsePlant(const std::optional<std::string>& plant);

// summary.json as a dict: every metric of the table that the run's vehicle reports (in table
// order), the car's per-wheel records, and the scene and vehicle it ran.
py::dict SummaryDict(const RunSummary& s, const Scene& scene);

// A run's trace as NumPy arrays viewing the RunResult's own storage (python/README.md, "No
// copies"): the block, rows × columns, whose base (a capsule) owns a reference to the result, and
// each column a strided view whose base is the block.
struct TraceView {
  py::array block;
  py::dict by_name;  // column name → read-only float64 array
  std::vector<std::string> columns;
};
TraceView ViewTrace(const std::shared_ptr<const RunResult>& result);

// One run's outputs (brakelab.Result). The arrays outlive this object safely.
class PyRunResult {
 public:
  PyRunResult(const std::shared_ptr<const RunResult>& result, const Scene& scene);

  const py::dict& summary() const { return summary_; }
  const py::dict& trace() const { return trace_.by_name; }
  const py::array& block() const { return trace_.block; }
  const std::vector<std::string>& columns() const { return trace_.columns; }
  py::object TraceFrame() const;  // pandas is imported here, not at module import

 private:
  py::dict summary_;
  TraceView trace_;
};

// brakelab.run(path, controller=callable): the scene stepped by a Python controller
// (simulation.cc).
PyRunResult RunWithController(const std::string& path, const std::optional<std::string>& plant,
                              const py::object& set, const py::object& controller);

// Adds brakelab.Simulation to the module (simulation.cc).
void RegisterSimulation(py::module_& m);

}  // namespace brakelab

#endif  // BRAKELAB_PYTHON_MODULE_H_
