#include "map/topology.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

namespace prime {

namespace {
bool contains(const std::vector<LaneId>& ids, LaneId id) {
  return std::find(ids.begin(), ids.end(), id) != ids.end();
}
}  // namespace

TopologyRepair repair_topology(std::vector<LaneSegment>& lanes) {
  TopologyRepair repair;
  std::unordered_map<LaneId, std::size_t> index;
  for (std::size_t i = 0; i < lanes.size(); ++i) index.emplace(lanes[i].id, i);
  auto known = [&](LaneId id) { return index.count(id) > 0; };

  for (std::size_t i = 0; i < lanes.size(); ++i) {
    LaneSegment& lane = lanes[i];
    auto prune = [&](std::vector<LaneId>& ids, const char* relation) {
      std::vector<LaneId> kept;
      for (LaneId id : ids) {
        if (known(id)) {
          if (!contains(kept, id)) kept.push_back(id);
        } else {
          repair.dropped.push_back({i, relation, id});
        }
      }
      ids = std::move(kept);
    };
    prune(lane.successors, "successor");
    prune(lane.predecessors, "predecessor");
    for (auto [neighbour, relation] : {std::pair{&lane.left_neighbour, "left neighbour"},
                                       std::pair{&lane.right_neighbour, "right neighbour"}}) {
      if (*neighbour && !known((*neighbour)->id)) {
        repair.dropped.push_back({i, relation, (*neighbour)->id});
        neighbour->reset();
      }
    }
  }
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    // Copies: a lane that is its own successor would grow the list being walked.
    const std::vector<LaneId> successors = lanes[i].successors;
    const std::vector<LaneId> predecessors = lanes[i].predecessors;
    const LaneSegment& lane = lanes[i];
    for (LaneId s : successors) {
      auto& preds = lanes[index.at(s)].predecessors;
      if (!contains(preds, lane.id)) {
        preds.push_back(lane.id);
        ++repair.links_completed;
      }
    }
    for (LaneId p : predecessors) {
      auto& succs = lanes[index.at(p)].successors;
      if (!contains(succs, lane.id)) {
        succs.push_back(lane.id);
        ++repair.links_completed;
      }
    }
  }
  return repair;
}

void infer_neighbour_directions(std::vector<LaneSegment>& lanes) {
  std::unordered_map<LaneId, std::size_t> index;
  for (std::size_t i = 0; i < lanes.size(); ++i) index.emplace(lanes[i].id, i);
  for (auto& lane : lanes) {
    for (auto* neighbour : {&lane.left_neighbour, &lane.right_neighbour}) {
      if (!*neighbour || (*neighbour)->direction != DrivingDirection::Unknown) continue;
      const auto it = index.find((*neighbour)->id);
      if (it == index.end() || lane.centerline.size() < 2) continue;
      const Polyline& other = lanes[it->second].centerline;
      if (other.size() < 2) continue;
      const Vec2 mid = lane.centerline[lane.centerline.size() / 2];
      const std::size_t k = std::min(lane.centerline.size() / 2, lane.centerline.size() - 2);
      const Vec2 dir = lane.centerline[k + 1] - lane.centerline[k];
      const PolylineProjection proj = project_onto(other, mid);
      const double diff = wrap_angle(proj.heading - std::atan2(dir.y(), dir.x()));
      (*neighbour)->direction =
          std::abs(diff) < std::numbers::pi / 2 ? DrivingDirection::Same : DrivingDirection::Opposite;
    }
  }
}

}  // namespace prime
