#include "brakelab/config/scene_loader.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "brakelab/common/config_error.h"
#include "brakelab/config/key_reader.h"
#include "brakelab/config/registry.h"

namespace brakelab {
namespace {

// The car's [vehicle] keys the quarter car has no counterpart of (vehicle/car_def.h), in
// file order: read on the car, refused with the reason on the quarter car.
const std::pair<const char*, double CarDef::*> kCarOnlyVehicleKeys[] = {
    {"wheelbase_m", &CarDef::wheelbase_m},
    {"cg_to_front_axle_m", &CarDef::cg_to_front_axle_m},
    {"cg_height_m", &CarDef::cg_height_m},
    {"track_width_m", &CarDef::track_width_m},
    {"yaw_inertia_kgm2", &CarDef::yaw_inertia_kgm2},
    {"pitch_inertia_kgm2", &CarDef::pitch_inertia_kgm2},
    {"roll_inertia_kgm2", &CarDef::roll_inertia_kgm2},
    {"suspension_stiffness_npm", &CarDef::suspension_stiffness_npm},
    {"suspension_damping_nspm", &CarDef::suspension_damping_nspm},
    {"rolling_resistance_coefficient", &CarDef::rolling_resistance_coefficient},
    {"drag_coefficient", &CarDef::drag_coefficient},
    {"frontal_area_m2", &CarDef::frontal_area_m2},
    {"air_density_kgpm3", &CarDef::air_density_kgpm3},
    {"rear_grip_scale", &CarDef::rear_grip_scale},
};

void ReadSurface(KeyReader& r, SurfaceSpec& s, bool allow_start) {
  if (allow_start) r.Number("start_m", s.start_m);
  std::string preset;
  r.String("surface", preset, BurckhardtPresetNames());
  double c1 = -1, c2 = -1, c3 = -1;
  r.Number("c1", c1);
  r.Number("c2", c2);
  r.Number("c3", c3);
  r.NumberArray("slip", s.slip);
  r.NumberArray("mu", s.mu);
  const toml::node* given = r.Get("c1") ? r.Get("c1") : r.Get("c2") ? r.Get("c2") : r.Get("c3");
  const bool coeffs = given != nullptr;
  for (const char* k : {"c1", "c2", "c3"}) {  // one alone would be checked as if 0 or -1
    if (coeffs && !r.Get(k)) {
      r.Fail(*given, r.Full(k), "missing key: custom Burckhardt coefficients take c1, c2 and c3");
    }
  }
  if (coeffs && !preset.empty()) {
    r.Fail(*r.Get("surface"), r.Full("surface"),
           "give either a surface preset or c1/c2/c3 coefficients, not both");
  }
  if (coeffs) {
    s.has_coefficients = true;
    s.coefficients = {c1, c2, c3};
    s.preset.clear();
  }
  if (!preset.empty()) s.preset = preset;
}

void ApplyOverride(toml::table& root, const std::string& text) {
  const std::string source = "--set " + text;
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw SceneError(source, 1, 1, text, "expected section.key=value");
  }
  toml::table patch;
  try {
    patch = toml::parse(text, source);
  } catch (const toml::parse_error& first) {
    // Let bare words through as strings: --set road.surface=ice. A value that starts like a
    // number is not a word: say what is wrong with the number (1e400 is not "a string").
    std::string key = text.substr(0, eq), value = text.substr(eq + 1);
    const size_t v = value.find_first_not_of(" \t");
    const char c0 = v == std::string::npos ? ' ' : value[v];
    if (std::isdigit(static_cast<unsigned char>(c0)) || c0 == '+' || c0 == '-' || c0 == '.') {
      errno = 0;
      char* end = nullptr;
      const double x = std::strtod(value.c_str() + v, &end);
      const bool whole = end && end != value.c_str() + v &&
                         std::string_view(end).find_first_not_of(" \t") == std::string_view::npos;
      const int column = static_cast<int>(eq + 2 + v);
      const std::string k = key.substr(0, key.find_last_not_of(" \t") + 1);
      if (whole && errno == ERANGE && std::abs(x) > 1.0) {
        throw SceneError(source, 1, column, k,
                         "expected a finite number, got " + value.substr(v) +
                             ": beyond the range of a double (about 1.8e308)");
      }
      throw SceneError(source, static_cast<int>(first.source().begin.line),
                       static_cast<int>(first.source().begin.column), k,
                       "expected a TOML value, got " + Quote(value.substr(v)) + ": " +
                           std::string(first.description()));
    }
    try {
      patch = toml::parse(key + "=\"" + value + "\"", source);
    } catch (const toml::parse_error& e) {
      throw SceneError(source, static_cast<int>(e.source().begin.line),
                       static_cast<int>(e.source().begin.column), key,
                       std::string(e.description()));
    }
  }
  // Deep-merge: tables merge key by key, anything else replaces.
  std::function<void(toml::table&, toml::table&)> merge = [&](toml::table& dst, toml::table& src) {
    for (auto& [k, v] : src) {
      toml::node* d = dst.get(k);
      if (d && d->is_table() && v.is_table()) {
        merge(*d->as_table(), *v.as_table());
      } else {
        dst.insert_or_assign(k, std::move(v));
      }
    }
  };
  merge(root, patch);
}

// A rule between two keys is reported on the key its factory names (vehicle.wheel_mass_kg must be
// below vehicle.mass_kg). When the scene never wrote that key but wrote the other one, the other
// is at fault: `--set vehicle.mass_kg=0x10` (16 kg) is blamed on vehicle.mass_kg at its value, not
// on the default wheel mass at 1:1, which the user never wrote.
std::optional<SceneError> BlameTheKeyThatWasSet(const std::string& key, const Scene& sc,
                                                const std::map<std::string, Pos>& pos) {
  auto num = [](double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", x);
    std::string s = b;
    if (const size_t e = s.find("e+"); e != std::string::npos) {  // 1e9, not 1e+09
      s = s.substr(0, e + 1) + s.substr(std::min(s.find_first_not_of('0', e + 2), s.size() - 1));
    }
    return s;
  };
  struct Rule {
    const char* key;
    const char* set;
    std::string expected;
  };
  const Rule rules[] = {
      {"vehicle.wheel_mass_kg", "vehicle.mass_kg",
       "a mass above vehicle.wheel_mass_kg (" + num(sc.vehicle.wheel_mass_kg) +
           " kg, its default)"},
      {"sim.control_period_s", "sim.physics_step_s",
       "a step that divides sim.control_period_s (" + num(sc.control_period_s) +
           " s, its default) 1 to 1000000 times"},
      {"sim.output_period_s", "sim.physics_step_s",
       "a step that divides sim.output_period_s (" + num(sc.run.output_period_s) +
           " s, its default) a whole number of times"},
      {"sim.physics_step_s", "sim.max_time_s",
       "at most " + num(kMaxPhysicsSteps) + " physics steps per run (sim.physics_step_s = " +
           num(sc.physics_step_s) + " s, its default)"},
      {"vehicle.initial_speed_mps", "sim.stop_speed_mps",
       "a stop speed below vehicle.initial_speed_mps (" + num(sc.initial_speed_mps()) +
           " m/s, its default)"},
  };
  for (const Rule& r : rules) {
    if (key != r.key) continue;
    const auto p = pos.find(r.set);
    if (p == pos.end()) return std::nullopt;
    return SceneError(p->second.file, p->second.line, p->second.column, r.set,
                      "expected " + r.expected);
  }
  return std::nullopt;
}

// A patch's surface keys are the ones its tire model reads, or they would be ignored: a preset or
// c1/c2/c3 for the Burckhardt and Pacejka tires, a slip/mu table for the tabulated one. A
// [[road.patches]] without any surface key would silently be dry asphalt.
void CheckPatchSurfaces(const Scene& sc, bool tabulated, const std::map<std::string, Pos>& pos,
                        const std::string& file) {
  const auto fail = [&](const std::string& key, const std::string& expected) {
    const auto it = pos.find(key);
    const Pos p = it != pos.end() ? it->second : Pos{file, 1, 1};
    throw SceneError(p.file, p.line, p.column, key, "expected " + expected);
  };
  for (const PatchSpec& patch : sc.patches) {
    const bool table = patch.key.rfind("road.patches[", 0) == 0;  // not a left/right half
    if (!table) {
      if (tabulated) {
        fail(patch.key,
             "a tire model that reads surface presets (tire.model = \"tabulated\" reads slip/mu "
             "tables: give a [[road.patches]] with slip and mu instead)");
      }
      continue;
    }
    const auto given = [&](const char* k) { return pos.count(patch.key + "." + k) > 0; };
    for (const char* k : {"surface", "c1", "c2", "c3"}) {
      if (tabulated && given(k)) {
        fail(patch.key + "." + k,
             "slip and mu: tire.model = \"tabulated\" reads a table, not a preset or c1/c2/c3");
      }
    }
    for (const char* k : {"slip", "mu"}) {
      if (!tabulated && given(k))
        fail(patch.key + "." + k, "tire.model = \"tabulated\" for slip/mu tables");
    }
    if (tabulated ? !given("slip") && !given("mu")
                  : !given("surface") && !given("c1") && !given("c2") && !given("c3")) {
      fail(patch.key, tabulated ? "a surface: slip and mu (tire.model = \"tabulated\")"
                                : "a surface: surface = a preset, or c1, c2 and c3");
    }
  }
}

// A rule over several keys is stated on one of them (the key the factory names), but a --set of
// another of its inputs may be what broke it: `--set vehicle.mass_kg=40000` makes the wheel loop
// too stiff for the file's sim.physics_step_s. When the named key was not itself set on the
// command line, a --set among its inputs is blamed, at its own text, with the rule.
std::optional<SceneError> BlameTheSetInput(const std::string& key, const std::string& expected,
                                           const std::map<std::string, Pos>& pos) {
  struct Rule {
    const char* key;
    std::vector<std::string_view> inputs;  // keys, or sections ending in '.'
  };
  // The explicit step's stability (sim/run.h, ValidateStepStability) reads the wheel's
  // load, inertia and radius, the tire's slope and slip floor, and the wheel substeps; the car's
  // CG must clear the wheel centres.
  static const Rule kRules[] = {
      {"sim.physics_step_s", {"vehicle.", "tire.", "road.", "sim.wheel_substeps"}},
      {"vehicle.cg_height_m", {"vehicle.wheel_radius_m"}},
  };
  const auto set_here = [&](const std::string& k) {
    const auto it = pos.find(k);
    return it != pos.end() && it->second.file.rfind("--set ", 0) == 0;
  };
  if (set_here(key)) return std::nullopt;
  for (const Rule& r : kRules) {
    if (key != r.key) continue;
    for (const auto& entry : pos) {
      // Not a structured binding: clang 14 (the fuzzer's compiler) cannot capture one.
      const std::string& k = entry.first;
      const Pos& p = entry.second;
      const bool input = std::any_of(r.inputs.begin(), r.inputs.end(), [&](std::string_view in) {
        return in.back() == '.' ? k.rfind(in, 0) == 0 : k == in;
      });
      if (!input || k == key || !set_here(k)) continue;
      return SceneError(p.file, p.line, p.column, k,
                        "expected a value that keeps " + key + " valid, which needs " + expected);
    }
  }
  return std::nullopt;
}

// One scene file being read: the scene so far, the positions of the keys read (for the
// refusals ValidateScene's factories throw) and the top-level table's reader. Each section has its
// reader below; ReadScene calls them in the file format's order (scenes/README.md).
struct SceneRead {
  SceneRead(const toml::table& root, const std::string& f) : file(f), top(root, "", file, pos) {
    sc.source = file;
  }
  // A key only the car has: refused on the quarter car with the reason.
  void CarOnly(const toml::node& n, const std::string& key) const {
    if (!sc.is_car()) {
      const Pos p = PosOf(n, file);
      throw SceneError(p.file, p.line, p.column, key, "needs vehicle.type = \"car\"");
    }
  }
  // A section only the car has: refused on the quarter car, else read by `read` and finished.
  template <typename Read>
  void CarSection(const std::string& name, const Read& read) {
    const toml::table* t = top.Table(name);
    if (!t) return;
    CarOnly(*t, name);
    KeyReader r(*t, name + ".", file, pos);
    read(r);
    r.Finish();
  }

  Scene sc;
  const std::string& file;
  std::map<std::string, Pos> pos;
  KeyReader top;
  SurfaceSpec tire_table;  // tire.slip / tire.mu: the tabulated curve for every segment
};

// [vehicle]: the quarter car's keys, or with type = "car" the car's and its step defaults.
void ReadVehicle(SceneRead& s) {
  Scene& sc = s.sc;
  const std::string& file = s.file;
  std::map<std::string, Pos>& pos = s.pos;
  KeyReader& top = s.top;
  if (const toml::table* t = top.Table("vehicle")) {
    KeyReader r(*t, "vehicle.", file, pos);
    std::string type = "quarter_car";
    r.String("type", type, {"quarter_car", "car"});
    if (type == "car") {
      // The car's keys (vehicle/car_def.h; scenes/README.md, "The car"), with its defaults.
      sc.vehicle_type = VehicleType::kCar;
      CarDef& c = sc.car;
      r.Number("mass_kg", c.mass_kg);
      for (const auto& [key, field] : kCarOnlyVehicleKeys) r.Number(key, c.*field);
      r.Number("wheel_mass_kg", c.wheel_mass_kg);
      r.Number("wheel_inertia_kgm2", c.wheel_inertia_kgm2);
      r.Number("wheel_radius_m", c.wheel_radius_m);
      r.Number("tire_vertical_stiffness_npm", c.tire_vertical_stiffness_npm);
      r.Number("tire_vertical_damping_nspm", c.tire_vertical_damping_nspm);
      r.Enum("load_transfer", c.load_transfer,
             std::vector<std::string>(kLoadTransferNames.begin(), kLoadTransferNames.end()));
      r.Number("initial_speed_mps", c.initial_speed_mps);
      // The car's step defaults: Bullet at 1 ms with the wheel loop in 10 substeps, 6 solver
      // iterations, a 1 kHz ECU (plugin/README.md, "Wheel substeps").
      sc.physics_step_s = 1e-3;
      sc.control_period_s = 1e-3;
      sc.solver_iterations = 6;
      sc.wheel_substeps = 10;
    } else {
      r.Number("mass_kg", sc.vehicle.mass_kg);
      r.Number("wheel_mass_kg", sc.vehicle.wheel_mass_kg);
      r.Number("wheel_inertia_kgm2", sc.vehicle.wheel_inertia_kgm2);
      r.Number("wheel_radius_m", sc.vehicle.wheel_radius_m);
      r.Number("initial_speed_mps", sc.vehicle.initial_speed_mps);
      for (const auto& entry : kCarOnlyVehicleKeys) {
        if (const toml::node* n = r.Get(entry.first)) {
          r.Fail(*n, r.Full(entry.first), "needs vehicle.type = \"car\"");
        }
      }
    }
    r.Finish();
  }
}

// [steering], [driver], [powertrain], [esc], [abs]: the car's sections.
void ReadCarSections(SceneRead& s) {
  Scene& sc = s.sc;
  s.CarSection("steering", [&](KeyReader& r) {
    r.Enum("type", sc.steering.type, SteeringTypeNames());
    r.Number("angle_deg", sc.steering.angle_deg);
    r.Number("start_s", sc.steering.start_s);
    r.Number("ramp_time_s", sc.steering.ramp_time_s);
    r.Number("frequency_hz", sc.steering.frequency_hz);
    r.Number("dwell_s", sc.steering.dwell_s);
    r.Number("ratio", sc.steering.ratio);
  });
  s.CarSection("driver", [&](KeyReader& r) {
    r.Enum("type", sc.driver.type, DriverTypeNames());
    r.Number("lateral_gain_radpm", sc.driver.lateral_gain_radpm);
    r.Number("heading_gain", sc.driver.heading_gain);
    r.Number("yaw_rate_gain_s", sc.driver.yaw_rate_gain_s);
    r.Number("max_steer_rate_degps", sc.driver.max_steer_rate_degps);
    r.Number("max_angle_deg", sc.driver.max_angle_deg);
    r.Number("turn_radius_m", sc.driver.turn_radius_m);
    r.Number("turn_lateral_acceleration_mps2", sc.driver.turn_lateral_acceleration_mps2);
  });
  s.CarSection("powertrain", [&](KeyReader& r) {
    r.Enum("drive", sc.powertrain.drive, DriveAxleNames());
    r.Number("target_speed_mps", sc.powertrain.target_speed_mps);
    r.Number("speed_gain_nmspm", sc.powertrain.speed_gain_nmspm);
    r.Number("speed_integral_gain_nmpm", sc.powertrain.speed_integral_gain_nmpm);
    r.Number("max_torque_nm", sc.powertrain.max_torque_nm);
  });
  s.CarSection("esc", [&](KeyReader& r) {
    EscDef& e = sc.esc;
    r.Boolean("enabled", e.enabled);
    r.Number("response_time_s", e.response_time_s);
    r.Number("yaw_rate_deadband_degps", e.yaw_rate_deadband_degps);
    r.Number("sideslip_time_s", e.sideslip_time_s);
    r.Number("friction", e.friction);
    r.Number("understeer_gradient_degpg", e.understeer_gradient_degpg);
    r.Number("max_torque_nm", e.max_torque_nm);
    r.Number("max_slip", e.max_slip);
    r.Number("torque_rate_nmps", e.torque_rate_nmps);
    r.Number("min_speed_mps", e.min_speed_mps);
  });
  s.CarSection("abs", [&](KeyReader& r) {
    r.Enum("strategy", sc.strategy.type, AxleStrategyNames());
    r.Number("yaw_limit_initial_nm", sc.strategy.yaw_limit_initial_nm);
    r.Number("yaw_limit_rate_nmps", sc.strategy.yaw_limit_rate_nmps);
    r.Number("yaw_limit_max_nm", sc.strategy.yaw_limit_max_nm);
    r.Number("yaw_yield_rate_nmps", sc.strategy.yaw_yield_rate_nmps);
    r.Number("yaw_yield_threshold_degps", sc.strategy.yaw_yield_threshold_degps);
    r.Number("yaw_yield_steer_deg", sc.strategy.yaw_yield_steer_deg);
  });
}

// [tire]: the model, θ, the slip floor and relaxation, a tabulated curve for every segment.
void ReadTire(SceneRead& s) {
  Scene& sc = s.sc;
  const std::string& file = s.file;
  std::map<std::string, Pos>& pos = s.pos;
  KeyReader& top = s.top;
  if (const toml::table* t = top.Table("tire")) {
    KeyReader r(*t, "tire.", file, pos);
    r.String("model", sc.tire_model, TireModelNames());
    r.Number("theta", sc.theta);
    r.Number("slip_speed_floor_mps", sc.vehicle.slip_speed_floor_mps);
    sc.car.slip_speed_floor_mps = sc.vehicle.slip_speed_floor_mps;
    r.Number("relaxation_longitudinal_m", sc.vehicle.relaxation.longitudinal_m);
    r.Number("relaxation_lateral_m", sc.vehicle.relaxation.lateral_m);
    sc.car.relaxation = sc.vehicle.relaxation;
    r.NumberArray("slip", s.tire_table.slip);
    r.NumberArray("mu", s.tire_table.mu);
    r.Finish();
  }
}

// [road]: one surface or [[road.segments]] along x; the car's split-μ sides and [[road.patches]].
void ReadRoad(SceneRead& s) {
  Scene& sc = s.sc;
  const std::string& file = s.file;
  std::map<std::string, Pos>& pos = s.pos;
  KeyReader& top = s.top;
  if (const toml::table* t = top.Table("road")) {
    KeyReader r(*t, "road.", file, pos);
    const toml::node* seg_node = r.Get("segments");
    const bool has_surface_keys = t->contains("surface") || t->contains("c1") ||
                                  t->contains("c2") || t->contains("c3") || t->contains("slip") ||
                                  t->contains("mu");
    if (seg_node) {
      if (has_surface_keys) {
        r.Fail(*seg_node, "road.segments",
               "give either road.surface (one surface) or [[road.segments]], not both");
      }
      const auto* arr = seg_node->as_array();
      if (!arr || !arr->is_array_of_tables() || arr->empty()) {
        r.Fail(*seg_node, "road.segments",
               "expected a non-empty array of tables [[road.segments]]");
      }
      sc.road.clear();
      sc.road_has_segments = true;
      for (size_t i = 0; i < arr->size(); ++i) {
        const toml::table& st = *arr->get(i)->as_table();
        const std::string path = "road.segments[" + std::to_string(i) + "]";
        pos[path] = PosOf(st, file);
        KeyReader sr(st, path + ".", file, pos);
        SurfaceSpec s;
        s.start_m = i == 0 ? 0.0 : -1.0;
        ReadSurface(sr, s, /*allow_start=*/true);
        sr.Finish();
        if (i > 0 && !st.contains("start_m")) {
          sr.Fail(st, "road.segments[" + std::to_string(i) + "].start_m",
                  "expected start_m on every segment after the first");
        }
        sc.road.push_back(s);
      }
    } else {
      ReadSurface(r, sc.road.front(), /*allow_start=*/false);
    }
    // Across the road (the car): split-μ halves, left is +y, and rectangular patches on top.
    for (const char* side : {"left_surface", "right_surface"}) {
      std::string preset;
      r.String(side, preset, BurckhardtPresetNames());
      if (preset.empty()) continue;
      s.CarOnly(*r.Get(side), r.Full(side));
      PatchSpec p;
      (std::string(side) == "left_surface" ? p.bounds.y_min_m : p.bounds.y_max_m) = 0.0;
      p.surface.preset = preset;
      p.key = r.Full(side);
      sc.patches.push_back(p);
    }
    if (const toml::node* pn = r.Get("patches")) {
      s.CarOnly(*pn, "road.patches");
      const auto* arr = pn->as_array();
      if (!arr || !arr->is_array_of_tables()) {
        r.Fail(*pn, "road.patches", "expected an array of tables [[road.patches]]");
      }
      for (size_t i = 0; i < arr->size(); ++i) {
        const toml::table& pt = *arr->get(i)->as_table();
        PatchSpec p;
        p.key = "road.patches[" + std::to_string(i) + "]";
        pos[p.key] = PosOf(pt, file);
        KeyReader pr(pt, p.key + ".", file, pos);
        pr.Number("x_min_m", p.bounds.x_min_m);
        pr.Number("x_max_m", p.bounds.x_max_m);
        pr.Number("y_min_m", p.bounds.y_min_m);
        pr.Number("y_max_m", p.bounds.y_max_m);
        ReadSurface(pr, p.surface, /*allow_start=*/false);
        pr.Finish();
        sc.patches.push_back(p);
      }
    }
    r.Finish();
  }
}

// A tabulated tire needs slip/mu tables (from [tire] or each segment); any other model refuses
// them. The patches' surfaces are checked with them.
void CheckTabulatedSurfaces(SceneRead& read) {
  Scene& sc = read.sc;
  const std::string& file = read.file;
  std::map<std::string, Pos>& pos = read.pos;
  const TireModelType* tire_type = FindTireModelType(sc.tire_model);
  if (tire_type && tire_type->tabulated) {
    for (size_t i = 0; i < sc.road.size(); ++i) {
      SurfaceSpec& s = sc.road[i];
      if (s.slip.empty() && s.mu.empty()) {
        s.slip = read.tire_table.slip;
        s.mu = read.tire_table.mu;
        s.table_from_tire = true;
      }
      if (s.slip.empty()) {
        throw SceneError(file, 1, 1, "tire.slip",
                         "tire.model = \"tabulated\" needs tire.slip and tire.mu (or slip/mu on "
                         "each road segment)");
      }
    }
  } else {
    for (const SurfaceSpec& s : sc.road) {
      if (!s.slip.empty() || !s.mu.empty()) {
        const std::string key = pos.count("tire.slip") ? "tire.slip" : "road.slip";
        const Pos p = pos.count(key) ? pos[key] : Pos{file, 1, 1};
        throw SceneError(p.file, p.line, p.column, key,
                         "slip/mu tables need tire.model = \"tabulated\"");
      }
    }
    if (!read.tire_table.slip.empty()) {
      const Pos p = pos["tire.slip"];
      throw SceneError(p.file, p.line, p.column, "tire.slip",
                       "slip/mu tables need tire.model = \"tabulated\"");
    }
  }
  CheckPatchSurfaces(sc, tire_type && tire_type->tabulated, pos, file);
}

// [brake], with the car's start condition and [brake.hydraulic].
void ReadBrake(SceneRead& s) {
  Scene& sc = s.sc;
  const std::string& file = s.file;
  std::map<std::string, Pos>& pos = s.pos;
  KeyReader& top = s.top;
  if (const toml::table* t = top.Table("brake")) {
    KeyReader r(*t, "brake.", file, pos);
    r.Number("max_torque_nm", sc.brake.max_torque_nm);
    r.Number("rate_limit_nmps", sc.brake.rate_limit_nmps);
    r.Number("lag_s", sc.brake.lag_time_constant_s);
    r.Enum("type", sc.brake.type, {"torque", "hydraulic"});
    // When the car's brakes come on (sim/car_run.h BrakeStartDef): the car only.
    for (const char* key : {"start_s", "start_condition", "steady_speed_tolerance",
                            "steady_lateral_tolerance", "steady_hold_s"}) {
      if (const toml::node* n = r.Get(key)) s.CarOnly(*n, r.Full(key));
    }
    r.Number("start_s", sc.brake_start.start_s);
    r.Enum("start_condition", sc.brake_start.condition, BrakeStartConditionNames());
    r.Number("steady_speed_tolerance", sc.brake_start.steady_speed_tolerance);
    r.Number("steady_lateral_tolerance", sc.brake_start.steady_lateral_tolerance);
    r.Number("steady_hold_s", sc.brake_start.steady_hold_s);
    if (const toml::table* ht = r.Table("hydraulic")) {
      KeyReader hr(*ht, "brake.hydraulic.", file, pos);
      HydraulicDef& h = sc.brake.hydraulic;
      hr.Number("master_pressure_pa", h.master_pressure_pa);
      hr.Number("pedal_rate_pa_per_s", h.pedal_rate_pa_per_s);
      hr.Number("build_rate_pa_per_s", h.build_rate_pa_per_s);
      hr.Number("build_time_constant_s", h.build_time_constant_s);
      hr.Number("dump_rate_pa_per_s", h.dump_rate_pa_per_s);
      hr.Number("dump_time_constant_s", h.dump_time_constant_s);
      hr.Number("inlet_dead_time_s", h.inlet_dead_time_s);
      hr.Number("outlet_dead_time_s", h.outlet_dead_time_s);
      hr.Number("caliper_compliance_m3_per_pa", h.caliper_compliance_m3_per_pa);
      hr.Number("rear_caliper_compliance_m3_per_pa", h.rear_caliper_compliance_m3_per_pa);
      hr.Number("accumulator_volume_m3", h.accumulator_volume_m3);
      hr.Number("pump_rate_m3_per_s", h.pump_rate_m3_per_s);
      hr.Number("pad_mu", h.pad_mu);
      hr.Number("front_caliper_factor_m3", h.front_caliper_factor_m3);
      hr.Number("rear_caliper_factor_m3", h.rear_caliper_factor_m3);
      hr.Number("pressure_band_pa", h.pressure_band_pa);
      hr.Finish();
    }
    r.Finish();
  }
}

// [controller]: the type, every registered type's own keys, the nominal model's.
void ReadController(SceneRead& s) {
  Scene& sc = s.sc;
  const std::string& file = s.file;
  std::map<std::string, Pos>& pos = s.pos;
  KeyReader& top = s.top;
  if (const toml::table* t = top.Table("controller")) {
    KeyReader r(*t, "controller.", file, pos);
    ControllerSpec& c = sc.controller;
    r.String("type", c.type, ControllerTypeNames());
    // Every registered type reads its own keys (config/registry.h), so compare can run them all.
    for (const ControllerType& type : ControllerTypes()) {
      type.read(r, c.params.find(type.name)->second);
    }
    r.OptionalNumber("model_mass_kg", c.model_mass_kg);
    r.OptionalNumber("model_wheel_inertia_kgm2", c.model_wheel_inertia_kgm2);
    r.OptionalNumber("model_wheel_radius_m", c.model_wheel_radius_m);
    r.String("model_surface", c.model_surface, BurckhardtPresetNames());
    r.Finish();
  }
}

// [reference]: the slip reference and the surface identifier's keys.
void ReadReference(SceneRead& s) {
  Scene& sc = s.sc;
  const std::string& file = s.file;
  std::map<std::string, Pos>& pos = s.pos;
  KeyReader& top = s.top;
  if (const toml::table* t = top.Table("reference")) {
    KeyReader r(*t, "reference.", file, pos);
    r.Enum("type", sc.run.reference.type, {"step", "ramp", "optimal", "identified"});
    r.Number("slip", sc.run.reference.slip);
    r.Number("ramp_time_s", sc.run.reference.ramp_time_s);
    SurfaceIdentifierDef& id = sc.run.reference.identifier;
    r.Number("memory_s", id.memory_s);
    r.Number("filter_s", id.filter_s);
    r.Number("min_speed_mps", id.min_speed_mps);
    r.Number("slip_min", id.slip_min);
    r.Number("slip_max", id.slip_max);
    r.Number("start_slip", id.start_slip);
    r.Number("slip_rate_ps", id.slip_rate_ps);
    r.Number("dither", id.dither);
    r.Number("dither_hz", id.dither_hz);
    r.Number("prior", id.prior);
    r.Number("flat_slope", id.flat_slope);
    r.Number("jump_error", id.jump_error);
    r.Number("rise_slope", id.rise_slope);
    r.Integer("jump_periods", id.jump_periods);
    r.Finish();
  }
}

// [sensors]: the ECU's sensors and estimators.
void ReadSensors(SceneRead& s) {
  Scene& sc = s.sc;
  const std::string& file = s.file;
  std::map<std::string, Pos>& pos = s.pos;
  KeyReader& top = s.top;
  if (const toml::table* t = top.Table("sensors")) {
    KeyReader r(*t, "sensors.", file, pos);
    SensorDef& d = sc.run.sensors;
    r.Boolean("oracle", d.oracle);
    r.Integer("wheel_teeth", d.wheel_teeth);
    r.Number("wheel_noise_radps", d.wheel_noise_radps);
    r.Number("wheel_resolution_radps", d.wheel_resolution_radps);
    r.Boolean("accelerometer", d.accelerometer);
    r.Number("accel_noise_mps2", d.accel_noise_mps2);
    r.Number("accel_bias_mps2", d.accel_bias_mps2);
    r.Number("accel_resolution_mps2", d.accel_resolution_mps2);
    r.Number("accel_bias_bound_mps2", d.accel_bias_bound_mps2);
    r.Number("accel_calibration_s", d.accel_calibration_s);
    r.Number("decel_uncertainty", d.decel_uncertainty);
    r.Number("accel_margin_mps2", d.accel_margin_mps2);
    r.Number("max_decel_mps2", d.max_decel_mps2);
    r.Number("max_accel_mps2", d.max_accel_mps2);
    r.Number("release_error", d.release_error);
    r.Number("release_max_s", d.release_max_s);
    r.Number("release_min_speed_mps", d.release_min_speed_mps);
    r.Number("release_gap_s", d.release_gap_s);
    if (sc.is_car()) {
      r.Number("yaw_rate_noise_radps", d.yaw_rate_noise_radps);
      r.Number("yaw_rate_bias_radps", d.yaw_rate_bias_radps);
    } else {
      for (const char* k : {"yaw_rate_noise_radps", "yaw_rate_bias_radps"}) {
        if (const toml::node* n = r.Get(k)) s.CarOnly(*n, r.Full(k));
      }
    }
    int seed = static_cast<int>(d.seed);
    r.Integer("seed", seed);
    d.seed = seed;
    r.Boolean("observer", d.observer);
    r.Number("observer_bandwidth_radps", d.observer_bandwidth_radps);
    r.Finish();
  }
}

// [disturbance]: the brake-torque ripple.
void ReadDisturbance(SceneRead& s) {
  Scene& sc = s.sc;
  const std::string& file = s.file;
  std::map<std::string, Pos>& pos = s.pos;
  KeyReader& top = s.top;
  if (const toml::table* t = top.Table("disturbance")) {
    KeyReader r(*t, "disturbance.", file, pos);
    DisturbanceDef& d = sc.disturbance();
    r.Number("brake_torque_bias_nm", d.bias_nm);
    r.Number("brake_torque_amplitude_nm", d.amplitude_nm);
    r.Number("brake_torque_frequency_hz", d.frequency_hz);
    r.Finish();
  }
}

// [metrics]: the lock detector.
void ReadMetrics(SceneRead& s) {
  Scene& sc = s.sc;
  const std::string& file = s.file;
  std::map<std::string, Pos>& pos = s.pos;
  KeyReader& top = s.top;
  if (const toml::table* t = top.Table("metrics")) {
    KeyReader r(*t, "metrics.", file, pos);
    r.Number("lock_min_speed_mps", sc.run.lock.min_speed_mps);
    r.Number("lock_min_duration_s", sc.run.lock.min_duration_s);
    r.Finish();
  }
}

// [sim]: the plant, steps, stop rule, trace and gravity.
void ReadSim(SceneRead& s) {
  Scene& sc = s.sc;
  const std::string& file = s.file;
  std::map<std::string, Pos>& pos = s.pos;
  KeyReader& top = s.top;
  if (const toml::table* t = top.Table("sim")) {
    KeyReader r(*t, "sim.", file, pos);
    std::string plant = PlantName(sc.plant);
    r.String("plant", plant, PlantNames());
    sc.plant = *ParsePlantName(plant);
    r.Number("physics_step_s", sc.physics_step_s);
    r.Number("control_period_s", sc.control_period_s);
    r.Integer("solver_iterations", sc.solver_iterations);
    r.Integer("wheel_substeps", sc.wheel_substeps);
    if (sc.is_car()) {
      r.Enum("analytic_car_step", sc.analytic_car_step,
             std::vector<std::string>(kCarStepSchemeNames.begin(), kCarStepSchemeNames.end()));
    } else if (const toml::node* n = r.Get("analytic_car_step")) {
      s.CarOnly(*n, r.Full("analytic_car_step"));
    }
    r.Number("stop_speed_mps", sc.run.stop_speed_mps);
    r.Number("max_time_s", sc.run.max_time_s);
    r.Number("output_period_s", sc.run.output_period_s);
    r.Number("metrics_end_speed_mps", sc.run.metrics_end_speed_mps);
    std::string trace_format = kTraceFormatNames[0];
    r.String("trace_format", trace_format,
             std::vector<std::string>(std::begin(kTraceFormatNames), std::end(kTraceFormatNames)));
    sc.trace_format = trace_format == kTraceFormatNames[1] ? TraceFormat::kNpy : TraceFormat::kCsv;
    r.Number("gravity_mps2", sc.gravity_mps2());
    r.Finish();
  }
}

// Range checks live in the factories (one source of truth); map their key back to a position.
void ValidateRead(SceneRead& s) {
  Scene& sc = s.sc;
  const std::string& file = s.file;
  std::map<std::string, Pos>& pos = s.pos;
  try {
    ValidateScene(sc);
    FillEcuModel(sc);  // from the validated vehicle and controller model
  } catch (const ConfigError& e) {
    // The factories name the exact key path (road.segments[1].c2); a key the file does not give
    // (its default is at fault) points at the nearest enclosing table that it does give.
    std::string key = e.key();
    if (auto blame = BlameTheSetInput(key, e.expected(), pos)) throw *blame;
    auto it = pos.find(key);
    if (it == pos.end()) {
      if (auto blame = BlameTheKeyThatWasSet(key, sc, pos)) throw *blame;
    }
    for (std::string parent = key; it == pos.end();) {
      const size_t cut = parent.find_last_of(".[");
      if (cut == std::string::npos) break;
      parent.resize(cut);
      it = pos.find(parent);
    }
    // Only the tire's own keys (c1, c2, c3) come without a section: they belong to road.
    if (key.find('.') == std::string::npos) key = "road." + key;
    if (it == pos.end()) throw SceneError(file, 1, 1, key, "expected " + e.expected());
    throw SceneError(it->second.file, it->second.line, it->second.column, key,
                     "expected " + e.expected());
  }
}

Scene ReadScene(const toml::table& root, const std::string& file) {
  SceneRead s(root, file);
  s.top.String("description", s.sc.description, {});
  ReadVehicle(s);
  ReadCarSections(s);
  ReadTire(s);
  ReadRoad(s);
  CheckTabulatedSurfaces(s);
  ReadBrake(s);
  ReadController(s);
  ReadReference(s);
  ReadSensors(s);
  ReadDisturbance(s);
  ReadMetrics(s);
  ReadSim(s);
  s.top.Finish();
  s.sc.run.gravity_mps2 = s.sc.gravity_mps2();
  ValidateRead(s);
  return std::move(s.sc);
}

}  // namespace

SceneError::SceneError(std::string file, int line, int column, std::string key,
                       const std::string& message)
    : std::runtime_error(file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " +
                         (key.empty() ? "" : key + ": ") + message),
      file_(std::move(file)),
      line_(line),
      column_(column),
      key_(std::move(key)),
      message_(message) {}

size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

Scene LoadSceneFromString(std::string_view toml_text, const std::string& source_name,
                          const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(toml_text, source_name);
  } catch (const toml::parse_error& e) {
    throw SceneError(source_name, static_cast<int>(e.source().begin.line),
                     static_cast<int>(e.source().begin.column), "",
                     "TOML syntax error: " + std::string(e.description()));
  }
  for (const std::string& o : overrides) ApplyOverride(root, o);
  return ReadScene(root, source_name);
}

std::string ReadSceneFile(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  // A symbolic-link loop or a folder without permission is not "no such file".
  if (ec && ec != std::errc::no_such_file_or_directory) {
    throw SceneError(path, 1, 1, "", "cannot open: " + ec.message());
  }
  if (!fs::exists(st)) {
    std::error_code lec;
    const bool dangling = fs::is_symlink(fs::symlink_status(path, lec));
    throw SceneError(path, 1, 1, "",
                     dangling ? "cannot open: a symbolic link to a missing file (" +
                                    fs::read_symlink(path, lec).string() + ")"
                              : std::string("cannot open: no such file"));
  }
  // Only regular files: a FIFO or /dev/zero would block or never end.
  if (!fs::is_regular_file(st)) throw SceneError(path, 1, 1, "", "not a regular file");
  if (std::filesystem::file_size(path, ec) > kMaxSceneFileBytes) {
    throw SceneError(path, 1, 1, "", "file larger than 16 MiB");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path, 1, 1, "", "cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Scene LoadScene(const std::string& path, const std::vector<std::string>& overrides) {
  return LoadSceneFromString(ReadSceneFile(path), path, overrides);
}

}  // namespace brakelab
