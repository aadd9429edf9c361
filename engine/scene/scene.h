#pragma once
// Agents' tracks on a common time base, and the scene that holds them with their map.
#include "geometry/polyline.h"
#include "map/lane_map.h"

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace prime {

enum class AgentType { Vehicle, Bus, Motorcyclist, Cyclist, Pedestrian, Static, Other };
const char* to_string(AgentType t);
bool is_vehicle(AgentType t);  // vehicle, bus, motorcyclist: what PRIME predicts

// Argoverse 2 forecasting roles (object_category 0..3); other sources leave Unscored.
enum class TrackRole { Fragment, Unscored, Scored, Focal };
const char* to_string(TrackRole r);

struct AgentSize {
  double length = 0.0;
  double width = 0.0;
};

// One agent over the whole scene time line: entry k belongs to scene step k, and
// valid[k] says whether the agent was observed then. Unobserved entries hold zeros.
struct Track {
  std::string id;
  AgentType type = AgentType::Other;
  std::string category;  // the source's own label, e.g. REGULAR_VEHICLE, car, vehicle
  TrackRole role = TrackRole::Unscored;
  std::vector<Vec2> position;
  std::vector<double> heading;  // radians; meaningful only where has_heading
  std::vector<Vec2> velocity;   // m/s; meaningful only where has_velocity
  std::vector<std::uint8_t> valid;
  bool has_heading = false;
  bool has_velocity = false;
  std::optional<AgentSize> size;

  std::size_t steps() const { return valid.size(); }
  std::size_t valid_count() const;
  std::optional<std::size_t> first_valid() const;
  std::optional<std::size_t> last_valid() const;
  bool valid_over(std::size_t first, std::size_t last) const;  // every step in [first, last]
  // Largest distance of a valid point in [first, last] from the first valid one there.
  // Unlike path length it does not grow with tracker jitter, so a parked car stays near 0.
  double max_displacement(std::size_t first, std::size_t last) const;
};

// The file format a scene came in; scenes made by `prime synth` are Av2Forecasting with
// metadata["generator"] set, since they go through the same readers as real data.
enum class SourceFormat { Av2Forecasting, Av2Sensor, CommonRoad, Interaction };
const char* to_string(SourceFormat f);

struct SceneSource {
  SourceFormat format = SourceFormat::Av2Forecasting;
  std::string path;  // the file or folder it was read from
};

struct Scene {
  std::string id;
  SceneSource source;
  std::shared_ptr<const LaneMap> map;
  double dt = 0.1;
  std::size_t num_steps = 0;
  std::vector<std::int64_t> timestamps_ns;  // per step; empty where the source has none
  std::vector<Track> tracks;
  std::optional<std::string> focal_track_id;
  // Steps [0, observed_steps) are the official history (AV2: 50); 0 when not defined.
  std::size_t observed_steps = 0;
  // False for scenes without a future to score against (Argoverse 2 test scenarios hold
  // only the observed steps): samples are cut for prediction, metrics have no truth.
  bool has_ground_truth = true;
  std::map<std::string, std::string> metadata;  // city, map id, version, defects...
  // Non-fatal findings of the reader (dropped dangling references, repaired links...).
  std::vector<std::string> warnings;

  double duration_s() const { return num_steps == 0 ? 0.0 : dt * static_cast<double>(num_steps - 1); }
  const Track* find_track(const std::string& id) const;
};

}  // namespace prime
