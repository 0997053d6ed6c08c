// Shared set-up for the physics tests: the paper's quarter car on a Burckhardt road, either plant.
#ifndef BRAKELAB_TESTS_SUPPORT_BRAKING_FIXTURE_H_
#define BRAKELAB_TESTS_SUPPORT_BRAKING_FIXTURE_H_

#include <cmath>
#include <memory>
#include <string>

#include "brakelab/controller/basic_controllers.h"
#include "brakelab/controller/control_loop.h"
#include "brakelab/plugin/bullet_plant.h"
#include "brakelab/sim/run.h"
#include "brakelab/tire/burckhardt_tire.h"
#include "brakelab/vehicle/analytic_plant.h"

namespace brakelab::testing {

inline Road PresetRoad(const std::string& name = "dry_asphalt", double theta = 1.0) {
  BurckhardtDef d;
  d.c = *BurckhardtPreset(name);
  d.theta = theta;
  d.label = name;
  return Road::Uniform(std::make_shared<BurckhardtTire>(d));
}

enum class Which { kAnalytic, kBullet };

inline std::unique_ptr<Plant> MakePlant(Which which, const QuarterCarDef& car, const Road& road,
                                        double h = 1e-4) {
  if (which == Which::kAnalytic) return std::make_unique<AnalyticPlant>(car, road, h);
  BulletWorldDef w;
  w.physics_step_s = h;
  return std::make_unique<BulletPlant>(car, road, w);
}

struct Outcome {
  RunResult result;
  PlantLedger start;
};

// Runs `controller` on a fresh plant (control at every physics step unless told otherwise).
inline Outcome Brake(Which which, std::unique_ptr<BrakeController> controller,
                     const QuarterCarDef& car = {}, const Road& road = PresetRoad(),
                     double h = 1e-4, RunDef run = {}) {
  auto plant = MakePlant(which, car, road, h);
  ControlLoopDef cd;
  cd.physics_step_s = h;
  cd.control_period_s = h;
  ControlLoop loop(std::move(controller), cd);
  Outcome o;
  o.start = plant->Ledger();
  run.gravity_mps2 = car.gravity_mps2;
  o.result = RunBraking(*plant, loop, road, run);
  return o;
}

// The quarter car rolling from its initial speed with no brake torque until max_time_s: it never
// stops, so the run is the free-rolling one.
inline Outcome FreeRoll(Which which, double max_time_s) {
  RunDef run;
  run.max_time_s = max_time_s;
  return Brake(which, MakeConstantBrake({0.0}), {}, PresetRoad(), 1e-4, run);
}

inline double RelErr(double a, double b) { return std::abs(a - b) / std::abs(b); }

}  // namespace brakelab::testing

#endif  // BRAKELAB_TESTS_SUPPORT_BRAKING_FIXTURE_H_
