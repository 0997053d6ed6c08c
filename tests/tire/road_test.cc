#include "plugin/tire/road.h"

#include <gtest/gtest.h>

#include <memory>

#include "controller/validate.h"
#include "plugin/tire/burckhardt_tire.h"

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
