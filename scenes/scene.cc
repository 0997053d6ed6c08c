#include "scenes/scene.h"

#include "controller/basic_controllers.h"
#include "controller/validate.h"
#include "plugin/bullet_plant.h"
#include "plugin/core/analytic_plant.h"
#include "plugin/tire/tabulated_tire.h"

namespace brakelab {

const char* PlantName(PlantKind kind) { return kind == PlantKind::kBullet ? "bullet" : "analytic"; }

Road BuildRoad(const Scene& scene) {
  std::vector<RoadSegment> segments;
  for (const SurfaceSpec& s : scene.road) {
    std::shared_ptr<const TireModel> tire;
    if (scene.tire_model == "tabulated") {
      TabulatedDef def{s.slip, s.mu, scene.theta, "tabulated"};
      tire = std::make_shared<TabulatedTire>(def);
    } else {
      BurckhardtDef def;
      def.theta = scene.theta;
      if (s.has_coefficients) {
        def.c = s.coefficients;
        def.label = "custom";
      } else {
        const auto preset = BurckhardtPreset(s.preset);
        if (!preset) throw ConfigError("road.surface", "a surface preset name");
        def.c = *preset;
        def.label = s.preset;
      }
      tire = std::make_shared<BurckhardtTire>(def);
    }
    segments.push_back({s.start_m, std::move(tire)});
  }
  return Road(std::move(segments));
}

std::unique_ptr<BrakeController> BuildController(const Scene& scene) {
  const ControllerSpec& c = scene.controller;
  if (c.type == "constant") return MakeConstantBrake({c.torque_nm});
  if (c.type == "ramp") return MakeRampBrake({c.torque_nm, c.rate_nmps});
  if (c.type == "lock") return MakeLockBrake({scene.brake.max_torque_nm});
  throw ConfigError("controller.type", "one of constant, ramp, lock");
}

std::unique_ptr<ControlLoop> BuildControlLoop(const Scene& scene) {
  ControlLoopDef def;
  def.control_period_s = scene.control_period_s;
  def.physics_step_s = scene.physics_step_s;
  def.actuator = scene.brake;
  return std::make_unique<ControlLoop>(BuildController(scene), def);
}

std::unique_ptr<Plant> BuildPlant(const Scene& scene) {
  QuarterCarDef car = scene.vehicle;
  if (scene.plant == PlantKind::kAnalytic) {
    return std::make_unique<AnalyticPlant>(car, BuildRoad(scene), scene.physics_step_s);
  }
  BulletWorldDef w;
  w.physics_step_s = scene.physics_step_s;
  w.solver_iterations = scene.solver_iterations;
  return std::make_unique<BulletPlant>(car, BuildRoad(scene), w);
}

void ValidateScene(const Scene& scene) {
  ValidateQuarterCarDef(scene.vehicle);
  RequirePositive(scene.theta, "tire.theta");
  BuildRoad(scene);
  BuildControlLoop(scene);
  ValidateBulletWorldDef({scene.physics_step_s, scene.solver_iterations});
  ValidateRunDef(scene.run, scene.physics_step_s);
}

}  // namespace brakelab
