// prime data ls / prime data show: what a dataset folder holds, as the readers see it.
#include "commands.h"
#include "io/dataset.h"
#include "param_args.h"
#include "scene_args.h"
#include "scene/samples.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <map>

namespace prime::cli {

namespace {

using nlohmann::json;

int data_ls(const ParsedArgs& args) {
  const std::string root = args.require("data");
  const SampleSettings settings = SampleSettings::from(params_from_args(args));
  const io::DatasetIndex index = index_or_fail(root);
  const bool as_json = args.has("json");
  json list = json::array();
  std::size_t failed = 0;
  if (!as_json)
    std::printf("%-44s %-16s %6s %7s %9s %8s\n", "scene", "format", "lanes", "tracks", "duration", "samples");
  for (const auto& entry : index.scenes) {
    Scene scene;
    try {
      scene = pipeline::load_sample_scene(entry);
    } catch (const std::exception& e) {
      ++failed;
      std::cerr << "error: " << e.what() << " (scene skipped)\n";
      continue;
    }
    const SampleSelection sel = select_samples(scene, settings);
    const std::size_t lanes = scene.map ? scene.map->lanes().size() : 0;
    if (as_json) {
      list.push_back({{"id", scene.id}, {"format", to_string(scene.source.format)}, {"lanes", lanes},
                      {"tracks", scene.tracks.size()}, {"duration_s", scene.duration_s()},
                      {"samples", sel.samples.size()}});
    } else {
      std::printf("%-44s %-16s %6zu %7zu %8.1fs %8zu\n", scene.id.c_str(), to_string(scene.source.format), lanes,
                  scene.tracks.size(), scene.duration_s(), sel.samples.size());
    }
  }
  if (as_json) std::cout << list.dump(2) << "\n";
  else std::printf("%zu scenes, %zu failed to load\n", index.scenes.size() - failed, failed);
  return failed == index.scenes.size() ? 1 : 0;
}

json scene_summary(const Scene& scene, const SampleSelection& sel) {
  std::map<std::string, std::size_t> by_type, lane_types;
  json tracks = json::array();
  for (const auto& t : scene.tracks) {
    ++by_type[to_string(t.type)];
    json item{{"id", t.id}, {"type", to_string(t.type)}, {"category", t.category}, {"role", to_string(t.role)},
              {"valid_steps", t.valid_count()}};
    if (auto f = t.first_valid()) item["first_step"] = *f;
    if (auto l = t.last_valid()) item["last_step"] = *l;
    if (t.size) item["size"] = {{"length", t.size->length}, {"width", t.size->width}};
    tracks.push_back(item);
  }
  std::size_t intersections = 0, computed = 0;
  for (const auto& l : scene.map->lanes()) {
    ++lane_types[to_string(l.type)];
    intersections += l.is_intersection;
    computed += l.centerline_from_boundaries;
  }
  const Bounds b = scene.map->bounds();
  json samples = json::array();
  for (const auto& s : sel.samples)
    samples.push_back({{"target", s.target_id}, {"t0", s.t0}, {"history_steps", s.history_steps},
                       {"future_steps", s.future_steps}, {"origin", to_string(s.origin)}});
  json out{{"id", scene.id},
           {"format", to_string(scene.source.format)},
           {"path", scene.source.path},
           {"dt", scene.dt},
           {"num_steps", scene.num_steps},
           {"duration_s", scene.duration_s()},
           {"observed_steps", scene.observed_steps},
           {"metadata", scene.metadata},
           {"warnings", scene.warnings},
           {"map",
            {{"lanes", scene.map->lanes().size()},
             {"lane_types", lane_types},
             {"intersection_lanes", intersections},
             {"centerlines_from_boundaries", computed},
             {"drivable_areas", scene.map->drivable_areas().size()},
             {"bounds", b.empty() ? json(nullptr) : json{b.min.x(), b.min.y(), b.max.x(), b.max.y()}}}},
           {"track_types", by_type},
           {"tracks", tracks},
           {"samples", samples},
           {"samples_skipped",
            {{"not_vehicle", sel.skipped_not_vehicle},
             {"incomplete", sel.skipped_incomplete},
             {"static", sel.skipped_static}}}};
  if (scene.focal_track_id) out["focal_track_id"] = *scene.focal_track_id;
  return out;
}

int data_show(const ParsedArgs& args) {
  const std::string root = args.require("data");
  const std::string id = args.require("scene");
  const SampleSettings settings = SampleSettings::from(params_from_args(args));
  const io::DatasetIndex index = index_or_fail(root);
  const Scene scene = io::load_scene(find_scene(index, id));
  std::cout << scene_summary(scene, select_samples(scene, settings)).dump(2) << "\n";
  return 0;
}

}  // namespace

std::vector<CommandSpec> data_commands() {
  return {
      {"data ls", "list the scenes a dataset folder holds (format, lanes, tracks, duration, samples)",
       with_params({text("data", "DIR", "dataset folder (AV2 forecasting/sensor, CommonRoad), searched recursively").needed(),
                    flag("json", "print one JSON list of {id, format, lanes, tracks, duration_s, samples}")}),
       data_ls},
      {"data show", "print one scene's summary as JSON (map, tracks, samples, reader warnings)",
       with_params({text("data", "DIR", "dataset folder").needed(), text("scene", "ID", "scene id as `prime data ls` prints it").needed(),
                    flag("json", "print one JSON document (what data show always prints; accepted like every report command's)")}),
       data_show},
  };
}

}  // namespace prime::cli
