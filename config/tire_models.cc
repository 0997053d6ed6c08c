// Registry entries of the tire models that read the road's surfaces: Burckhardt (a preset or
// c1/c2/c3 per surface) and tabulated μ(λ) (a slip/mu table per surface or tire.slip/tire.mu)
// (tire/README.md).
#include "brakelab/common/config_error.h"
#include "brakelab/config/registry.h"
#include "brakelab/config/scene.h"
#include "brakelab/tire/burckhardt_tire.h"
#include "brakelab/tire/tabulated_tire.h"

namespace brakelab {
namespace {

// The tire factories name their keys without the table (c1, tire.slip); a surface's keys live
// under road. (the loader adds road.segments[i] for segmented roads).
[[noreturn]] void RethrowOnRoad(const ConfigError& e, bool own_table) {
  const std::string& key = e.key();
  if (key.rfind("tire.", 0) == 0) {
    if (!own_table) throw e;
    throw ConfigError("road." + key.substr(5), e.expected());
  }
  if (key.rfind("road.", 0) == 0) throw e;
  throw ConfigError("road." + key, e.expected());
}

}  // namespace

TireModelType BurckhardtTireType() {
  TireModelType t;
  t.name = "burckhardt";
  t.description = "μ(λ) = c1 (1 − e^(−c2 λ)) − c3 λ: a preset or c1/c2/c3 per surface";
  t.build = [](const SurfaceSpec& s, double theta) -> std::shared_ptr<const TireModel> {
    BurckhardtDef def;
    def.theta = theta;
    def.c = SurfaceCoefficients(s);
    def.label = SurfaceLabel(s);
    try {
      return std::make_shared<BurckhardtTire>(def);
    } catch (const ConfigError& e) {
      if (e.key() == "tire.theta") throw;
      RethrowOnRoad(e, true);
    }
  };
  return t;
}

TireModelType TabulatedTireType() {
  TireModelType t;
  t.name = "tabulated";
  t.description = "a measured μ(λ) table, linearly interpolated: slip/mu per surface";
  t.tabulated = true;
  t.build = [](const SurfaceSpec& s, double theta) -> std::shared_ptr<const TireModel> {
    try {
      return std::make_shared<TabulatedTire>(TabulatedDef{s.slip, s.mu, theta, "tabulated"});
    } catch (const ConfigError& e) {
      if (e.key() == "tire.theta") throw;
      RethrowOnRoad(e, !s.table_from_tire);
    }
  };
  return t;
}

}  // namespace brakelab
