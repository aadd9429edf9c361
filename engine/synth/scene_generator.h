#pragma once
// `prime synth` scenes: a road network, traffic driven through it, and the tracker output a
// perception stack would report (jitter, dropped detections, a few known defects), shaped
// like an Argoverse 2 forecasting scenario: 110 steps at 10 Hz, 50 observed, one focal
// track. Pure: no files; io/av2_writer.h writes them.
#include "params/param_spec.h"
#include "scene/scene.h"
#include "synth/road_network.h"
#include "synth/traffic.h"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace prime::synth {

inline constexpr std::size_t kSceneSteps = 110;
inline constexpr std::size_t kObservedSteps = 50;
inline constexpr double kSceneDt = 0.1;
inline constexpr int kGeneratorVersion = 1;

struct SynthOptions {
  double position_sigma_m = 0.03;      // tracker jitter, per axis
  double position_correlation = 0.7;   // step-to-step correlation of the jitter (AR(1))
  double heading_sigma_rad = 0.01;
  double velocity_sigma_mps = 0.05;
  double drop_rate = 0.02;             // per step, for unscored and fragment tracks
  bool inject_defects = true;          // id switches and position oscillation
  std::size_t background_vehicles = 5; // typical count; each scene varies around it
  std::size_t pedestrians = 2;         // at most

  static std::vector<ParamSpec> param_specs();  // "synth.*", declared through ParamBinding
  static SynthOptions from(const ParamSet& params);
};

struct Defect {
  std::string type;  // "id_switch", "position_oscillation", "dropped_detections"
  std::vector<std::string> tracks;  // id_switch: {old id, new id}
  std::size_t step = 0;             // first affected step (id_switch: first step of the new id)
  std::size_t last_step = 0;        // last affected step
  double amplitude_m = 0.0;         // position_oscillation only
  std::vector<std::size_t> steps;   // dropped_detections only: every dropped step
};

// What an agent really did, before the tracker saw it.
struct TruthTrack {
  std::string id;
  AgentType type = AgentType::Other;
  Maneuver maneuver = Maneuver::KeepLane;
  std::vector<LaneId> route;  // empty for pedestrians
  std::vector<Vec2> position;
  std::vector<double> heading;
  std::vector<double> speed;
  std::vector<std::uint8_t> present;  // in the scene at that step (before dropped detections)
};

struct SynthScene {
  std::uint64_t seed = 0;
  std::uint64_t index = 0;
  std::string scenario_id;
  RoadType road = RoadType::Straight;
  Maneuver focal_maneuver = Maneuver::KeepLane;
  RoadNetwork network;
  // Tracks as reported (noise, drops, defects), quantised to the precision written, and
  // the map: what reading the written files back gives.
  Scene scene;
  std::vector<TruthTrack> truth;                 // one per scene track, same order and ids
  std::map<std::string, std::string> maneuvers;  // track id -> to_string(Maneuver)
  std::vector<Defect> defects;
  SynthOptions options;
  int attempts = 1;  // traffic draws needed until the focal maneuver came out as planned
  bool focal_as_planned = false;  // false only if every draw failed (the last one is kept)
  // AV2 scenario columns.
  std::int64_t start_timestamp_ns = 0;
  std::string city = "synthetic";
  std::string map_id;
  std::string slice_id;
};

// Scene `index` of a run: road types cycle with period 5, and each road's focal maneuvers
// cycle with index / 5, so indices 0..23 cover every road type and driving maneuver.
RoadType road_for_index(std::uint64_t index);
Maneuver focal_maneuver_for_index(std::uint64_t index);
const std::vector<Maneuver>& focal_maneuvers(RoadType road);

// UUID-shaped (version 4 layout), a pure function of seed and index.
std::string scenario_id_for(std::uint64_t seed, std::uint64_t index);

SynthScene generate_scene(std::uint64_t seed, std::uint64_t index, const SynthOptions& options = {});

}  // namespace prime::synth
