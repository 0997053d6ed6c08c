// A braking scene: everything one run needs, as plain data with defaults (docs/design.md §7: specs
// are data-driven). The loader (scene_loader.h) fills it from TOML; the Build* functions turn it
// into plant, road and controller objects through their validating factories.
#ifndef BRAKELAB_CONFIG_SCENE_H_
#define BRAKELAB_CONFIG_SCENE_H_

#include <any>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "brakelab/controller/actuator.h"
#include "brakelab/controller/axle_strategy.h"
#include "brakelab/controller/brake_controller.h"
#include "brakelab/controller/control_loop.h"
#include "brakelab/controller/nominal_model.h"
#include "brakelab/sim/car_run.h"
#include "brakelab/sim/run.h"
#include "brakelab/tire/burckhardt_tire.h"
#include "brakelab/tire/road.h"
#include "brakelab/vehicle/car_def.h"
#include "brakelab/vehicle/car_plant.h"
#include "brakelab/vehicle/double_track_plant.h"
#include "brakelab/vehicle/driver.h"
#include "brakelab/vehicle/plant.h"
#include "brakelab/vehicle/powertrain.h"
#include "brakelab/vehicle/quarter_car_def.h"
#include "brakelab/vehicle/steering.h"

namespace brakelab {

// One road segment's surface: a Burckhardt preset, custom Burckhardt coefficients, or (with
// tire.model = "tabulated") a measured μ(λ) table.
struct SurfaceSpec {
  double start_m = 0.0;
  std::string preset = "dry_asphalt";  // empty when coefficients or a table are given
  bool has_coefficients = false;
  BurckhardtCoefficients coefficients;
  std::vector<double> slip, mu;  // tabulated
  bool table_from_tire = false;  // the table is tire.slip/tire.mu, not the segment's own
};

// The controller of a scene: its type, and every registered type's parameters (config/registry.h)
// so `brakelab compare` can run them all on one scene.
struct ControllerSpec {
  ControllerSpec();  // every registered type at its defaults
  std::string type = "constant";
  std::map<std::string, std::any, std::less<>> params;  // by type name
  // The controller's nominal model (absmc, pid, bang_bang); unset fields take the vehicle's true
  // values.
  std::optional<double> model_mass_kg, model_wheel_inertia_kgm2, model_wheel_radius_m;
  std::string model_surface = "dry_asphalt";  // nominal friction curve (θ = 1)

  template <typename P>
  const P& Params(std::string_view type_name) const {
    return std::any_cast<const P&>(params.find(type_name)->second);
  }
  template <typename P>
  P& MutableParams(std::string_view type_name) {
    return std::any_cast<P&>(params.find(type_name)->second);
  }
};

enum class PlantKind { kBullet, kAnalytic };
// The plants' names (sim.plant, --plant, Python's plant=): one row per PlantKind, in the enum's
// order. Every name a user can write and every message that lists them reads this table.
struct PlantNaming {
  PlantKind kind;
  const char* name;
};
inline constexpr PlantNaming kPlantNames[] = {{PlantKind::kBullet, "bullet"},
                                              {PlantKind::kAnalytic, "analytic"}};
// sim.trace_format: the file a run's trace is written to (app/output.h): trace.csv, shortest
// round-trip text, or trace.npy, NumPy's binary format (scenes/README.md, "Format").
enum class TraceFormat { kCsv, kNpy };
inline constexpr const char* kTraceFormatNames[] = {"csv", "npy"};  // in the enum's order
enum class VehicleType { kQuarterCar, kCar };  // vehicle.type: "quarter_car" (default) | "car"

// A rectangle of road with its own surface, over the segments (road.left_surface /
// road.right_surface make two half-planes; [[road.patches]] any rectangle).
struct PatchSpec {
  RoadPatch bounds;  // its tire is filled by BuildRoad
  SurfaceSpec surface;
  std::string key;  // scene key path, for messages: road.patches[0], road.left_surface
};

struct Scene {
  std::string source;  // file the scene came from (for messages)
  std::string description;
  VehicleType vehicle_type = VehicleType::kQuarterCar;
  QuarterCarDef vehicle;      // vehicle.type = "quarter_car"
  CarDef car;                 // vehicle.type = "car"
  SteeringDef steering;       // [steering]: the car only
  DriverDef driver;           // [driver]: the car only
  AxleStrategyDef strategy;   // [abs]: the car only
  PowertrainDef powertrain;   // [powertrain]: the car only
  BrakeStartDef brake_start;  // brake.start_s, brake.start_condition, brake.steady_*: the car only
  EscDef esc;                 // [esc]: the car only
  std::vector<PatchSpec> patches;
  std::string tire_model = "burckhardt";  // a registered tire model (config/registry.h)
  double theta = 1.0;
  std::vector<SurfaceSpec> road{SurfaceSpec{}};
  bool road_has_segments = false;  // [[road.segments]] (errors name road.segments[i].key)
  ActuatorDef brake;
  ControllerSpec controller;
  PlantKind plant = PlantKind::kBullet;
  double physics_step_s = 1e-4;
  double control_period_s = 1e-4;
  int solver_iterations = 4;  // see BulletWorldDef; the car's default is 6 (BulletCarWorldDef)
  // sim.wheel_substeps: the wheel loop at physics_step_s / this; the car's default is 10
  int wheel_substeps = 1;
  // sim.analytic_car_step: how the analytic car divides physics_step_s (double_track_plant.h)
  CarStepScheme analytic_car_step = CarStepScheme::kExponential;
  RunDef run;
  TraceFormat trace_format = TraceFormat::kCsv;
  bool is_car() const { return vehicle_type == VehicleType::kCar; }

  // The facts both vehicles have, from whichever definition holds them: the one place that
  // chooses between `vehicle` and `car` for them.
  int wheel_count() const { return is_car() ? kCarWheels : 1; }
  // The wheels' names in summaries and regtest criteria: "wheel", or fl, fr, rl, rr.
  std::vector<std::string> WheelNames() const;
  double wheel_radius_m() const { return is_car() ? car.wheel_radius_m : vehicle.wheel_radius_m; }
  double initial_speed_mps() const {
    return is_car() ? car.initial_speed_mps : vehicle.initial_speed_mps;
  }
  double& initial_speed_mps() {
    return is_car() ? car.initial_speed_mps : vehicle.initial_speed_mps;
  }
  double gravity_mps2() const { return is_car() ? car.gravity_mps2 : vehicle.gravity_mps2; }
  double& gravity_mps2() { return is_car() ? car.gravity_mps2 : vehicle.gravity_mps2; }
  const DisturbanceDef& disturbance() const {
    return is_car() ? car.disturbance : vehicle.disturbance;
  }
  DisturbanceDef& disturbance() { return is_car() ? car.disturbance : vehicle.disturbance; }
};

const char* PlantName(PlantKind kind);
// The plant named `name`, or nothing for a name that is not in kPlantNames.
std::optional<PlantKind> ParsePlantName(std::string_view name);
// Every plant's name, in the table's order (the loader's list of allowed sim.plant values).
std::vector<std::string> PlantNames();
// The names for a message: "bullet or analytic".
std::string PlantNamesText();

// Factories. Each validates and throws ConfigError naming the scene key at fault.
Road BuildRoad(const Scene& scene);
// `wheel`: the car's wheel index (car_def.h order); 0 for the quarter car.
std::unique_ptr<BrakeController> BuildController(const Scene& scene, int wheel = 0);
std::unique_ptr<ControlLoop> BuildControlLoop(const Scene& scene, int wheel = 0);
// The scene's loop (control period, physics step, brake actuator) around another controller,
// for wheel `wheel` (its axle selects a hydraulic brake's caliper).
std::unique_ptr<ControlLoop> BuildControlLoop(const Scene& scene,
                                              std::unique_ptr<BrakeController> controller,
                                              int wheel = 0);
std::unique_ptr<Plant> BuildPlant(const Scene& scene);        // the quarter car
std::unique_ptr<CarPlant> BuildCarPlant(const Scene& scene);  // the car
// The car's run definition: steering, driver, axle strategy, powertrain, brake onset and ESC.
inline CarRunDef BuildCarRunDef(const Scene& scene) {
  return {scene.steering,   scene.driver,      scene.strategy,
          scene.powertrain, scene.brake_start, scene.esc};
}

// Physical bounds of a scene (scenes/README.md, "Bounds", gives each reason). Past them a value is
// not a vehicle braking on a road, and the run would return finite-looking nonsense.
inline constexpr double kMaxGravityMps2 = 100.0;  // 10 g: no road vehicle brakes in more
inline constexpr double kMaxTheta = 2.0;       // θ μmax ≤ 2.3 (dry asphalt), past racing slicks
inline constexpr double kMaxMassKg = 1e4;      // a quarter of a 40 t truck
inline constexpr double kMaxCarMassKg = 4e4;   // the car: a 40 t truck, the EU's heaviest
inline constexpr double kMaxSpeedMps = 150.0;  // 540 km/h, above any road car's top speed
inline constexpr double kMaxTorqueNm = 1e5;    // 3× a heavy truck's wheel brake (~30 kN·m)
// The most physics steps one run may take (sim.max_time_s / sim.physics_step_s): 3 min of the
// analytic plant, 40 min of Bullet at this project's VM's cost per step (docs/performance.md, "The
// quarter car").
inline constexpr double kMaxPhysicsSteps = 1e9;
// The lowest stop speed: a run must end (v only approaches 0 under a sliding brake), and the
// distance still to go from 0.01 m/s, v²/(2 θ μ g), is below 0.4 mm even on ice at θ = 0.3.
inline constexpr double kMinStopSpeedMps = 0.01;

// Builds every object once without running anything: the last check of `validate`/`run`.
// Also refuses values beyond the bounds above, a run of more than kMaxPhysicsSteps steps, and a
// scene that starts at or below its stop speed (it would "stop" at t = 0 without braking).
void ValidateScene(const Scene& scene);

// The scene with controller `name` selected: a controller type, or an observer name of absmc
// ("ndo", "rbf", "none"). Throws ConfigError for an unknown name.
Scene WithController(const Scene& scene, const std::string& name);

// The controller's nominal model from the scene (controller.model_* keys, else the vehicle's; on
// the car, wheel `wheel`'s quarter: its static load, and the mass that load is the weight of).
NominalModel BuildNominalModel(const Scene& scene, int wheel = 0);

// A surface's Burckhardt coefficients: its own c1/c2/c3, or its preset's (ConfigError on
// road.surface for an unknown preset). Every tire model that reads surfaces uses it.
BurckhardtCoefficients SurfaceCoefficients(const SurfaceSpec& surface);
std::string SurfaceLabel(const SurfaceSpec& surface);  // the preset's name, or "custom"

// Fills what the ECU knows of its own vehicle into scene.run (the loader calls it after reading
// every key): the nominal wheel (controller.model_* or the vehicle's) for sensors.wheel_radius_m
// and the identifier, the identifier's F̂z per wheel (the nominal model's, car_def.h order), and
// its candidate surfaces: the seven Burckhardt presets at θ = 1 (docs/design.md §10).
void FillEcuModel(Scene& scene);

// The vehicle type's name ("quarter_car" or "car").
const char* VehicleTypeName(VehicleType type);

}  // namespace brakelab

#endif  // BRAKELAB_CONFIG_SCENE_H_
