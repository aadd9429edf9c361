#include "pipeline/nn_library.h"

#include <cstdio>
#include <iostream>

namespace prime::pipeline {

NearestNeighbourLibrary build_nn_library(const io::DatasetIndex& index, const SampleFilter& evaluated, const ParamSet& params,
                                         const RunSettings& settings) {
  if (evaluated.scenes.empty())
    throw InputError("baselines", "--baselines nn learns from the scenes a run does not evaluate: give --held-out or --scenes");
  NearestNeighbourLibrary library(NearestNeighbourSettings::from(params));
  std::size_t scenes = 0, samples = 0;
  for (const auto& entry : index.scenes) {
    if (evaluated.selects(entry.id)) continue;
    Scene scene;
    try {
      scene = load_sample_scene(entry);
    } catch (const std::exception& e) {
      std::cerr << "nn library: " << e.what() << " (scene skipped)\n";
      continue;
    }
    ++scenes;
    for (const auto& sample : select_samples(scene, settings.samples).samples) {
      ++samples;
      library.add(scene, sample, generate_candidates(scene, sample, settings.generator));
    }
  }
  std::fprintf(stderr, "nn library: %zu examples from %zu samples of %zu other scenes\n", library.size(), samples, scenes);
  return library;
}

}  // namespace prime::pipeline
