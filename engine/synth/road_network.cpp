#include "synth/road_network.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace prime::synth {

const char* to_string(RoadType t) {
  switch (t) {
    case RoadType::Straight: return "straight";
    case RoadType::Curved: return "curved";
    case RoadType::TJunction: return "t_junction";
    case RoadType::FourWay: return "four_way";
    case RoadType::UTurn: return "u_turn";
  }
  return "straight";
}

const std::vector<RoadType>& all_road_types() {
  static const std::vector<RoadType> types{RoadType::Straight, RoadType::Curved, RoadType::TJunction,
                                           RoadType::FourWay, RoadType::UTurn};
  return types;
}

const SynthLane* RoadNetwork::find(LaneId id) const {
  for (const auto& lane : lanes)
    if (lane.segment.id == id) return &lane;
  return nullptr;
}

std::shared_ptr<const LaneMap> RoadNetwork::lane_map() const {
  std::vector<LaneSegment> segments;
  segments.reserve(lanes.size());
  for (const auto& lane : lanes) segments.push_back(lane.segment);
  return std::make_shared<const LaneMap>(std::move(segments), drivable_areas);
}

namespace {

constexpr double kPi = std::numbers::pi;
// How far outside the road edge pedestrians walk.
constexpr double kSidewalkOffset = 2.5;

// Accumulates a network in a local frame; finish() places it and samples the geometry.
class Builder {
 public:
  Builder(RoadType type, Rng& rng) : rng_(rng) {
    net_.type = type;
    // Ids in the range real AV2 archives use, distinct per scene.
    next_lane_id_ = 100'000'000 + static_cast<LaneId>(rng_.below(300'000)) * 1000;
  }

  std::size_t add_curve(ReferenceCurve curve) {
    net_.curves.push_back(std::move(curve));
    return net_.curves.size() - 1;
  }
  const ReferenceCurve& curve(std::size_t i) const { return net_.curves[i]; }

  LaneId add_lane(std::size_t curve, double s_begin, double s_end, double offset, double width,
                  std::string left_mark, std::string right_mark, bool intersection, Turn turn) {
    SynthLane lane;
    lane.segment.id = next_lane_id_;
    next_lane_id_ += 1 + static_cast<LaneId>(rng_.below(9));
    lane.segment.is_intersection = intersection;
    lane.segment.type = LaneType::Vehicle;
    lane.left_mark = std::move(left_mark);
    lane.right_mark = std::move(right_mark);
    lane.curve = curve;
    lane.s_begin = s_begin;
    lane.s_end = s_end;
    lane.offset = offset;
    lane.width = width;
    lane.turn = turn;
    net_.lanes.push_back(std::move(lane));
    return net_.lanes.back().segment.id;
  }

  SynthLane& lane(LaneId id) {
    for (auto& l : net_.lanes)
      if (l.segment.id == id) return l;
    throw std::logic_error("synth: unknown lane id");
  }

  void link(LaneId from, LaneId to) {
    lane(from).segment.successors.push_back(to);
    lane(to).segment.predecessors.push_back(from);
  }
  void same_direction_neighbours(LaneId left, LaneId right) {
    lane(left).segment.right_neighbour = LaneNeighbour{right, DrivingDirection::Same};
    lane(right).segment.left_neighbour = LaneNeighbour{left, DrivingDirection::Same};
  }
  // Innermost lanes of an undivided two-way road: each is the other's left neighbour.
  void opposite_neighbours(LaneId a, LaneId b) {
    lane(a).segment.left_neighbour = LaneNeighbour{b, DrivingDirection::Opposite};
    lane(b).segment.left_neighbour = LaneNeighbour{a, DrivingDirection::Opposite};
  }

  void add_area(Polyline polygon) { local_areas_.push_back(std::move(polygon)); }
  void add_crossing(Polyline edge1, Polyline edge2) {
    net_.crossings.push_back({0, std::move(edge1), std::move(edge2)});
  }
  void add_sidewalk(Polyline line) { net_.sidewalks.push_back(std::move(line)); }
  void add_stop_line(std::vector<LaneId> lanes) { net_.stop_lines.push_back(std::move(lanes)); }

  RoadNetwork finish() {
    const double angle = rng_.uniform(-kPi, kPi);
    const Vec2 shift(std::round(rng_.uniform(-3000.0, 3000.0)), std::round(rng_.uniform(-3000.0, 3000.0)));
    auto place = [&](Polyline& line) {
      for (auto& p : line) p = rotate(p, angle) + shift;
    };
    for (auto& c : net_.curves) c = c.transformed(angle, shift);
    for (auto& line : net_.sidewalks) place(line);
    std::int64_t next_id = next_lane_id_ + 1000;
    for (auto& crossing : net_.crossings) {
      place(crossing.edge1);
      place(crossing.edge2);
      crossing.id = next_id++;
    }
    for (auto& polygon : local_areas_) {
      place(polygon);
      net_.drivable_areas.push_back({next_id++, std::move(polygon)});
    }
    for (auto& lane : net_.lanes) {
      const ReferenceCurve& c = net_.curves[lane.curve];
      auto sampled = [&](double offset) { return sample_offset(c, lane.s_begin, lane.s_end, offset, 0.25); };
      lane.segment.centerline = simplify(sampled(lane.offset), 0.01, 8.0);
      lane.segment.left_boundary = simplify(sampled(lane.offset + 0.5 * lane.width), 0.02, 40.0);
      lane.segment.right_boundary = simplify(sampled(lane.offset - 0.5 * lane.width), 0.02, 40.0);
    }
    return std::move(net_);
  }

  Rng& rng() { return rng_; }

 private:
  Rng& rng_;
  RoadNetwork net_;
  std::vector<Polyline> local_areas_;
  LaneId next_lane_id_ = 0;
};

// The band of `curve` between two lateral offsets (left-positive), as a closed polygon. It
// runs a metre past both ends along the end tangents: lanes end exactly at s_begin/s_end,
// and a point on the polygon's edge could count as outside.
Polyline band_polygon(const ReferenceCurve& curve, double s_begin, double s_end, double left_offset,
                      double right_offset) {
  const double h0 = curve.pose_at(s_begin).heading, h1 = curve.pose_at(s_end).heading;
  const Vec2 back = -Vec2(std::cos(h0), std::sin(h0)), ahead(std::cos(h1), std::sin(h1));
  auto edge = [&](double offset) {
    Polyline line = simplify(sample_offset(curve, s_begin, s_end, offset, 1.0), 0.02, 1e9);
    line.insert(line.begin(), line.front() + back);
    line.push_back(line.back() + ahead);
    return line;
  };
  const Polyline left = edge(left_offset);
  const Polyline right = edge(right_offset);
  Polyline polygon = left;
  polygon.insert(polygon.end(), right.rbegin(), right.rend());
  return polygon;
}

// One driving direction along a curve: lanes[segment][lane], lane 0 next to the centre.
std::vector<std::vector<LaneId>> add_carriageway(Builder& b, std::size_t curve, const std::vector<double>& breaks,
                                                 int lane_count, double inner_edge, double width,
                                                 const std::string& inner_mark) {
  std::vector<std::vector<LaneId>> lanes(breaks.size() - 1);
  for (std::size_t j = 0; j + 1 < breaks.size(); ++j) {
    for (int i = 0; i < lane_count; ++i) {
      const double offset = -(inner_edge + (i + 0.5) * width);
      lanes[j].push_back(b.add_lane(curve, breaks[j], breaks[j + 1], offset, width,
                                    i == 0 ? inner_mark : "DASHED_WHITE",
                                    i == lane_count - 1 ? "SOLID_WHITE" : "DASHED_WHITE", false, Turn::None));
    }
    for (int i = 0; i + 1 < lane_count; ++i) b.same_direction_neighbours(lanes[j][i], lanes[j][i + 1]);
    if (j > 0)
      for (int i = 0; i < lane_count; ++i) b.link(lanes[j - 1][i], lanes[j][i]);
  }
  return lanes;
}

struct TwoWayRoad {
  std::size_t forward_curve = 0;
  std::size_t backward_curve = 0;
  // forward[j] covers forward arc length [breaks[j], breaks[j+1]]; backward[j] the mirror
  // image, so backward[segments-1-j] lies beside forward[j].
  std::vector<std::vector<LaneId>> forward, backward;
  double length = 0.0;
  double left_edge = 0.0;   // offsets of the road edges on the forward curve
  double right_edge = 0.0;
};

TwoWayRoad add_two_way_road(Builder& b, const ReferenceCurve& forward, const std::vector<double>& breaks,
                            int forward_lanes, int backward_lanes, double width, double median,
                            bool with_area) {
  TwoWayRoad road;
  road.length = forward.length();
  road.forward_curve = b.add_curve(forward);
  road.backward_curve = b.add_curve(forward.reversed());
  std::vector<double> mirrored;
  for (auto it = breaks.rbegin(); it != breaks.rend(); ++it) mirrored.push_back(road.length - *it);
  const bool divided = median > 0.0;
  const std::string centre_mark = divided ? "SOLID_YELLOW" : "DOUBLE_SOLID_YELLOW";
  road.forward = add_carriageway(b, road.forward_curve, breaks, forward_lanes, 0.5 * median, width, centre_mark);
  road.backward = add_carriageway(b, road.backward_curve, mirrored, backward_lanes, 0.5 * median, width, centre_mark);
  const std::size_t segments = breaks.size() - 1;
  if (!divided)
    for (std::size_t j = 0; j < segments; ++j) b.opposite_neighbours(road.forward[j][0], road.backward[segments - 1 - j][0]);
  road.left_edge = 0.5 * median + backward_lanes * width;
  road.right_edge = -(0.5 * median + forward_lanes * width);
  const ReferenceCurve& c = b.curve(road.forward_curve);
  if (with_area) {
    if (divided) {
      b.add_area(band_polygon(c, 0.0, road.length, -0.5 * median, road.right_edge));
      b.add_area(band_polygon(c, 0.0, road.length, road.left_edge, 0.5 * median));
    } else {
      b.add_area(band_polygon(c, 0.0, road.length, road.left_edge, road.right_edge));
    }
  }
  for (double side : {road.left_edge + kSidewalkOffset, road.right_edge - kSidewalkOffset})
    b.add_sidewalk(simplify(sample_offset(c, 0.0, road.length, side, 1.0), 0.02, 10.0));
  return road;
}

std::vector<double> even_breaks(double length, double target_segment) {
  const int n = std::max(1, static_cast<int>(std::lround(length / target_segment)));
  std::vector<double> breaks;
  for (int i = 0; i <= n; ++i) breaks.push_back(length * i / n);
  return breaks;
}

Vec2 unit(double a) { return {std::cos(a), std::sin(a)}; }

RoadNetwork build_straight(Rng& rng) {
  Builder b(RoadType::Straight, rng);
  const double width = rng.uniform(3.3, 3.8);
  const double length = rng.uniform(240.0, 280.0);
  const double crossing = length * rng.uniform(0.5, 0.6);
  const double crossing_width = 3.0;
  const double after = crossing + crossing_width + 2.0;
  const std::vector<double> breaks{0.0, 0.5 * crossing, crossing, after, 0.5 * (after + length), length};
  const ReferenceCurve forward(Vec2(-0.5 * length, 0.0), 0.0, {{length, 0.0, 0.0}});
  const TwoWayRoad road = add_two_way_road(b, forward, breaks, 3, 2, width, 0.0, true);
  const ReferenceCurve& c = b.curve(road.forward_curve);
  // The crosswalk lies between the two stop lines: forward traffic stops where segment 1
  // ends, backward traffic where the mirror of segment 3 ends.
  auto across = [&](double s) {
    return Polyline{c.offset_point(s, road.left_edge), c.offset_point(s, road.right_edge)};
  };
  b.add_crossing(across(crossing + 1.0), across(crossing + 1.0 + crossing_width));
  b.add_stop_line(road.forward[1]);
  b.add_stop_line(road.backward[breaks.size() - 2 - 3]);
  return b.finish();
}

RoadNetwork build_curved(Rng& rng) {
  Builder b(RoadType::Curved, rng);
  const double width = rng.uniform(3.3, 3.8);
  const double sign = rng.chance(0.5) ? 1.0 : -1.0;
  const double k1 = sign / rng.uniform(40.0, 90.0);
  const double k2 = (rng.chance(0.7) ? -sign : sign) / rng.uniform(40.0, 120.0);
  const double t1 = rng.uniform(20.0, 30.0), a1 = rng.uniform(30.0, 55.0);
  const double t2 = rng.uniform(20.0, 30.0), a2 = rng.uniform(30.0, 55.0);
  const std::vector<CurvePiece> pieces{
      {rng.uniform(25.0, 40.0), 0.0, 0.0}, {t1, 0.0, k1}, {a1, k1, k1}, {t1, k1, 0.0},
      {rng.uniform(15.0, 30.0), 0.0, 0.0}, {t2, 0.0, k2}, {a2, k2, k2}, {t2, k2, 0.0},
      {rng.uniform(25.0, 40.0), 0.0, 0.0}};
  ReferenceCurve local(Vec2(0.0, 0.0), 0.0, pieces);
  // Centre the road on the origin so placement spreads scenes evenly.
  const Vec2 mid = local.pose_at(0.5 * local.length()).position;
  const ReferenceCurve forward(-mid, 0.0, pieces);
  add_two_way_road(b, forward, even_breaks(forward.length(), 55.0), 2, 2, width, 0.0, true);
  return b.finish();
}

RoadNetwork build_u_turn(Rng& rng) {
  Builder b(RoadType::UTurn, rng);
  const double width = rng.uniform(3.3, 3.7);
  const double median = rng.uniform(4.0, 5.0);
  const double length = rng.uniform(230.0, 260.0);
  const double s_turn = length * rng.uniform(0.55, 0.65);
  const std::vector<double> breaks{0.0, 0.5 * s_turn, s_turn, 0.5 * (s_turn + length), length};
  const ReferenceCurve forward(Vec2(-0.5 * length, 0.0), 0.0, {{length, 0.0, 0.0}});
  const TwoWayRoad road = add_two_way_road(b, forward, breaks, 2, 2, width, median, true);
  const ReferenceCurve& c = b.curve(road.forward_curve);
  // Median opening: from the inner forward lane into the outer backward lane, a half
  // circle wide enough (radius ~5.5 m) for an ordinary car.
  const double from_offset = -(0.5 * median + 0.5 * width);
  const double to_offset = 0.5 * median + 1.5 * width;
  const double radius = 0.5 * (to_offset - from_offset);
  const CurvePose at = c.pose_at(s_turn);
  const ReferenceCurve half_turn(c.offset_point(s_turn, from_offset), at.heading,
                                 {{kPi * radius, 1.0 / radius, 1.0 / radius}});
  b.add_area(band_polygon(c, s_turn - 3.0, s_turn + radius + 3.0, 0.5 * median + 0.5, -0.5 * median - 0.5));
  // `c` refers into the curve list, which the next line may reallocate.
  const std::size_t turn_curve = b.add_curve(half_turn);
  const LaneId connector = b.add_lane(turn_curve, 0.0, half_turn.length(), 0.0, width, "NONE", "NONE", true, Turn::UTurn);
  const std::size_t segments = breaks.size() - 1;
  b.link(road.forward[1][0], connector);
  b.link(connector, road.backward[segments - 1 - 1][1]);
  return b.finish();
}

struct ArmSpec {
  double angle = 0.0;   // direction from the junction centre out along the arm
  double edge = 10.0;   // distance of the stop line (box edge) from the centre
  double length = 100.0;
  int lanes_in = 1;
  int lanes_out = 1;
  bool left_turn_lane = false;  // incoming lane 0 turns left only
};

struct BuiltArm {
  ArmSpec spec;
  TwoWayRoad road;
  double width = 3.5;
  std::vector<LaneId> incoming() const { return road.forward.back(); }
  std::vector<LaneId> outgoing() const { return road.backward.front(); }
};

// Arms meeting in a box around the origin, every legal connector between them
// (right-hand traffic; no U-turns inside junctions).
void add_junction(Builder& b, std::vector<ArmSpec> specs, double width, Polyline box) {
  std::vector<BuiltArm> arms;
  for (const auto& spec : specs) {
    const Vec2 u = unit(spec.angle);
    const ReferenceCurve forward((spec.edge + spec.length) * u, spec.angle + kPi, {{spec.length, 0.0, 0.0}});
    BuiltArm arm{spec, add_two_way_road(b, forward, even_breaks(spec.length, 50.0), spec.lanes_in, spec.lanes_out,
                                        width, 0.0, false),
                 width};
    const ReferenceCurve& c = b.curve(arm.road.forward_curve);
    // The box polygon reaches 0.5 m past the stop lines, so arm and box overlap instead of
    // merely touching (a point on a shared edge could fall outside both).
    b.add_area(band_polygon(c, 0.0, spec.length, arm.road.left_edge, arm.road.right_edge));
    const Vec2 n = unit(spec.angle + 0.5 * kPi);
    const double half = std::max(spec.lanes_in, spec.lanes_out) * width;
    auto across = [&](double d) { return Polyline{d * u - half * n, d * u + half * n}; };
    b.add_crossing(across(spec.edge - 0.5), across(spec.edge - 3.5));
    b.add_stop_line(arm.incoming());
    arms.push_back(std::move(arm));
  }
  b.add_area(std::move(box));

  for (const auto& from : arms) {
    const double heading_in = b.curve(from.road.forward_curve).pose_at(from.road.length).heading;
    for (const auto& to : arms) {
      if (&from == &to) continue;
      const double heading_out = b.curve(to.road.backward_curve).pose_at(0.0).heading;
      const double turn_angle = wrap_angle(heading_out - heading_in);
      const Turn turn = std::abs(turn_angle) < 0.5 ? Turn::Straight : turn_angle > 0 ? Turn::Left : Turn::Right;
      std::vector<std::pair<int, int>> pairs;  // incoming lane -> outgoing lane
      const int first_through = from.spec.left_turn_lane ? 1 : 0;
      if (turn == Turn::Left) pairs.push_back({0, 0});
      if (turn == Turn::Right) pairs.push_back({from.spec.lanes_in - 1, to.spec.lanes_out - 1});
      if (turn == Turn::Straight)
        for (int i = first_through; i < from.spec.lanes_in; ++i) pairs.push_back({i, std::min(i, to.spec.lanes_out - 1)});
      for (const auto& [i, j] : pairs) {
        // Copies, not references: adding lanes and curves below reallocates both lists.
        const SynthLane in_lane = b.lane(from.incoming()[i]);
        const SynthLane out_lane = b.lane(to.outgoing()[j]);
        const Vec2 start = b.curve(in_lane.curve).offset_point(in_lane.s_end, in_lane.offset);
        const Vec2 end = b.curve(out_lane.curve).offset_point(out_lane.s_begin, out_lane.offset);
        const std::size_t curve = b.add_curve(ReferenceCurve::fillet(start, heading_in, end, heading_out));
        const double length = b.curve(curve).length();
        const LaneId connector = b.add_lane(curve, 0.0, length, 0.0, width, "NONE", "NONE", true, turn);
        b.link(in_lane.segment.id, connector);
        b.link(connector, out_lane.segment.id);
      }
    }
  }
}

Polyline rectangle(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

RoadNetwork build_t_junction(Rng& rng) {
  Builder b(RoadType::TJunction, rng);
  const double width = rng.uniform(3.3, 3.7);
  // Box sizes chosen so right turns keep a radius of 7 m or more.
  const double main_edge = 0.5 * width + rng.uniform(7.5, 9.0);
  const double side_edge = 1.5 * width + rng.uniform(7.0, 8.5);
  const double arm_length = rng.uniform(95.0, 110.0);
  std::vector<ArmSpec> arms{
      {kPi, main_edge, arm_length, 2, 2, false},
      {0.0, main_edge, arm_length, 2, 2, false},
      {-0.5 * kPi, side_edge, arm_length, 1, 1, false},
  };
  add_junction(b, arms, width, rectangle(-main_edge - 0.5, -side_edge - 0.5, main_edge + 0.5, 2.0 * width));
  return b.finish();
}

RoadNetwork build_four_way(Rng& rng) {
  Builder b(RoadType::FourWay, rng);
  const double width = rng.uniform(3.3, 3.7);
  const double edge = 1.5 * width + rng.uniform(7.5, 9.0);
  const double arm_length = rng.uniform(95.0, 110.0);
  std::vector<ArmSpec> arms;
  for (int k = 0; k < 4; ++k) arms.push_back({0.5 * kPi * k, edge, arm_length, 2, 2, true});
  add_junction(b, arms, width, rectangle(-edge - 0.5, -edge - 0.5, edge + 0.5, edge + 0.5));
  return b.finish();
}

}  // namespace

RoadNetwork build_road(RoadType type, Rng& rng) {
  switch (type) {
    case RoadType::Straight: return build_straight(rng);
    case RoadType::Curved: return build_curved(rng);
    case RoadType::TJunction: return build_t_junction(rng);
    case RoadType::FourWay: return build_four_way(rng);
    case RoadType::UTurn: return build_u_turn(rng);
  }
  throw std::invalid_argument("build_road: unknown road type");
}

}  // namespace prime::synth
