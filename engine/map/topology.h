#pragma once
// Repairs applied to lane graphs as sources deliver them.
#include "map/lane_map.h"

#include <string>
#include <vector>

namespace prime {

struct TopologyRepair {
  std::size_t dangling_dropped = 0;  // references to lanes not in the set
  std::size_t links_completed = 0;   // reverse successor/predecessor links that were missing
  std::vector<std::string> dropped;  // one line per dropped reference
};

// Maps are cropped around a log, so references past the crop are normal: they are dropped.
// Some sources list a link from one side only; path search walks both successors and
// predecessors, so the missing reverse link is added.
TopologyRepair repair_topology(std::vector<LaneSegment>& lanes);

// Fills unknown neighbour directions by comparing the two centerlines' headings where the
// lanes run side by side.
void infer_neighbour_directions(std::vector<LaneSegment>& lanes);

}  // namespace prime
