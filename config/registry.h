// The registries of controller types and tire models (docs/design.md §7: a plug-in is a table,
// not a switch). Each entry says everything about its kind once: its name, how it reads its scene
// keys, how it is built (through its validating factory), and how it describes its parameters in
// summary.json. Adding a controller or a tire model is one file that defines its entry plus one
// line in config/registry.cc; the loader, `compare`, summaries and error messages read the lists.
#ifndef BRAKELAB_CONFIG_REGISTRY_H_
#define BRAKELAB_CONFIG_REGISTRY_H_

#include <any>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "brakelab/common/text_format.h"
#include "brakelab/controller/brake_controller.h"
#include "brakelab/tire/tire_model.h"

namespace brakelab {

class KeyReader;
struct Scene;
struct SurfaceSpec;

// A compare name that selects a variant of a controller type ("ndo" is absmc with the NDO).
struct ControllerVariant {
  std::string name;
  std::function<void(std::any& params)> select;
};

struct ControllerType {
  std::string name;         // controller.type
  std::string description;  // one line, for `brakelab --help` and messages
  std::function<std::any()> defaults;
  // Reads this type's keys from the [controller] table (or sub-tables it owns) into `params`.
  std::function<void(KeyReader& controller_table, std::any& params)> read;
  // Builds and validates (ConfigError names the scene key) from its params and the scene, for
  // wheel `wheel` (the car's index, car_def.h; 0 for the quarter car).
  std::function<std::unique_ptr<BrakeController>(const std::any& params, const Scene& scene,
                                                 int wheel)>
      build;
  // Its parameters, as summary.json's controller_params (after "type").
  std::function<void(const std::any& params, const Scene& scene, JsonObject& out)> describe;
  std::vector<ControllerVariant> variants;  // compare names; empty: the type's own name
  // A compare name with an argument, e.g. "plugin:PATH" (empty prefix: none). A type with one is
  // selected by that pattern only, not listed by CompareNames (it cannot be built without it).
  std::string compare_prefix;    // "plugin:"
  std::string compare_argument;  // its name in help and messages: "PATH"
  std::function<void(std::any& params, const std::string& argument)> select_argument;
};

// Wraps typed functions over the parameter struct P into a ControllerType.
template <typename P>
ControllerType MakeControllerType(
    std::string name, std::string description, std::function<void(KeyReader&, P&)> read,
    std::function<std::unique_ptr<BrakeController>(const P&, const Scene&, int wheel)> build,
    std::function<void(const P&, const Scene&, JsonObject&)> describe,
    std::vector<std::pair<std::string, std::function<void(P&)>>> variants = {}) {
  ControllerType t;
  t.name = std::move(name);
  t.description = std::move(description);
  t.defaults = [] { return std::any(P{}); };
  t.read = [read](KeyReader& r, std::any& p) { read(r, std::any_cast<P&>(p)); };
  t.build = [build](const std::any& p, const Scene& s, int wheel) {
    return build(std::any_cast<const P&>(p), s, wheel);
  };
  t.describe = [describe](const std::any& p, const Scene& s, JsonObject& o) {
    describe(std::any_cast<const P&>(p), s, o);
  };
  for (auto& variant : variants) {
    // (No structured binding: clang 14, the fuzz build's compiler, cannot capture one.)
    std::function<void(P&)> select = variant.second;
    t.variants.push_back({variant.first, [select](std::any& p) { select(std::any_cast<P&>(p)); }});
  }
  return t;
}

std::span<const ControllerType> ControllerTypes();
const ControllerType* FindControllerType(std::string_view name);
std::vector<std::string> ControllerTypeNames();
// The names `brakelab compare --controllers` takes: each type's variants, or its name.
std::vector<std::string> CompareNames();
// The compare names that take an argument, as help shows them: "plugin:PATH".
std::vector<std::string> CompareNamePatterns();

struct TireModelType {
  std::string name;  // tire.model
  std::string description;
  // Builds one surface's model with friction scale θ; validates (ConfigError names the key).
  std::function<std::shared_ptr<const TireModel>(const SurfaceSpec& surface, double theta)> build;
  // Whether a surface of this model takes a slip/mu table (else a preset or c1/c2/c3).
  bool tabulated = false;
};

std::span<const TireModelType> TireModelTypes();
const TireModelType* FindTireModelType(std::string_view name);
std::vector<std::string> TireModelNames();

// The constant brake's parameters: one torque, or on the car a front and a rear torque per wheel
// (controller.torque_nm, controller.rear_torque_nm; the rear defaults to the front).
struct ConstantParams {
  double torque_nm = 1000.0;
  std::optional<double> rear_torque_nm;
};

// The entries, each defined in its own file (config/controller_*.cc, config/tire_*.cc).
ControllerType ConstantControllerType();
ControllerType RampControllerType();
ControllerType LockControllerType();
ControllerType AbsmcControllerType();
ControllerType BangBangControllerType();
ControllerType PidControllerType();
ControllerType RuleBasedControllerType();  // config/controller_rule_based.cc
ControllerType PluginControllerType();     // config/controller_plugin.cc: a C plug-in (dlopen)
// The plug-in library a scene runs (controller.library resolved as the loader opens it), or ""
// if its controller is not a plug-in: messages about a misbehaving plug-in name it.
std::string PluginLibraryPath(const Scene& scene);
TireModelType BurckhardtTireType();
TireModelType TabulatedTireType();
TireModelType PacejkaTireType();

}  // namespace brakelab

#endif  // BRAKELAB_CONFIG_REGISTRY_H_
