#include "scene/scene.h"

#include <algorithm>

namespace prime {

const char* to_string(AgentType t) {
  switch (t) {
    case AgentType::Vehicle: return "vehicle";
    case AgentType::Bus: return "bus";
    case AgentType::Motorcyclist: return "motorcyclist";
    case AgentType::Cyclist: return "cyclist";
    case AgentType::Pedestrian: return "pedestrian";
    case AgentType::Static: return "static";
    case AgentType::Other: return "other";
  }
  return "other";
}

bool is_vehicle(AgentType t) {
  return t == AgentType::Vehicle || t == AgentType::Bus || t == AgentType::Motorcyclist;
}

const char* to_string(TrackRole r) {
  switch (r) {
    case TrackRole::Fragment: return "fragment";
    case TrackRole::Unscored: return "unscored";
    case TrackRole::Scored: return "scored";
    case TrackRole::Focal: return "focal";
  }
  return "unscored";
}

const char* to_string(SourceFormat f) {
  switch (f) {
    case SourceFormat::Av2Forecasting: return "av2-forecasting";
    case SourceFormat::Av2Sensor: return "av2-sensor";
    case SourceFormat::CommonRoad: return "commonroad";
    case SourceFormat::Interaction: return "interaction";
  }
  return "unknown";
}

std::size_t Track::valid_count() const {
  return static_cast<std::size_t>(std::count(valid.begin(), valid.end(), 1));
}

std::optional<std::size_t> Track::first_valid() const {
  for (std::size_t k = 0; k < valid.size(); ++k)
    if (valid[k]) return k;
  return std::nullopt;
}

std::optional<std::size_t> Track::last_valid() const {
  for (std::size_t k = valid.size(); k-- > 0;)
    if (valid[k]) return k;
  return std::nullopt;
}

bool Track::valid_over(std::size_t first, std::size_t last) const {
  if (last >= valid.size() || first > last) return false;
  for (std::size_t k = first; k <= last; ++k)
    if (!valid[k]) return false;
  return true;
}

double Track::max_displacement(std::size_t first, std::size_t last) const {
  double extent = 0.0;
  std::optional<Vec2> origin;
  for (std::size_t k = first; k <= last && k < valid.size(); ++k) {
    if (!valid[k]) continue;
    if (!origin) origin = position[k];
    extent = std::max(extent, (position[k] - *origin).norm());
  }
  return extent;
}

const Track* Scene::find_track(const std::string& track_id) const {
  for (const auto& t : tracks)
    if (t.id == track_id) return &t;
  return nullptr;
}

}  // namespace prime
