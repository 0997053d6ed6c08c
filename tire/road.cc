#include "brakelab/tire/road.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "brakelab/common/config_error.h"

namespace brakelab {

Road::Road(std::vector<RoadSegment> segments) : segments_(std::move(segments)) {
  if (segments_.empty()) throw ConfigError("road.segments", "at least one segment");
  if (segments_.front().start_m != 0.0) {
    throw ConfigError("road.segments", "the first segment to start at start_m = 0");
  }
  for (size_t i = 0; i < segments_.size(); ++i) {
    if (!segments_[i].tire) throw ConfigError("road.segments", "a surface for every segment");
    RequireFinite(segments_[i].start_m, "road.segments.start_m");
    if (i > 0 && !(segments_[i].start_m > segments_[i - 1].start_m)) {
      throw ConfigError("road.segments", "strictly increasing start_m");
    }
  }
}

Road Road::Uniform(std::shared_ptr<const TireModel> tire) {
  return Road({RoadSegment{0.0, std::move(tire)}});
}

size_t Road::SegmentIndexAt(double x_m) const {
  size_t i = 0;
  // Roads have a handful of segments: a linear scan beats a binary search here.
  while (i + 1 < segments_.size() && x_m >= segments_[i + 1].start_m) ++i;
  return i;
}

void Road::AddPatch(RoadPatch patch, const std::string& key) {
  if (!patch.tire) throw ConfigError(key, "a surface for the patch");
  // Each bound is named by its own key, so a NaN is blamed where it is written.
  const std::pair<double, const char*> bounds[] = {{patch.x_min_m, "x_min_m"},
                                                   {patch.x_max_m, "x_max_m"},
                                                   {patch.y_min_m, "y_min_m"},
                                                   {patch.y_max_m, "y_max_m"}};
  for (const auto& [value, name] : bounds) {
    if (std::isnan(value))
      throw ConfigError(key + "." + name, "a number (±inf for no bound), got nan");
  }
  if (!(patch.x_min_m < patch.x_max_m)) throw ConfigError(key + ".x_max_m", "x_max_m > x_min_m");
  if (!(patch.y_min_m < patch.y_max_m)) throw ConfigError(key + ".y_max_m", "y_max_m > y_min_m");
  patches_.push_back(std::move(patch));
}

const TireModel& Road::PatchOrSegmentAt(double x_m, double y_m) const {
  for (auto it = patches_.rbegin(); it != patches_.rend(); ++it) {
    if (it->Contains(x_m, y_m)) return *it->tire;
  }
  return TireAt(x_m);
}

double Road::SteepestInitialSlope() const {
  double slope = 0.0;
  for (const RoadSegment& seg : segments_) slope = std::max(slope, seg.tire->MuSlope(0.0));
  for (const RoadPatch& p : patches_) slope = std::max(slope, p.tire->MuSlope(0.0));
  return slope;
}

const RoadSegment& Road::SegmentAt(double x_m) const { return segments_[SegmentIndexAt(x_m)]; }

double Road::IdealStoppingDistance(double x0_m, double v0_mps, double v_stop_mps,
                                   double gravity_mps2) const {
  double v2 = v0_mps * v0_mps;
  const double v2_stop = v_stop_mps * v_stop_mps;
  if (v2 <= v2_stop) return 0.0;
  double x = x0_m;
  double distance = 0.0;
  for (size_t i = SegmentIndexAt(x0_m); i < segments_.size(); ++i) {
    const double decel = gravity_mps2 * segments_[i].tire->MuMax();
    const double end = i + 1 < segments_.size() ? segments_[i + 1].start_m
                                                : std::numeric_limits<double>::infinity();
    const double length = end - x;
    const double needed = (v2 - v2_stop) / (2.0 * decel);
    if (needed <= length) return distance + needed;
    v2 -= 2.0 * decel * length;
    distance += length;
    x = end;
  }
  return std::numeric_limits<double>::infinity();  // unreachable: last segment is unbounded
}

}  // namespace brakelab
