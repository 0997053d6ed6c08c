// Registry entry of controllers loaded at run time: controller.type = "plugin" loads a shared
// library through the C ABI of controller/controller_plugin.h (controller/README.md, "C plug-ins";
// scenes/README.md, "[controller] plugin"). The loader lives here, not in controller/, because
// opening files is I/O (docs/design.md §1: controller/ has none).
#include "brakelab/controller/controller_plugin.h"

#include <dlfcn.h>

#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "brakelab/common/config_error.h"
#include "brakelab/config/key_reader.h"
#include "brakelab/config/registry.h"
#include "brakelab/config/scene.h"

namespace brakelab {
namespace {

namespace fs = std::filesystem;

constexpr const char* kLibraryKey = "controller.library";

// controller.library and the free [controller.params] table, in the table's order.
struct PluginParams {
  std::string library;  // as written; relative paths are the scene file's folder's
  std::vector<std::pair<std::string, double>> params;
};

struct DlClose {
  void operator()(void* handle) const { dlclose(handle); }
};

// One dlopen of the library, shared by every instance built from it (each wheel's controller),
// so it is closed after the last instance is destroyed.
class PluginLibrary {
 public:
  // Opens `path` and checks its table; every refusal is a ConfigError on controller.library.
  static std::shared_ptr<const PluginLibrary> Open(const fs::path& path) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) {
      throw ConfigError(kLibraryKey, "a shared library; no such file: " + path.string());
    }
    dlerror();
    std::unique_ptr<void, DlClose> handle(dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL));
    if (!handle) {
      const char* why = dlerror();
      throw ConfigError(kLibraryKey, "a loadable shared library: " + std::string(why ? why : "?"));
    }
    dlerror();
    void* symbol = dlsym(handle.get(), BRAKELAB_CONTROLLER_PLUGIN_SYMBOL);
    if (!symbol) {
      throw ConfigError(kLibraryKey, std::string("a brakelab C plug-in exporting ") +
                                         BRAKELAB_CONTROLLER_PLUGIN_SYMBOL +
                                         "() (controller/controller_plugin.h); " +
                                         path.filename().string() + " does not");
    }
    // POSIX guarantees a data pointer from dlsym converts to a function pointer.
    brakelab_controller_plugin_fn get_table;
    static_assert(sizeof get_table == sizeof symbol);
    std::memcpy(&get_table, &symbol, sizeof symbol);
    const brakelab_controller_plugin_t* table = get_table();
    if (!table) {
      throw ConfigError(kLibraryKey, std::string("a plug-in table from ") +
                                         BRAKELAB_CONTROLLER_PLUGIN_SYMBOL + "(), got NULL");
    }
    // abi_version first: it is the one member whose place every ABI version shares.
    if (table->abi_version != BRAKELAB_CONTROLLER_ABI_VERSION) {
      throw ConfigError(kLibraryKey, "a plug-in of ABI version " +
                                         std::to_string(BRAKELAB_CONTROLLER_ABI_VERSION) +
                                         " (controller/controller_plugin.h), got version " +
                                         std::to_string(table->abi_version) + " in " +
                                         path.filename().string() +
                                         "; rebuild it against this brakelab");
    }
    if (!table->create || !table->reset || !table->compute || !table->destroy) {
      throw ConfigError(kLibraryKey,
                        "a plug-in table with create, reset, compute and destroy set (" +
                            path.filename().string() + " leaves one NULL)");
    }
    return std::shared_ptr<const PluginLibrary>(new PluginLibrary(std::move(handle), *table));
  }

  const brakelab_controller_plugin_t& table() const { return table_; }
  std::string name() const { return table_.name ? table_.name : "unnamed"; }

 private:
  PluginLibrary(std::unique_ptr<void, DlClose> handle, const brakelab_controller_plugin_t& table)
      : handle_(std::move(handle)), table_(table) {}
  std::unique_ptr<void, DlClose> handle_;
  brakelab_controller_plugin_t table_;  // a copy: the library's own stays valid while open
};

// The BrakeController seam around one plug-in instance. Members in this order so the instance
// is destroyed (by the plug-in's destroy) before the library can be closed.
class PluginController final : public BrakeController {
 public:
  struct Destroy {
    void (*destroy)(void*);
    void operator()(void* instance) const { destroy(instance); }
  };
  PluginController(std::shared_ptr<const PluginLibrary> library,
                   std::unique_ptr<void, Destroy> instance, double max_torque_nm)
      : library_(std::move(library)),
        instance_(std::move(instance)),
        max_torque_nm_(max_torque_nm) {}

  void Reset() override {
    library_->table().reset(instance_.get());
    diag_ = {};
    last_nm_ = 0.0;
    rejected_ = {};
  }

  double Compute(const BrakeMeasurement& m, double period_s) override {
    const brakelab_measurement cm{m.t_s,      m.omega_radps,   m.v_mps,         m.brake_torque_nm,
                                  m.slip_ref, m.slip_ref_rate, m.slip_ref_accel};
    const double torque_nm = library_->table().compute(instance_.get(), &cm, period_s);
    if (library_->table().diagnostics) ReadDiagnostics();
    // One rule for every command that is not a brake torque (NaN, ±inf, < 0, > the brake's
    // maximum): the brake holds the previous command, and the run counts it. Clamping would
    // turn +inf into full braking and NaN into none, opposite answers to the same fault.
    if (!(torque_nm >= 0.0 && torque_nm <= max_torque_nm_)) {
      if (rejected_.count++ == 0) {
        rejected_.first_t_s = m.t_s;
        rejected_.first_value = torque_nm;
      }
      return last_nm_;
    }
    last_nm_ = torque_nm;
    return torque_nm;
  }

  RejectedOutputs Rejected() const override { return rejected_; }

  std::string Name() const override { return "plugin:" + library_->name(); }
  ControllerDiagnostics Diagnostics() const override { return diag_; }

 private:
  // The names controller/controller_plugin.h lists map onto ControllerDiagnostics; others are
  // the plug-in's own and ignored here.
  void ReadDiagnostics() {
    const char* const* names = nullptr;
    const double* values = nullptr;
    const int n = library_->table().diagnostics(instance_.get(), &names, &values);
    if (n <= 0 || !names || !values) return;
    diag_.valid = true;
    for (int i = 0; i < n; ++i) {
      if (!names[i]) continue;
      for (const DiagnosticSignal& signal : kDiagnosticSignals) {
        if (std::strcmp(names[i], signal.name) == 0) diag_.*signal.member = values[i];
      }
    }
  }

  std::shared_ptr<const PluginLibrary> library_;
  std::unique_ptr<void, Destroy> instance_;
  double max_torque_nm_;
  ControllerDiagnostics diag_;
  double last_nm_ = 0.0;  // the last accepted command
  RejectedOutputs rejected_;
};

fs::path ResolveLibrary(const std::string& library, const Scene& scene) {
  const fs::path p(library);
  if (p.is_absolute()) return p;
  // Relative to the scene file's folder, so a scene and its plug-in travel together. A scene
  // given by bare name has an empty folder: "." then keeps a '/' in the path, or dlopen would
  // search the library path for the bare name instead.
  const fs::path folder = fs::path(scene.source).parent_path();
  return (folder.empty() ? fs::path(".") : folder) / p;
}

std::unique_ptr<BrakeController> BuildPlugin(const PluginParams& p, const Scene& scene, int wheel) {
  if (p.library.empty()) {
    throw ConfigError(kLibraryKey, "a shared library path (controller.type = \"plugin\")");
  }
  std::shared_ptr<const PluginLibrary> library =
      PluginLibrary::Open(ResolveLibrary(p.library, scene));
  const NominalModel model = BuildNominalModel(scene, wheel);
  brakelab_controller_context context{};
  context.control_period_s = scene.control_period_s;
  context.wheel = wheel;
  context.wheel_radius_m = model.wheel_radius_m;
  context.slip_speed_floor_mps = model.slip_speed_floor_mps;
  context.max_torque_nm = scene.brake.max_torque_nm;
  context.model_mass_kg = model.mass_kg;
  context.model_wheel_inertia_kgm2 = model.wheel_inertia_kgm2;
  std::vector<const char*> names;
  std::vector<double> values;
  for (const auto& [name, value] : p.params) {
    names.push_back(name.c_str());
    values.push_back(value);
  }
  std::array<char, BRAKELAB_CONTROLLER_ERROR_SIZE> error{};
  const brakelab_controller_plugin_t& t = library->table();
  std::unique_ptr<void, PluginController::Destroy> instance(
      t.create(&context, names.data(), values.data(), static_cast<int>(names.size()), error.data(),
               error.size()),
      PluginController::Destroy{t.destroy});
  if (!instance) {
    error.back() = '\0';
    throw ConfigError(kLibraryKey,
                      "a plug-in that accepts [controller.params]; " + library->name() +
                          "'s create failed: " + (error[0] ? error.data() : "(no reason given)"));
  }
  return std::make_unique<PluginController>(std::move(library), std::move(instance),
                                            scene.brake.max_torque_nm);
}

}  // namespace

std::string PluginLibraryPath(const Scene& scene) {
  if (scene.controller.type != "plugin") return "";
  const PluginParams& p = scene.controller.Params<PluginParams>("plugin");
  return p.library.empty() ? "" : ResolveLibrary(p.library, scene).string();
}

ControllerType PluginControllerType() {
  ControllerType t = MakeControllerType<PluginParams>(
      "plugin", "a C plug-in: controller.library, numbers in [controller.params] (ABI v1)",
      [](KeyReader& r, PluginParams& p) {
        r.String("library", p.library, {});
        if (const toml::table* t = r.Table("params")) {
          // A free table: any key, every value a number (the C ABI passes doubles).
          for (const auto& [k, v] : *t) {
            const std::string key = r.prefix() + "params." + std::string(k.str());
            r.positions()[key] = PosOf(v, r.file());
            if (const auto* f = v.as_floating_point()) {
              p.params.emplace_back(std::string(k.str()), f->get());
            } else if (const auto* i = v.as_integer()) {
              p.params.emplace_back(std::string(k.str()), static_cast<double>(i->get()));
            } else {
              r.Fail(v, key,
                     "expected a number (plug-in parameters are doubles), got " + TypeName(v));
            }
          }
        }
      },
      BuildPlugin,
      [](const PluginParams& p, const Scene& s, JsonObject& o) {
        o.String("library", p.library.empty() ? "" : ResolveLibrary(p.library, s).string());
        JsonObject params;
        for (const auto& [name, value] : p.params) params.Number(name, value);
        o.Raw("params", params.str());
      });
  // compare --controllers plugin:PATH: PATH as given on the command line (the working folder's).
  t.compare_prefix = "plugin:";
  t.compare_argument = "PATH";
  t.select_argument = [](std::any& params, const std::string& path) {
    std::any_cast<PluginParams&>(params).library = fs::absolute(path).string();
  };
  return t;
}

}  // namespace brakelab
