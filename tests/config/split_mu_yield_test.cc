// The modified-individual strategy's yield to the driver on split-μ (controller/axle_strategy.h;
// docs/design.md §10, "Yielding to the driver"), on scenes/car_split_mu.toml with the lane keeper,
// on the scene's split and on splits drawn at random (fixed seed).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "brakelab/config/scene_loader.h"
#include "brakelab/regulation/criteria.h"
#include "brakelab/tests/support/scene_run.h"

namespace brakelab {
namespace {

// A stop's summary, with the largest |y| of the CG over the whole stop in lateral_offset_m (not
// only where it ended).
RunSummary SplitMuStop(std::vector<std::string> sets) {
  sets.push_back("sim.max_time_s=60");
  const Scene scene = LoadScene(BRAKELAB_SOURCE_DIR "/scenes/car_split_mu.toml", sets);
  const RunResult r = testing::RunCarScene(scene);
  RunSummary s = r.summary;
  s.lateral_offset_m = MaxAbsLateralOffset(r.trace);
  return s;
}

TEST(SplitMuYield, WithTheLaneKeeperStopsInAQuarterOfTheFixedCapsDistanceAndStaysInLane) {
  for (const std::string plant : {"analytic", "bullet"}) {
    const std::vector<std::string> lane = {"sim.plant=\"" + plant + "\"",
                                           "driver.type=\"lane_keep\""};
    std::vector<std::string> fixed = lane;
    fixed.push_back("abs.yaw_yield_rate_nmps=0");
    const RunSummary yielded = SplitMuStop(lane), capped = SplitMuStop(fixed);
    ASSERT_TRUE(yielded.stopped && capped.stopped) << plant;
    EXPECT_LT(yielded.stopping_distance_m, 0.25 * capped.stopping_distance_m) << plant;
    EXPECT_LT(std::abs(yielded.lateral_offset_m), 1.75) << plant;
  }
}

// Dry asphalt, wet asphalt or dry concrete beside ice or snow, either side high, from 60, 80 or
// 100 km/h: with the lane keeper the yielding limit stops no longer than the fixed cap, keeps the
// car in its lane, and stays within 1.5 times select-low rear's distance (the stop the full yield
// would give; 1.41 at worst in docs/design.md's draws).
TEST(SplitMuYield, StaysInLaneAndNoLongerThanTheFixedCapOnRandomSplits) {
  std::mt19937 rng(424242);
  const char* high[] = {"dry_asphalt", "wet_asphalt", "dry_concrete"};
  const char* low[] = {"ice", "snow"};
  const double speeds[] = {16.67, 22.22, 27.78};
  for (int k = 0; k < 5; ++k) {
    const std::string hi = high[rng() % 3], lo = low[rng() % 2];
    const bool left_high = rng() % 2 == 0;
    const double v = speeds[rng() % 3];
    const std::vector<std::string> lane = {"sim.plant=\"analytic\"", "driver.type=\"lane_keep\"",
                                           "road.left_surface=\"" + (left_high ? hi : lo) + "\"",
                                           "road.right_surface=\"" + (left_high ? lo : hi) + "\"",
                                           "vehicle.initial_speed_mps=" + std::to_string(v)};
    const std::string what =
        hi + "/" + lo + (left_high ? " high left " : " high right ") + std::to_string(v) + " m/s";
    std::vector<std::string> fixed = lane, slr = lane;
    fixed.push_back("abs.yaw_yield_rate_nmps=0");
    slr.push_back("abs.strategy=\"select_low_rear\"");
    const RunSummary y = SplitMuStop(lane), c = SplitMuStop(fixed), s = SplitMuStop(slr);
    ASSERT_TRUE(y.stopped) << what;
    EXPECT_LE(y.stopping_distance_m, c.stopping_distance_m) << what;
    EXPECT_LT(std::abs(y.lateral_offset_m), 1.75) << what;
    EXPECT_LT(std::abs(y.heading_change_deg), 15.0) << what;
    EXPECT_LT(y.stopping_distance_m, 1.5 * s.stopping_distance_m) << what;
  }
}

// ESC under ABS (docs/design.md §11, "ESC and ABS"): with the steering held, its relief of the
// dry front wheel turns the capped car less than the cap alone (6.8° → 4.5° analytic, 6.9° →
// 4.7° Bullet), at the cost of about 2 m.
TEST(SplitMuYield, EscUnderAbsTurnsTheCappedCarLessWithTheSteeringHeld) {
  for (const std::string plant : {"analytic", "bullet"}) {
    const RunSummary off = SplitMuStop({"sim.plant=\"" + plant + "\""});
    const RunSummary on = SplitMuStop({"sim.plant=\"" + plant + "\"", "esc.enabled=true"});
    ASSERT_TRUE(off.stopped && on.stopped) << plant;
    EXPECT_LT(std::abs(on.heading_change_deg), 0.8 * std::abs(off.heading_change_deg)) << plant;
    EXPECT_LT(on.stopping_distance_m, off.stopping_distance_m + 5.0) << plant;
  }
}

}  // namespace
}  // namespace brakelab
