#pragma once
// Finds the scenes under a folder by their file layout and loads them on demand.
#include "io/read_error.h"
#include "scene/scene.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace prime::io {

struct SceneEntry {
  std::string id;
  SourceFormat format = SourceFormat::Av2Forecasting;
  std::string path;      // scenario table, sensor-log folder, CommonRoad file, INTERACTION csv
  std::string map_path;  // AV2 map archive or Lanelet2 map; empty for CommonRoad (map inside)
  std::string companion_path;          // INTERACTION: pedestrian_tracks_NNN.csv beside the vehicles
  std::optional<std::int64_t> case_id;  // INTERACTION prediction challenge: the case in `path`
};

struct DatasetIndex {
  std::string root;
  std::vector<SceneEntry> scenes;   // sorted by id
  // Folders that look like scenes but are incomplete, and symbolic-link cycles (once each).
  std::vector<std::string> errors;
};

// Layouts recognised (any depth below root, which may also be a single scene):
//  - AV2 forecasting: a folder with scenario_<id>.parquet or .csv and log_map_archive_*.json
//    (parquet is preferred when both exist: it is the original);
//  - AV2 sensor log: a folder with tracks_city.csv and map/log_map_archive_*.json;
//  - CommonRoad: *.xml files whose root element is <commonRoad>;
//  - INTERACTION recordings: recorded_trackfiles/<Location>/vehicle_tracks_NNN.csv (with
//    pedestrian_tracks_NNN.csv beside it), one scene <Location>_NNN, map maps/<Location>.osm
//    (or .osm_xy) next to recorded_trackfiles/;
//  - INTERACTION prediction challenge: <split>/<Location>_<split>.csv whose header starts
//    with case_id, one scene <Location>_<split>_<case> per case, maps/ next to <split>/.
// Symbolic links to folders are followed everywhere; a link back into its own ancestry is
// reported once in `errors` and not walked, and a folder reached twice is indexed once.
DatasetIndex index_dataset(const std::string& root);

// Throws ReadError naming the file and place at fault.
Scene load_scene(const SceneEntry& entry);

}  // namespace prime::io
