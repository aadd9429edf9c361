#include "io/dataset.h"

#include "io/av2.h"
#include "io/av2_parquet.h"
#include "io/commonroad.h"
#include "io/json_util.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>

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
  for (auto it = fs::recursive_directory_iterator(base, fs::directory_options::skip_permission_denied, ec);
       it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) break;
    if (it->is_directory()) {
      // A sensor log's map/ folder belongs to its log, not a scene of its own.
      if (it->path().filename() == "map" && fs::is_regular_file(it->path().parent_path() / "tracks_city.csv")) {
        it.disable_recursion_pending();
        continue;
      }
      index_folder(it->path(), index);
    }
  }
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
  }
  return scene;
}

}  // namespace prime::io
