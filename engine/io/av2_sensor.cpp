#include "io/av2.h"
#include "io/csv_table.h"
#include "io/dense_timeline.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <unordered_map>
#include <unordered_set>

namespace prime::io {

namespace fs = std::filesystem;

namespace {
std::string find_map_archive(const fs::path& folder) {
  const fs::path map_dir = folder / "map";
  std::vector<std::string> found;
  if (fs::is_directory(map_dir)) {
    for (const auto& e : fs::directory_iterator(map_dir)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("log_map_archive_", 0) == 0 && e.path().extension() == ".json") found.push_back(e.path().string());
    }
  }
  if (found.empty()) throw ReadError(map_dir.string(), "", "expected a log_map_archive_*.json file");
  std::sort(found.begin(), found.end());
  return found.front();
}
}  // namespace

Scene read_av2_sensor_log(const std::string& folder) {
  const fs::path dir(folder);
  const std::string tracks_path = (dir / "tracks_city.csv").string();
  const CsvTable t = CsvTable::read(tracks_path);
  const std::size_t c_ts = t.column("timestamp_ns"), c_frame = t.column("frame"), c_uuid = t.column("track_uuid"),
                    c_cat = t.column("category"), c_x = t.column("x_city"), c_y = t.column("y_city"),
                    c_heading = t.column("heading_city"), c_len = t.column("length_m"), c_wid = t.column("width_m");
  if (t.rows() == 0) throw ReadError(tracks_path, "", "no annotation rows");

  // Frames index the time line; their timestamps give dt.
  std::map<std::int64_t, std::int64_t> frame_time;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    const std::int64_t frame = t.integer(i, c_frame);
    if (frame < 0 || frame > 1'000'000) t.fail(i, c_frame, "a frame index in [0, 1000000]");
    const std::int64_t ts = t.integer(i, c_ts);
    const auto [it, fresh] = frame_time.emplace(frame, ts);
    if (!fresh && it->second != ts) t.fail(i, c_ts, "the same timestamp as other rows of frame " + std::to_string(frame));
  }
  const std::int64_t first_frame = frame_time.begin()->first;
  const std::int64_t last_frame = frame_time.rbegin()->first;

  Scene scene;
  scene.id = dir.filename().string();
  if (scene.id.empty()) scene.id = dir.parent_path().filename().string();
  scene.source = {SourceFormat::Av2Sensor, folder};
  scene.num_steps = static_cast<std::size_t>(last_frame - first_frame + 1);
  std::vector<double> gaps;
  for (auto it = frame_time.begin(), next = std::next(it); next != frame_time.end(); ++it, ++next)
    gaps.push_back(static_cast<double>(next->second - it->second) * 1e-9 / static_cast<double>(next->first - it->first));
  if (gaps.empty()) {
    scene.dt = 0.1;
  } else {
    std::nth_element(gaps.begin(), gaps.begin() + static_cast<long>(gaps.size() / 2), gaps.end());
    scene.dt = gaps[gaps.size() / 2];
    if (!(scene.dt > 0.0)) throw ReadError(tracks_path, "column timestamp_ns", "timestamps must increase with frame");
  }
  // Frames missing from the file get the nominal time of their slot.
  for (std::int64_t f = first_frame; f <= last_frame; ++f) {
    const auto it = frame_time.find(f);
    scene.timestamps_ns.push_back(it != frame_time.end()
                                      ? it->second
                                      : frame_time.begin()->second + std::llround((f - first_frame) * scene.dt * 1e9));
  }
  scene.metadata["first_frame"] = std::to_string(first_frame);
  // Every track spans the whole time line: a sparse one must not turn a small table into GBs
  // of tracks (io/dense_timeline.h). The row named is the first of the frame after the
  // largest hole.
  {
    std::unordered_set<std::string_view> uuids;
    for (std::size_t i = 0; i < t.rows(); ++i) uuids.insert(t.text(i, c_uuid));
    std::int64_t hole = 0, after_hole = last_frame;
    for (auto it = frame_time.begin(), next = std::next(it); next != frame_time.end(); ++it, ++next)
      if (next->first - it->first > hole) hole = next->first - it->first, after_hole = next->first;
    std::size_t row = 0;
    while (t.integer(row, c_frame) != after_hole) ++row;
    check_dense_timeline(tracks_path, "line " + std::to_string(t.line_of(row)), uuids.size(), scene.num_steps, scene.dt, t.rows(),
                         "frames " + std::to_string(first_frame) + ".." + std::to_string(last_frame) +
                             ", the largest hole " + std::to_string(hole) + " frames up to frame " +
                             std::to_string(after_hole));
  }

  std::unordered_map<std::string, std::size_t> track_index;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    const std::string& uuid = t.text(i, c_uuid);
    auto [it, fresh] = track_index.try_emplace(uuid, scene.tracks.size());
    if (fresh) {
      Track tr;
      tr.id = uuid;
      tr.category = t.text(i, c_cat);
      tr.type = av2_agent_type(tr.category);
      tr.position.assign(scene.num_steps, Vec2::Zero());
      tr.heading.assign(scene.num_steps, 0.0);
      tr.velocity.assign(scene.num_steps, Vec2::Zero());
      tr.valid.assign(scene.num_steps, 0);
      tr.has_heading = true;
      tr.size = AgentSize{t.number(i, c_len), t.number(i, c_wid)};
      scene.tracks.push_back(std::move(tr));
    }
    Track& tr = scene.tracks[it->second];
    const auto step = static_cast<std::size_t>(t.integer(i, c_frame) - first_frame);
    if (tr.valid[step]) t.fail(i, c_frame, "one row per track and frame (track " + uuid + " repeats it)");
    tr.valid[step] = 1;
    tr.position[step] = {t.number(i, c_x), t.number(i, c_y)};
    tr.heading[step] = t.number(i, c_heading);
  }
  // The annotations carry no velocities: has_velocity stays false and estimating them is
  // the state estimator's job, not the reader's.
  scene.map = read_av2_map(find_map_archive(dir), &scene.warnings);
  return scene;
}

}  // namespace prime::io
