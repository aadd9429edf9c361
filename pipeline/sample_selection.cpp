#include "pipeline/sample_selection.h"

#include "scene/resample.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>

namespace prime::pipeline {

using nlohmann::json;

io::DatasetIndex index_or_fail(const std::string& root) {
  io::DatasetIndex index = io::index_dataset(root);
  for (const auto& e : index.errors) std::cerr << "warning: " << e << "\n";
  if (index.scenes.empty()) throw InputError("data", "no scenes found under " + root);
  return index;
}

const io::SceneEntry& find_scene(const io::DatasetIndex& index, const std::string& id) {
  for (const auto& entry : index.scenes)
    if (entry.id == id) return entry;
  std::string known;
  for (std::size_t i = 0; i < index.scenes.size() && i < 5; ++i) known += (i ? ", " : "") + index.scenes[i].id;
  throw InputError("scene", "no scene '" + id + "' under " + index.root + " (e.g. " + known + "; see `prime data ls`)",
                   InputError::Kind::NotFound);
}

Scene load_sample_scene(const io::SceneEntry& entry) { return resample_scene(io::load_scene(entry)); }

PredictionSample resolve_sample(const Scene& scene, const SampleSettings& settings, const std::optional<std::string>& target,
                                const std::optional<std::size_t>& t0) {
  const SampleSelection selection = select_samples(scene, settings);
  if (target && !scene.find_track(*target))
    throw InputError("target", "no track '" + *target + "' in scene " + scene.id, InputError::Kind::NotFound);
  if (t0) {
    const std::string id = target ? *target : (selection.samples.empty() ? std::string() : selection.samples[0].target_id);
    if (id.empty()) throw InputError("target", "t0 needs a target: the scene has no default sample");
    const auto history = static_cast<std::size_t>(std::llround(settings.history_s / scene.dt));
    const auto future = static_cast<std::size_t>(std::llround(settings.future_s / scene.dt));
    if (*t0 + 1 < history || *t0 + future >= scene.num_steps)
      throw InputError("t0", "t0 " + std::to_string(*t0) + " leaves no room for " + std::to_string(history) +
                                 " observed and " + std::to_string(future) + " future steps in a scene of " +
                                 std::to_string(scene.num_steps) + " (valid: " +
                                 std::to_string(history > 0 ? history - 1 : 0) + ".." +
                                 std::to_string(scene.num_steps > future ? scene.num_steps - future - 1 : 0) + ")");
    return {scene.id, id, *t0, history, future, SampleOrigin::Window};
  }
  for (const auto& s : selection.samples)
    if (!target || s.target_id == *target) return s;
  if (target) throw InputError("target", "track '" + *target + "' gives no sample with these settings: give t0 (see `prime data show`)");
  throw InputError("target", "scene " + scene.id + " has no sample with these settings: give target and t0 (see `prime data show`)");
}

std::string sample_key(const std::string& scene, const std::string& target, std::size_t t0) {
  return scene + "/" + target + "/" + std::to_string(t0);
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  for (std::string rest = text; !rest.empty();) {
    const auto comma = rest.find(',');
    if (comma != 0) out.push_back(rest.substr(0, comma));
    rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
  }
  return out;
}

std::vector<std::string> read_split(const std::string& path, const std::string& part) {
  if (part != "train" && part != "val") throw InputError("split", "--split expects train or val, got '" + part + "'");
  std::ifstream in(path);
  if (!in) throw InputError("split", "cannot open the split file " + path + " (give --split-file)");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw InputError("split", path + ": not JSON: " + e.what());
  }
  if (!j.is_object() || !j.contains(part) || !j[part].is_array())
    throw InputError("split", path + ": expected {\"name\", \"doc\", \"train\": [scene id, ...], \"val\": [...]}, no \"" + part +
                                  "\" list");
  std::vector<std::string> ids;
  for (std::size_t i = 0; i < j[part].size(); ++i) {
    if (!j[part][i].is_string())
      throw InputError("split", path + ": " + part + "[" + std::to_string(i) + "]: expected a scene id (a string)");
    ids.push_back(j[part][i].get<std::string>());
  }
  if (ids.empty()) throw InputError("split", path + ": the \"" + part + "\" list is empty");
  return ids;
}

std::vector<std::string> held_out_scenes(const std::string& notes_json, const std::string& model_path) {
  std::vector<std::string> ids;
  try {
    const json notes = json::parse(notes_json);
    if (notes.contains("split"))
      for (const auto& [source, part] : notes["split"].items())
        if (part.contains("val_scene_ids"))
          for (const auto& id : part["val_scene_ids"]) ids.push_back(id.get<std::string>());
  } catch (const json::exception& e) {
    throw InputError("held-out", "--held-out: the notes of " + model_path + " are not readable: " + e.what());
  }
  if (ids.empty())
    throw InputError("held-out",
                     "--held-out: " + model_path + " names no validation scenes (its notes have no split.*.val_scene_ids)");
  return ids;
}

bool SampleFilter::selects(const std::string& scene_id) const {
  return scenes.empty() || std::find(scenes.begin(), scenes.end(), scene_id) != scenes.end();
}

json DatasetWalk::scenes_json() const {
  json failed = json::array();
  for (const auto& f : scenes_failed) failed.push_back({{"scene", f.scene}, {"reason", f.reason}});
  return {{"selected", scenes_selected}, {"without_samples", scenes_without_samples}, {"failed", failed}};
}

json DatasetWalk::samples_failed_json() const {
  json out = json::array();
  for (const auto& f : samples_failed)
    out.push_back({{"index", f.index}, {"scene", f.scene}, {"target", f.target}, {"t0", f.t0}, {"reason", f.reason}});
  return out;
}

json DatasetWalk::to_json() const { return {{"scenes", scenes_json()}, {"samples_failed", samples_failed_json()}}; }

DatasetWalk for_each_sample(const io::DatasetIndex& index, const SampleFilter& filter, const SampleSettings& settings,
                            const SampleVisit& visit, const std::string& progress_label,
                            const std::function<void()>& after_scene, bool progress) {
  const auto start = std::chrono::steady_clock::now();
  DatasetWalk walk;
  std::size_t position = 0;
  for (const auto& entry : index.scenes) {
    if (position >= filter.limit) break;
    if (!filter.selects(entry.id)) continue;
    ++walk.scenes_selected;
    Scene scene;
    try {
      scene = load_sample_scene(entry);
    } catch (const std::exception& e) {
      std::cerr << progress_label << ": " << e.what() << " (scene skipped)\n";  // the same in every shard
      walk.scenes_failed.push_back({entry.id, e.what()});
      if (after_scene) after_scene();
      continue;
    }
    const SampleSelection selection = select_samples(scene, settings);
    if (selection.samples.empty()) ++walk.scenes_without_samples;
    for (const auto& sample : selection.samples) {
      if (position >= filter.limit) break;
      const std::size_t i = position++;
      if (!filter.shard.takes(i)) continue;
      try {
        visit(scene, sample, i);
      } catch (const InputError&) {
        throw;
      } catch (const std::exception& e) {
        std::cerr << progress_label << ": " << sample_key(scene.id, sample.target_id, sample.t0) << ": " << e.what()
                  << " (sample skipped)\n";
        walk.samples_failed.push_back({i, scene.id, sample.target_id, sample.t0, e.what()});
      }
      if (++walk.samples_visited % 50 == 0 && progress) {
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::fprintf(stderr, "%s: %zu samples, %.1f samples/s\n", progress_label.c_str(), walk.samples_visited,
                     walk.samples_visited / s);
      }
    }
    if (after_scene) after_scene();
  }
  return walk;
}

}  // namespace prime::pipeline
