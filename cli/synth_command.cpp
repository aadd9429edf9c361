// prime synth: writes synthetic scenes in the Argoverse 2 forecasting layout (the embedded
// samples in samples/scenes are made this way).
#include "commands.h"
#include "io/av2_writer.h"
#include "synth/scene_generator.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <iostream>
#include <map>

namespace prime::cli {

namespace {

synth::SynthOptions options_from(const ParsedArgs& args) {
  ParamSet params(synth::SynthOptions::param_specs());
  try {
    for (const auto& assignment : args.all("param")) params.set_from_assignment(assignment);
  } catch (const ParamError& e) {
    throw UsageError(e.what());
  }
  return synth::SynthOptions::from(params);
}

std::string param_doc() {
  std::string doc = "set a generator tunable:";
  for (const auto& spec : synth::SynthOptions::param_specs()) doc += " " + spec.name;
  return doc;
}

int run_synth(const ParsedArgs& args) {
  const std::filesystem::path out = args.require("out");
  const std::uint64_t seed = args.get_count("seed", 7);
  const std::uint64_t count = args.get_count("count", 24);
  const std::uint64_t first = args.get_count("first", 0);
  const synth::SynthOptions options = options_from(args);
  const std::string format_name = args.get("format").value_or("csv");  // one of its declared choices
  const io::ScenarioFormat format = format_name == "parquet" ? io::ScenarioFormat::Parquet
                                    : format_name == "both"  ? io::ScenarioFormat::Both
                                                             : io::ScenarioFormat::Csv;

  nlohmann::ordered_json scenes = nlohmann::ordered_json::array();
  std::map<std::string, int> roads, focal_maneuvers, track_maneuvers, defects;
  std::uintmax_t bytes = 0;
  for (std::uint64_t i = first; i < first + count; ++i) {
    const synth::SynthScene scene = synth::generate_scene(seed, i, options);
    const io::WrittenScene written = io::write_synth_scene(out, scene, format);
    std::uintmax_t scene_bytes = 0;
    for (const auto& f : {written.scenario_csv, written.scenario_parquet, written.map_json, written.meta_json})
      if (!f.empty()) scene_bytes += std::filesystem::file_size(f);
    bytes += scene_bytes;
    const std::string road = synth::to_string(scene.road);
    const std::string maneuver = synth::to_string(scene.focal_maneuver);
    ++roads[road];
    ++focal_maneuvers[maneuver];
    for (const auto& [id, m] : scene.maneuvers) ++track_maneuvers[m];
    std::size_t rows = 0;
    for (const auto& t : scene.scene.tracks) rows += t.valid_count();
    nlohmann::ordered_json defect_types = nlohmann::ordered_json::array();
    for (const auto& d : scene.defects) {
      ++defects[d.type];
      defect_types.push_back(d.type);
    }
    std::cerr << "prime synth: [" << (i - first + 1) << "/" << count << "] " << scene.scenario_id << "  " << road
              << "  " << maneuver << "  " << scene.scene.tracks.size() << " tracks"
              << (scene.focal_as_planned ? "" : "  (focal maneuver not as planned)") << "\n";
    nlohmann::ordered_json entry;
    entry["index"] = i;
    entry["scenario_id"] = scene.scenario_id;
    entry["folder"] = written.folder.generic_string();
    entry["road"] = road;
    entry["focal_track_id"] = scene.scene.focal_track_id.value_or("");
    entry["focal_maneuver"] = maneuver;
    entry["focal_as_planned"] = scene.focal_as_planned;
    entry["tracks"] = scene.scene.tracks.size();
    entry["rows"] = rows;
    entry["defects"] = defect_types;
    entry["bytes"] = scene_bytes;
    scenes.push_back(entry);
  }
  std::cerr << "prime synth: wrote " << count << " scenes (" << bytes << " bytes) to " << out.generic_string() << "\n";
  if (args.has("json")) {
    nlohmann::ordered_json doc;
    doc["generator"] = "prime synth";
    doc["out"] = out.generic_string();
    doc["seed"] = seed;
    doc["first"] = first;
    doc["count"] = count;
    doc["bytes"] = bytes;
    doc["roads"] = roads;
    doc["focal_maneuvers"] = focal_maneuvers;
    doc["track_maneuvers"] = track_maneuvers;
    doc["defects"] = defects;
    doc["scenes"] = scenes;
    std::cout << doc.dump(2) << "\n";
  }
  return 0;
}

}  // namespace

std::vector<CommandSpec> synth_commands() {
  return {{"synth",
           "write synthetic scenes (Argoverse 2 forecasting layout) made by the project's own generator",
           {text("out", "DIR", "folder to write <scenario_id>/ scene folders into (created if missing)").needed(),
            count("seed", "N", "random seed; the same seed gives byte-identical files (default 7)"),
            count("count", "M", "number of scenes (default 24: covers every road type and maneuver)"),
            count("first", "I", "index of the first scene (default 0); scene i is the same in any run"),
            choice("format", {"csv", "parquet", "both"}, "scenario table format (default csv; both writes row-identical twins)"),
            param_option(synth::SynthOptions::param_specs(), param_doc()),
            flag("json", "print one JSON document: scenes written, per-road and per-maneuver counts")},
           run_synth}};
}

}  // namespace prime::cli
