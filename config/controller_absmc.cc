// Registry entry of ABSMC, the paper's adaptive backstepping sliding-mode controller with its
// observers (controller/README.md; docs/design.md §3). Its keys sit flat in [controller], named
// as the paper names the gains; the compare names ndo, rbf and none pick the observer.
#include "brakelab/config/key_reader.h"
#include "brakelab/config/registry.h"
#include "brakelab/config/scene.h"
#include "brakelab/controller/absmc.h"

namespace brakelab {
namespace {

// The numeric keys, listed once for reading and for describing.
struct AbsmcNumber {
  const char* key;
  double& (*field)(AbsmcDef&);
};
constexpr AbsmcNumber kAbsmcNumbers[] = {
    {"k1", [](AbsmcDef& d) -> double& { return d.k1; }},
    {"k2", [](AbsmcDef& d) -> double& { return d.k2; }},
    {"rho1", [](AbsmcDef& d) -> double& { return d.rho1; }},
    {"rho2", [](AbsmcDef& d) -> double& { return d.rho2; }},
    {"eta", [](AbsmcDef& d) -> double& { return d.eta; }},
    {"gamma1", [](AbsmcDef& d) -> double& { return d.gamma1; }},
    {"gamma2", [](AbsmcDef& d) -> double& { return d.gamma2; }},
    {"kappa", [](AbsmcDef& d) -> double& { return d.ndo.kappa; }},
    {"theta0", [](AbsmcDef& d) -> double& { return d.theta0; }},
    {"theta_min", [](AbsmcDef& d) -> double& { return d.theta_min; }},
    {"theta_max", [](AbsmcDef& d) -> double& { return d.theta_max; }},
    {"delta_max", [](AbsmcDef& d) -> double& { return d.delta_max; }},
    {"slip_rate_filter_s", [](AbsmcDef& d) -> double& { return d.slip_rate_filter_s; }},
    {"hold_speed_mps", [](AbsmcDef& d) -> double& { return d.hold_speed_mps; }},
    {"rbf_width", [](AbsmcDef& d) -> double& { return d.rbf.width; }},
    {"rbf_e1_scale", [](AbsmcDef& d) -> double& { return d.rbf.e1_scale; }},
    {"rbf_e2_scale", [](AbsmcDef& d) -> double& { return d.rbf.e2_scale; }},
    {"rbf_gain", [](AbsmcDef& d) -> double& { return d.rbf.gain; }},
    {"rbf_leakage", [](AbsmcDef& d) -> double& { return d.rbf.leakage; }},
};

// A function-local static, not a namespace-scope one: the registry (config/registry.cc) may be
// built during another translation unit's static initialisation, before this one's.
const std::vector<std::string>& ObserverNames() {
  static const std::vector<std::string> names = {"ndo", "rbf", "none"};
  return names;
}

ObserverType ObserverFromName(const std::string& name) {
  return name == "ndo"   ? ObserverType::kNdo
         : name == "rbf" ? ObserverType::kRbf
                         : ObserverType::kNone;
}

}  // namespace

ControllerType AbsmcControllerType() {
  std::vector<std::pair<std::string, std::function<void(AbsmcDef&)>>> variants;
  for (const std::string& name : ObserverNames()) {
    variants.emplace_back(name, [name](AbsmcDef& d) { d.observer = ObserverFromName(name); });
  }
  return MakeControllerType<AbsmcDef>(
      "absmc", "adaptive backstepping sliding-mode control with an ndo, rbf or no observer",
      [](KeyReader& r, AbsmcDef& d) {
        std::string observer = ObserverName(d.observer);
        r.String("observer", observer, ObserverNames());
        d.observer = ObserverFromName(observer);
        for (const AbsmcNumber& n : kAbsmcNumbers) r.Number(n.key, n.field(d));
        r.Integer("rbf_grid", d.rbf.grid);
      },
      [](const AbsmcDef& p, const Scene& s, int wheel) {
        AbsmcDef def = p;
        def.model = BuildNominalModel(s, wheel);
        def.max_torque_nm = s.brake.max_torque_nm;
        return MakeAbsmc(def);
      },
      [](const AbsmcDef& p, const Scene& s, JsonObject& o) {
        AbsmcDef d = p;
        o.String("observer", ObserverName(d.observer));
        for (const AbsmcNumber& n : kAbsmcNumbers) o.Number(n.key, n.field(d));
        o.Number("rbf_grid", d.rbf.grid);
        const NominalModel m = BuildNominalModel(s);
        o.Number("model_mass_kg", m.mass_kg);
        o.Number("model_wheel_inertia_kgm2", m.wheel_inertia_kgm2);
        o.Number("model_wheel_radius_m", m.wheel_radius_m);
        o.String("model_surface", s.controller.model_surface);
      },
      std::move(variants));
}

}  // namespace brakelab
