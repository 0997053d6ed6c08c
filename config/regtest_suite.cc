#include "brakelab/config/regtest_suite.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>

#include "brakelab/common/config_error.h"
#include "brakelab/config/key_reader.h"
#include "brakelab/config/registry.h"
#include "brakelab/config/scene_loader.h"

namespace brakelab {
namespace {

namespace fs = std::filesystem;
constexpr double kKmh = 1.0 / 3.6;  // m/s per km/h

// An array of strings (`set`, `no_lock_wheels`); each element's position is kept for messages.
std::vector<std::pair<std::string, Pos>> StringArray(KeyReader& r, std::string_view key) {
  std::vector<std::pair<std::string, Pos>> out;
  const toml::node* n = r.Get(key);
  if (!n) return out;
  const auto* a = n->as_array();
  if (!a) r.Fail(*n, r.Full(key), "expected an array of strings, got " + TypeName(*n));
  for (const toml::node& e : *a) {
    const auto* s = e.as_string();
    if (!s) r.Fail(e, r.Full(key), "expected an array of strings, found " + TypeName(e));
    out.emplace_back(s->get(), PosOf(e, r.file()));
  }
  return out;
}

// Loads a test's scene; a refused `set` entry is reported at its place in the suite file, any
// other refusal (the scene file's own) behind the test's `scene` key.
Scene LoadTestScene(const std::string& path, const std::vector<std::pair<std::string, Pos>>& sets,
                    const Pos& scene_pos, const std::string& key) {
  std::vector<std::string> overrides;
  for (const auto& s : sets) overrides.push_back(s.first);
  try {
    return LoadScene(path, overrides);
  } catch (const SceneError& e) {
    for (size_t j = 0; j < sets.size(); ++j) {
      if (e.file() == "--set " + sets[j].first) {
        const Pos& p = sets[j].second;
        throw SceneError(p.file, p.line, p.column, e.key(), e.message() + " (set in " + key + ")");
      }
    }
    throw SceneError(scene_pos.file, scene_pos.line, scene_pos.column, key + ".scene",
                     std::string(e.what()));
  }
}

}  // namespace

Scene AbsStopScene(Scene scene, const RegtestCase& t) {
  if (t.procedure != RegtestProcedure::kAdhesionUtilisation) return scene;
  const AdhesionProcedure& a = t.adhesion;
  scene.initial_speed_mps() = a.abs_start_kmh * kKmh;
  scene.run.stop_speed_mps = std::min(scene.run.stop_speed_mps, 0.9 * a.abs_to_kmh * kKmh);
  scene.run.max_time_s = std::max(scene.run.max_time_s, 120.0);
  return scene;
}

Scene AxleStopScene(Scene scene, const RegtestCase& t, int axle, double torque_nm) {
  const AdhesionProcedure& a = t.adhesion;
  scene.initial_speed_mps() = a.axle_start_kmh * kKmh;
  scene.run.stop_speed_mps = std::min(scene.run.stop_speed_mps, 0.9 * a.axle_to_kmh * kKmh);
  scene.run.max_time_s = std::max(scene.run.max_time_s, 120.0);
  scene.controller.type = "constant";
  if (torque_nm > 0) scene.brake.rate_limit_nmps = torque_nm / a.axle_apply_time_s;
  ConstantParams& p = scene.controller.MutableParams<ConstantParams>("constant");
  if (scene.is_car()) {
    p.torque_nm = axle == 0 ? torque_nm : 0.0;
    p.rear_torque_nm = axle == 0 ? 0.0 : torque_nm;
  } else {
    p.torque_nm = torque_nm;
    p.rear_torque_nm.reset();
  }
  return scene;
}

namespace {
// The open-loop steering of a handling manoeuvre over max_time_s, the brakes never coming on.
void SteerWithoutBraking(Scene& scene, double max_time_s) {
  scene.driver.type = DriverType::kOpenLoop;
  scene.run.max_time_s = max_time_s;
  scene.brake_start.start_s = max_time_s + 1.0;
  scene.brake_start.condition = BrakeStartCondition::kTime;
}
}  // namespace

Scene SineWithDwellScene(Scene scene, const RegtestCase& t, double amplitude_deg, int direction) {
  const SineWithDwellProcedure& p = t.sine_with_dwell;
  scene.initial_speed_mps() = p.speed_kmh * kKmh;
  scene.steering.type = SteeringType::kSineWithDwell;
  scene.steering.angle_deg = direction * amplitude_deg / scene.steering.ratio;
  scene.steering.start_s = p.coast_s;
  scene.steering.frequency_hz = p.frequency_hz;
  scene.steering.dwell_s = p.dwell_s;
  scene.powertrain.drive = DriveAxle::kNone;  // S7.9.2: the throttle released: coasting
  SteerWithoutBraking(scene, SineWithDwellEnd(scene.steering) + p.after_cos_s);
  return scene;
}

namespace {
// The powertrain holds the scene's initial speed (the rear axle unless the scene drives one)
// while the driver steers and the brakes stay off.
void DriveWithoutBraking(Scene& scene, double max_time_s) {
  if (scene.powertrain.drive == DriveAxle::kNone) scene.powertrain.drive = DriveAxle::kRear;
  scene.powertrain.target_speed_mps = scene.initial_speed_mps();
  SteerWithoutBraking(scene, max_time_s);
}
}  // namespace

SineWithDwellProcedure SteerReadingOf(const RegtestCase& t, double gravity_mps2) {
  SineWithDwellProcedure p = t.sine_with_dwell;
  if (t.procedure == RegtestProcedure::kStepSteer) {
    p.speed_kmh = t.step_steer.speed_kmh;
    p.sis_target_g = t.step_steer.lateral_accel_mps2 / gravity_mps2;
    p.sis_fit_max_g = std::max(p.sis_fit_max_g, 1.25 * p.sis_target_g);
  }
  return p;
}

Scene StepSteerScene(Scene scene, const RegtestCase& t, double amplitude_deg, int direction) {
  const StepSteerProcedure& p = t.step_steer;
  scene.initial_speed_mps() = p.speed_kmh * kKmh;
  scene.steering.type = SteeringType::kRamp;
  scene.steering.angle_deg = direction * amplitude_deg / scene.steering.ratio;
  scene.steering.start_s = p.run_in_s;
  scene.steering.ramp_time_s = p.steer_time_s;
  DriveWithoutBraking(scene, p.run_in_s + p.steer_time_s + p.hold_s);
  return scene;
}

Scene SlowlyIncreasingSteerScene(Scene scene, const RegtestCase& t, int direction) {
  const SineWithDwellProcedure p = SteerReadingOf(t, scene.car.gravity_mps2);
  const double kLastDeg = p.min_last_deg;  // the series' own end: the steer covers every run
  scene.initial_speed_mps() = p.speed_kmh * kKmh;
  scene.steering.type = SteeringType::kRamp;
  scene.steering.angle_deg = direction * kLastDeg / scene.steering.ratio;
  scene.steering.start_s = p.coast_s;
  scene.steering.ramp_time_s = kLastDeg / p.sis_rate_degps;
  DriveWithoutBraking(scene, p.coast_s + scene.steering.ramp_time_s);
  return scene;
}

bool LooksLikeRegtestSuite(const std::string& path) {
  try {
    const toml::table t = toml::parse(ReadSceneFile(path), path);
    return t.contains("tests") && !t.contains("base");
  } catch (...) {
    return false;
  }
}

std::string ResolveSuitePath(const std::string& suite) {
  std::error_code ec;
  if (fs::is_regular_file(suite, ec)) return suite;
  const std::string file = "regtests/" + suite + ".toml";
  std::vector<fs::path> candidates = {fs::path("scenes") / file};
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    // The build folder inside the source tree (build/brakelab), and <prefix>/share/brakelab.
    for (fs::path dir = self.parent_path(); !dir.empty() && dir != dir.root_path();
         dir = dir.parent_path()) {
      candidates.push_back(dir / "scenes" / file);
      candidates.push_back(dir / "share" / "brakelab" / "scenes" / file);
    }
  }
  for (const fs::path& p : candidates) {
    if (fs::is_regular_file(p, ec)) return p.string();
  }
  return suite;  // LoadRegtestSuite refuses it, naming it
}

RegtestSuite LoadRegtestSuite(const std::string& path) {
  const std::string text = ReadSceneFile(path);
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw SceneError(path, static_cast<int>(b.line), static_cast<int>(b.column), "(syntax)",
                     std::string(e.description()));
  }
  std::map<std::string, Pos> positions;
  KeyReader top(root, "", path, positions);
  RegtestSuite suite;
  suite.source = path;
  top.String("description", suite.description, {});
  const auto common = StringArray(top, "set");
  const toml::node* tests = top.Get("tests");
  top.Finish();
  if (!tests || !tests->as_array() || tests->as_array()->empty()) {
    throw SceneError(path, tests ? PosOf(*tests, path).line : 1,
                     tests ? PosOf(*tests, path).column : 1, "tests",
                     "expected an array of tables [[tests]] with at least one test");
  }
  const fs::path folder = fs::path(path).parent_path();
  int index = 0;
  for (const toml::node& node : *tests->as_array()) {
    const std::string key = "tests[" + std::to_string(index++) + "]";
    const auto* table = node.as_table();
    if (!table) {
      const Pos p = PosOf(node, path);
      throw SceneError(p.file, p.line, p.column, key, "expected a table, got " + TypeName(node));
    }
    KeyReader r(*table, key + ".", path, positions);
    RegtestCase t;
    r.String("name", t.name, {});
    const toml::node* name_node = r.Get("name");
    if (t.name.empty() ||
        t.name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_-") != std::string::npos) {
      const Pos p = name_node ? PosOf(*name_node, path) : PosOf(*table, path);
      throw SceneError(p.file, p.line, p.column, key + ".name",
                       "expected a name of a-z, 0-9, _ and - (a folder name)");
    }
    for (const RegtestCase& other : suite.tests) {
      if (other.name == t.name) {
        const Pos p = PosOf(*name_node, path);
        throw SceneError(p.file, p.line, p.column, key + ".name",
                         "expected a name no other test has, got '" + t.name + "' again");
      }
    }
    r.String("regulation", t.regulation, {});
    std::string scene;
    r.String("scene", scene, {});
    const toml::node* scene_node = r.Get("scene");
    if (!scene_node) {
      const Pos p = PosOf(*table, path);
      throw SceneError(p.file, p.line, p.column, key + ".scene",
                       "expected the scene file (relative to the suite's folder)");
    }
    t.scene_path = (fs::path(scene).is_absolute() ? fs::path(scene) : folder / scene)
                       .lexically_normal()
                       .string();
    std::string procedure = kRegtestProcedureNames[0];
    const std::vector<std::string> procedures(std::begin(kRegtestProcedureNames),
                                              std::end(kRegtestProcedureNames));
    r.String("procedure", procedure, procedures);
    t.procedure = static_cast<RegtestProcedure>(
        std::find(procedures.begin(), procedures.end(), procedure) - procedures.begin());
    const bool sine_with_dwell = t.procedure == RegtestProcedure::kSineWithDwell;
    const bool step_steer = t.procedure == RegtestProcedure::kStepSteer;
    r.Boolean("esc_off", t.esc_off);
    std::vector<std::pair<std::string, Pos>> sets = common;
    for (auto& s : StringArray(r, "set")) sets.push_back(std::move(s));
    for (const auto& s : sets) t.overrides.push_back(s.first);
    const auto wheels = StringArray(r, "no_lock_wheels");
    const auto strategies = StringArray(r, "strategies");
    auto positive = [&](std::string_view k, std::optional<double>& out) {
      r.OptionalNumber(k, out);
      if (out && !(std::isfinite(*out) && *out > 0)) {
        const Pos p = PosOf(*r.Get(k), path);
        throw SceneError(p.file, p.line, p.column, r.Full(k), "expected a finite number > 0");
      }
    };
    positive("max_stopping_distance_m", t.criteria.max_stopping_distance_m);
    positive("max_abs_lateral_offset_m", t.criteria.max_abs_lateral_offset_m);
    positive("min_adhesion_utilisation", t.criteria.min_adhesion_utilisation);
    positive("max_yaw_rate_response_time_s", t.step_criteria.max_yaw_rate_response_time_s);
    positive("max_yaw_rate_overshoot_pct", t.step_criteria.max_yaw_rate_overshoot_pct);
    positive("max_lateral_accel_response_time_s",
             t.step_criteria.max_lateral_accel_response_time_s);
    r.Finish();

    const Pos scene_pos = PosOf(*scene_node, path);
    const Scene loaded = LoadTestScene(t.scene_path, sets, scene_pos, key);
    const std::vector<std::string> names = loaded.WheelNames();
    for (const auto& [w, p] : wheels) {
      if (w == "all") {
        t.criteria.no_lock_wheels = names;
        continue;
      }
      if (std::find(names.begin(), names.end(), w) == names.end()) {
        std::string list = "all";
        for (const std::string& n : names) list += ", " + n;
        throw SceneError(p.file, p.line, p.column, key + ".no_lock_wheels",
                         "expected one of " + list + " (the scene's " +
                             VehicleTypeName(loaded.vehicle_type) + "), got '" + w + "'");
      }
      if (std::find(t.criteria.no_lock_wheels.begin(), t.criteria.no_lock_wheels.end(), w) ==
          t.criteria.no_lock_wheels.end()) {
        t.criteria.no_lock_wheels.push_back(w);
      }
    }
    for (const auto& [name, p] : strategies) {
      if (!loaded.is_car()) {
        throw SceneError(
            p.file, p.line, p.column, key + ".strategies",
            "expected a car scene (vehicle.type = \"car\"): abs.strategy is the car's");
      }
      auto with = sets;
      with.emplace_back("abs.strategy=\"" + name + "\"", p);
      LoadTestScene(t.scene_path, with, scene_pos, key);
      t.strategies.push_back(name);
    }
    const bool adhesion = t.procedure == RegtestProcedure::kAdhesionUtilisation;
    if (t.esc_off && !sine_with_dwell) {
      const Pos p = PosOf(*r.Get("esc_off"), path);
      throw SceneError(p.file, p.line, p.column, key + ".esc_off",
                       "expected procedure = \"sine_with_dwell\" for esc_off");
    }
    if (t.criteria.min_adhesion_utilisation && !adhesion) {
      const Pos p = PosOf(*r.Get("min_adhesion_utilisation"), path);
      throw SceneError(p.file, p.line, p.column, key + ".min_adhesion_utilisation",
                       "expected procedure = \"adhesion_utilisation\" for this criterion");
    }
    const bool step_criteria = t.step_criteria.max_yaw_rate_response_time_s ||
                               t.step_criteria.max_yaw_rate_overshoot_pct ||
                               t.step_criteria.max_lateral_accel_response_time_s;
    if (step_criteria && !step_steer) {
      for (const char* k : {"max_yaw_rate_response_time_s", "max_yaw_rate_overshoot_pct",
                            "max_lateral_accel_response_time_s"}) {
        if (const toml::node* n = r.Get(k)) {
          const Pos p = PosOf(*n, path);
          throw SceneError(p.file, p.line, p.column, key + "." + k,
                           "expected procedure = \"step_steer\" for this criterion");
        }
      }
    }
    if ((sine_with_dwell || step_steer) &&
        (!t.criteria.no_lock_wheels.empty() || t.criteria.max_stopping_distance_m ||
         t.criteria.max_abs_lateral_offset_m)) {
      for (const char* k :
           {"no_lock_wheels", "max_stopping_distance_m", "max_abs_lateral_offset_m"}) {
        if (const toml::node* n = r.Get(k)) {
          const Pos p = PosOf(*n, path);
          throw SceneError(p.file, p.line, p.column, key + "." + k,
                           "expected a braking procedure (stop or adhesion_utilisation) for this "
                           "criterion: the " +
                               procedure + " procedure brakes nothing");
        }
      }
    }
    if (step_steer && !step_criteria) {
      const Pos p = PosOf(*table, path);
      throw SceneError(p.file, p.line, p.column, key,
                       "expected at least one criterion: max_yaw_rate_response_time_s, "
                       "max_yaw_rate_overshoot_pct, max_lateral_accel_response_time_s");
    }
    if (!sine_with_dwell && !step_steer && t.criteria.no_lock_wheels.empty() &&
        !t.criteria.max_stopping_distance_m && !t.criteria.max_abs_lateral_offset_m &&
        !t.criteria.min_adhesion_utilisation) {
      const Pos p = PosOf(*table, path);
      throw SceneError(p.file, p.line, p.column, key,
                       "expected at least one criterion: no_lock_wheels, max_stopping_distance_m, "
                       "max_abs_lateral_offset_m, min_adhesion_utilisation");
    }
    if (sine_with_dwell || step_steer) {
      // FMVSS 126 and ISO 7401 are the car's; the sine with dwell's criteria are the standard's
      // own (the yaw-rate ratios and the displacement), checked on every run of the series.
      if (!loaded.is_car()) {
        throw SceneError(scene_pos.file, scene_pos.line, scene_pos.column, key + ".scene",
                         std::string("expected a car scene (vehicle.type = \"car\") for the ") +
                             (step_steer ? "step steer" : "sine with dwell"));
      }
      try {
        ValidateSineWithDwellProcedure(t.sine_with_dwell);
        ValidateStepSteerProcedure(t.step_steer);
        ValidateScene(sine_with_dwell ? SineWithDwellScene(loaded, t, 270.0, 1)
                                      : StepSteerScene(loaded, t, 90.0, 1));
        ValidateScene(SlowlyIncreasingSteerScene(loaded, t, 1));
        if (t.esc_off) {
          Scene off = loaded;
          off.esc.enabled = false;
          ValidateScene(off);
        }
      } catch (const ConfigError& e) {
        throw SceneError(scene_pos.file, scene_pos.line, scene_pos.column, key + ".scene",
                         std::string("the procedure's runs: ") + e.what());
      }
    }
    if (adhesion) {
      // The annex's speeds must lie inside the run: checked once here so no search starts
      // from a scene the procedure cannot time.
      try {
        ValidateScene(AbsStopScene(loaded, t));
        ValidateScene(AxleStopScene(loaded, t, 0, loaded.brake.max_torque_nm));
      } catch (const ConfigError& e) {
        throw SceneError(scene_pos.file, scene_pos.line, scene_pos.column, key + ".scene",
                         std::string("the adhesion procedure's runs: ") + e.what());
      }
    }
    suite.tests.push_back(std::move(t));
  }
  return suite;
}

}  // namespace brakelab
