#pragma once
// Finds the scenes under a folder by their file layout and loads them on demand.
#include "io/read_error.h"
#include "scene/scene.h"

#include <string>
#include <vector>

namespace prime::io {

struct SceneEntry {
  std::string id;
  SourceFormat format = SourceFormat::Av2Forecasting;
  std::string path;      // scenario table, sensor-log folder or CommonRoad file
  std::string map_path;  // AV2 map archive; empty for CommonRoad (map inside the file)
};

struct DatasetIndex {
  std::string root;
  std::vector<SceneEntry> scenes;   // sorted by id
  std::vector<std::string> errors;  // folders that look like scenes but are incomplete
};

// Layouts recognised (any depth below root, which may also be a single scene):
//  - AV2 forecasting: a folder with scenario_<id>.parquet or .csv and log_map_archive_*.json
//    (parquet is preferred when both exist: it is the original);
//  - AV2 sensor log: a folder with tracks_city.csv and map/log_map_archive_*.json;
//  - CommonRoad: *.xml files whose root element is <commonRoad>.
DatasetIndex index_dataset(const std::string& root);

// Throws ReadError naming the file and place at fault.
Scene load_scene(const SceneEntry& entry);

}  // namespace prime::io
