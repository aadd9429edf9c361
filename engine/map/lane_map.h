#pragma once
// HD map model: lane segments with their topology, drivable areas, and a spatial index.
#include "geometry/polyline.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

namespace prime {

using LaneId = std::int64_t;

enum class LaneType { Vehicle, Bike, Bus, Pedestrian, Other };
const char* to_string(LaneType t);

// Whether a neighbouring lane is driven the same way as this one.
enum class DrivingDirection { Same, Opposite, Unknown };
const char* to_string(DrivingDirection d);

struct LaneNeighbour {
  LaneId id = 0;
  DrivingDirection direction = DrivingDirection::Unknown;
};

struct LaneSegment {
  LaneId id = 0;
  Polyline centerline;
  Polyline left_boundary;
  Polyline right_boundary;
  // True when the source had no centerline and it was computed from the boundaries.
  bool centerline_from_boundaries = false;
  std::vector<LaneId> successors;
  std::vector<LaneId> predecessors;
  std::optional<LaneNeighbour> left_neighbour;
  std::optional<LaneNeighbour> right_neighbour;
  LaneType type = LaneType::Vehicle;
  bool is_intersection = false;
  // The source's own lane label where it has one (Lanelet2 subtype: road, highway,
  // crosswalk, bicycle_lane...); empty otherwise.
  std::string subtype;
  // Legal speed where the source tags one (Lanelet2 speed_limit), metres per second.
  std::optional<double> speed_limit_mps;
};

// A traffic rule kept for display (Lanelet2 regulatory elements: stop lines, traffic signs
// and lights, right of way): its lines and the lanes it governs. Generation ignores them.
struct RegulatoryElement {
  std::int64_t id = 0;
  std::string subtype;            // speed_limit, traffic_sign, traffic_light, all_way_stop...
  std::vector<Polyline> lines;    // stop lines, sign and light positions (ref_line, refers)
  std::vector<LaneId> lanes;      // lanes that reference the element
};

struct DrivableArea {
  std::int64_t id = 0;
  Polyline boundary;  // closed polygon, first vertex not repeated
};

// A lane found near a query point, measured against its centerline.
struct LaneHit {
  LaneId id = 0;
  double distance = 0.0;   // metres from the query point to the centerline
  double s = 0.0;          // arc length of the foot point along the centerline
  double heading = 0.0;    // centerline direction at the foot point, radians
};

// Immutable once built. The index is a stack of uniform grids of centerline segments (10 m
// cells, then 8 times coarser per level): each segment lies in the finest level where it
// covers a few cells, so a query touches only the few cells around the point on each level
// and building stays linear in the number of segments, however long they are.
class LaneMap {
 public:
  LaneMap() = default;
  // Throws std::invalid_argument on duplicate ids or lanes with an empty centerline.
  LaneMap(std::vector<LaneSegment> lanes, std::vector<DrivableArea> drivable_areas,
          std::vector<RegulatoryElement> regulatory_elements = {});

  const std::vector<LaneSegment>& lanes() const { return lanes_; }
  const std::vector<DrivableArea>& drivable_areas() const { return areas_; }
  const std::vector<RegulatoryElement>& regulatory_elements() const { return regulatory_; }
  const LaneSegment* find(LaneId id) const;
  Bounds bounds() const { return bounds_; }

  // Every lane whose centerline passes within `radius` metres of p, nearest first.
  std::vector<LaneHit> lanes_within(const Vec2& p, double radius) const;

  // The nearest lane within `max_distance` whose direction at the foot point differs from
  // `heading` by at most `max_heading_diff` radians.
  std::optional<LaneHit> nearest_lane(const Vec2& p, double heading, double max_heading_diff,
                                      double max_distance) const;

  // Inside any drivable-area polygon. Maps without drivable areas answer false.
  bool on_drivable_area(const Vec2& p) const;

  // The road surface as a raster, for constraint checks that ask millions of times: the
  // drivable areas where the source has them, otherwise the lane polygons (left boundary
  // then right boundary reversed). Cells are `surface_resolution()` metres; a cell counts
  // as road when its centre is. Outside the map bounds: not road.
  bool on_road_surface(const Vec2& p) const {
    const double fx = (p.x() - surface_origin_.x()) * surface_inverse_resolution_;
    const double fy = (p.y() - surface_origin_.y()) * surface_inverse_resolution_;
    if (!(fx >= 0.0 && fy >= 0.0 && fx < surface_w_cells_ && fy < surface_h_cells_)) return false;
    // Both below 65536 here (build_surface): a signed 32-bit truncation, one instruction,
    // where one to an unsigned 64-bit size takes a comparison and a branch each.
    const auto cx = static_cast<std::size_t>(static_cast<std::int32_t>(fx));
    const auto cy = static_cast<std::size_t>(static_cast<std::int32_t>(fy));
    return surface_[cy * surface_w_ + cx] != 0;
  }
  double surface_resolution() const { return surface_resolution_; }
  bool surface_from_drivable_areas() const { return !areas_.empty(); }

  // Successor/predecessor/neighbour ids that name no lane in this map.
  std::vector<std::string> dangling_references() const;

  // Cell entries the spatial index holds (a segment counts once per cell it is filed in):
  // what building the index cost, for tests and benchmarks.
  std::size_t index_entries() const { return index_entries_; }

 private:
  struct CellEntry {
    std::uint32_t lane;
    std::uint32_t segment;
  };
  std::int64_t cell_key(std::int64_t cx, std::int64_t cy) const { return cx * 1000003LL + cy; }
  void build_index();
  void build_surface();

  std::vector<LaneSegment> lanes_;
  std::vector<DrivableArea> areas_;
  std::vector<RegulatoryElement> regulatory_;
  std::vector<Bounds> area_bounds_;
  std::unordered_map<LaneId, std::uint32_t> by_id_;
  // Level L has cells of 10 * 8^L metres (up to ~5e12 m).
  static constexpr std::size_t kLevels = 14;
  static constexpr double kMaxCellsPerSegment = 64;
  static double level_cell_size(std::size_t level) { return std::ldexp(10.0, 3 * static_cast<int>(level)); }
  std::array<std::unordered_map<std::int64_t, std::vector<CellEntry>>, kLevels> grids_;
  std::vector<CellEntry> long_segments_;  // too big for every level: every query checks them
  std::size_t index_entries_ = 0;
  Bounds bounds_;
  std::vector<std::uint8_t> surface_;
  std::size_t surface_w_ = 0, surface_h_ = 0;
  double surface_w_cells_ = 0.0, surface_h_cells_ = 0.0;  // the same as doubles, for the bounds test
  Vec2 surface_origin_ = Vec2::Zero();
  double surface_resolution_ = 0.2;
  double surface_inverse_resolution_ = 5.0;
};

}  // namespace prime
