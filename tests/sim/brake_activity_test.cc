// BrakeActivity (sim/slip_metrics.h): brake cycles and valve switches per second.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>

#include "brakelab/controller/brake_controller.h"
#include "brakelab/sim/run.h"
#include "brakelab/sim/slip_metrics.h"

namespace brakelab {
namespace {

constexpr double kStep = 1e-4;

TEST(BrakeActivity, CountsOneCycleForEveryReleaseOfATorqueThatCyclesAtAKnownRate) {
  // A torque between 200 and 1000 N·m at 8 Hz for 2 s: 16 releases.
  BrakeActivity a;
  for (int k = 0; k < 20000; ++k) {
    const double t = k * kStep;
    a.Add(kStep, 600.0 + 400.0 * std::cos(2.0 * std::numbers::pi * 8.0 * t), std::nullopt);
  }
  EXPECT_NEAR(a.cycles_per_s(), 8.0, 0.5 + 1e-9);
}

TEST(BrakeActivity, CountsNoCycleInARippleOfAFewPercent) {
  // A continuous modulation (an ABSMC's torque around its equilibrium, a dither): no release.
  BrakeActivity a;
  for (int k = 0; k < 20000; ++k) {
    a.Add(kStep, 800.0 * (1.0 + 0.08 * std::sin(2.0 * std::numbers::pi * 25.0 * k * kStep)),
          std::nullopt);
  }
  EXPECT_EQ(a.cycles_per_s(), 0.0);
}

TEST(BrakeActivity, CountsEveryValveModeChangeAndReportsNanWithoutValves) {
  BrakeActivity valves, none;
  const ValveMode pattern[] = {ValveMode::kBuild, ValveMode::kHold, ValveMode::kDump,
                               ValveMode::kHold};
  // 100 modes of 10 ms each over 1 s: 99 changes.
  for (int k = 0; k < 10000; ++k) {
    valves.Add(kStep, 500.0, pattern[(k / 100) % 4]);
    none.Add(kStep, 500.0, std::nullopt);
  }
  EXPECT_NEAR(valves.valve_switches_per_s(), 99.0, 1e-6);
  EXPECT_TRUE(std::isnan(none.valve_switches_per_s()));
}

}  // namespace
}  // namespace brakelab
