#pragma once
// INTERACTION dataset tracks (https://interaction-dataset.com), with their Lanelet2 map.
//
// Two layouts, both next to maps/<Location>.osm (or .osm_xy where no .osm exists):
//  - recorded trackfiles: recorded_trackfiles/<Location>/vehicle_tracks_NNN.csv and, beside
//    it, pedestrian_tracks_NNN.csv: one scene per NNN holding both. Columns track_id,
//    frame_id, timestamp_ms, agent_type, x, y, vx, vy and, for vehicles, psi_rad, length,
//    width. Pedestrian ids (P4...) keep their prefix; agent_type pedestrian/bicycle.
//  - the prediction challenge: train/<Location>_train.csv, val/<Location>_val.csv (and
//    test files) whose rows lead with case_id; every case is an independent scene (track
//    ids repeat across cases), 10 observed + 30 future frames at 10 Hz in train/val.
// The time line runs over the frames; the step is read from timestamp_ms, so recordings
// at any rate load as recorded. Vehicles' heading is psi_rad; rows without it (pedestrians)
// leave the track without heading.
#include "io/read_error.h"
#include "scene/scene.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace prime::io {

// agent_type label to agent type: car, truck, bus, motorcycle, bicycle, pedestrian...;
// "pedestrian/bicycle" (the recordings' one label for both) is Pedestrian.
AgentType interaction_agent_type(std::string_view label);

// Throws ReadError naming file, line and column for every malformed row: a missing column,
// a non-numeric or non-finite number, a frame outside [0, 1000000], a track seen twice in
// one frame, timestamps that disagree with the frames; and the map's errors.
// `pedestrian_csv` may be empty.
Scene read_interaction_recording(const std::string& vehicle_csv, const std::string& pedestrian_csv,
                                 std::shared_ptr<const LaneMap> map, const std::string& id);

// The case ids of a challenge file, in file order (each once).
std::vector<std::int64_t> interaction_case_ids(const std::string& csv);
// One case of a challenge file as a scene.
Scene read_interaction_case(const std::string& csv, std::int64_t case_id, std::shared_ptr<const LaneMap> map,
                            const std::string& id);

}  // namespace prime::io
