#include "generator/path_search.h"
#include "params/param_binding.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>

namespace prime {

namespace {
std::vector<ParamBinding<PathSearchSettings>> path_bindings() {
  using S = PathSearchSettings;
  return {
      {"paths.forward_m", &S::forward_m, 10.0, 400.0, 5.0, "m", "D_F: how far ahead the lane search follows successors"},
      {"paths.backward_m", &S::backward_m, 0.0, 100.0, 5.0, "m", "D_B: how far behind it follows predecessors"},
      {"paths.root_radius_m", &S::root_radius_m, 0.5, 10.0, 0.1, "m", "Lanes whose centerline passes this close to the target start a search"},
      {"paths.root_heading_deg", &S::root_heading_deg, 5.0, 180.0, 5.0, "deg", "Largest heading difference between target and a root lane"},
      {"paths.neighbour_roots", &S::neighbour_roots, 0, 1, 1, "bool", "Also start on same-direction neighbours of the roots (linked by the map, or sharing a boundary where it links none), so lane changes have a path"},
      {"paths.duplicate_m", &S::duplicate_m, 0.0, 5.0, 0.1, "m", "Paths whose centerlines ahead stay this close on average count as one"},
      {"paths.max_paths", &S::max_paths, 1.0, 200.0, 1.0, "count", "Cap on reference paths per target"},
      {"paths.polygon_roots", &S::polygon_roots, 0, 1, 1, "bool", "Lanes whose polygon holds the target are roots too, however far their centerline"},
  };
}
}  // namespace

std::vector<ParamSpec> PathSearchSettings::param_specs() { return specs_of(path_bindings()); }
PathSearchSettings PathSearchSettings::from(const ParamSet& params) { return settings_from(params, path_bindings()); }

const char* to_string(PathOrigin o) { return o == PathOrigin::Lanes ? "lanes" : "estimated_state"; }

namespace {

constexpr std::size_t kMaxSequencesPerRoot = 64;
// Lane polygons are searched among lanes whose centerline passes this close.
constexpr double kPolygonSearchRadius = 10.0;

// The lane's polygon: left boundary, then the right boundary reversed (even-odd rule).
bool inside_lane(const LaneSegment& lane, const Vec2& p) {
  if (lane.left_boundary.size() < 2 || lane.right_boundary.size() < 2) return false;
  Polyline ring = lane.left_boundary;
  ring.insert(ring.end(), lane.right_boundary.rbegin(), lane.right_boundary.rend());
  bool inside = false;
  for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
    const Vec2& a = ring[i];
    const Vec2& b = ring[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

bool drivable(const LaneSegment& lane) { return lane.type == LaneType::Vehicle || lane.type == LaneType::Bus; }

// Forward sequences from `root`, each covering at least `remaining` metres or ending where
// the map does. Cycles (roundabouts) stop at the first repeated lane.
void forward_dfs(const LaneMap& map, std::vector<LaneId>& stack, double remaining,
                 std::vector<std::vector<LaneId>>& out) {
  if (out.size() >= kMaxSequencesPerRoot) return;
  const LaneSegment* lane = map.find(stack.back());
  std::vector<LaneId> next;
  if (remaining > 0.0) {
    for (LaneId s : lane->successors) {
      const LaneSegment* succ = map.find(s);
      if (succ && drivable(*succ) && std::find(stack.begin(), stack.end(), s) == stack.end()) next.push_back(s);
    }
  }
  if (next.empty()) {
    out.push_back(stack);
    return;
  }
  for (LaneId s : next) {
    stack.push_back(s);
    forward_dfs(map, stack, remaining - polyline_length(map.find(s)->centerline), out);
    stack.pop_back();
  }
}

void backward_dfs(const LaneMap& map, std::vector<LaneId>& stack, double remaining,
                  std::vector<std::vector<LaneId>>& out) {
  if (out.size() >= kMaxSequencesPerRoot) return;
  const LaneSegment* lane = map.find(stack.back());
  std::vector<LaneId> prev;
  if (remaining > 0.0) {
    for (LaneId p : lane->predecessors) {
      const LaneSegment* pred = map.find(p);
      if (pred && drivable(*pred) && std::find(stack.begin(), stack.end(), p) == stack.end()) prev.push_back(p);
    }
  }
  if (prev.empty()) {
    out.push_back(stack);
    return;
  }
  for (LaneId p : prev) {
    stack.push_back(p);
    backward_dfs(map, stack, remaining - polyline_length(map.find(p)->centerline), out);
    stack.pop_back();
  }
}

Polyline join_centerlines(const LaneMap& map, const std::vector<LaneId>& lanes) {
  Polyline joined;
  for (LaneId id : lanes) {
    const Polyline& c = map.find(id)->centerline;
    for (const Vec2& p : c)
      if (joined.empty() || (p - joined.back()).norm() > 1e-6) joined.push_back(p);
  }
  return joined;
}

// Long lanelets (US-101 runs for hundreds of metres) would make references far longer than
// the search asked for: keep D_B behind and D_F ahead of the target, plus a little slack
// so the smoothing and spline ends stay away from where candidates start.
Polyline cropped(const Polyline& joined, const Vec2& position, const PathSearchSettings& settings) {
  constexpr double kSlack = 10.0;
  const auto arc = cumulative_arc_length(joined);
  const double s = project_onto(joined, position).s;
  const double from = std::max(0.0, s - settings.backward_m - kSlack);
  const double to = std::min(arc.back(), s + settings.forward_m + kSlack);
  Polyline out{point_at(joined, arc, from)};
  for (std::size_t i = 0; i < joined.size(); ++i)
    if (arc[i] > from && arc[i] < to) out.push_back(joined[i]);
  out.push_back(point_at(joined, arc, to));
  return out;
}

// Distance from p to the polyline (as project_onto's, without the arc length and heading
// it also works out: one square root per point, not two per segment).
double distance_to(const Polyline& line, const Vec2& p) {
  if (line.size() == 1) return (line.front() - p).norm();
  double best = 1e300;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Vec2 ab = line[i + 1] - line[i];
    const double len2 = ab.squaredNorm();
    const double u = len2 > 0.0 ? std::clamp((p - line[i]).dot(ab) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (line[i] + u * ab - p).squaredNorm());
  }
  return std::sqrt(best);
}

double mean_distance_to(const Polyline& line, const std::vector<Vec2>& points) {
  if (points.empty() || line.empty()) return 0.0;
  double total = 0.0;
  for (const Vec2& p : points) total += distance_to(line, p);
  return total / static_cast<double>(points.size());
}

// Lanes beside `lane` on a side where the map links no neighbour, found from the geometry
// as Lanelet2's routing graph finds neighbours from shared bounds: a lane driven the same
// way (heading within `max_heading`) whose boundary on this side passes along this lane's
// boundary there, at the target's station and one lane width ahead, within a quarter of the
// lane's own width (so the test scales with the map's lanes, not with one map's metres).
std::vector<LaneId> boundary_neighbours(const LaneMap& map, const LaneSegment& lane, const Vec2& position, double max_heading) {
  std::vector<LaneId> out;
  if (lane.left_boundary.size() < 2 || lane.right_boundary.size() < 2 || lane.centerline.size() < 2) return out;
  const PolylineProjection left = project_onto(lane.left_boundary, position);
  const PolylineProjection right = project_onto(lane.right_boundary, position);
  const auto left_arc = cumulative_arc_length(lane.left_boundary), right_arc = cumulative_arc_length(lane.right_boundary);
  const Vec2 pl = point_at(lane.left_boundary, left_arc, left.s), pr = point_at(lane.right_boundary, right_arc, right.s);
  const double width = (pl - pr).norm();
  if (!(width > 0.5)) return out;
  const double heading = project_onto(lane.centerline, position).heading;
  const double tolerance = 0.25 * width;
  for (const bool on_left : {true, false}) {
    if (on_left ? lane.left_neighbour.has_value() : lane.right_neighbour.has_value()) continue;
    const Polyline& own = on_left ? lane.left_boundary : lane.right_boundary;
    const auto& arc = on_left ? left_arc : right_arc;
    const double s0 = on_left ? left.s : right.s;
    const Vec2 here = on_left ? pl : pr;
    const Vec2 ahead = point_at(own, arc, std::min(arc.back(), s0 + width));
    for (const LaneHit& hit : map.lanes_within(here, width)) {
      const LaneSegment* other = map.find(hit.id);
      if (hit.id == lane.id || !drivable(*other) || std::abs(wrap_angle(hit.heading - heading)) > max_heading) continue;
      const Polyline& shared = on_left ? other->right_boundary : other->left_boundary;
      if (shared.size() < 2) continue;
      // The other lane's centre lies on this side, and its facing boundary runs along ours.
      const Vec2 to_other = point_at(other->centerline, cumulative_arc_length(other->centerline), hit.s) - here;
      const double side = std::cos(heading) * to_other.y() - std::sin(heading) * to_other.x();
      if ((side > 0) != on_left) continue;
      if (distance_to(shared, here) <= tolerance && distance_to(shared, ahead) <= tolerance) out.push_back(hit.id);
    }
  }
  return out;
}

}  // namespace

// Projects each sample near the previous foot.
bool coincide_ahead(const LanePath& a, const LanePath& b, double ahead_m, double duplicate_m) {
  const double length = std::min(a.reference.length() - a.target_s, ahead_m);
  if (length <= 0.0) return 0.0 < duplicate_m;
  constexpr double kStep = 2.0;
  const double samples = std::floor(length / kStep) + 1.0;
  const double budget = duplicate_m * samples;
  double total = 0.0;
  double hint = b.target_s;
  for (double ds = 0.0; ds <= length; ds += kStep) {
    const Vec2 p = a.reference.at(a.target_s + ds).position;
    const PathProjection foot = b.reference.project_near(p, hint);
    hint = foot.s;
    total += std::abs(foot.d);
    if (total >= budget) return false;
  }
  return total / samples < duplicate_m;
}

bool keeps_offset_ahead(const LanePath& a, const LanePath& b, double ahead_m, double tolerance_m) {
  const double length = std::min(a.reference.length() - a.target_s, ahead_m);
  constexpr double kStep = 2.0;
  const double samples = std::floor(std::max(length, 0.0) / kStep) + 1.0;
  const double budget = tolerance_m * samples;
  double hint = b.target_s;
  double d0 = 0.0, total = 0.0;
  for (double ds = 0.0; ds <= length || ds == 0.0; ds += kStep) {
    const PathProjection foot = b.reference.project_near(a.reference.at(a.target_s + ds).position, hint);
    hint = foot.s;
    if (ds == 0.0) d0 = foot.d;
    total += std::abs(foot.d - d0);
    if (total >= budget) return false;
  }
  return total / samples < tolerance_m;
}

PathSearchResult search_paths(const LaneMap& map, const Vec2& position, double heading,
                              const std::vector<Vec2>& history, const PathSearchSettings& settings) {
  PathSearchResult result;
  if (!std::isfinite(position.x()) || !std::isfinite(position.y()) || !std::isfinite(heading)) {
    result.failure = "non-finite target state";
    return result;
  }
  const double max_heading = settings.root_heading_deg * std::numbers::pi / 180.0;
  std::vector<LaneId> roots;
  bool any_near = false;  // a lane near or around the target, whatever its heading
  const double search_radius = settings.polygon_roots ? std::max(settings.root_radius_m, kPolygonSearchRadius) : settings.root_radius_m;
  for (const LaneHit& hit : map.lanes_within(position, search_radius)) {
    const LaneSegment* lane = map.find(hit.id);
    const bool near = hit.distance <= settings.root_radius_m || (settings.polygon_roots && inside_lane(*lane, position));
    any_near = any_near || near;
    if (near && drivable(*lane) && std::abs(wrap_angle(hit.heading - heading)) <= max_heading) roots.push_back(hit.id);
  }
  if (settings.neighbour_roots) {
    const std::size_t direct = roots.size();
    for (std::size_t i = 0; i < direct; ++i) {
      const LaneSegment* lane = map.find(roots[i]);
      for (const auto& n : {lane->left_neighbour, lane->right_neighbour}) {
        if (n && n->direction == DrivingDirection::Same && drivable(*map.find(n->id)) &&
            std::find(roots.begin(), roots.end(), n->id) == roots.end())
          roots.push_back(n->id);
      }
      // Where the map links none on a side, the lane that shares the boundary there.
      for (LaneId id : boundary_neighbours(map, *lane, position, max_heading))
        if (std::find(roots.begin(), roots.end(), id) == roots.end()) roots.push_back(id);
    }
  }
  result.roots = roots.size();
  if (roots.empty()) {
    char radius[32];
    std::snprintf(radius, sizeof radius, "%.1f", settings.root_radius_m);
    result.failure = !any_near ? "no lane within " + std::string(radius) + " m or around the target"
                               : "no nearby lane has a compatible heading";
    return result;
  }

  std::set<std::vector<LaneId>> seen;
  std::vector<LanePath> candidates;
  for (LaneId root : roots) {
    const LaneSegment* lane = map.find(root);
    const PolylineProjection proj = project_onto(lane->centerline, position);
    const double root_length = polyline_length(lane->centerline);

    std::vector<std::vector<LaneId>> backward, forward;
    std::vector<LaneId> stack{root};
    backward_dfs(map, stack, settings.backward_m - proj.s, backward);
    stack = {root};
    forward_dfs(map, stack, settings.forward_m - (root_length - proj.s), forward);

    // One backward sequence per root: the one the target's history lies closest to.
    std::vector<LaneId> behind = backward.front();
    double best_fit = 1e300;
    for (const auto& seq : backward) {
      std::vector<LaneId> ordered(seq.rbegin(), seq.rend());
      const double fit = mean_distance_to(join_centerlines(map, ordered), history);
      if (fit < best_fit) {
        best_fit = fit;
        behind = ordered;
      }
    }
    for (const auto& ahead : forward) {
      std::vector<LaneId> lanes = behind;
      lanes.insert(lanes.end(), ahead.begin() + 1, ahead.end());
      if (!seen.insert(lanes).second) {
        ++result.duplicates_removed;
        continue;
      }
      LanePath path;
      path.lanes = lanes;
      path.root = root;
      try {
        path.reference = ReferencePath::from_polyline(cropped(join_centerlines(map, lanes), position, settings));
      } catch (const std::invalid_argument&) {
        continue;  // degenerate centerline: no usable path here
      }
      path.target_s = path.reference.project(position).s;
      candidates.push_back(std::move(path));
    }
  }

  // Longest first, so a shorter path that coincides with a longer one is the one dropped.
  std::stable_sort(candidates.begin(), candidates.end(), [](const LanePath& a, const LanePath& b) {
    return a.reference.length() - a.target_s > b.reference.length() - b.target_s;
  });
  for (auto& c : candidates) {
    bool duplicate = false;
    for (const auto& kept : result.paths) {
      if (coincide_ahead(c, kept, settings.forward_m, settings.duplicate_m)) {
        duplicate = true;
        break;
      }
    }
    if (duplicate) {
      ++result.duplicates_removed;
      continue;
    }
    if (result.paths.size() >= settings.max_paths) break;
    result.paths.push_back(std::move(c));
  }
  if (result.paths.empty()) result.failure = "no usable reference path";
  return result;
}

LanePath state_reference_path(const Vec2& position, double heading, double speed, double yaw_rate,
                              double max_curvature, const PathSearchSettings& settings) {
  // Curvature from the turn rate; a nearly stopped target has no usable turn rate.
  double kappa = speed > 1e-3 ? yaw_rate / speed : 0.0;
  kappa = std::clamp(kappa, -max_curvature, max_curvature);
  constexpr double kStep = 1.0;
  const double turn_length = std::abs(kappa) > 1e-9 ? 0.5 * std::numbers::pi / std::abs(kappa) : 0.0;
  Polyline line;
  const Vec2 back_dir(std::cos(heading), std::sin(heading));
  for (double s = -settings.backward_m; s < 0.0; s += kStep) line.push_back(position + s * back_dir);
  Vec2 p = position;
  double h = heading;
  line.push_back(p);
  for (double s = kStep; s <= settings.forward_m + 1e-9; s += kStep) {
    // Exact arc over each step (midpoint heading), straight once a quarter turn is done.
    const double k = s <= turn_length ? kappa : 0.0;
    const double mid = h + 0.5 * k * kStep;
    p += kStep * Vec2(std::cos(mid), std::sin(mid));
    h += k * kStep;
    line.push_back(p);
  }
  LanePath path;
  path.origin = PathOrigin::EstimatedState;
  // No smoothing: the arc is smooth already, and smoothing would flatten its start.
  path.reference = ReferencePath::from_polyline(line, 0.25, 0.0);
  path.target_s = path.reference.project(position).s;
  return path;
}

}  // namespace prime
