#pragma once
// Which samples a front end works on: one sample resolved from (scene, target?, t0?), and
// the samples of a dataset walked in the fixed order of the index and of select_samples,
// cut by scene list, split, global limit and shard. A scene that fails to load, or that
// gives no sample under the run's setting, is reported, counted and skipped; a sample whose
// visit throws is reported, counted and skipped; the walk goes on.
#include "io/dataset.h"
#include "pipeline/input_error.h"
#include "pipeline/shard_files.h"
#include "scene/samples.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace prime::pipeline {

// The dataset's index; warnings about incomplete scene folders go to stderr. InputError
// ("data") when the folder holds no scene at all.
io::DatasetIndex index_or_fail(const std::string& root);
// InputError(NotFound, "scene") naming a few known ids when `id` is not in the index.
const io::SceneEntry& find_scene(const io::DatasetIndex& index, const std::string& id);

// The scene as samples are cut from it: the recording resampled to the benchmark's 10 Hz
// grid (resample_scene; a scene already on the grid comes back unchanged), so a 25 Hz or
// 5 Hz recording gives samples like any other. Throws what io::load_scene throws. Views of
// the raw recording load it with io::load_scene instead.
Scene load_sample_scene(const io::SceneEntry& entry);

// The sample for target / t0 (both optional): by default the scene's first selected sample;
// with a target only, that target's first selected sample; with t0 too, exactly that window
// (checked against the scene's length). InputError naming "target" or "t0" otherwise.
PredictionSample resolve_sample(const Scene& scene, const SampleSettings& settings, const std::optional<std::string>& target,
                                const std::optional<std::size_t>& t0);

std::string sample_key(const std::string& scene, const std::string& target, std::size_t t0);

// "a,b,,c" -> {a, b, c}: the comma-separated lists of options and requests.
std::vector<std::string> split_list(const std::string& text);

// A scene-level split file (samples/splits/shared_data.json):
//   {"name", "doc", "train": [scene id, ...], "val": [scene id, ...]}
// The scene ids of part `part` ("train" or "val"). InputError("split") naming the file and
// what is wrong.
std::vector<std::string> read_split(const std::string& path, const std::string& part);
constexpr const char* kDefaultSplitFile = "samples/splits/shared_data.json";

// The validation scene ids a model's training held out (its notes' split), real and
// synthetic. InputError("held-out") when the notes name none.
std::vector<std::string> held_out_scenes(const std::string& notes_json, const std::string& model_path);

// Which samples a run visits: scenes (empty: all), a limit on the global sample sequence
// (so the shards of a limited run partition exactly the samples of the unsharded one), and
// a shard.
struct SampleFilter {
  std::vector<std::string> scenes;
  std::size_t limit = SIZE_MAX;
  ShardSpec shard;
  bool selects(const std::string& scene_id) const;
};

struct SceneFailure {
  std::string scene, reason;
};
struct SampleFailure {
  std::size_t index = 0;  // in the global sample sequence
  std::string scene, target;
  std::size_t t0 = 0;
  std::string reason;
};

// What a walk over a dataset met. The scene counts are the same in every shard of a run.
struct DatasetWalk {
  std::size_t scenes_selected = 0;        // in the index and the filter
  std::size_t scenes_without_samples = 0; // loaded, but no sample under this setting
  std::vector<SceneFailure> scenes_failed;
  std::size_t samples_visited = 0;        // in this shard
  std::vector<SampleFailure> samples_failed;  // visits that threw
  nlohmann::json scenes_json() const;     // {selected, without_samples, failed: [{scene, reason}]}
  nlohmann::json samples_failed_json() const;  // [{index, scene, target, t0, reason}]
  // Both, as a shard file's end line keeps them: {"scenes": ..., "samples_failed": ...}.
  nlohmann::json to_json() const;
};

using SampleVisit = std::function<void(const Scene&, const PredictionSample&, std::size_t index)>;

// Calls visit(scene, sample, index) for every selected sample (index: position in the global
// sequence), with progress on stderr every 50 samples. A visit that throws InputError stops
// the walk (the request itself is wrong); any other exception is reported on stderr, counted
// in samples_failed, and the walk goes on.
// after_scene, when given, runs after each selected scene (loaded, failed or without samples).
// progress false leaves out the progress lines (a quick pass beside the real work); failures
// are still named.
DatasetWalk for_each_sample(const io::DatasetIndex& index, const SampleFilter& filter, const SampleSettings& settings,
                            const SampleVisit& visit, const std::string& progress_label,
                            const std::function<void()>& after_scene = {}, bool progress = true);

}  // namespace prime::pipeline
