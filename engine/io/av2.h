#pragma once
// Argoverse 2 readers: map archives (log_map_archive_*.json), motion-forecasting scenario
// tables (CSV here, parquet in av2_parquet.h) and sensor-log tracks (tracks_city.csv).
#include "io/read_error.h"
#include "scene/scene.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace prime::io {

// Lane segments without a `centerline` get one computed from their boundaries.
// References to lanes outside the archive (maps are cropped) are dropped, and links given
// in one direction only (A lists B as successor, B lacks A as predecessor) are completed;
// both are reported in `warnings`, which may be null.
std::shared_ptr<const LaneMap> read_av2_map(const std::string& path,
                                            std::vector<std::string>* warnings);
std::shared_ptr<const LaneMap> parse_av2_map(const std::string& path, const std::string& text,
                                             std::vector<std::string>* warnings);

// The scenario table exactly as the official parquet schema has it, one entry per row.
// Scenario-wide columns (scenario_id, focal_track_id, ...) repeat on every row in the file;
// readers keep every row's value so the builder can check they agree.
struct Av2ScenarioRows {
  std::vector<std::uint8_t> observed;
  std::vector<std::string> track_id;
  std::vector<std::string> object_type;
  std::vector<std::int64_t> object_category;
  std::vector<std::int64_t> timestep;
  std::vector<double> position_x, position_y, heading, velocity_x, velocity_y;
  std::vector<std::string> scenario_id;
  std::vector<std::int64_t> start_timestamp, end_timestamp, num_timestamps;
  std::vector<std::string> focal_track_id;
  std::vector<std::string> city;
  std::vector<std::string> where;  // per row, for errors: "line 12" (CSV), "row 11" (parquet)

  std::size_t size() const { return track_id.size(); }
};

Av2ScenarioRows read_av2_scenario_csv(const std::string& path);

// Builds the scene; `file` names the table in errors. Throws ReadError for non-finite
// coordinates, timesteps outside [0, num_timestamps), duplicate (track, timestep) rows and
// scenario columns that disagree between rows.
Scene build_av2_scenario(const std::string& file, const Av2ScenarioRows& rows,
                         std::shared_ptr<const LaneMap> map);

// One sensor log folder: tracks_city.csv plus map/log_map_archive_*.json.
Scene read_av2_sensor_log(const std::string& folder);

// Maps an AV2 object type or annotation category to the engine's agent type; unknown
// labels become Other rather than failing (the official list has about 30 categories).
AgentType av2_agent_type(const std::string& label);

}  // namespace prime::io
