// A quarter-car scene run end to end, as `brakelab run` does it (the scene tests' shared step).
#ifndef BRAKELAB_TESTS_SUPPORT_SCENE_RUN_H_
#define BRAKELAB_TESTS_SUPPORT_SCENE_RUN_H_

#include "brakelab/plugin/core/run.h"
#include "brakelab/scenes/scene_loader.h"

namespace brakelab::testing {

inline RunResult RunQuarterCarScene(const Scene& scene) {
  auto plant = BuildPlant(scene);
  auto loop = BuildControlLoop(scene);
  return RunBraking(*plant, *loop, BuildRoad(scene), scene.run);
}

}  // namespace brakelab::testing

#endif  // BRAKELAB_TESTS_SUPPORT_SCENE_RUN_H_
