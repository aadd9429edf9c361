#include "scene_args.h"

#include <algorithm>

namespace prime::cli {

std::vector<OptionSpec> selection_options() {
  return {text("scenes", "LIST", "only these scene ids (comma-separated)"),
          choice("split", {"train", "val"}, "only the scenes of that part of the split file"),
          text("split-file", "FILE", std::string("the scene-level split for --split (default ") + pipeline::kDefaultSplitFile + ")"),
          count("limit", "N", "only the first N samples of the dataset (before sharding)"),
          text("shard", "I/N", "every N-th sample starting at I (deterministic)")};
}

std::vector<OptionSpec> with_selection(std::vector<OptionSpec> options) {
  for (auto& o : selection_options()) options.push_back(o);
  return options;
}

pipeline::SampleFilter filter_from_args(const ParsedArgs& args) {
  pipeline::SampleFilter f;
  f.scenes = split_list(args.get("scenes").value_or(""));
  if (const auto part = args.get("split")) {
    const auto ids = pipeline::read_split(args.get("split-file").value_or(pipeline::kDefaultSplitFile), *part);
    if (f.scenes.empty()) {
      f.scenes = ids;
    } else {
      std::erase_if(f.scenes, [&](const std::string& s) { return std::find(ids.begin(), ids.end(), s) == ids.end(); });
      if (f.scenes.empty()) throw UsageError("--scenes names no scene of --split " + *part);
    }
  } else if (args.has("split-file")) {
    throw UsageError("--split-file goes with --split train|val");
  }
  if (const auto limit = args.get_count("limit")) f.limit = *limit;
  f.shard = pipeline::parse_shard(args.get("shard"));
  return f;
}

void apply_held_out(const ParsedArgs& args, pipeline::SampleFilter& filter, const std::string& notes_json,
                    const std::string& model_path) {
  if (!args.has("held-out")) return;
  if (args.has("scenes") || args.has("split")) throw UsageError("--held-out excludes --scenes and --split");
  filter.scenes = pipeline::held_out_scenes(notes_json, model_path);
}

PredictionSample sample_from_args(const Scene& scene, const SampleSettings& settings, const std::optional<std::string>& target,
                               std::optional<std::size_t> t0) {
  try {
    return pipeline::resolve_sample(scene, settings, target, t0);
  } catch (const pipeline::InputError& e) {
    throw UsageError("--" + e.field() + ": " + e.what());
  }
}

}  // namespace prime::cli
