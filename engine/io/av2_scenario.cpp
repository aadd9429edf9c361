#include "io/av2.h"
#include "io/csv_table.h"
#include "io/dense_timeline.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <unordered_set>

namespace prime::io {

AgentType av2_agent_type(const std::string& label) {
  std::string l;
  for (char c : label) l += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (l == "vehicle" || l == "regular_vehicle" || l == "large_vehicle" || l == "box_truck" ||
      l == "truck" || l == "truck_cab" || l == "ego_vehicle" || l == "railed_vehicle")
    return AgentType::Vehicle;
  if (l == "bus" || l == "school_bus" || l == "articulated_bus") return AgentType::Bus;
  // The sensor taxonomy boxes a rider (MOTORCYCLIST, BICYCLIST) apart from the machine
  // (MOTORCYCLE, BICYCLE), and a trailer apart from what tows it: only the one that drives
  // is an agent to predict; the machine or trailer stays an Other.
  if (l == "motorcyclist") return AgentType::Motorcyclist;
  if (l == "cyclist" || l == "bicyclist" || l == "wheeled_rider") return AgentType::Cyclist;
  if (l == "riderless_bicycle") return AgentType::Static;
  if (l == "pedestrian" || l == "official_signaler" || l == "stroller" || l == "wheelchair" ||
      l == "wheeled_device")
    return AgentType::Pedestrian;
  if (l == "static" || l == "bollard" || l == "construction_cone" || l == "construction_barrel" ||
      l == "sign" || l == "stop_sign" || l == "message_board_trailer" ||
      l == "mobile_pedestrian_crossing_sign" || l == "traffic_light_trailer" || l == "construction")
    return AgentType::Static;
  return AgentType::Other;
}

Av2ScenarioRows read_av2_scenario_csv(const std::string& path) {
  const CsvTable t = CsvTable::read(path);
  const std::size_t c_observed = t.column("observed"), c_track = t.column("track_id"),
                    c_type = t.column("object_type"), c_cat = t.column("object_category"),
                    c_step = t.column("timestep"), c_x = t.column("position_x"), c_y = t.column("position_y"),
                    c_heading = t.column("heading"), c_vx = t.column("velocity_x"), c_vy = t.column("velocity_y"),
                    c_scenario = t.column("scenario_id"), c_start = t.column("start_timestamp"),
                    c_end = t.column("end_timestamp"), c_num = t.column("num_timestamps"),
                    c_focal = t.column("focal_track_id"), c_city = t.column("city");
  Av2ScenarioRows r;
  const std::size_t n = t.rows();
  for (std::size_t i = 0; i < n; ++i) {
    r.observed.push_back(t.boolean(i, c_observed) ? 1 : 0);
    r.track_id.push_back(t.text(i, c_track));
    r.object_type.push_back(t.text(i, c_type));
    r.object_category.push_back(t.integer(i, c_cat));
    r.timestep.push_back(t.integer(i, c_step));
    r.position_x.push_back(t.number(i, c_x));
    r.position_y.push_back(t.number(i, c_y));
    r.heading.push_back(t.number(i, c_heading));
    r.velocity_x.push_back(t.number(i, c_vx));
    r.velocity_y.push_back(t.number(i, c_vy));
    r.scenario_id.push_back(t.text(i, c_scenario));
    r.start_timestamp.push_back(t.integer(i, c_start));
    r.end_timestamp.push_back(t.integer(i, c_end));
    r.num_timestamps.push_back(t.integer(i, c_num));
    r.focal_track_id.push_back(t.text(i, c_focal));
    r.city.push_back(t.text(i, c_city));
    r.where.push_back("line " + std::to_string(t.line_of(i)));
  }
  return r;
}

namespace {
TrackRole role_from(std::int64_t category) {
  switch (category) {
    case 0: return TrackRole::Fragment;
    case 1: return TrackRole::Unscored;
    case 2: return TrackRole::Scored;
    default: return TrackRole::Focal;
  }
}
}  // namespace

Scene build_av2_scenario(const std::string& file, const Av2ScenarioRows& rows,
                         std::shared_ptr<const LaneMap> map) {
  const std::size_t n = rows.size();
  if (n == 0) throw ReadError(file, "", "the scenario table has no rows");
  auto fail = [&](std::size_t i, const std::string& column, const std::string& what) -> void {
    throw ReadError(file, rows.where[i] + ", column " + column, what);
  };
  auto same_as_first = [&](std::size_t i, const auto& column, const std::string& name) {
    if (column[i] != column[0]) fail(i, name, "differs from the first row; the whole table must describe one scenario");
  };

  Scene scene;
  scene.id = rows.scenario_id[0];
  scene.source = {SourceFormat::Av2Forecasting, file};
  scene.map = std::move(map);
  const std::int64_t steps = rows.num_timestamps[0];
  if (steps <= 1 || steps > 100000) fail(0, "num_timestamps", "expected between 2 and 100000 timesteps");
  scene.num_steps = static_cast<std::size_t>(steps);
  const std::int64_t start = rows.start_timestamp[0], end = rows.end_timestamp[0];
  std::int64_t span = 0;
  if (end <= start || __builtin_sub_overflow(end, start, &span))
    fail(0, "end_timestamp", "expected end_timestamp after start_timestamp (and within 292 years of it)");
  scene.dt = static_cast<double>(span) * 1e-9 / static_cast<double>(steps - 1);
  // Timestamps in the official tables come from a 10 Hz clock; keep dt exact at 0.1 when it
  // rounds to it, so step counts are integral.
  if (std::abs(scene.dt - 0.1) < 1e-3) scene.dt = 0.1;
  for (std::int64_t k = 0; k < steps; ++k)
    // span * k / (steps - 1) without the product overflowing (steps <= 100000).
    scene.timestamps_ns.push_back(start + span / (steps - 1) * k + span % (steps - 1) * k / (steps - 1));
  scene.focal_track_id = rows.focal_track_id[0];
  scene.metadata["city"] = rows.city[0];

  std::unordered_map<std::string, std::size_t> track_index;
  // Every track spans all num_timestamps steps: a table of a few one-row tracks declaring
  // 100000 steps must not ask for GBs (io/dense_timeline.h).
  {
    std::unordered_set<std::string_view> track_ids(rows.track_id.begin(), rows.track_id.end());
    check_dense_timeline(file, rows.where[0] + ", column num_timestamps", track_ids.size(), scene.num_steps, scene.dt, n,
                         "num_timestamps " + std::to_string(steps));
  }
  std::int64_t last_observed = -1;
  bool any_future_row = false;
  for (std::size_t i = 0; i < n; ++i) {
    same_as_first(i, rows.scenario_id, "scenario_id");
    same_as_first(i, rows.num_timestamps, "num_timestamps");
    same_as_first(i, rows.focal_track_id, "focal_track_id");
    const std::int64_t k = rows.timestep[i];
    if (k < 0 || k >= steps)
      fail(i, "timestep", "expected a timestep in [0, " + std::to_string(steps) + "), found " + std::to_string(k));
    for (const auto& [name, v] : {std::pair{"position_x", rows.position_x[i]}, {"position_y", rows.position_y[i]},
                                  {"heading", rows.heading[i]}, {"velocity_x", rows.velocity_x[i]},
                                  {"velocity_y", rows.velocity_y[i]}})
      if (!std::isfinite(v)) fail(i, name, "expected a finite number");
    if (rows.object_category[i] < 0 || rows.object_category[i] > 3)
      fail(i, "object_category", "expected 0 (fragment), 1 (unscored), 2 (scored) or 3 (focal)");

    auto [it, fresh] = track_index.try_emplace(rows.track_id[i], scene.tracks.size());
    if (fresh) {
      Track t;
      t.id = rows.track_id[i];
      t.category = rows.object_type[i];
      t.type = av2_agent_type(rows.object_type[i]);
      t.role = role_from(rows.object_category[i]);
      t.position.assign(scene.num_steps, Vec2::Zero());
      t.heading.assign(scene.num_steps, 0.0);
      t.velocity.assign(scene.num_steps, Vec2::Zero());
      t.valid.assign(scene.num_steps, 0);
      t.has_heading = t.has_velocity = true;
      scene.tracks.push_back(std::move(t));
    }
    Track& t = scene.tracks[it->second];
    const auto step = static_cast<std::size_t>(k);
    if (t.valid[step]) fail(i, "timestep", "track " + t.id + " has two rows for timestep " + std::to_string(k));
    t.valid[step] = 1;
    t.position[step] = {rows.position_x[i], rows.position_y[i]};
    t.heading[step] = rows.heading[i];
    t.velocity[step] = {rows.velocity_x[i], rows.velocity_y[i]};
    if (rows.observed[i]) last_observed = std::max(last_observed, k);
    else any_future_row = true;
  }
  scene.observed_steps = static_cast<std::size_t>(last_observed + 1);
  // A test-split scenario: every row is observed history, there is no future to score.
  scene.has_ground_truth = any_future_row;
  if (!any_future_row) scene.metadata["ground_truth"] = "none (test split: observed steps only)";
  if (!scene.find_track(*scene.focal_track_id))
    fail(0, "focal_track_id", "focal track " + *scene.focal_track_id + " has no rows");
  return scene;
}

}  // namespace prime::io
