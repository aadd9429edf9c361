#include "scene_args.h"

#include <algorithm>
#include <charconv>

namespace prime::cli {

std::vector<OptionSpec> selection_options() {
  return {{"scenes", "LIST", "only these scene ids (comma-separated)"},
          {"split", "train|val", "only the scenes of that part of the split file"},
          {"split-file", "FILE", std::string("the scene-level split for --split (default ") + pipeline::kDefaultSplitFile + ")"},
          {"limit", "N", "only the first N samples of the dataset (before sharding)"},
          {"shard", "I/N", "every N-th sample starting at I (deterministic)"}};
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
  if (const auto l = args.get("limit")) {
    try {
      std::size_t used = 0;
      f.limit = std::stoul(*l, &used);
      if (used != l->size()) throw std::invalid_argument("trailing text");
    } catch (const std::exception&) {
      throw UsageError("--limit expects a sample count, got '" + *l + "'");
    }
  }
  f.shard = pipeline::parse_shard(args.get("shard"));
  return f;
}

void apply_held_out(const ParsedArgs& args, pipeline::SampleFilter& filter, const std::string& notes_json,
                    const std::string& model_path) {
  if (!args.has("held-out")) return;
  if (args.has("scenes") || args.has("split")) throw UsageError("--held-out excludes --scenes and --split");
  filter.scenes = pipeline::held_out_scenes(notes_json, model_path);
}

std::optional<std::size_t> parse_t0(const std::optional<std::string>& t0) {
  if (!t0) return std::nullopt;
  std::size_t step = 0;
  const auto [ptr, ec] = std::from_chars(t0->data(), t0->data() + t0->size(), step);
  if (ec != std::errc() || ptr != t0->data() + t0->size() || t0->empty())
    throw UsageError("--t0 expects a step index, got '" + *t0 + "'");
  return step;
}

PredictionSample sample_from_args(const Scene& scene, const SampleSettings& settings, const std::optional<std::string>& target,
                               const std::optional<std::string>& t0) {
  try {
    return pipeline::resolve_sample(scene, settings, target, parse_t0(t0));
  } catch (const pipeline::InputError& e) {
    throw UsageError("--" + e.field() + ": " + e.what());
  }
}

}  // namespace prime::cli
