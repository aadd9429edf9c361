#pragma once
// Step 2 of PRIME's generator: the lane sequences a target can follow, found by depth-first
// search along successors (D_F ahead) and predecessors (D_B behind) from the lanes it is on.
#include "generator/reference_path.h"
#include "map/lane_map.h"
#include "params/param_spec.h"

#include <string>
#include <vector>

namespace prime {

struct PathSearchSettings {
  double forward_m = 140.0;    // D_F
  double backward_m = 20.0;    // D_B
  double root_radius_m = 2.5;  // lanes whose centerline passes this close are roots
  double root_heading_deg = 60.0;
  bool neighbour_roots = true;  // also start on same-direction neighbours (lane changes)
  double duplicate_m = 0.5;     // paths whose centerlines stay this close ahead are one
  std::size_t max_paths = 24;
  // Lanes whose polygon holds the target (and whose heading is compatible) are roots too,
  // however far their centerline: wide lanes, lanes in an intersection.
  bool polygon_roots = true;

  static std::vector<ParamSpec> param_specs();
  static PathSearchSettings from(const ParamSet& params);
};

// Where a reference path comes from: the lane graph, or (for targets off it: parking lots,
// inside intersections, map gaps, cropped maps) the estimated state itself.
enum class PathOrigin { Lanes, EstimatedState };
const char* to_string(PathOrigin o);

struct LanePath {
  std::vector<LaneId> lanes;  // backward part, root, forward part, in driving order
  LaneId root = 0;
  PathOrigin origin = PathOrigin::Lanes;
  ReferencePath reference;
  double target_s = 0.0;  // the target's projection on the reference
};

struct PathSearchResult {
  std::vector<LanePath> paths;
  std::size_t roots = 0;
  std::size_t duplicates_removed = 0;
  std::string failure;  // why there is no path, when `paths` is empty
};

// `history` are the target's observed positions, oldest first; they choose the backward
// sequence that fits the target's past best.
PathSearchResult search_paths(const LaneMap& map, const Vec2& position, double heading,
                              const std::vector<Vec2>& history, const PathSearchSettings& settings);

// Whether two references coincide ahead of the target: their mean distance over the first
// `ahead_m` metres ahead of `a`'s target point (sampled every 2 m along `a`) stays below
// `duplicate_m`. Stops as soon as the sum can no longer stay below it.
bool coincide_ahead(const LanePath& a, const LanePath& b, double ahead_m, double duplicate_m);

// Whether `a` runs parallel to `b` ahead of the target: the offset from `b` of the points of
// `a` over its first `ahead_m` metres (every 2 m) stays, on average, within `tolerance_m` of
// its offset at the target. A target that drives along `a` then keeps its offset on `b`,
// which `b`'s candidates hold.
bool keeps_offset_ahead(const LanePath& a, const LanePath& b, double ahead_m, double tolerance_m);

// The fallback reference from the estimated state: straight behind the target for D_B, then
// ahead along its heading with the curvature its turn rate gives (yaw_rate / speed, capped
// at `max_curvature`) until it has turned a quarter circle, straight after that, for D_F.
// No lanes; origin EstimatedState.
LanePath state_reference_path(const Vec2& position, double heading, double speed, double yaw_rate,
                              double max_curvature, const PathSearchSettings& settings);

}  // namespace prime
