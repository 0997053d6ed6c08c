// The registrations: one line per controller type and per tire model.
#include "brakelab/config/registry.h"

namespace brakelab {

std::span<const ControllerType> ControllerTypes() {
  static const std::vector<ControllerType> types = {
      ConstantControllerType(),  RampControllerType(),     LockControllerType(),
      AbsmcControllerType(),     BangBangControllerType(), PidControllerType(),
      RuleBasedControllerType(), PluginControllerType(),
  };
  return types;
}

const ControllerType* FindControllerType(std::string_view name) {
  for (const ControllerType& t : ControllerTypes()) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

std::vector<std::string> ControllerTypeNames() {
  std::vector<std::string> names;
  for (const ControllerType& t : ControllerTypes()) names.push_back(t.name);
  return names;
}

std::vector<std::string> CompareNames() {
  // ABS first, as `compare`'s help lists them: the absmc variants, then the others.
  std::vector<std::string> names;
  for (const ControllerType& t : ControllerTypes()) {
    for (const ControllerVariant& v : t.variants) names.push_back(v.name);
  }
  for (const ControllerType& t : ControllerTypes()) {
    if (t.variants.empty() && t.compare_prefix.empty()) names.push_back(t.name);
  }
  return names;
}

std::vector<std::string> CompareNamePatterns() {
  std::vector<std::string> names;
  for (const ControllerType& t : ControllerTypes()) {
    if (!t.compare_prefix.empty()) names.push_back(t.compare_prefix + t.compare_argument);
  }
  return names;
}

std::span<const TireModelType> TireModelTypes() {
  static const std::vector<TireModelType> types = {BurckhardtTireType(), TabulatedTireType(),
                                                   PacejkaTireType()};
  return types;
}

const TireModelType* FindTireModelType(std::string_view name) {
  for (const TireModelType& t : TireModelTypes()) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

std::vector<std::string> TireModelNames() {
  std::vector<std::string> names;
  for (const TireModelType& t : TireModelTypes()) names.push_back(t.name);
  return names;
}

}  // namespace brakelab
