#include "brakelab/config/scene.h"

#include <cmath>
#include <cstdio>
#include <iterator>
#include <numbers>

#include "brakelab/common/config_error.h"
#include "brakelab/config/registry.h"
#include "brakelab/controller/basic_controllers.h"
#include "brakelab/plugin/bullet_car_plant.h"
#include "brakelab/plugin/bullet_plant.h"
#include "brakelab/vehicle/analytic_plant.h"
#include "brakelab/vehicle/body_modes.h"
#include "brakelab/vehicle/double_track_plant.h"

namespace brakelab {

namespace {

// Whether `value` is one of PlantKind's enumerators. The switch has no default, so a kind added
// to the enum without a case here is flagged by -Wswitch; given its case, it fails the first
// static_assert below until kPlantNames has its row.
constexpr bool IsPlantKind(size_t value) {
  switch (static_cast<PlantKind>(value)) {
    case PlantKind::kBullet:
    case PlantKind::kAnalytic:
      return true;
  }
  return false;
}
constexpr bool RowsInEnumOrder() {
  for (size_t i = 0; i < std::size(kPlantNames); ++i) {
    if (kPlantNames[i].kind != static_cast<PlantKind>(i)) return false;
  }
  return true;
}
static_assert(!IsPlantKind(std::size(kPlantNames)), "kPlantNames: a PlantKind has no row");
// PlantName indexes the table by kind.
static_assert(RowsInEnumOrder(), "kPlantNames: one row per PlantKind, in the enum's order");

}  // namespace

const char* PlantName(PlantKind kind) { return kPlantNames[static_cast<size_t>(kind)].name; }

std::optional<PlantKind> ParsePlantName(std::string_view name) {
  for (const PlantNaming& p : kPlantNames) {
    if (name == p.name) return p.kind;
  }
  return std::nullopt;
}

std::vector<std::string> PlantNames() {
  std::vector<std::string> names;
  for (const PlantNaming& p : kPlantNames) names.emplace_back(p.name);
  return names;
}

std::string PlantNamesText() {
  std::string text;
  for (size_t i = 0; i < std::size(kPlantNames); ++i) {
    if (i > 0) text += i + 1 == std::size(kPlantNames) ? " or " : ", ";
    text += kPlantNames[i].name;
  }
  return text;
}

ControllerSpec::ControllerSpec() {
  for (const ControllerType& t : ControllerTypes()) params.emplace(t.name, t.defaults());
}

Road BuildRoad(const Scene& scene) {
  const TireModelType* model = FindTireModelType(scene.tire_model);
  if (!model) throw ConfigError("tire.model", "a registered tire model");
  std::vector<RoadSegment> segments;
  for (size_t i = 0; i < scene.road.size(); ++i) {
    const SurfaceSpec& s = scene.road[i];
    std::shared_ptr<const TireModel> tire;
    try {
      tire = model->build(s, scene.theta);
    } catch (const ConfigError& e) {
      // A segment's own key gets the segment's path: road.segments[1].c2, not road.c2.
      const std::string& key = e.key();
      if (scene.road_has_segments && key.rfind("road.", 0) == 0) {
        throw ConfigError("road.segments[" + std::to_string(i) + "]." + key.substr(5),
                          e.expected());
      }
      throw;
    }
    segments.push_back({s.start_m, std::move(tire)});
  }
  Road road(std::move(segments));
  for (const PatchSpec& p : scene.patches) {
    RoadPatch patch = p.bounds;
    try {
      patch.tire = model->build(p.surface, scene.theta);
    } catch (const ConfigError& e) {
      const std::string& key = e.key();
      if (key.rfind("road.", 0) == 0 && p.key.rfind("road.patches", 0) == 0) {
        throw ConfigError(p.key + "." + key.substr(5), e.expected());
      }
      throw ConfigError(p.key, e.expected());
    }
    road.AddPatch(std::move(patch), p.key);
  }
  return road;
}

Scene WithController(const Scene& scene, const std::string& name) {
  Scene out = scene;
  for (const ControllerType& t : ControllerTypes()) {
    if (t.name == name) {
      out.controller.type = name;
      return out;
    }
    for (const ControllerVariant& v : t.variants) {
      if (v.name == name) {
        out.controller.type = t.name;
        v.select(out.controller.params.find(t.name)->second);
        return out;
      }
    }
    if (!t.compare_prefix.empty() && name.size() > t.compare_prefix.size() &&
        name.compare(0, t.compare_prefix.size(), t.compare_prefix) == 0) {
      out.controller.type = t.name;
      t.select_argument(out.controller.params.find(t.name)->second,
                        name.substr(t.compare_prefix.size()));
      return out;
    }
  }
  std::string names;
  for (const auto& n : CompareNames()) names += (names.empty() ? "" : ", ") + n;
  for (const auto& n : CompareNamePatterns()) names += (names.empty() ? "" : ", ") + n;
  throw ConfigError("--controllers", "names among " + names);
}

NominalModel BuildNominalModel(const Scene& scene, int wheel) {
  const ControllerSpec& c = scene.controller;
  NominalModel m;
  if (scene.is_car()) {
    // Each wheel's controller sees its own quarter of the car: the mass whose weight is the
    // wheel's static load (docs/design.md §9), the wheel's J and R.
    const CarDef& car = scene.car;
    const CarMassProperties p = DeriveMassProperties(car);
    m.mass_kg = c.model_mass_kg.value_or(p.static_fz_n.at(wheel) / car.gravity_mps2);
    m.wheel_inertia_kgm2 = c.model_wheel_inertia_kgm2.value_or(car.wheel_inertia_kgm2);
    m.wheel_radius_m = c.model_wheel_radius_m.value_or(car.wheel_radius_m);
    m.normal_load_n = m.mass_kg * car.gravity_mps2;
    m.slip_speed_floor_mps = car.slip_speed_floor_mps;
  } else {
    m.mass_kg = c.model_mass_kg.value_or(scene.vehicle.mass_kg);
    m.wheel_inertia_kgm2 = c.model_wheel_inertia_kgm2.value_or(scene.vehicle.wheel_inertia_kgm2);
    m.wheel_radius_m = c.model_wheel_radius_m.value_or(scene.vehicle.wheel_radius_m);
    m.normal_load_n = m.mass_kg * scene.vehicle.gravity_mps2;
    m.slip_speed_floor_mps = scene.vehicle.slip_speed_floor_mps;
  }
  const auto preset = BurckhardtPreset(c.model_surface);
  if (!preset) throw ConfigError("controller.model_surface", "a surface preset name");
  BurckhardtDef def;
  def.c = *preset;
  auto tire = std::make_shared<BurckhardtTire>(def);
  m.mu = [tire](double slip) { return tire->Mu(slip); };
  m.mu_slope = [tire](double slip) { return tire->MuSlope(slip); };
  return m;
}

std::unique_ptr<ControlLoop> BuildControlLoop(const Scene& scene,
                                              std::unique_ptr<BrakeController> controller,
                                              int wheel) {
  ControlLoopDef def;
  def.control_period_s = scene.control_period_s;
  def.physics_step_s = scene.physics_step_s;
  def.actuator = scene.brake;
  def.rear_axle = scene.is_car() && (wheel == kRearLeft || wheel == kRearRight);
  def.wheel_inertia_kgm2 = BuildNominalModel(scene, wheel).wheel_inertia_kgm2;
  return std::make_unique<ControlLoop>(std::move(controller), def);
}

std::unique_ptr<BrakeController> BuildController(const Scene& scene, int wheel) {
  const ControllerSpec& c = scene.controller;
  const ControllerType* type = FindControllerType(c.type);
  if (!type) {
    std::string names;
    for (const auto& n : ControllerTypeNames()) names += (names.empty() ? "" : ", ") + n;
    throw ConfigError("controller.type", "one of " + names);
  }
  return type->build(c.params.find(type->name)->second, scene, wheel);
}

std::unique_ptr<ControlLoop> BuildControlLoop(const Scene& scene, int wheel) {
  return BuildControlLoop(scene, BuildController(scene, wheel), wheel);
}

std::unique_ptr<CarPlant> BuildCarPlant(const Scene& scene) {
  if (scene.plant == PlantKind::kAnalytic) {
    if (scene.analytic_car_step != CarStepScheme::kFixed) {
      // The exponential scheme or RK4 over each physics step, divided as the state needs
      // (docs/design.md §9, "Step control in the analytic car").
      return std::make_unique<DoubleTrackPlant>(scene.car, BuildRoad(scene), scene.physics_step_s,
                                                LoadTransferSolve::kFixedPoint,
                                                scene.analytic_car_step);
    }
    // The fine reference integrates everything at the wheel substep, as the Bullet car steps its
    // stiff wheel loop, with the run loop at physics_step_s.
    return std::make_unique<SubsteppedCarPlant>(
        std::make_unique<DoubleTrackPlant>(scene.car, BuildRoad(scene),
                                           scene.physics_step_s / scene.wheel_substeps),
        scene.wheel_substeps);
  }
  BulletCarWorldDef w;
  w.physics_step_s = scene.physics_step_s;
  w.wheel_substeps = scene.wheel_substeps;
  w.solver_iterations = scene.solver_iterations;
  return std::make_unique<BulletCarPlant>(scene.car, BuildRoad(scene), w);
}

BurckhardtCoefficients SurfaceCoefficients(const SurfaceSpec& s) {
  if (s.has_coefficients) return s.coefficients;
  const auto preset = BurckhardtPreset(s.preset);
  if (!preset) throw ConfigError("road.surface", "a surface preset name");
  return *preset;
}

std::string SurfaceLabel(const SurfaceSpec& s) { return s.has_coefficients ? "custom" : s.preset; }

void FillEcuModel(Scene& scene) {
  const int wheels = scene.wheel_count();
  SurfaceIdentifierDef& id = scene.run.reference.identifier;
  id.normal_load_n.clear();
  // The ECU's nominal vehicle for its speed estimator: each wheel's nominal load, their sum as
  // the mass, and the wheel centres from the CG.
  SensorDef& ecu = scene.run.sensors;
  ecu.normal_load_n.clear();
  ecu.wheel_x_m.assign(wheels, 0.0);
  ecu.wheel_y_m.assign(wheels, 0.0);
  id.load_transfer = WheelLoadDef{};
  id.wheel_teeth = ecu.oracle ? 0 : ecu.wheel_teeth;
  if (scene.is_car()) {
    const CarMassProperties p = DeriveMassProperties(scene.car);
    for (int i = 0; i < wheels; ++i) {
      ecu.wheel_x_m[i] = p.hub_x_m[i];
      ecu.wheel_y_m[i] = p.hub_y_m[i];
    }
    // The identifier's wheel loads follow the car's pitch (controller/wheel_load_estimator.h):
    // the moment (m h + 4 J/R) d over the wheelbase, half per wheel, through the pitch mode.
    const BodyModes modes = ComputeBodyModes(scene.car);
    const double per_wheel = modes.pitch_moment_per_decel_kgm / (2.0 * scene.car.wheelbase_m);
    for (int i = 0; i < wheels; ++i) {
      id.load_transfer.transfer_n_per_mps2.push_back(IsFrontWheel(i) ? per_wheel : -per_wheel);
    }
    id.load_transfer.pitch_frequency_hz = modes.pitch.natural_frequency_hz;
    id.load_transfer.pitch_damping_ratio = modes.pitch.damping_ratio;
    const CornerImpedance corner =
        CornerImpedanceAt(scene.car, 2.0 * std::numbers::pi * modes.pitch.natural_frequency_hz);
    id.load_transfer.damper_lead_s = corner.damping_nspm / corner.stiffness_npm;
  }
  double load = 0.0;
  for (int i = 0; i < wheels; ++i) {
    const NominalModel m = BuildNominalModel(scene, i);
    if (i == 0) {
      id.wheel_inertia_kgm2 = m.wheel_inertia_kgm2;
      id.wheel_radius_m = m.wheel_radius_m;
      id.slip_speed_floor_mps = m.slip_speed_floor_mps;
      scene.run.sensors.wheel_radius_m = m.wheel_radius_m;
      scene.run.sensors.wheel_inertia_kgm2 = m.wheel_inertia_kgm2;
    }
    id.normal_load_n.push_back(m.normal_load_n);
    ecu.normal_load_n.push_back(m.normal_load_n);
    load += m.normal_load_n;
  }
  ecu.mass_kg = load / scene.gravity_mps2();
  id.load_transfer.mass_kg = ecu.mass_kg;
}

std::vector<std::string> Scene::WheelNames() const {
  if (!is_car()) return {"wheel"};
  return {kCarWheelNames.begin(), kCarWheelNames.end()};
}

const char* VehicleTypeName(VehicleType type) {
  return type == VehicleType::kCar ? "car" : "quarter_car";
}

std::unique_ptr<Plant> BuildPlant(const Scene& scene) {
  QuarterCarDef car = scene.vehicle;
  if (scene.plant == PlantKind::kAnalytic) {
    // As the car's (BuildCarPlant): the reference integrates at the wheel substep.
    auto plant = std::make_unique<AnalyticPlant>(car, BuildRoad(scene),
                                                 scene.physics_step_s / scene.wheel_substeps);
    if (scene.wheel_substeps == 1) return plant;
    return std::make_unique<SubsteppedPlant>(std::move(plant), scene.wheel_substeps);
  }
  BulletWorldDef w;
  w.physics_step_s = scene.physics_step_s;
  w.solver_iterations = scene.solver_iterations;
  w.wheel_substeps = scene.wheel_substeps;
  return std::make_unique<BulletPlant>(car, BuildRoad(scene), w);
}

namespace {

// %g without its exponent's padding: 1e9, not 1e+09.
std::string Short(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  std::string s = buf;
  if (const size_t e = s.find("e+"); e != std::string::npos) {
    const size_t digits = s.find_first_not_of('0', e + 2);
    s = s.substr(0, e + 1) + (digits == std::string::npos ? "0" : s.substr(digits));
  }
  return s;
}

// Refuses |x| > max with the bound and its reason (scenes/README.md, "Bounds"); NaN was
// refused before by the factory's own finiteness check.
void RequireAtMost(double x, double max, const std::string& key, const std::string& what,
                   const std::string& unit) {
  if (!(std::abs(x) <= max)) {
    throw ConfigError(key, what + " of at most " + Short(max) + (unit.empty() ? "" : " ") + unit +
                               " (scenes/README.md, Bounds), got " + Short(x));
  }
}

}  // namespace

void ValidateScene(const Scene& scene) {
  const bool car = scene.is_car();
  // The step first: the other periods are checked as multiples of it, so a step of 10 s must be
  // blamed on the step, not on the control period that it no longer divides.
  if (car) {
    ValidateBulletCarWorldDef(
        {scene.physics_step_s, scene.wheel_substeps, scene.solver_iterations});
  } else {
    ValidateBulletWorldDef({scene.physics_step_s, scene.solver_iterations, scene.wheel_substeps});
  }
  RequirePositive(scene.run.max_time_s, "sim.max_time_s");
  const double steps = scene.run.max_time_s / scene.physics_step_s * scene.wheel_substeps;
  if (!(steps <= kMaxPhysicsSteps)) {
    throw ConfigError(
        "sim.physics_step_s",
        "at most " + Short(kMaxPhysicsSteps) +
            " physics steps per run (sim.max_time_s / sim.physics_step_s = " + Short(steps) + ")");
  }
  if (car) {
    ValidateCarDef(scene.car);
    ValidateSteeringDef(scene.steering, scene.control_period_s);
    ValidateDriverDef(scene.driver);
    ValidateAxleStrategyDef(scene.strategy);
    ValidatePowertrainDef(scene.powertrain);
    ValidateBrakeStartDef(scene.brake_start);
    ValidateEscDef(scene.esc);
    // The steady turn's radius from its lateral acceleration needs the target speed.
    (void)Driver(scene.driver, scene.steering, scene.car.wheelbase_m,
                 TargetSpeedMps(scene.powertrain, scene.car));
    RequireAtMost(TargetSpeedMps(scene.powertrain, scene.car), kMaxSpeedMps,
                  "powertrain.target_speed_mps", "a speed", "m/s");
  } else {
    ValidateQuarterCarDef(scene.vehicle);
  }
  const double mass_kg = car ? scene.car.mass_kg : scene.vehicle.mass_kg;
  const double v0_mps = scene.initial_speed_mps();
  const double gravity_mps2 = scene.gravity_mps2();
  RequireAtMost(mass_kg, car ? kMaxCarMassKg : kMaxMassKg, "vehicle.mass_kg", "a mass", "kg");
  RequireAtMost(v0_mps, kMaxSpeedMps, "vehicle.initial_speed_mps", "a speed", "m/s");
  RequireAtMost(gravity_mps2, kMaxGravityMps2, "sim.gravity_mps2", "a gravity", "m/s²");
  RequirePositive(scene.theta, "tire.theta");
  RequireAtMost(scene.theta, kMaxTheta, "tire.theta", "a friction scale θ", "");
  RequireAtMost(scene.brake.max_torque_nm, kMaxTorqueNm, "brake.max_torque_nm", "a torque", "N·m");
  const ConstantParams& constant = scene.controller.Params<ConstantParams>("constant");
  RequireAtMost(constant.torque_nm, kMaxTorqueNm, "controller.torque_nm", "a torque", "N·m");
  RequireAtMost(constant.rear_torque_nm.value_or(0.0), kMaxTorqueNm, "controller.rear_torque_nm",
                "a torque", "N·m");
  RequireAtMost(scene.controller.Params<RampBrakeDef>("ramp").torque_nm, kMaxTorqueNm,
                "controller.torque_nm", "a torque", "N·m");
  const DisturbanceDef& dist = scene.disturbance();
  RequireAtMost(dist.bias_nm, kMaxTorqueNm, "disturbance.brake_torque_bias_nm", "a torque", "N·m");
  RequireAtMost(dist.amplitude_nm, kMaxTorqueNm, "disturbance.brake_torque_amplitude_nm",
                "a torque", "N·m");
  // A run must end: the stop speed has a finite floor (scenes/README.md, "Edge cases").
  if (!(scene.run.stop_speed_mps >= kMinStopSpeedMps) || !std::isfinite(scene.run.stop_speed_mps)) {
    throw ConfigError("sim.stop_speed_mps", "a finite stop speed of at least " +
                                                Short(kMinStopSpeedMps) +
                                                " m/s (a run must end; scenes/README.md)");
  }
  // A scene that starts at or below the stop speed has nothing to brake: refused rather than
  // reported as a stop at t = 0 (scenes/README.md, "Edge cases").
  if (!(v0_mps > scene.run.stop_speed_mps)) {
    throw ConfigError("vehicle.initial_speed_mps", "a speed above sim.stop_speed_mps (" +
                                                       Short(scene.run.stop_speed_mps) +
                                                       " m/s): the scene starts stopped");
  }
  const Road road = BuildRoad(scene);
  if (car) {
    for (int i = 0; i < kCarWheels; ++i) BuildControlLoop(scene, i);
  } else {
    BuildControlLoop(scene);
  }
  ValidateRunDef(scene.run, scene.physics_step_s);
  if (car) {
    // The wheel loop runs at the wheel substep on both car plants; the heaviest wheel is stiffest.
    const CarMassProperties p = DeriveMassProperties(scene.car);
    double fz = 0.0;
    for (double f : p.static_fz_n) fz = std::max(fz, f);
    ValidateStepStability(fz, scene.car.wheel_inertia_kgm2, scene.car.wheel_radius_m,
                          scene.car.slip_speed_floor_mps, road,
                          scene.physics_step_s / scene.wheel_substeps);
  } else {
    const QuarterCarDef& v = scene.vehicle;
    ValidateStepStability(v.mass_kg * v.gravity_mps2, v.wheel_inertia_kgm2, v.wheel_radius_m,
                          v.slip_speed_floor_mps, road,
                          scene.physics_step_s / scene.wheel_substeps);
  }
}

}  // namespace brakelab
