// The scene synthesizer: determinism, physical plausibility of the noise-free motion, lane
// graph consistency, and coverage of road types and maneuvers by the default run.
#include "synth/scene_generator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace prime::synth {
namespace {

constexpr std::uint64_t kSeed = 7;
constexpr std::size_t kDefaultCount = 24;

// Generating is the slow part; the first 24 scenes of seed 7 (the committed samples) are
// shared by the tests below.
const std::vector<SynthScene>& default_scenes() {
  static const std::vector<SynthScene> scenes = [] {
    std::vector<SynthScene> out;
    for (std::size_t i = 0; i < kDefaultCount; ++i) out.push_back(generate_scene(kSeed, i));
    return out;
  }();
  return scenes;
}

std::string where(const SynthScene& s, const TruthTrack& t, std::size_t k) {
  return "scene " + std::to_string(s.index) + " (" + to_string(s.road) + ") track " + t.id + " (" +
         to_string(t.maneuver) + ") step " + std::to_string(k);
}

bool present3(const TruthTrack& t, std::size_t k) {
  return k >= 1 && k + 1 < t.present.size() && t.present[k - 1] && t.present[k] && t.present[k + 1];
}

TEST(SynthScene, SameSeedAndIndexGiveIdenticalScenes) {
  for (std::uint64_t index : {0u, 3u, 9u}) {
    const SynthScene a = generate_scene(kSeed, index);
    const SynthScene b = generate_scene(kSeed, index);
    EXPECT_EQ(a.scenario_id, b.scenario_id);
    EXPECT_EQ(a.scene.metadata, b.scene.metadata);
    ASSERT_EQ(a.scene.tracks.size(), b.scene.tracks.size());
    for (std::size_t t = 0; t < a.scene.tracks.size(); ++t) {
      const Track& x = a.scene.tracks[t];
      const Track& y = b.scene.tracks[t];
      EXPECT_EQ(x.id, y.id);
      EXPECT_EQ(x.valid, y.valid);
      for (std::size_t k = 0; k < x.steps(); ++k) {
        EXPECT_EQ(x.position[k], y.position[k]);
        EXPECT_EQ(x.heading[k], y.heading[k]);
        EXPECT_EQ(x.velocity[k], y.velocity[k]);
      }
    }
    ASSERT_EQ(a.network.lanes.size(), b.network.lanes.size());
    for (std::size_t l = 0; l < a.network.lanes.size(); ++l) {
      EXPECT_EQ(a.network.lanes[l].segment.id, b.network.lanes[l].segment.id);
      EXPECT_EQ(a.network.lanes[l].segment.centerline, b.network.lanes[l].segment.centerline);
    }
  }
}

TEST(SynthScene, DifferentSeedsOrIndicesGiveDifferentScenes) {
  const SynthScene a = generate_scene(kSeed, 0);
  const SynthScene b = generate_scene(kSeed + 1, 0);
  const SynthScene c = generate_scene(kSeed, 5);  // same road type and maneuver as index 0
  EXPECT_NE(a.scenario_id, b.scenario_id);
  EXPECT_NE(a.scenario_id, c.scenario_id);
  EXPECT_EQ(a.road, c.road);
  const Track* fa = a.scene.find_track(*a.scene.focal_track_id);
  const Track* fb = b.scene.find_track(*b.scene.focal_track_id);
  const Track* fc = c.scene.find_track(*c.scene.focal_track_id);
  ASSERT_TRUE(fa && fb && fc);
  EXPECT_NE(fa->position[0], fb->position[0]);
  EXPECT_NE(fa->position[0], fc->position[0]);
}

TEST(SynthScene, ScenarioIdsAreUuidShapedAndDistinct) {
  std::set<std::string> seen;
  for (std::uint64_t i = 0; i < 100; ++i) {
    const std::string id = scenario_id_for(kSeed, i);
    ASSERT_EQ(id.size(), 36u) << id;
    EXPECT_EQ(id[8], '-');
    EXPECT_EQ(id[14], '4') << id;  // version nibble
    EXPECT_TRUE(seen.insert(id).second) << id;
  }
}

TEST(SynthScene, FirstTwentyFourCoverEveryRoadTypeAndManeuver) {
  std::set<RoadType> roads;
  std::set<Maneuver> maneuvers;
  for (const SynthScene& s : default_scenes()) {
    roads.insert(s.road);
    maneuvers.insert(s.focal_maneuver);
    EXPECT_EQ(s.scene.metadata.at("road"), to_string(s.road));
    EXPECT_EQ(s.scene.metadata.at("focal_maneuver"), to_string(s.focal_maneuver));
    EXPECT_EQ(s.maneuvers.at(*s.scene.focal_track_id), to_string(s.focal_maneuver));
  }
  for (RoadType r : all_road_types()) EXPECT_TRUE(roads.count(r)) << "road type " << to_string(r) << " missing";
  for (Maneuver m : driving_maneuvers()) EXPECT_TRUE(maneuvers.count(m)) << "maneuver " << to_string(m) << " missing";
}

TEST(SynthScene, ScenesHaveTheForecastingShape) {
  for (const SynthScene& s : default_scenes()) {
    const Scene& scene = s.scene;
    EXPECT_EQ(scene.num_steps, 110u);
    EXPECT_EQ(scene.observed_steps, 50u);
    EXPECT_DOUBLE_EQ(scene.dt, 0.1);
    EXPECT_EQ(scene.timestamps_ns.size(), 110u);
    EXPECT_EQ(scene.metadata.at("generator"), "prime synth");
    ASSERT_TRUE(scene.focal_track_id);
    const Track* focal = scene.find_track(*scene.focal_track_id);
    ASSERT_NE(focal, nullptr);
    EXPECT_EQ(focal->role, TrackRole::Focal);
    EXPECT_TRUE(focal->valid_over(0, 109)) << "scene " << s.index;
    EXPECT_TRUE(is_vehicle(focal->type));
    ASSERT_EQ(s.truth.size(), scene.tracks.size());
    int focal_count = 0;
    for (std::size_t t = 0; t < scene.tracks.size(); ++t) {
      const Track& track = scene.tracks[t];
      EXPECT_EQ(track.id, s.truth[t].id);
      EXPECT_EQ(track.steps(), 110u);
      EXPECT_EQ(track.position.size(), 110u);
      EXPECT_GT(track.valid_count(), 0u);
      focal_count += track.role == TrackRole::Focal;
      if (track.role == TrackRole::Scored) {
        EXPECT_TRUE(track.valid_over(0, 109));
      }
      for (std::size_t k = 0; k < 110; ++k) {
        // A reported detection is always of an agent that was really there.
        if (track.valid[k]) {
          EXPECT_TRUE(s.truth[t].present[k]) << track.id << " step " << k;
        }
      }
      if (t > 0) {
        EXPECT_LT(scene.tracks[t - 1].id, track.id);  // AV2 order
      }
    }
    EXPECT_EQ(focal_count, 1);
  }
}

TEST(SynthScene, SomeScenesHaveScoredTracksAndNonVehicles) {
  int scored = 0, pedestrians = 0, cyclists = 0, av = 0, fragments = 0;
  for (const SynthScene& s : default_scenes()) {
    for (const Track& t : s.scene.tracks) {
      scored += t.role == TrackRole::Scored;
      fragments += t.role == TrackRole::Fragment;
      pedestrians += t.type == AgentType::Pedestrian;
      cyclists += t.type == AgentType::Cyclist;
      av += t.id == "AV";
    }
  }
  EXPECT_GE(scored, 12);
  EXPECT_GE(pedestrians, 5);
  EXPECT_GE(cyclists, 3);
  EXPECT_GE(av, 12);
  EXPECT_GE(fragments, 5);
}

TEST(SynthScene, VehiclesStayOnTheDrivableArea) {
  for (const SynthScene& s : default_scenes()) {
    for (const TruthTrack& t : s.truth) {
      if (!is_vehicle(t.type) && t.type != AgentType::Cyclist) continue;
      for (std::size_t k = 0; k < t.present.size(); ++k) {
        if (!t.present[k]) continue;
        ASSERT_TRUE(s.scene.map->on_drivable_area(t.position[k])) << where(s, t, k);
      }
    }
  }
}

TEST(SynthScene, VehicleAccelerationStaysWithinPhysicalLimits) {
  constexpr double dt = 0.1;
  double worst = 0.0;
  for (const SynthScene& s : default_scenes()) {
    for (const TruthTrack& t : s.truth) {
      if (!is_vehicle(t.type)) continue;
      for (std::size_t k = 1; k + 1 < t.present.size(); ++k) {
        if (!present3(t, k)) continue;
        // Total acceleration (longitudinal and centripetal) by central differences.
        const double a = (t.position[k + 1] - 2.0 * t.position[k] + t.position[k - 1]).norm() / (dt * dt);
        worst = std::max(worst, a);
        ASSERT_LE(a, 8.0) << where(s, t, k);
        EXPECT_LE(t.speed[k], 20.0) << where(s, t, k);
        EXPECT_GE(t.speed[k], 0.0) << where(s, t, k);
      }
    }
  }
  EXPECT_GT(worst, 0.5);  // traffic does brake and turn
}

TEST(SynthScene, VehiclePathCurvatureIsDrivable) {
  for (const SynthScene& s : default_scenes()) {
    for (const TruthTrack& t : s.truth) {
      if (!is_vehicle(t.type)) continue;
      for (std::size_t k = 1; k + 1 < t.present.size(); ++k) {
        if (!present3(t, k)) continue;
        const Vec2 a = t.position[k - 1], b = t.position[k], c = t.position[k + 1];
        const double ab = (b - a).norm(), bc = (c - b).norm(), ca = (a - c).norm();
        // Below 2 m/s a step is shorter than the error of the finite difference allows.
        if (ab < 0.2 || bc < 0.2) continue;
        const Vec2 u = b - a, v = c - b;
        const double cross = std::abs(u.x() * v.y() - u.y() * v.x());
        const double curvature = 2.0 * cross / (ab * bc * ca);  // Menger curvature
        ASSERT_LE(curvature, 1.0 / 3.0) << where(s, t, k);
      }
    }
  }
}

TEST(SynthScene, HeadingsFollowTheMotion) {
  for (const SynthScene& s : default_scenes()) {
    for (const TruthTrack& t : s.truth) {
      for (std::size_t k = 1; k + 1 < t.present.size(); ++k) {
        if (!present3(t, k)) continue;
        const Vec2 d = t.position[k + 1] - t.position[k - 1];
        if (d.norm() < 0.4) continue;
        const double motion = std::atan2(d.y(), d.x());
        ASSERT_LT(std::abs(wrap_angle(t.heading[k] - motion)), 0.1) << where(s, t, k);
      }
    }
  }
}

TEST(SynthScene, ReportedTracksCarryTrackerNoise) {
  for (const SynthScene& s : default_scenes()) {
    const Track& focal = *s.scene.find_track(*s.scene.focal_track_id);
    const TruthTrack& truth = *std::find_if(s.truth.begin(), s.truth.end(), [&](const TruthTrack& t) { return t.id == focal.id; });
    double sum = 0.0, worst = 0.0;
    for (std::size_t k = 0; k < 110; ++k) {
      const double e = (focal.position[k] - truth.position[k]).norm();
      sum += e;
      worst = std::max(worst, e);
    }
    EXPECT_GT(sum / 110.0, 0.005) << "scene " << s.index;
    EXPECT_LT(sum / 110.0, 0.1) << "scene " << s.index;
    EXPECT_LT(worst, 0.3) << "scene " << s.index;
  }
}

TEST(SynthScene, LaneGraphIsConsistent) {
  for (const SynthScene& s : default_scenes()) {
    const LaneMap& map = *s.scene.map;
    EXPECT_TRUE(map.dangling_references().empty()) << "scene " << s.index;
    EXPECT_FALSE(map.drivable_areas().empty());
    for (const LaneSegment& lane : map.lanes()) {
      const std::string at = "scene " + std::to_string(s.index) + " lane " + std::to_string(lane.id);
      for (LaneId next : lane.successors) {
        const LaneSegment* n = map.find(next);
        ASSERT_NE(n, nullptr) << at;
        EXPECT_EQ(std::count(n->predecessors.begin(), n->predecessors.end(), lane.id), 1) << at;
        // Linked lanes meet end to start.
        EXPECT_LT((lane.centerline.back() - n->centerline.front()).norm(), 0.05) << at;
      }
      for (LaneId prev : lane.predecessors) {
        const LaneSegment* p = map.find(prev);
        ASSERT_NE(p, nullptr) << at;
        EXPECT_EQ(std::count(p->successors.begin(), p->successors.end(), lane.id), 1) << at;
      }
      auto check_neighbour = [&](const std::optional<LaneNeighbour>& n, bool is_left) {
        if (!n) return;
        const LaneSegment* other = map.find(n->id);
        ASSERT_NE(other, nullptr) << at;
        // Same direction: I am its right (left) neighbour; opposite: we are each other's left.
        const auto& back = n->direction == DrivingDirection::Same ? (is_left ? other->right_neighbour : other->left_neighbour)
                                                                  : other->left_neighbour;
        ASSERT_TRUE(back) << at;
        EXPECT_EQ(back->id, lane.id) << at;
        EXPECT_LT(map.lanes_within(lane.centerline.front(), 5.0).size(), 20u);
      };
      check_neighbour(lane.left_neighbour, true);
      check_neighbour(lane.right_neighbour, false);
      // Lane width 3-4 m, measured between the boundaries at the middle of the lane.
      const auto arc = cumulative_arc_length(lane.centerline);
      const Vec2 mid = point_at(lane.centerline, arc, 0.5 * arc.back());
      const double width = project_onto(lane.left_boundary, mid).distance + project_onto(lane.right_boundary, mid).distance;
      EXPECT_GE(width, 3.0) << at;
      EXPECT_LE(width, 4.0) << at;
      if (!lane.is_intersection) {
        EXPECT_TRUE(map.on_drivable_area(mid)) << at;
      }
    }
    for (const SynthLane& lane : s.network.lanes) {
      const ReferenceCurve& c = s.network.curves[lane.curve];
      // An offset lane bends 1/(1/k - d): check the sharper side.
      const double k = c.max_abs_curvature();
      const double k_lane = k / std::max(1e-9, 1.0 - k * std::abs(lane.offset));
      EXPECT_LE(k_lane, 1.0 / 3.0) << "scene " << s.index << " lane " << lane.segment.id;
    }
  }
}

TEST(SynthScene, FocalManeuversHappenAsLabelled) {
  for (const SynthScene& s : default_scenes()) {
    const TruthTrack& f = *std::find_if(s.truth.begin(), s.truth.end(),
                                        [&](const TruthTrack& t) { return t.id == *s.scene.focal_track_id; });
    const std::string at = "scene " + std::to_string(s.index) + " " + to_string(s.focal_maneuver);
    const double turned = [&] {
      double sum = 0.0;
      for (std::size_t k = 1; k < 110; ++k) sum += wrap_angle(f.heading[k] - f.heading[k - 1]);
      return sum;
    }();
    auto has_turn = [&](Turn turn) {
      return std::any_of(f.route.begin(), f.route.end(), [&](LaneId id) { return s.network.find(id)->turn == turn; });
    };
    // The route moves from a lane to the successor of its left (right) neighbour.
    auto changes_lane = [&](bool left) {
      for (std::size_t i = 0; i + 1 < f.route.size(); ++i) {
        const auto& n = left ? s.network.find(f.route[i])->segment.left_neighbour
                             : s.network.find(f.route[i])->segment.right_neighbour;
        if (!n || n->direction != DrivingDirection::Same) continue;
        const auto& next = s.network.find(n->id)->segment.successors;
        if (std::count(next.begin(), next.end(), f.route[i + 1])) return true;
      }
      return false;
    };
    switch (s.focal_maneuver) {
      case Maneuver::TurnLeft:
        EXPECT_TRUE(has_turn(Turn::Left)) << at;
        EXPECT_GT(turned, 1.2) << at;
        break;
      case Maneuver::TurnRight:
        EXPECT_TRUE(has_turn(Turn::Right)) << at;
        EXPECT_LT(turned, -1.2) << at;
        break;
      case Maneuver::UTurn:
        EXPECT_TRUE(has_turn(Turn::UTurn)) << at;
        EXPECT_GT(turned, 2.8) << at;
        break;
      case Maneuver::ChangeLaneLeft: EXPECT_TRUE(changes_lane(true)) << at; break;
      case Maneuver::ChangeLaneRight: EXPECT_TRUE(changes_lane(false)) << at; break;
      case Maneuver::BrakeToStop:
        EXPECT_GT(f.speed[0], 5.0) << at;
        EXPECT_LT(f.speed[109], 0.2) << at;
        break;
      case Maneuver::AccelerateFromRest:
        EXPECT_LT(f.speed[0], 0.05) << at;
        EXPECT_GT(f.speed[109], 3.0) << at;
        break;
      case Maneuver::KeepLane: EXPECT_LT(std::abs(turned), 1.0) << at; break;
      default: break;
    }
  }
}

TEST(SynthScene, DefectsAreListedAndFindable) {
  std::map<std::string, int> kinds;
  for (const SynthScene& s : default_scenes()) {
    for (const Defect& d : s.defects) {
      ++kinds[d.type];
      ASSERT_FALSE(d.tracks.empty());
      for (const auto& id : d.tracks) EXPECT_NE(s.scene.find_track(id), nullptr) << id;
      EXPECT_LE(d.step, d.last_step);
      if (d.type == "id_switch") {
        ASSERT_EQ(d.tracks.size(), 2u);
        const Track& before = *s.scene.find_track(d.tracks[0]);
        const Track& after = *s.scene.find_track(d.tracks[1]);
        EXPECT_LT(*before.last_valid(), d.step);
        EXPECT_GE(*after.first_valid(), d.step);
        EXPECT_EQ(before.role, TrackRole::Fragment);
      }
      if (d.type == "dropped_detections") {
        const Track& t = *s.scene.find_track(d.tracks[0]);
        for (std::size_t k : d.steps) EXPECT_FALSE(t.valid[k]);
        EXPECT_NE(t.role, TrackRole::Focal);
      }
    }
    EXPECT_NE(s.scene.metadata.at("defects"), "");
  }
  EXPECT_GE(kinds["id_switch"], 3);
  EXPECT_GE(kinds["position_oscillation"], 3);
  EXPECT_GE(kinds["dropped_detections"], 10);
}

TEST(SynthScene, OptionsComeFromDeclaredParameters) {
  ParamSet params(SynthOptions::param_specs());
  params.set("synth.drop_rate", 0.0);
  params.set("synth.defects", 0.0);
  const SynthOptions o = SynthOptions::from(params);
  EXPECT_EQ(o.drop_rate, 0.0);
  EXPECT_FALSE(o.inject_defects);
  const SynthScene s = generate_scene(kSeed, 1, o);
  EXPECT_TRUE(s.defects.empty());
  for (std::size_t t = 0; t < s.scene.tracks.size(); ++t) {
    for (std::size_t k = 0; k < 110; ++k) {
      if (s.truth[t].present[k]) {
        EXPECT_TRUE(s.scene.tracks[t].valid[k]) << s.scene.tracks[t].id << " step " << k;
      }
    }
  }
}

}  // namespace
}  // namespace prime::synth
