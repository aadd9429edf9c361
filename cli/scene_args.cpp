#include "scene_args.h"

#include <charconv>
#include <cmath>
#include <iostream>

namespace prime::cli {

io::DatasetIndex index_or_fail(const std::string& root) {
  io::DatasetIndex index = io::index_dataset(root);
  for (const auto& e : index.errors) std::cerr << "warning: " << e << "\n";
  if (index.scenes.empty()) throw std::runtime_error("no scenes found under " + root);
  return index;
}

const io::SceneEntry& find_scene(const io::DatasetIndex& index, const std::string& id) {
  for (const auto& entry : index.scenes)
    if (entry.id == id) return entry;
  std::string known;
  for (std::size_t i = 0; i < index.scenes.size() && i < 5; ++i) known += (i ? ", " : "") + index.scenes[i].id;
  throw UsageError("no scene '" + id + "' under " + index.root + " (e.g. " + known + "; see `prime data ls`)");
}

PredictionSample choose_sample(const Scene& scene, const SampleSettings& settings,
                               const std::optional<std::string>& target, const std::optional<std::string>& t0) {
  const SampleSelection selection = select_samples(scene, settings);
  if (t0) {
    std::size_t step = 0;
    const auto [ptr, ec] = std::from_chars(t0->data(), t0->data() + t0->size(), step);
    if (ec != std::errc() || ptr != t0->data() + t0->size()) throw UsageError("--t0 expects a step index, got '" + *t0 + "'");
    const std::string id = target ? *target : (selection.samples.empty() ? std::string() : selection.samples[0].target_id);
    if (id.empty()) throw UsageError("--t0 needs --target: the scene has no default sample");
    const Track* track = scene.find_track(id);
    if (!track) throw UsageError("no track '" + id + "' in scene " + scene.id);
    const auto history = static_cast<std::size_t>(std::llround(settings.history_s / scene.dt));
    const auto future = static_cast<std::size_t>(std::llround(settings.future_s / scene.dt));
    if (step + 1 < history || step + future >= scene.num_steps)
      throw UsageError("--t0 " + *t0 + " leaves no room for " + std::to_string(history) + " observed and " +
                       std::to_string(future) + " future steps in a scene of " + std::to_string(scene.num_steps));
    return {scene.id, id, step, history, future, SampleOrigin::Window};
  }
  for (const auto& s : selection.samples)
    if (!target || s.target_id == *target) return s;
  if (target)
    throw UsageError("track '" + *target + "' gives no sample with these settings (give --t0, or see `prime data show`)");
  throw UsageError("scene " + scene.id + " has no sample with these settings (see `prime data show`)");
}

}  // namespace prime::cli
