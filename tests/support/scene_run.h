// Scene runs end to end, as `brakelab run` does them (the scene tests' shared steps).
#ifndef BRAKELAB_TESTS_SUPPORT_SCENE_RUN_H_
#define BRAKELAB_TESTS_SUPPORT_SCENE_RUN_H_

#include <array>
#include <memory>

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

}  // namespace brakelab::testing

#endif  // BRAKELAB_TESTS_SUPPORT_SCENE_RUN_H_
