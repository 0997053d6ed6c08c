#include "brakelab/tire/road.h"

#include <gtest/gtest.h>

#include <memory>

#include "brakelab/common/config_error.h"
#include "brakelab/tire/burckhardt_tire.h"

namespace brakelab {
namespace {

std::shared_ptr<const TireModel> Surface(const char* name) {
  BurckhardtDef d;
  d.c = *BurckhardtPreset(name);
  d.label = name;
  return std::make_shared<BurckhardtTire>(d);
}

TEST(Road, ReturnsTheSurfaceOfTheSegmentUnderTheWheel) {
  Road road({{0.0, Surface("dry_asphalt")}, {10.0, Surface("ice")}});
  EXPECT_EQ(road.TireAt(9.999).label(), "dry_asphalt");
  EXPECT_EQ(road.TireAt(10.0).label(), "ice");
  EXPECT_EQ(road.TireAt(1e6).label(), "ice");
}

TEST(Road, IdealDistanceOnOneSurfaceIsTheConstantDecelerationClosedForm) {
  Road road = Road::Uniform(Surface("dry_asphalt"));
  const double g = 9.8, mu = road.TireAt(0).MuMax();
  EXPECT_NEAR(road.IdealStoppingDistance(0, 20, 0.5, g), (400 - 0.25) / (2 * g * mu), 1e-12);
}

TEST(Road, IdealDistanceAcrossAMuJumpAddsSegmentBySegment) {
  Road road({{0.0, Surface("dry_asphalt")}, {10.0, Surface("ice")}});
  const double g = 9.8, mu1 = road.TireAt(0).MuMax(), mu2 = road.TireAt(20).MuMax();
  const double v2_at_jump = 400 - 2 * g * mu1 * 10.0;
  EXPECT_NEAR(road.IdealStoppingDistance(0, 20, 0.5, g), 10.0 + (v2_at_jump - 0.25) / (2 * g * mu2),
              1e-9);
}

TEST(Road, RefusesSegmentsOutOfOrder) {
  EXPECT_THROW(Road({{0.0, Surface("ice")}, {0.0, Surface("snow")}}), ConfigError);
  EXPECT_THROW(Road({{5.0, Surface("ice")}}), ConfigError);
}

}  // namespace
}  // namespace brakelab

namespace brakelab {
namespace {

Road SplitMu() {
  Road road = Road::Uniform(Surface("dry_asphalt"));
  RoadPatch left;
  left.y_min_m = 0.0;
  left.tire = Surface("dry_asphalt");
  RoadPatch right;
  right.y_max_m = 0.0;
  right.tire = Surface("ice");
  road.AddPatch(left);
  road.AddPatch(right);
  return road;
}

TEST(RoadPatches, GiveTheLeftHalfOfASplitMuRoadItsSurfaceAndTheRightHalfTheOther) {
  const Road road = SplitMu();
  EXPECT_EQ(road.TireAt(12.0, 0.7).label(), "dry_asphalt");
  EXPECT_EQ(road.TireAt(12.0, -0.7).label(), "ice");
  EXPECT_EQ(road.TireAt(12.0, 0.0).label(), "dry_asphalt");  // y = 0 belongs to the left half
}

TEST(RoadPatches, LayLaterPatchesOnTopAndLeaveTheSegmentsElsewhere) {
  Road road({{0.0, Surface("dry_asphalt")}, {30.0, Surface("wet_asphalt")}});
  RoadPatch ice;
  ice.x_min_m = 10.0;
  ice.x_max_m = 20.0;
  ice.y_min_m = 0.0;
  ice.y_max_m = 2.0;
  ice.tire = Surface("ice");
  road.AddPatch(ice);
  RoadPatch snow = ice;
  snow.x_min_m = 15.0;
  snow.tire = Surface("snow");
  road.AddPatch(snow);
  EXPECT_EQ(road.TireAt(12.0, 1.0).label(), "ice");
  EXPECT_EQ(road.TireAt(17.0, 1.0).label(), "snow");          // on top
  EXPECT_EQ(road.TireAt(12.0, -1.0).label(), "dry_asphalt");  // beside the patch
  EXPECT_EQ(road.TireAt(20.0, 1.0).label(), "dry_asphalt");   // x_max is outside
  EXPECT_EQ(road.TireAt(35.0, 1.0).label(), "wet_asphalt");   // the segment at x
}

TEST(RoadPatches, RefuseAnEmptyRectangleOrAMissingSurface) {
  Road road = Road::Uniform(Surface("dry_asphalt"));
  RoadPatch bad;
  bad.tire = Surface("ice");
  bad.x_min_m = 5.0;
  bad.x_max_m = 5.0;
  EXPECT_THROW(road.AddPatch(bad, "road.patches[0]"), ConfigError);
  RoadPatch none;
  EXPECT_THROW(road.AddPatch(none), ConfigError);
}

}  // namespace
}  // namespace brakelab
