#include "io/dataset.h"

#include "io/av2.h"
#include "io/av2_parquet.h"
#include "io/commonroad.h"
#include "io/interaction.h"
#include "io/json_util.h"
#include "io/lanelet2.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

namespace prime::io {

namespace fs = std::filesystem;

namespace {

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

// Cheap sniff: the first kilobytes of a CommonRoad file hold the <commonRoad root tag.
bool looks_like_commonroad(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::string head(4096, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return head.find("<commonRoad") != std::string::npos;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// maps/<Location>.osm next to `layout_root`; the metric .osm_xy twin where no .osm exists.
std::optional<fs::path> interaction_map(const fs::path& layout_root, const std::string& location) {
  for (const char* ext : {".osm", ".osm_xy"}) {
    const fs::path candidate = layout_root / "maps" / (location + ext);
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec)) return candidate;
  }
  return std::nullopt;
}

std::string first_line(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::string line;
  std::getline(in, line);
  return line;
}

// recorded_trackfiles/<Location>/{vehicle,pedestrian}_tracks_NNN.csv: one scene per NNN.
void index_interaction_recordings(const fs::path& dir, const std::vector<fs::path>& files, DatasetIndex& index) {
  std::map<std::string, fs::path> vehicles, pedestrians;
  for (const auto& f : files) {
    const std::string name = f.filename().string();
    if (f.extension() != ".csv") continue;
    if (starts_with(name, "vehicle_tracks_")) vehicles[f.stem().string().substr(15)] = f;
    else if (starts_with(name, "pedestrian_tracks_")) pedestrians[f.stem().string().substr(18)] = f;
  }
  if (vehicles.empty() && pedestrians.empty()) return;
  const std::string location = dir.filename().string();
  const auto map = interaction_map(dir.parent_path().parent_path(), location);
  std::set<std::string> numbers;
  for (const auto& [n, f] : vehicles) numbers.insert(n);
  for (const auto& [n, f] : pedestrians) numbers.insert(n);
  for (const std::string& n : numbers) {
    const auto v = vehicles.find(n);
    const auto p = pedestrians.find(n);
    const fs::path main = v != vehicles.end() ? v->second : p->second;
    if (!map) {
      index.errors.push_back(main.string() + ": no maps/" + location + ".osm (or .osm_xy) next to recorded_trackfiles/; scene skipped");
      continue;
    }
    SceneEntry entry{location + "_" + n, SourceFormat::Interaction, main.string(), map->string(), "", std::nullopt};
    if (v != vehicles.end() && p != pedestrians.end()) entry.companion_path = p->second.string();
    index.scenes.push_back(std::move(entry));
  }
}

// <split>/<Location>_<split>.csv with a leading case_id column: one scene per case.
void index_interaction_challenge(const fs::path& dir, const std::vector<fs::path>& files, DatasetIndex& index) {
  const std::string split = dir.filename().string();
  for (const auto& f : files) {
    const std::string stem = f.stem().string();
    if (f.extension() != ".csv" || !ends_with(stem, "_" + split)) continue;
    if (!starts_with(first_line(f), "case_id")) continue;
    const std::string location = stem.substr(0, stem.size() - split.size() - 1);
    const auto map = interaction_map(dir.parent_path(), location);
    if (!map) {
      index.errors.push_back(f.string() + ": no maps/" + location + ".osm (or .osm_xy) next to " + split + "/; scenes skipped");
      continue;
    }
    try {
      for (const std::int64_t id : interaction_case_ids(f.string()))
        index.scenes.push_back({stem + "_" + std::to_string(id), SourceFormat::Interaction, f.string(), map->string(), "", id});
    } catch (const ReadError& e) {
      index.errors.push_back(std::string(e.what()) + " (scenes skipped)");
    }
  }
}

void index_folder(const fs::path& dir, DatasetIndex& index) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());

  std::map<std::string, fs::path> parquet, csv;
  std::vector<fs::path> maps;
  for (const auto& f : files) {
    const std::string name = f.filename().string();
    const std::string ext = f.extension().string();
    if (starts_with(name, "scenario_") && ext == ".parquet") parquet[f.stem().string().substr(9)] = f;
    else if (starts_with(name, "scenario_") && ext == ".csv") csv[f.stem().string().substr(9)] = f;
    else if (starts_with(name, "log_map_archive_") && ext == ".json") maps.push_back(f);
    else if (ext == ".xml" && looks_like_commonroad(f))
      index.scenes.push_back({f.stem().string(), SourceFormat::CommonRoad, f.string(), ""});
  }
  std::map<std::string, fs::path> tables = csv;
  for (const auto& [id, p] : parquet) tables[id] = p;  // the original format wins
  for (const auto& [id, table] : tables) {
    if (maps.empty()) {
      index.errors.push_back(table.string() + ": no log_map_archive_*.json beside it; scene skipped");
      continue;
    }
    // Prefer the archive named after the scenario; a folder normally holds just one.
    fs::path chosen = maps.front();
    for (const auto& m : maps)
      if (m.filename().string().find(id) != std::string::npos) chosen = m;
    index.scenes.push_back({id, SourceFormat::Av2Forecasting, table.string(), chosen.string()});
  }
  if (fs::is_regular_file(dir / "tracks_city.csv")) {
    index.scenes.push_back({dir.filename().string(), SourceFormat::Av2Sensor, dir.string(), ""});
  }
  if (dir.parent_path().filename() == "recorded_trackfiles") index_interaction_recordings(dir, files, index);
  else index_interaction_challenge(dir, files, index);
}

// Every folder below `dir`, links to folders followed. `ancestry` holds the canonical paths
// of the folders being walked, so a link back into them is a cycle; `visited` every folder
// indexed so far, so one reached through two links is indexed once.
void walk(const fs::path& dir, std::vector<fs::path>& ancestry, std::set<fs::path>& visited, DatasetIndex& index) {
  std::vector<fs::path> children;
  std::error_code ec;
  for (auto it = fs::directory_iterator(dir, fs::directory_options::skip_permission_denied, ec);
       !ec && it != fs::directory_iterator(); it.increment(ec)) {
    std::error_code type_ec;
    if (it->is_directory(type_ec)) children.push_back(it->path());
  }
  std::sort(children.begin(), children.end());
  for (const fs::path& child : children) {
    // A sensor log's map/ folder belongs to its log, not a scene of its own.
    if (child.filename() == "map" && fs::is_regular_file(dir / "tracks_city.csv")) continue;
    std::error_code canon_ec;
    const fs::path real = fs::canonical(child, canon_ec);
    if (canon_ec) {
      index.errors.push_back(child.string() + ": cannot resolve (" + canon_ec.message() + "); not followed");
      continue;
    }
    if (std::find(ancestry.begin(), ancestry.end(), real) != ancestry.end()) {
      index.errors.push_back(child.string() + ": symbolic-link cycle back to " + real.string() + "; not followed");
      continue;
    }
    if (!visited.insert(real).second) continue;
    index_folder(child, index);
    ancestry.push_back(real);
    walk(child, ancestry, visited, index);
    ancestry.pop_back();
  }
}

void read_scene_metadata(const fs::path& file, Scene& scene) {
  const std::string path = file.string();
  const nlohmann::json doc = parse_json_document(path, read_text_file(path));
  if (!doc.is_object()) throw ReadError(path, "/", "expected an object");
  for (const auto& [key, value] : doc.items())
    scene.metadata[key] = value.is_string() ? value.get<std::string>() : value.dump();
}

}  // namespace

DatasetIndex index_dataset(const std::string& root) {
  DatasetIndex index;
  index.root = root;
  const fs::path base(root);
  std::error_code ec;
  if (fs::is_regular_file(base, ec)) {
    const std::string ext = base.extension().string();
    if (ext == ".xml" && looks_like_commonroad(base))
      index.scenes.push_back({base.stem().string(), SourceFormat::CommonRoad, base.string(), ""});
    else
      index_folder(base.parent_path().empty() ? fs::path(".") : base.parent_path(), index);
    return index;
  }
  if (!fs::is_directory(base, ec)) {
    index.errors.push_back(root + ": no such file or folder");
    return index;
  }
  index_folder(base, index);
  std::error_code canon_ec;
  const fs::path real_base = fs::canonical(base, canon_ec);
  std::vector<fs::path> ancestry{canon_ec ? base : real_base};
  std::set<fs::path> visited{ancestry.front()};
  walk(base, ancestry, visited, index);
  std::sort(index.scenes.begin(), index.scenes.end(),
            [](const SceneEntry& a, const SceneEntry& b) { return a.id != b.id ? a.id < b.id : a.path < b.path; });
  return index;
}

Scene load_scene(const SceneEntry& entry) {
  Scene scene;
  switch (entry.format) {
    case SourceFormat::Av2Forecasting: {
      std::vector<std::string> warnings;
      auto map = read_av2_map(entry.map_path, &warnings);
      const fs::path table(entry.path);
      const Av2ScenarioRows rows = table.extension() == ".parquet" ? read_av2_scenario_parquet(entry.path)
                                                                   : read_av2_scenario_csv(entry.path);
      scene = build_av2_scenario(entry.path, rows, std::move(map));
      scene.warnings.insert(scene.warnings.end(), warnings.begin(), warnings.end());
      const fs::path meta = table.parent_path() / "scene_meta.json";
      if (fs::is_regular_file(meta)) read_scene_metadata(meta, scene);
      break;
    }
    case SourceFormat::Av2Sensor:
      scene = read_av2_sensor_log(entry.path);
      break;
    case SourceFormat::CommonRoad:
      scene = read_commonroad(entry.path);
      break;
    case SourceFormat::Interaction: {
      Lanelet2Map map = read_lanelet2_map(entry.map_path);
      const std::string id = entry.id;
      scene = entry.case_id ? read_interaction_case(entry.path, *entry.case_id, map.map, id)
                            : read_interaction_recording(entry.path, entry.companion_path, map.map, id);
      scene.metadata["map"] = entry.map_path;
      scene.warnings.insert(scene.warnings.begin(), map.warnings.begin(), map.warnings.end());
      break;
    }
  }
  return scene;
}

}  // namespace prime::io
