// Registry entry of the rule-based ABS baseline (controller/README.md, "Rule-based ABS"): the
// Bosch cycle and the five-phase variant, keys under [controller.rule_based].
#include "brakelab/config/key_reader.h"
#include "brakelab/config/registry.h"
#include "brakelab/config/scene.h"
#include "brakelab/controller/rule_based.h"

namespace brakelab {
namespace {

// Each key once: its name and its field, read and described from this one list.
struct RuleBasedKey {
  const char* name;
  double RuleBasedDef::*field;
};
constexpr RuleBasedKey kRuleBasedKeys[] = {
    {"decel_threshold_mps2", &RuleBasedDef::decel_threshold_mps2},
    {"accel_threshold_mps2", &RuleBasedDef::accel_threshold_mps2},
    {"high_accel_threshold_mps2", &RuleBasedDef::high_accel_threshold_mps2},
    {"slip_threshold", &RuleBasedDef::slip_threshold},
    {"max_slip", &RuleBasedDef::max_slip},
    {"low_mu_hold_s", &RuleBasedDef::low_mu_hold_s},
    {"min_dump_s", &RuleBasedDef::min_dump_s},
    {"pulse_build_s", &RuleBasedDef::pulse_build_s},
    {"pulse_hold_s", &RuleBasedDef::pulse_hold_s},
    {"five_phase_eps1_mps2", &RuleBasedDef::five_phase_eps1_mps2},
    {"five_phase_eps2_mps2", &RuleBasedDef::five_phase_eps2_mps2},
    {"five_phase_eps3_mps2", &RuleBasedDef::five_phase_eps3_mps2},
    {"five_phase_eps4_mps2", &RuleBasedDef::five_phase_eps4_mps2},
    {"accel_filter_s", &RuleBasedDef::accel_filter_s},
    {"min_speed_mps", &RuleBasedDef::min_speed_mps},
    {"torque_build_rate_nmps", &RuleBasedDef::torque_build_rate_nmps},
    {"torque_dump_rate_nmps", &RuleBasedDef::torque_dump_rate_nmps},
};
// A function-local static, not a namespace-scope one: the registry (config/registry.cc) may be
// built during another translation unit's static initialisation, before this one's.
const std::vector<std::string>& VariantNames() {
  static const std::vector<std::string> names = {"bosch", "five_phase"};
  return names;
}

}  // namespace

ControllerType RuleBasedControllerType() {
  return MakeControllerType<RuleBasedDef>(
      "rule_based",
      "rule-based ABS on wheel deceleration and slip thresholds, commanding the hydraulic "
      "modulator's valves; keys under [controller.rule_based]",
      [](KeyReader& r, RuleBasedDef& p) {
        if (const toml::table* t = r.Table("rule_based")) {
          KeyReader rr(*t, r.prefix() + "rule_based.", r.file(), r.positions());
          rr.Enum("variant", p.variant, VariantNames());
          for (const RuleBasedKey& k : kRuleBasedKeys) rr.Number(k.name, p.*k.field);
          rr.Finish();
        }
      },
      [](const RuleBasedDef& p, const Scene& s, int wheel) {
        const NominalModel model = BuildNominalModel(s, wheel);
        RuleBasedDef def = p;
        def.wheel_radius_m = model.wheel_radius_m;
        def.slip_speed_floor_mps = model.slip_speed_floor_mps;
        def.max_torque_nm = s.brake.max_torque_nm;
        return MakeRuleBased(def);
      },
      [](const RuleBasedDef& p, const Scene&, JsonObject& o) {
        o.String("variant", VariantNames().at(static_cast<size_t>(p.variant)));
        for (const RuleBasedKey& k : kRuleBasedKeys) o.Number(k.name, p.*k.field);
      },
      {{"rule_based", [](RuleBasedDef& p) { p.variant = RuleBasedVariant::kBosch; }},
       {"five_phase", [](RuleBasedDef& p) { p.variant = RuleBasedVariant::kFivePhase; }}});
}

}  // namespace brakelab
