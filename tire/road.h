// A straight road along +x made of segments, each with its own tire-road friction curve, so a
// scene can switch from dry asphalt to ice at a given distance (μ-jump), and, across it, of
// rectangular patches laid on top (a split-μ road's left and right halves, an ice patch under
// the left wheels). Road x is forward at the start, y to the driver's left.
#ifndef BRAKELAB_TIRE_ROAD_H_
#define BRAKELAB_TIRE_ROAD_H_

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "brakelab/tire/tire_model.h"

namespace brakelab {

struct RoadSegment {
  double start_m = 0.0;                   // x where this surface begins (first segment: 0)
  std::shared_ptr<const TireModel> tire;  // friction curve on this segment
};

// A rectangle of road [x_min, x_max) × [y_min, y_max) with its own surface, laid over the
// segments; bounds may be infinite (a split-μ half is x ∈ (−∞, ∞), y ∈ [0, ∞)).
struct RoadPatch {
  double x_min_m = -std::numeric_limits<double>::infinity();
  double x_max_m = std::numeric_limits<double>::infinity();
  double y_min_m = -std::numeric_limits<double>::infinity();
  double y_max_m = std::numeric_limits<double>::infinity();
  std::shared_ptr<const TireModel> tire;
  bool Contains(double x_m, double y_m) const {
    return x_m >= x_min_m && x_m < x_max_m && y_m >= y_min_m && y_m < y_max_m;
  }
};

class Road {
 public:
  // Validates: at least one segment, the first starting at 0, starts strictly increasing,
  // no null models. Throws ConfigError naming "road.segments".
  explicit Road(std::vector<RoadSegment> segments);

  // A one-surface road.
  static Road Uniform(std::shared_ptr<const TireModel> tire);

  // Lays `patch` over everything so far (later patches lie on top). Validates: a surface, and
  // x_min < x_max, y_min < y_max (not NaN). Throws ConfigError naming `key`.
  void AddPatch(RoadPatch patch, const std::string& key = "road.patches");

  // The segment under position x (x < 0 belongs to the first segment).
  const RoadSegment& SegmentAt(double x_m) const;
  const TireModel& TireAt(double x_m) const { return *SegmentAt(x_m).tire; }
  size_t SegmentIndexAt(double x_m) const;

  // The surface under the road point (x, y): the topmost patch containing it, else the segment
  // at x. This is what a tire of the full vehicle reads at its own contact point.
  const TireModel& TireAt(double x_m, double y_m) const {
    // Every wheel asks at every stage: a one-surface road answers without a search.
    if (is_uniform()) return *segments_.front().tire;
    return PatchOrSegmentAt(x_m, y_m);
  }

  const std::vector<RoadPatch>& patches() const { return patches_; }
  // The largest μ'(0) of any surface on the road (segments and patches): the stiffest the
  // wheel-spin loop can be anywhere on it (sim/README.md, "Step stability").
  double SteepestInitialSlope() const;
  bool has_patches() const { return !patches_.empty(); }
  // One surface everywhere: no patch and a single segment.
  bool is_uniform() const { return patches_.empty() && segments_.size() == 1; }

  const std::vector<RoadSegment>& segments() const { return segments_; }

  // docs/design.md §6: the physical limit of stopping from v0 to v_stop starting at x0,
  // decelerating at g·μmax of each segment in turn (θ is folded into μmax). Exact for
  // piecewise-constant deceleration: v² falls by 2 g μmax_i L_i over segment i.
  double IdealStoppingDistance(double x0_m, double v0_mps, double v_stop_mps,
                               double gravity_mps2) const;

 private:
  const TireModel& PatchOrSegmentAt(double x_m, double y_m) const;
  std::vector<RoadSegment> segments_;
  std::vector<RoadPatch> patches_;
};

}  // namespace brakelab

#endif  // BRAKELAB_TIRE_ROAD_H_
