// ESC on the sine with dwell of scenes/car_sine_with_dwell.toml (docs/design.md §11): the
// oversteering car fails FMVSS 126's yaw-rate criteria without ESC and passes them with it, on
// both plants.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "brakelab/config/scene_loader.h"
#include "brakelab/regulation/sine_with_dwell.h"
#include "brakelab/sim/car_run.h"
#include "brakelab/tests/support/scene_run.h"

namespace brakelab {
namespace {

struct Outcome {
  SineWithDwellRun run;
  double final_yaw_deg = 0.0;  // the heading at the run's end
};

Outcome RunSineWithDwell(const std::string& plant, bool esc) {
  Scene scene =
      LoadScene(BRAKELAB_SOURCE_DIR "/scenes/car_sine_with_dwell.toml",
                {"sim.plant=\"" + plant + "\"", esc ? "esc.enabled=true" : "esc.enabled=false"});
  const RunResult r = testing::RunCarScene(scene);
  const SineWithDwellProcedure p;
  // 270° at the steering wheel against an A of 45° (6 A: the displacement is judged too).
  return {EvaluateSineWithDwellRun(r.trace, scene.steering.start_s,
                                   SineWithDwellEnd(scene.steering), 270.0, 1, 45.0, p),
          r.trace.Last("yaw_deg")};
}

TEST(EscScene, TheOversteeringCarSpinsOutOfTheSineWithDwellWithoutEscOnEitherPlant) {
  for (const std::string plant : {"analytic", "bullet"}) {
    const Outcome o = RunSineWithDwell(plant, false);
    EXPECT_FALSE(o.run.pass) << plant;
    EXPECT_GT(std::abs(o.final_yaw_deg), 180.0) << plant;  // it turned round
  }
  // The analytic car yaws on through the dwell: 1.0 s after the steer it still turns faster than
  // at its peak.
  EXPECT_GT(RunSineWithDwell("analytic", false).run.ratio_1s, 1.0);
}

TEST(EscScene, EscStopsTheYawWithinTheCriteriaAndKeepsTheLateralDisplacementOnBothPlants) {
  for (const std::string plant : {"analytic", "bullet"}) {
    const Outcome o = RunSineWithDwell(plant, true);
    const SineWithDwellRun& r = o.run;
    EXPECT_TRUE(r.pass) << plant;
    EXPECT_LE(r.ratio_1s, 0.35) << plant;
    EXPECT_LE(r.ratio_1_75s, 0.20) << plant;
    EXPECT_GE(r.displacement_m, 1.83) << plant;
    EXPECT_LT(std::abs(o.final_yaw_deg), 90.0) << plant;
  }
}

}  // namespace
}  // namespace brakelab
