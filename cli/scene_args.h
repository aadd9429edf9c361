#pragma once
// Finding the scene and the sample a command was asked about.
#include "args.h"
#include "io/dataset.h"
#include "scene/samples.h"

#include <optional>
#include <string>

namespace prime::cli {

// Warnings about incomplete scene folders go to stderr; no scene at all is an error.
io::DatasetIndex index_or_fail(const std::string& root);
// UsageError naming a few known ids when `id` is not in the index.
const io::SceneEntry& find_scene(const io::DatasetIndex& index, const std::string& id);

// The sample for --target / --t0 (both optional): by default the scene's first selected
// sample; with --target only, that target's first selected sample; with --t0 too, exactly
// that window. Throws UsageError explaining what is missing.
PredictionSample choose_sample(const Scene& scene, const SampleSettings& settings,
                               const std::optional<std::string>& target, const std::optional<std::string>& t0);

}  // namespace prime::cli
