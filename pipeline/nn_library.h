#pragma once
// NN+map's library: every sample of the scenes of a dataset that a run does not evaluate,
// with the generator's reference paths.
#include "baselines/nearest_neighbour.h"
#include "io/dataset.h"
#include "params/param_spec.h"
#include "pipeline/run_settings.h"
#include "pipeline/sample_selection.h"

namespace prime::pipeline {

// InputError("baselines") when the run evaluates every scene (nothing left to learn from).
// Progress on stderr; a scene that fails to load is reported and skipped.
NearestNeighbourLibrary build_nn_library(const io::DatasetIndex& index, const SampleFilter& evaluated, const ParamSet& params,
                                         const RunSettings& settings);

}  // namespace prime::pipeline
