#include "map/lane_map.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace prime {

const char* to_string(LaneType t) {
  switch (t) {
    case LaneType::Vehicle: return "vehicle";
    case LaneType::Bike: return "bike";
    case LaneType::Bus: return "bus";
    case LaneType::Pedestrian: return "pedestrian";
    case LaneType::Other: return "other";
  }
  return "other";
}

const char* to_string(DrivingDirection d) {
  switch (d) {
    case DrivingDirection::Same: return "same";
    case DrivingDirection::Opposite: return "opposite";
    case DrivingDirection::Unknown: return "unknown";
  }
  return "unknown";
}

LaneMap::LaneMap(std::vector<LaneSegment> lanes, std::vector<DrivableArea> drivable_areas,
                 std::vector<RegulatoryElement> regulatory_elements)
    : lanes_(std::move(lanes)), areas_(std::move(drivable_areas)), regulatory_(std::move(regulatory_elements)) {
  for (std::uint32_t i = 0; i < lanes_.size(); ++i) {
    const LaneSegment& lane = lanes_[i];
    if (lane.centerline.empty())
      throw std::invalid_argument("lane " + std::to_string(lane.id) + " has an empty centerline");
    if (!by_id_.emplace(lane.id, i).second)
      throw std::invalid_argument("duplicate lane id " + std::to_string(lane.id));
    for (const auto& p : lane.centerline) bounds_.extend(p);
    for (const auto& p : lane.left_boundary) bounds_.extend(p);
    for (const auto& p : lane.right_boundary) bounds_.extend(p);
  }
  for (const auto& area : areas_) {
    area_bounds_.push_back(polyline_bounds(area.boundary));
    for (const auto& p : area.boundary) bounds_.extend(p);
  }
  build_index();
  build_surface();
}

namespace {
// Marks the cells whose centres lie inside `polygon` (even-odd), one scanline per row. Edges
// are sorted by their lowest y and each row looks only at the edges that span it, so a
// polygon of n vertices over r rows costs O(n log n + r * spanning edges), not O(r * n): a
// lanelet of thousands of boundary points across a large raster stays cheap.
void fill_polygon(const Polyline& polygon, const Vec2& origin, double res, std::size_t w, std::size_t h,
                  std::vector<std::uint8_t>& cells) {
  const std::size_t n = polygon.size();
  if (n < 3) return;
  struct Edge {
    double y_low, y_high;  // the edge spans scanlines y with y_low <= y < y_high
    Vec2 a, c;
  };
  std::vector<Edge> edges;
  edges.reserve(n);
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = polygon[i];
    const Vec2& c = polygon[j];
    const double lo = std::min(a.y(), c.y()), hi = std::max(a.y(), c.y());
    if (lo < hi) edges.push_back({lo, hi, a, c});  // horizontal (or NaN) edges cross no scanline
  }
  if (edges.empty()) return;
  std::sort(edges.begin(), edges.end(), [](const Edge& l, const Edge& r) { return l.y_low < r.y_low; });
  const Bounds b = polyline_bounds(polygon);
  const auto row0 = static_cast<std::size_t>(std::max(0.0, std::floor((b.min.y() - origin.y()) / res)));
  const auto row1 = std::min(h, static_cast<std::size_t>(std::max(0.0, std::ceil((b.max.y() - origin.y()) / res)) + 1));
  std::vector<const Edge*> active;
  std::size_t next = 0;
  std::vector<double> xs;
  for (std::size_t row = row0; row < row1; ++row) {
    const double y = origin.y() + (static_cast<double>(row) + 0.5) * res;
    while (next < edges.size() && edges[next].y_low <= y) active.push_back(&edges[next++]);
    xs.clear();
    for (std::size_t k = 0; k < active.size();) {
      const Edge& e = *active[k];
      if (e.y_high <= y) {  // below this row for good: scanlines only go up
        active[k] = active.back();
        active.pop_back();
        continue;
      }
      const Vec2& a = e.a;
      const Vec2& c = e.c;
      xs.push_back(a.x() + (y - a.y()) * (c.x() - a.x()) / (c.y() - a.y()));
      ++k;
    }
    if (active.empty() && next == edges.size()) break;
    std::sort(xs.begin(), xs.end());
    for (std::size_t k = 0; k + 1 < xs.size(); k += 2) {
      // Cells whose centre x + 0.5 lies in [xs[k], xs[k+1]).
      const double c0 = std::ceil((xs[k] - origin.x()) / res - 0.5);
      const double c1 = std::ceil((xs[k + 1] - origin.x()) / res - 0.5);
      const auto col0 = static_cast<std::size_t>(std::clamp(c0, 0.0, static_cast<double>(w)));
      const auto col1 = static_cast<std::size_t>(std::clamp(c1, 0.0, static_cast<double>(w)));
      if (col0 < col1) std::fill(cells.begin() + static_cast<std::ptrdiff_t>(row * w + col0),
                                 cells.begin() + static_cast<std::ptrdiff_t>(row * w + col1), std::uint8_t{1});
    }
  }
}
}  // namespace

void LaneMap::build_surface() {
  if (bounds_.empty()) return;
  const Vec2 extent = bounds_.max - bounds_.min;
  // Coordinates so far apart that their difference overflows: no raster (nothing is road).
  if (!std::isfinite(extent.x()) || !std::isfinite(extent.y())) return;
  // Keep the raster within ~16 M cells, however large the map, and each side within 65536
  // cells (13 km at 0.2 m): a long, thin map would otherwise give the side that is not thin
  // more rows than a polygon fill can scan in reasonable time, or overflow it.
  surface_resolution_ = std::max({0.2, std::sqrt(extent.x() * extent.y() / 16e6), (extent.x() + 2.0) / 65536.0,
                                  (extent.y() + 2.0) / 65536.0});
  surface_inverse_resolution_ = 1.0 / surface_resolution_;
  surface_origin_ = bounds_.min - Vec2(1.0, 1.0);
  surface_w_ = static_cast<std::size_t>(std::ceil((extent.x() + 2.0) / surface_resolution_));
  surface_h_ = static_cast<std::size_t>(std::ceil((extent.y() + 2.0) / surface_resolution_));
  surface_w_cells_ = static_cast<double>(surface_w_);
  surface_h_cells_ = static_cast<double>(surface_h_);
  surface_.assign(surface_w_ * surface_h_, 0);
  if (!areas_.empty()) {
    // Spans only ever set cells, so overlapping polygons give their union.
    for (const auto& area : areas_)
      fill_polygon(area.boundary, surface_origin_, surface_resolution_, surface_w_, surface_h_, surface_);
    return;
  }
  for (const auto& lane : lanes_) {
    if (lane.left_boundary.size() < 2 || lane.right_boundary.size() < 2) continue;
    Polyline polygon = lane.left_boundary;
    polygon.insert(polygon.end(), lane.right_boundary.rbegin(), lane.right_boundary.rend());
    fill_polygon(polygon, surface_origin_, surface_resolution_, surface_w_, surface_h_, surface_);
  }
}

const LaneSegment* LaneMap::find(LaneId id) const {
  const auto it = by_id_.find(id);
  return it == by_id_.end() ? nullptr : &lanes_[it->second];
}

namespace {
// Cell numbers cell_key can combine without overflowing an int64 (and NaN fails).
bool within_cell_range(double x0, double x1, double y0, double y1) {
  constexpr double limit = 1e12;
  return std::abs(x0) < limit && std::abs(x1) < limit && std::abs(y0) < limit && std::abs(y1) < limit;
}
}  // namespace

void LaneMap::build_index() {
  for (std::uint32_t li = 0; li < lanes_.size(); ++li) {
    const Polyline& c = lanes_[li].centerline;
    const std::size_t segments = c.size() == 1 ? 1 : c.size() - 1;
    for (std::uint32_t si = 0; si < segments; ++si) {
      const Vec2& a = c[si];
      const Vec2& b = c.size() == 1 ? c[si] : c[si + 1];
      // The finest level whose cells the segment's box covers at most kMaxCellsPerSegment
      // of: a short segment lands in a few 10 m cells, a long one in a few coarse cells,
      // so building costs O(segments) however long the segments are (a lanelet resampled
      // into 2000 segments of 600 m once filled 7 M cells).
      bool placed = false;
      for (std::size_t level = 0; level < kLevels && !placed; ++level) {
        const double size = level_cell_size(level);
        const double fx0 = std::floor(std::min(a.x(), b.x()) / size), fx1 = std::floor(std::max(a.x(), b.x()) / size);
        const double fy0 = std::floor(std::min(a.y(), b.y()) / size), fy1 = std::floor(std::max(a.y(), b.y()) / size);
        if (!((fx1 - fx0 + 1.0) * (fy1 - fy0 + 1.0) <= kMaxCellsPerSegment) || !within_cell_range(fx0, fx1, fy0, fy1))
          continue;
        const auto x0 = static_cast<std::int64_t>(fx0), x1 = static_cast<std::int64_t>(fx1);
        const auto y0 = static_cast<std::int64_t>(fy0), y1 = static_cast<std::int64_t>(fy1);
        for (auto cx = x0; cx <= x1; ++cx)
          for (auto cy = y0; cy <= y1; ++cy) grids_[level][cell_key(cx, cy)].push_back({li, si});
        index_entries_ += static_cast<std::size_t>((x1 - x0 + 1) * (y1 - y0 + 1));
        placed = true;
      }
      // Longer than the coarsest cells (or too far out for cell_key's int64 cell numbers):
      // every query checks it.
      if (!placed) {
        long_segments_.push_back({li, si});
        ++index_entries_;
      }
    }
  }
}

std::vector<LaneHit> LaneMap::lanes_within(const Vec2& p, double radius) const {
  if (!(radius >= 0.0) || !std::isfinite(p.x()) || !std::isfinite(p.y())) return {};
  // Best segment per lane among the cells the query disc touches, on every level.
  std::unordered_map<std::uint32_t, std::pair<double, std::uint32_t>> best;
  const auto consider = [&](const CellEntry& e) {
    const Polyline& c = lanes_[e.lane].centerline;
    const Vec2& a = c[e.segment];
    const Vec2& b = c.size() == 1 ? a : c[e.segment + 1];
    const double d = point_segment_distance(p, a, b);
    if (!(d <= radius)) return;
    auto [slot, inserted] = best.try_emplace(e.lane, d, e.segment);
    if (!inserted && d < slot->second.first) slot->second = {d, e.segment};
  };
  const auto visit_cells = [&](const auto& grid, double fx0, double fx1, double fy0, double fy1) {
    const auto x0 = static_cast<std::int64_t>(fx0), x1 = static_cast<std::int64_t>(fx1);
    const auto y0 = static_cast<std::int64_t>(fy0), y1 = static_cast<std::int64_t>(fy1);
    for (auto cx = x0; cx <= x1; ++cx) {
      for (auto cy = y0; cy <= y1; ++cy) {
        const auto it = grid.find(cell_key(cx, cy));
        if (it == grid.end()) continue;
        for (const CellEntry& e : it->second) consider(e);
      }
    }
  };
  for (std::size_t level = 0; level < kLevels; ++level) {
    // Most maps use one or two levels; the finest is always computed, for the check below.
    if (level > 0 && grids_[level].empty()) continue;
    const double size = level_cell_size(level);
    const double fx0 = std::floor((p.x() - radius) / size), fx1 = std::floor((p.x() + radius) / size);
    const double fy0 = std::floor((p.y() - radius) / size), fy1 = std::floor((p.y() + radius) / size);
    // Absurd radius (or a point too far out for int64 cell numbers): refuse, do not hang.
    // Decided on the finest level whether or not it holds segments, so the answer does not
    // depend on where the map's segments lie; coarser levels then have fewer, smaller cells.
    if (level == 0 && (!((fx1 - fx0 + 1.0) * (fy1 - fy0 + 1.0) <= 1e6) || !within_cell_range(fx0, fx1, fy0, fy1)))
      return {};
    if (!grids_[level].empty()) visit_cells(grids_[level], fx0, fx1, fy0, fy1);
  }
  for (const CellEntry& e : long_segments_) consider(e);
  std::vector<LaneHit> hits;
  hits.reserve(best.size());
  for (const auto& [lane_index, found] : best) {
    const LaneSegment& lane = lanes_[lane_index];
    const PolylineProjection proj = project_onto(lane.centerline, p);
    hits.push_back({lane.id, proj.distance, proj.s, proj.heading});
  }
  std::sort(hits.begin(), hits.end(), [](const LaneHit& a, const LaneHit& b) {
    return a.distance != b.distance ? a.distance < b.distance : a.id < b.id;
  });
  return hits;
}

std::optional<LaneHit> LaneMap::nearest_lane(const Vec2& p, double heading,
                                             double max_heading_diff,
                                             double max_distance) const {
  for (const LaneHit& hit : lanes_within(p, max_distance)) {
    if (std::abs(wrap_angle(hit.heading - heading)) <= max_heading_diff) return hit;
  }
  return std::nullopt;
}

bool LaneMap::on_drivable_area(const Vec2& p) const {
  for (std::size_t i = 0; i < areas_.size(); ++i) {
    const Bounds& b = area_bounds_[i];
    if (p.x() < b.min.x() || p.x() > b.max.x() || p.y() < b.min.y() || p.y() > b.max.y()) continue;
    if (polygon_contains(areas_[i].boundary, p)) return true;
  }
  return false;
}

std::vector<std::string> LaneMap::dangling_references() const {
  std::vector<std::string> out;
  auto check = [&](LaneId from, const char* relation, LaneId to) {
    if (!find(to))
      out.push_back("lane " + std::to_string(from) + " " + relation + " " + std::to_string(to) +
                    " is not in the map");
  };
  for (const auto& lane : lanes_) {
    for (LaneId s : lane.successors) check(lane.id, "successor", s);
    for (LaneId s : lane.predecessors) check(lane.id, "predecessor", s);
    if (lane.left_neighbour) check(lane.id, "left neighbour", lane.left_neighbour->id);
    if (lane.right_neighbour) check(lane.id, "right neighbour", lane.right_neighbour->id);
  }
  return out;
}

}  // namespace prime
