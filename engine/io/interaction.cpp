#include "io/interaction.h"

#include "io/csv_table.h"
#include "io/dense_timeline.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <unordered_map>
#include <unordered_set>

namespace prime::io {

AgentType interaction_agent_type(std::string_view label) {
  if (label == "car" || label == "truck" || label == "van") return AgentType::Vehicle;
  if (label == "bus") return AgentType::Bus;
  if (label == "motorcycle") return AgentType::Motorcyclist;
  if (label == "bicycle") return AgentType::Cyclist;
  if (label == "pedestrian" || label == "pedestrian/bicycle") return AgentType::Pedestrian;
  return AgentType::Other;
}

namespace {

// Frame numbers past this are corrupt; the memory a sparse time line asks for is bounded
// apart, by check_dense_timeline.
constexpr std::int64_t kMaxFrame = 1'000'000;
// Scene timestamps are int64 nanoseconds: +-9e12 ms (285 years around 1970) still fit.
constexpr double kMaxTimestampMs = 9e12;

struct Row {
  std::string track_id;
  std::string label;
  std::int64_t frame = 0;
  std::int64_t timestamp_ms = 0;
  Vec2 position = Vec2::Zero();
  Vec2 velocity = Vec2::Zero();
  std::optional<double> heading;
  std::optional<AgentSize> size;
  std::string file;
  std::size_t line = 0;
};

std::int64_t case_id_of(const CsvTable& t, std::size_t row, std::size_t col) {
  // The challenge files write case ids as floats ("12.0").
  const double v = t.number(row, col);
  if (v != std::floor(v) || std::fabs(v) > 1e15) t.fail(row, col, "an integral case_id");
  return static_cast<std::int64_t>(v);
}

// Rows of one table, those of `only_case` when given.
void read_rows(const std::string& path, std::optional<std::int64_t> only_case, std::vector<Row>& out) {
  const CsvTable t = CsvTable::read(path);
  const std::size_t c_track = t.column("track_id"), c_frame = t.column("frame_id"), c_ts = t.column("timestamp_ms"),
                    c_type = t.column("agent_type"), c_x = t.column("x"), c_y = t.column("y"), c_vx = t.column("vx"),
                    c_vy = t.column("vy");
  const bool has_case = t.has_column("case_id");
  const std::optional<std::size_t> c_case = has_case ? std::optional(t.column("case_id")) : std::nullopt;
  if (only_case && !c_case) throw ReadError(path, "line 1", "expected a case_id column (prediction-challenge layout)");
  const auto optional_column = [&](const char* name) -> std::optional<std::size_t> {
    return t.has_column(name) ? std::optional(t.column(name)) : std::nullopt;
  };
  const auto c_psi = optional_column("psi_rad"), c_len = optional_column("length"), c_wid = optional_column("width");
  for (std::size_t i = 0; i < t.rows(); ++i) {
    if (only_case && case_id_of(t, i, *c_case) != *only_case) continue;
    Row r;
    r.track_id = t.text(i, c_track);
    if (r.track_id.empty()) t.fail(i, c_track, "a track id");
    // Challenge files write integral ids as floats too; "3.0" and "3" are one track.
    if (r.track_id.size() > 2 && r.track_id.compare(r.track_id.size() - 2, 2, ".0") == 0)
      r.track_id.resize(r.track_id.size() - 2);
    const double frame = t.number(i, c_frame);
    if (frame != std::floor(frame) || frame < 0 || frame > static_cast<double>(kMaxFrame))
      t.fail(i, c_frame, "an integral frame_id in [0, " + std::to_string(kMaxFrame) + "]");
    r.frame = static_cast<std::int64_t>(frame);
    const double ts = t.number(i, c_ts);
    if (ts != std::floor(ts) || !(std::fabs(ts) <= kMaxTimestampMs))
      t.fail(i, c_ts, "an integral timestamp_ms within +-9e12 (int64 nanoseconds)");
    r.timestamp_ms = static_cast<std::int64_t>(ts);
    r.label = t.text(i, c_type);
    r.position = Vec2(t.number(i, c_x), t.number(i, c_y));
    r.velocity = Vec2(t.number(i, c_vx), t.number(i, c_vy));
    if (c_psi && !t.is_empty(i, *c_psi)) r.heading = t.number(i, *c_psi);
    if (c_len && c_wid && !t.is_empty(i, *c_len) && !t.is_empty(i, *c_wid)) {
      const AgentSize size{t.number(i, *c_len), t.number(i, *c_wid)};
      if (size.length < 0 || size.width < 0) t.fail(i, *c_len, "a non-negative length and width");
      r.size = size;
    }
    r.file = path;
    r.line = t.line_of(i);
    out.push_back(std::move(r));
  }
}

Scene build_scene(const std::vector<Row>& rows, const std::string& source_path, std::shared_ptr<const LaneMap> map,
                  const std::string& id) {
  if (rows.empty()) throw ReadError(source_path, "", "expected track rows, found none");
  // Frames index the time line; their timestamps give the step.
  std::map<std::int64_t, const Row*> frame_time;
  for (const Row& r : rows) {
    const auto [it, fresh] = frame_time.emplace(r.frame, &r);
    if (!fresh && it->second->timestamp_ms != r.timestamp_ms)
      throw ReadError(r.file, "line " + std::to_string(r.line),
                      "expected timestamp_ms " + std::to_string(it->second->timestamp_ms) + " for frame " +
                          std::to_string(r.frame) + " (as at " + it->second->file + " line " +
                          std::to_string(it->second->line) + "), found " + std::to_string(r.timestamp_ms));
  }
  std::vector<double> steps;
  for (auto it = frame_time.begin(), next = std::next(it); next != frame_time.end(); ++it, ++next)
    steps.push_back(static_cast<double>(next->second->timestamp_ms - it->second->timestamp_ms) * 1e-3 /
                    static_cast<double>(next->first - it->first));
  Scene scene;
  scene.id = id;
  scene.source = {SourceFormat::Interaction, source_path};
  scene.map = std::move(map);
  if (steps.empty()) {
    scene.dt = 0.1;  // a single frame: the dataset's recording rate
  } else {
    std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2), steps.end());
    scene.dt = steps[steps.size() / 2];
    if (!(scene.dt > 0.0))
      throw ReadError(source_path, "", "expected timestamp_ms to grow with frame_id");
  }
  const std::int64_t first = frame_time.begin()->first;
  scene.num_steps = static_cast<std::size_t>(frame_time.rbegin()->first - first + 1);
  // Frames missing between recorded ones get times at the median step: the whole time line
  // must still fit int64 nanoseconds (a corrupt timestamp can make the step years long).
  const double first_ns = static_cast<double>(frame_time.begin()->second->timestamp_ms) * 1e6;
  if (!(std::fabs(first_ns) + static_cast<double>(scene.num_steps - 1) * scene.dt * 1e9 < 9e18))
    throw ReadError(source_path, "",
                    "expected a time line within int64 nanoseconds, found " + std::to_string(scene.num_steps) +
                        " frames at a median step of " + std::to_string(scene.dt) + " s");
  // Every track spans the whole time line: a sparse one (rows a million frames apart) must
  // not turn a small file into GBs of tracks (io/dense_timeline.h). The row named is the one
  // after the time line's largest hole.
  {
    std::unordered_set<std::string_view> track_ids;
    for (const Row& r : rows) track_ids.insert(r.track_id);
    auto after_hole = std::prev(frame_time.end());
    std::int64_t hole = 0;
    for (auto it = frame_time.begin(), next = std::next(it); next != frame_time.end(); ++it, ++next)
      if (next->first - it->first > hole) hole = next->first - it->first, after_hole = next;
    check_dense_timeline(after_hole->second->file, "line " + std::to_string(after_hole->second->line),
                         track_ids.size(), scene.num_steps, scene.dt, rows.size(),
                         "frames " + std::to_string(first) + ".." + std::to_string(frame_time.rbegin()->first) +
                             ", the largest hole " + std::to_string(hole) + " frames up to frame " +
                             std::to_string(after_hole->first));
  }
  scene.timestamps_ns.assign(scene.num_steps, 0);
  for (std::size_t k = 0; k < scene.num_steps; ++k)
    scene.timestamps_ns[k] = frame_time.begin()->second->timestamp_ms * 1'000'000 +
                             static_cast<std::int64_t>(std::llround(static_cast<double>(k) * scene.dt * 1e9));
  for (const auto& [frame, row] : frame_time)
    scene.timestamps_ns[static_cast<std::size_t>(frame - first)] = row->timestamp_ms * 1'000'000;

  std::unordered_map<std::string, std::size_t> track_of;
  std::map<std::pair<std::size_t, std::size_t>, const Row*> seen;
  for (const Row& r : rows) {
    auto [it, fresh] = track_of.emplace(r.track_id, scene.tracks.size());
    if (fresh) {
      Track track;
      track.id = r.track_id;
      track.category = r.label;
      track.type = interaction_agent_type(r.label);
      track.position.assign(scene.num_steps, Vec2::Zero());
      track.heading.assign(scene.num_steps, 0.0);
      track.velocity.assign(scene.num_steps, Vec2::Zero());
      track.valid.assign(scene.num_steps, 0);
      track.has_heading = true;
      track.has_velocity = true;
      scene.tracks.push_back(std::move(track));
    }
    Track& track = scene.tracks[it->second];
    const auto k = static_cast<std::size_t>(r.frame - first);
    const auto [at, first_time] = seen.emplace(std::pair{it->second, k}, &r);
    if (!first_time)
      throw ReadError(r.file, "line " + std::to_string(r.line),
                      "expected track " + r.track_id + " once per frame, found frame " + std::to_string(r.frame) +
                          " again (first at line " + std::to_string(at->second->line) + ")");
    track.valid[k] = 1;
    track.position[k] = r.position;
    track.velocity[k] = r.velocity;
    if (r.heading) track.heading[k] = *r.heading;
    track.has_heading = track.has_heading && r.heading.has_value();
    if (r.size && !track.size) track.size = r.size;
  }
  scene.metadata["dataset"] = "INTERACTION";
  return scene;
}

}  // namespace

Scene read_interaction_recording(const std::string& vehicle_csv, const std::string& pedestrian_csv,
                                 std::shared_ptr<const LaneMap> map, const std::string& id) {
  std::vector<Row> rows;
  read_rows(vehicle_csv, std::nullopt, rows);
  if (!pedestrian_csv.empty()) read_rows(pedestrian_csv, std::nullopt, rows);
  Scene scene = build_scene(rows, vehicle_csv, std::move(map), id);
  if (!pedestrian_csv.empty()) scene.metadata["pedestrian_tracks"] = pedestrian_csv;
  return scene;
}

std::vector<std::int64_t> interaction_case_ids(const std::string& csv) {
  const CsvTable t = CsvTable::read(csv);
  const std::size_t c_case = t.column("case_id");
  std::vector<std::int64_t> ids;
  std::set<std::int64_t> seen;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    const std::int64_t id = case_id_of(t, i, c_case);
    if (seen.insert(id).second) ids.push_back(id);
  }
  return ids;
}

Scene read_interaction_case(const std::string& csv, std::int64_t case_id, std::shared_ptr<const LaneMap> map,
                            const std::string& id) {
  std::vector<Row> rows;
  read_rows(csv, case_id, rows);
  if (rows.empty()) throw ReadError(csv, "", "expected rows of case_id " + std::to_string(case_id) + ", found none");
  Scene scene = build_scene(rows, csv, std::move(map), id);
  scene.metadata["case_id"] = std::to_string(case_id);
  return scene;
}

}  // namespace prime::io
