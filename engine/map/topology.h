#pragma once
// Repairs applied to lane graphs as sources deliver them.
#include "map/lane_map.h"

#include <string>
#include <vector>

namespace prime {

struct DroppedReference {
  std::size_t lane_index = 0;  // into the lanes given to repair_topology
  std::string relation;        // "successor", "predecessor", "left neighbour", "right neighbour"
  LaneId missing = 0;
};

struct TopologyRepair {
  std::vector<DroppedReference> dropped;  // references to lanes not in the set
  std::size_t links_completed = 0;        // reverse successor/predecessor links that were missing
};

// Maps are cropped around a log, so references past the crop are normal: they are dropped.
// Some sources list a link from one side only; path search walks both successors and
// predecessors, so the missing reverse link is added.
TopologyRepair repair_topology(std::vector<LaneSegment>& lanes);

// Fills unknown neighbour directions by comparing the two centerlines' headings where the
// lanes run side by side.
void infer_neighbour_directions(std::vector<LaneSegment>& lanes);

}  // namespace prime
