// brakelab.Simulation, a scene stepped one control period at a time by a controller in Python,
// and brakelab.run(path, controller=f), the same loop driven by a callable (python/README.md,
// "Controllers in the loop"). Both step config/scene_session.h's SceneSession with external
// commands, the construction and loop `brakelab run` uses with the scene's controller.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "brakelab/config/scene_loader.h"
#include "brakelab/config/scene_session.h"
#include "brakelab/python/module.h"

namespace brakelab {
namespace {

template <typename S>
struct Field {
  const char* name;
  double S::*member;
};

// The observation: what a built-in controller's Compute is given at a control instant
// (BrakeMeasurement, controller/brake_controller.h), one value per wheel.
constexpr Field<BrakeMeasurement> kObservationFields[] = {
    {"t_s", &BrakeMeasurement::t_s},
    {"omega_radps", &BrakeMeasurement::omega_radps},
    {"v_mps", &BrakeMeasurement::v_mps},
    {"brake_torque_nm", &BrakeMeasurement::brake_torque_nm},
    {"slip_ref", &BrakeMeasurement::slip_ref},
    {"slip_ref_rate", &BrakeMeasurement::slip_ref_rate},
    {"slip_ref_accel", &BrakeMeasurement::slip_ref_accel},
    {"held", &BrakeMeasurement::held},
};

// The plants' true states (PlantState, vehicle/plant.h; CarState, vehicle/car_state.h).
constexpr Field<PlantState> kQuarterStateFields[] = {
    {"t_s", &PlantState::t_s},
    {"theta", &PlantState::theta},
    {"optimal_slip", &PlantState::optimal_slip},
    {"x_m", &PlantState::x_m},
    {"v_mps", &PlantState::v_mps},
    {"omega_radps", &PlantState::omega_radps},
    {"rolling_speed_mps", &PlantState::rolling_speed_mps},
    {"slip", &PlantState::slip},
    {"mu", &PlantState::mu},
    {"fx_n", &PlantState::fx_n},
    {"fz_n", &PlantState::fz_n},
    {"brake_torque_nm", &PlantState::brake_torque_nm},
};
constexpr Field<CarState> kCarBodyFields[] = {
    {"t_s", &CarState::t_s},
    {"x_m", &CarState::x_m},
    {"y_m", &CarState::y_m},
    {"yaw_rad", &CarState::yaw_rad},
    {"vx_mps", &CarState::vx_mps},
    {"vy_mps", &CarState::vy_mps},
    {"speed_mps", &CarState::speed_mps},
    {"yaw_rate_radps", &CarState::yaw_rate_radps},
    {"pitch_rad", &CarState::pitch_rad},
    {"roll_rad", &CarState::roll_rad},
    {"cg_height_m", &CarState::cg_height_m},
};
constexpr Field<CarWheelState> kCarWheelFields[] = {
    {"steer_rad", &CarWheelState::steer_rad},
    {"omega_radps", &CarWheelState::omega_radps},
    {"hub_speed_mps", &CarWheelState::hub_speed_mps},
    {"lateral_speed_mps", &CarWheelState::lateral_speed_mps},
    {"slip", &CarWheelState::slip},
    {"slip_angle_rad", &CarWheelState::slip_angle_rad},
    {"mu", &CarWheelState::mu},
    {"fx_n", &CarWheelState::fx_n},
    {"fy_n", &CarWheelState::fy_n},
    {"fz_n", &CarWheelState::fz_n},
    {"brake_torque_nm", &CarWheelState::brake_torque_nm},
    {"contact_x_m", &CarWheelState::contact_x_m},
    {"contact_y_m", &CarWheelState::contact_y_m},
    {"optimal_slip", &CarWheelState::optimal_slip},
    {"mu_max", &CarWheelState::mu_max},
};

// The optional reward of step() (python/README.md, "Gymnasium conventions"); the names are
// written once, here.
enum class RewardKind { kNone, kSlipError, kStoppingDistance };
constexpr const char* kRewardNames[] = {"slip_error", "stopping_distance"};

RewardKind ParseReward(const std::optional<std::string>& reward) {
  if (!reward) return RewardKind::kNone;
  if (*reward == kRewardNames[0]) return RewardKind::kSlipError;
  if (*reward == kRewardNames[1]) return RewardKind::kStoppingDistance;
  throw py::value_error("reward: expected None, '" + std::string(kRewardNames[0]) + "' or '" +
                        kRewardNames[1] + "', got '" + *reward + "'");
}

std::string TypeName(const py::handle& v) {
  return py::str(py::type::of(v).attr("__name__")).cast<std::string>();
}

// A per-wheel array of `n` values: the car's observation, state and model columns.
template <typename S, typename Get>
py::array_t<double> PerWheel(const S* items, int n, Get get) {
  py::array_t<double> a(n);
  double* out = a.mutable_data();
  for (int i = 0; i < n; ++i) out[i] = get(items[i]);
  return a;
}

// What one step's caller passes: a torque per wheel and, optionally, the controller's signals.
struct Commands {
  std::array<double, kCarWheels> torque_nm{};
  std::array<ControllerDiagnostics, kCarWheels> diagnostics{};
  bool has_diagnostics = false;
};

// Reads `n` numbers from `value` (a number for one wheel, else a sequence or array of shape
// (n,)) into `out`. `name` and `expected` make the refusals: TypeError for what is not numbers,
// ValueError for a wrong shape.
void ReadPerWheel(const py::handle& value, int n, const std::string& name, const char* expected,
                  double* out) {
  if (value.is_none() || PyBool_Check(value.ptr())) {
    throw py::type_error(name + ": expected " + expected + ", got " + TypeName(value));
  }
  if (n == 1 && (PyFloat_Check(value.ptr()) || PyLong_Check(value.ptr()))) {
    out[0] = value.cast<double>();
    return;
  }
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  if (!a || py::isinstance<py::str>(value) || py::isinstance<py::bytes>(value)) {
    throw py::type_error(name + ": expected " + expected + ", got " + TypeName(value));
  }
  const bool fits = n == 1 ? a.size() == 1 && a.ndim() <= 1 : a.ndim() == 1 && a.shape(0) == n;
  if (!fits) {
    throw py::value_error(name + ": expected " + expected + ", got shape " +
                          py::str(a.attr("shape")).cast<std::string>());
  }
  for (int i = 0; i < n; ++i) out[i] = a.data()[i];
}

Commands ParseCommands(const py::handle& command, const py::handle& diagnostics, int n) {
  Commands c;
  ReadPerWheel(command, n, "command",
               n == 1 ? "a brake torque in N·m (a float)"
                      : "4 brake torques in N·m, one per wheel (fl, fr, rl, rr): a sequence or "
                        "an array of shape (4,)",
               c.torque_nm.data());
  if (diagnostics.is_none()) return c;
  if (!py::isinstance<py::dict>(diagnostics)) {
    throw py::type_error("diagnostics: expected a dict of signal name: value, got " +
                         TypeName(diagnostics));
  }
  for (const auto& [k, v] : py::reinterpret_borrow<py::dict>(diagnostics)) {
    const std::string key = py::str(k).cast<std::string>();
    const DiagnosticSignal* field = nullptr;
    for (const DiagnosticSignal& f : kDiagnosticSignals) {
      if (key == f.name) field = &f;
    }
    if (!field) {
      std::string names;
      for (const DiagnosticSignal& f : kDiagnosticSignals)
        names += (names.empty() ? "" : ", ") + std::string(f.name);
      throw py::value_error("diagnostics: unknown signal '" + key + "'; expected one of " + names);
    }
    double values[kCarWheels];
    ReadPerWheel(v, n, "diagnostics['" + key + "']",
                 n == 1 ? "a float" : "4 values, one per wheel (fl, fr, rl, rr)", values);
    for (int i = 0; i < n; ++i) c.diagnostics[i].*field->member = values[i];
  }
  for (int i = 0; i < n; ++i) c.diagnostics[i].valid = true;
  c.has_diagnostics = true;
  return c;
}

// Marks a simulation in use for the length of a call: a second thread's call on the same
// simulation meanwhile raises instead of racing it (each thread its own Simulation is the
// supported use; python/README.md, "Threads").
class InUse {
 public:
  InUse(bool& flag, const char* what) : flag_(flag) {
    if (flag_) {
      throw std::runtime_error(std::string(what) +
                               ": another thread is using this Simulation; give each thread its "
                               "own");
    }
    flag_ = true;
  }
  InUse(const InUse&) = delete;
  InUse& operator=(const InUse&) = delete;
  ~InUse() { flag_ = false; }

 private:
  bool& flag_;
};

}  // namespace

class PySimulation {
 public:
  PySimulation(std::string path, const std::optional<std::string>& plant, const py::object& set,
               const std::optional<std::string>& reward)
      : path_(std::move(path)),
        plant_(ParsePlant(plant)),
        overrides_(Overrides(set)),
        reward_(ParseReward(reward)) {
    Load(std::nullopt);
    Build();
  }

  ~PySimulation() {
    // The plant may be Bullet's: it is destroyed in its turn (BulletMutex, module.h). No thread
    // holds that mutex while it waits for the GIL, so waiting here with the GIL held is safe.
    std::unique_lock<std::mutex> turn(BulletMutex(), std::defer_lock);
    if (scene_.plant == PlantKind::kBullet) turn.lock();
    session_.reset();
  }

  PySimulation(const PySimulation&) = delete;
  PySimulation& operator=(const PySimulation&) = delete;

  // Gymnasium's reset: (observation, info). A seed is the sensors' noise seed (sensors.seed);
  // Gymnasium's `options` are accepted empty (there are none).
  py::tuple Reset(const py::object& seed, const py::object& options) {
    InUse use(in_use_, "reset");
    if (!options.is_none() && !(py::isinstance<py::dict>(options) && py::len(options) == 0)) {
      throw py::value_error("options: expected None or an empty dict (there are no reset options)");
    }
    if (!seed.is_none()) {
      if (PyBool_Check(seed.ptr()) || !py::isinstance<py::int_>(seed)) {
        throw py::type_error("seed: expected None or an int, got " + TypeName(seed));
      }
      Load(py::str(seed).cast<std::string>());
    }
    if (!fresh_ || !session_) Build();
    return py::make_tuple(Observation(), Info());
  }

  // Gymnasium's step: (observation, reward, terminated, truncated, info).
  py::tuple Step(const py::handle& command, const py::handle& diagnostics) {
    InUse use(in_use_, "step");
    const double before = slip_error_sq_s_;
    Advance(ParseCommands(command, diagnostics, wheels()));
    double reward = 0.0;
    if (reward_ == RewardKind::kSlipError) {
      reward = -(slip_error_sq_s_ - before) / (wheels() * scene_.control_period_s);
    } else if (reward_ == RewardKind::kStoppingDistance && done_) {
      reward = -result_->summary.stopping_distance_m;
    }
    const bool truncated =
        done_ && result_->summary.end_reason == EndReasonName(EndReason::kMaxTime);
    return py::make_tuple(Observation(), reward, done_ && !truncated, truncated, Info());
  }

  // brakelab.run(path, controller=f): f(observation) → command, or (command, diagnostics).
  void RunController(const py::object& controller) {
    InUse use(in_use_, "run");
    while (!done_) {
      const py::object out = controller(Observation());
      if (py::isinstance<py::tuple>(out) && py::len(out) == 2 &&
          (py::isinstance<py::dict>(out[py::int_(1)]) || out[py::int_(1)].is_none())) {
        const py::tuple pair = py::reinterpret_borrow<py::tuple>(out);
        Advance(ParseCommands(pair[0], pair[1], wheels()));
      } else {
        Advance(ParseCommands(out, py::none(), wheels()));
      }
    }
  }

  bool done() const { return done_; }
  double time_s() const { return time_s_; }
  int wheels() const { return scene_.wheel_count(); }

  // What the controller is given at the next control instant: BrakeMeasurement's fields, floats
  // on the quarter car, arrays of the four wheels on the car (t_s a float on both).
  py::dict Observation() const {
    py::dict d;
    if (!scene_.is_car()) {
      for (const auto& f : kObservationFields) d[f.name] = measurements_[0].*f.member;
      return d;
    }
    for (const auto& f : kObservationFields) {
      if (f.member == &BrakeMeasurement::t_s) {
        d[f.name] = measurements_[0].t_s;
      } else {
        d[f.name] = PerWheel(measurements_.data(), kCarWheels,
                             [&](const BrakeMeasurement& m) { return m.*f.member; });
      }
    }
    return d;
  }

  // The plant's true state now (for research: a controller sees observations only).
  py::dict State() {
    InUse use(in_use_, "state");
    py::dict d;
    if (!scene_.is_car()) {
      const PlantState& s = Session().quarter_state();
      for (const auto& f : kQuarterStateFields) d[f.name] = s.*f.member;
      return d;
    }
    const CarState& s = Session().car_state();
    for (const auto& f : kCarBodyFields) d[f.name] = s.*f.member;
    d["support_lost"] = s.support_lost;
    for (const auto& f : kCarWheelFields) {
      d[f.name] = PerWheel(s.wheels.data(), kCarWheels,
                           [&](const CarWheelState& w) { return w.*f.member; });
    }
    return d;
  }

  // The controller's nominal model, as the scene gives it to a built-in controller
  // (BuildNominalModel): per wheel on the car.
  py::dict Model() const {
    std::vector<NominalModel> models;
    for (int i = 0; i < wheels(); ++i) models.push_back(BuildNominalModel(scene_, i));
    py::dict d;
    auto put = [&](const char* name, double NominalModel::*member) {
      if (wheels() == 1) {
        d[name] = models[0].*member;
      } else {
        d[name] =
            PerWheel(models.data(), wheels(), [&](const NominalModel& m) { return m.*member; });
      }
    };
    put("mass_kg", &NominalModel::mass_kg);
    put("wheel_inertia_kgm2", &NominalModel::wheel_inertia_kgm2);
    put("wheel_radius_m", &NominalModel::wheel_radius_m);
    put("normal_load_n", &NominalModel::normal_load_n);
    put("slip_speed_floor_mps", &NominalModel::slip_speed_floor_mps);
    return d;
  }

  const PyRunResult& Result() {
    if (!done_) {
      throw std::runtime_error(
          "the run has not ended: step() until done (its summary and trace are the finished "
          "run's)");
    }
    if (!py_result_) py_result_.emplace(result_, scene_);
    return *py_result_;
  }

  // The finished run's trace (Result.trace), or a copy of the rows so far.
  py::dict Trace() {
    if (done_) return Result().trace();
    InUse use(in_use_, "trace");
    SceneSession& session = Session();
    auto so_far = std::make_shared<RunResult>();
    {
      py::gil_scoped_release release;
      so_far->trace = session.trace();
    }
    return ViewTrace(so_far).by_name;
  }

  const Scene& scene() const { return scene_; }
  std::optional<std::string> reward() const {
    if (reward_ == RewardKind::kNone) return std::nullopt;
    return kRewardNames[static_cast<int>(reward_) - 1];
  }

 private:
  // Loads the scene as `brakelab run` does, with a new seed if given, else the last one (a
  // SceneError leaves the simulation as it was). The run is built by Build.
  void Load(const std::optional<std::string>& seed) {
    std::vector<std::string> overrides = overrides_;
    if (seed || seed_) overrides.push_back("sensors.seed=" + seed.value_or(seed_.value_or("")));
    Scene scene;
    {
      py::gil_scoped_release release;
      scene = LoadScene(path_, overrides);
    }
    if (plant_) scene.plant = *plant_;  // as --plant: after the scene was checked
    if (seed) seed_ = seed;
    std::unique_lock<std::mutex> turn(BulletMutex(), std::defer_lock);
    if (session_ && scene_.plant == PlantKind::kBullet) turn.lock();
    session_.reset();  // built from the old scene
    scene_ = std::move(scene);
  }

  SceneSession& Session() {
    if (!session_) throw std::runtime_error("the run could not be built: reset() builds it again");
    return *session_;
  }

  // (Re)builds the run from the scene: the plant at rest at its initial speed, the first
  // observation.
  void Build() {
    result_.reset();
    py_result_.reset();
    done_ = fresh_ = false;
    {
      py::gil_scoped_release release;
      std::unique_lock<std::mutex> turn(BulletMutex(), std::defer_lock);
      if (scene_.plant == PlantKind::kBullet) turn.lock();
      session_.reset();
      session_ = std::make_unique<SceneSession>(scene_, CommandSource::kExternal);
    }
    fresh_ = true;
    Sync();
  }

  // One control period with these commands, the GIL released while the plant steps.
  void Advance(const Commands& c) {
    if (done_) {
      throw std::runtime_error("step: the run has ended (" + result_->summary.end_reason +
                               " at t = " + std::to_string(time_s_) +
                               " s); reset() starts it again");
    }
    SceneSession& session = Session();
    fresh_ = false;
    {
      py::gil_scoped_release release;
      std::unique_lock<std::mutex> turn(BulletMutex(), std::defer_lock);
      if (scene_.plant == PlantKind::kBullet) turn.lock();
      const auto n = static_cast<size_t>(wheels());
      session.Step(std::span<const double>(c.torque_nm.data(), n),
                   c.has_diagnostics
                       ? std::span<const ControllerDiagnostics>(c.diagnostics.data(), n)
                       : std::span<const ControllerDiagnostics>());
      if (session.done()) result_ = std::make_shared<const RunResult>(session.TakeResult());
    }
    Sync();
  }

  // The values Python reads between calls, from the session.
  void Sync() {
    SceneSession& session = Session();
    done_ = session.done();
    time_s_ = session.time_s();
    slip_error_sq_s_ = session.slip_error_sq_s();
    const std::span<const BrakeMeasurement> m = session.measurements();
    std::copy(m.begin(), m.end(), measurements_.begin());
    if (done_ && !result_) result_ = std::make_shared<const RunResult>(session.TakeResult());
  }

  py::dict Info() const {
    py::dict d;
    d["t_s"] = time_s_;
    if (done_) d["end_reason"] = result_->summary.end_reason;
    return d;
  }

  std::string path_;
  std::optional<PlantKind> plant_;
  std::vector<std::string> overrides_;
  std::optional<std::string> seed_;  // sensors.seed, as TOML text
  RewardKind reward_;
  Scene scene_;
  std::unique_ptr<SceneSession> session_;
  std::shared_ptr<const RunResult> result_;  // once done
  std::optional<PyRunResult> py_result_;     // built from result_ on first use
  bool in_use_ = false;
  bool fresh_ = false;  // built and not stepped: reset() has nothing to undo
  bool done_ = false;
  double time_s_ = 0.0;
  double slip_error_sq_s_ = 0.0;
  std::array<BrakeMeasurement, kCarWheels> measurements_{};
};

PyRunResult RunWithController(const std::string& path, const std::optional<std::string>& plant,
                              const py::object& set, const py::object& controller) {
  if (!PyCallable_Check(controller.ptr())) {
    throw py::type_error(
        "controller: expected a callable taking the observation and returning the command, got " +
        TypeName(controller));
  }
  PySimulation sim(path, plant, set, std::nullopt);
  sim.RunController(controller);
  return sim.Result();
}

void RegisterSimulation(py::module_& m) {
  py::class_<PySimulation>(
      m, "Simulation",
      "A scene stepped one control period at a time by a controller in Python, with Gymnasium's "
      "reset/step conventions (python/README.md, \"Controllers in the loop\")")
      .def(py::init<std::string, const std::optional<std::string>&, const py::object&,
                    const std::optional<std::string>&>(),
           py::arg("scene"), py::kw_only(), py::arg("plant") = py::none(),
           py::arg("set") = py::none(), py::arg("reward") = py::none(),
           "Loads and checks the scene as brakelab.run does and builds its run, ready to step.")
      .def("reset", &PySimulation::Reset, py::kw_only(), py::arg("seed") = py::none(),
           py::arg("options") = py::none(),
           "Starts the run again: (observation, info). seed: the sensors' noise seed.")
      .def("step", &PySimulation::Step, py::arg("command"), py::kw_only(),
           py::arg("diagnostics") = py::none(),
           "Advances one control period with this brake torque per wheel: (observation, reward, "
           "terminated, truncated, info). The GIL is released while the plant steps.")
      .def("observation", &PySimulation::Observation,
           "What the controller is given at the next control instant.")
      .def("state", &PySimulation::State, "The plant's true state now.")
      .def(
          "summary", [](PySimulation& s) { return s.Result().summary(); },
          "summary.json as a dict (Result.summary), once done.")
      .def("result", &PySimulation::Result, py::return_value_policy::copy,
           "The finished run as a brakelab.Result, once done.")
      .def_property_readonly("trace", &PySimulation::Trace,
                             "column name -> float64 array: the finished run's (Result.trace), "
                             "or a copy of the rows so far")
      .def_property_readonly("done", &PySimulation::done, "The stop rule fired.")
      .def_property_readonly("time", &PySimulation::time_s, "Simulated time now [s].")
      .def_property_readonly("wheels", &PySimulation::wheels,
                             "1 (the quarter car) or 4 (the car: fl, fr, rl, rr)")
      .def_property_readonly(
          "control_period_s", [](const PySimulation& s) { return s.scene().control_period_s; },
          "The time one step advances (sim.control_period_s).")
      .def_property_readonly(
          "max_torque_nm", [](const PySimulation& s) { return s.scene().brake.max_torque_nm; },
          "The largest command accepted (brake.max_torque_nm).")
      .def_property_readonly("model", &PySimulation::Model,
                             "The controller's nominal model as the scene gives it to a "
                             "built-in controller (per wheel on the car).")
      .def_property_readonly("reward", &PySimulation::reward,
                             "None, 'slip_error' or 'stopping_distance'");
}

}  // namespace brakelab
