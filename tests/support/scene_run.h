// Scene runs end to end, as `brakelab run` does them (the scene tests' shared steps).
#ifndef BRAKELAB_TESTS_SUPPORT_SCENE_RUN_H_
#define BRAKELAB_TESTS_SUPPORT_SCENE_RUN_H_

#include <array>
#include <cmath>
#include <cstddef>
#include <memory>
#include <numbers>
#include <string>

#include "brakelab/config/scene_loader.h"
#include "brakelab/sim/car_run.h"
#include "brakelab/sim/run.h"

namespace brakelab::testing {

inline RunResult RunQuarterCarScene(const Scene& scene) {
  auto plant = BuildPlant(scene);
  auto loop = BuildControlLoop(scene);
  return RunBraking(*plant, *loop, BuildRoad(scene), scene.run);
}

// A car scene's four control loops, one per wheel: owned here, handed to the run as pointers.
struct CarLoops {
  std::array<std::unique_ptr<ControlLoop>, kCarWheels> owned;
  std::array<ControlLoop*, kCarWheels> loops{};
};
inline CarLoops BuildCarLoops(const Scene& scene) {
  CarLoops out;
  for (int i = 0; i < kCarWheels; ++i) {
    out.owned[i] = BuildControlLoop(scene, i);
    out.loops[i] = out.owned[i].get();
  }
  return out;
}

// A car scene run end to end, each wheel with its own control loop, as `brakelab run` does it.
inline RunResult RunCarScene(const Scene& scene) {
  auto plant = BuildCarPlant(scene);
  const CarLoops loops = BuildCarLoops(scene);
  return RunCarBraking(*plant, loops.loops, BuildCarRunDef(scene), scene.car, BuildRoad(scene),
                       scene.run);
}

// A car's planar kinetic energy at a trace row [J]: the CG's translation, the yaw at the whole
// car's Iz and the four wheel spins (what the energy invariants of the car tests watch).
class PlanarKineticEnergy {
 public:
  PlanarKineticEnergy(const TraceTable& trace, const CarDef& car)
      : trace_(trace),
        car_(car),
        yaw_inertia_kgm2_(DeriveMassProperties(car).total_yaw_inertia_kgm2),
        v_(trace.Column("v_mps")),
        yaw_rate_(trace.Column("yaw_rate_degps")) {
    for (int i = 0; i < kCarWheels; ++i) {
      omega_[i] = trace.Column(std::string(kCarWheelNames[i]) + "_omega_radps");
    }
  }
  double operator()(size_t row) const {
    const double deg = std::numbers::pi / 180.0;
    double e = 0.5 * car_.mass_kg * std::pow(trace_.at(row, v_), 2) +
               0.5 * yaw_inertia_kgm2_ * std::pow(trace_.at(row, yaw_rate_) * deg, 2);
    for (int i = 0; i < kCarWheels; ++i) {
      e += 0.5 * car_.wheel_inertia_kgm2 * std::pow(trace_.at(row, omega_[i]), 2);
    }
    return e;
  }

 private:
  const TraceTable& trace_;
  CarDef car_;
  double yaw_inertia_kgm2_;
  size_t v_, yaw_rate_;
  std::array<size_t, kCarWheels> omega_{};
};

}  // namespace brakelab::testing

#endif  // BRAKELAB_TESTS_SUPPORT_SCENE_RUN_H_
