#pragma once
// The options that pick samples, declared once for every command that runs over a dataset
// (--scenes, --limit, --shard, --split, --split-file), and the one-sample options
// (--target, --t0) read into the pipeline's terms.
#include "options.h"
#include "pipeline/sample_selection.h"

#include <optional>
#include <string>
#include <vector>

namespace prime::cli {

using pipeline::find_scene;     // UsageError-like InputError naming known ids
using pipeline::index_or_fail;  // warnings on stderr; no scene at all is an error

// --scenes, --limit, --shard, --split, --split-file.
std::vector<OptionSpec> selection_options();
// `options` followed by selection_options().
std::vector<OptionSpec> with_selection(std::vector<OptionSpec> options);
// The filter those options give. --split names a part of the split file (train|val): its
// scenes, intersected with --scenes when both are given.
pipeline::SampleFilter filter_from_args(const ParsedArgs& args);
// --held-out: the scenes the model's notes held out (not together with --scenes or --split).
void apply_held_out(const ParsedArgs& args, pipeline::SampleFilter& filter, const std::string& notes_json,
                    const std::string& model_path);

// The sample for --target / --t0 (a count option: the step index; pipeline::resolve_sample,
// its errors name the option).
PredictionSample sample_from_args(const Scene& scene, const SampleSettings& settings,
                               const std::optional<std::string>& target, std::optional<std::size_t> t0);

using pipeline::split_list;  // "a,b,,c" -> {a, b, c}

}  // namespace prime::cli
