#pragma once
// What prime serve's caches may hold, declared once here in MB (and in entries), reported by
// /api/health ("caches": each cache's bound and what it holds now) and listed in the README.
// Bounded in bytes, not in answers: the 10-minute soak's resident memory varied by 17 %
// while the caches were bounded by entry counts alone, because one cached predict answer is
// 2 KB without states and MBs with them, so 128 answers were anywhere between 1 and 200 MB.
#include "scene/scene.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>

namespace prime::web {

struct Payload;

struct CacheBudget {
  // Loaded scenes as recorded (the scene view draws these) and resampled to the benchmark's
  // grid (samples are cut from these); a scene's size is estimated by approximate_bytes.
  std::size_t scene_entries = 16;
  double scenes_mb = 96.0;
  double grid_scenes_mb = 96.0;
  // The /api/scenes/ID documents (map and tracks as JSON).
  double scene_documents_mb = 32.0;
  // Predict answers and figures (SVG/PNG bodies).
  std::size_t result_entries = 128;
  double predictions_mb = 48.0;
  double figures_mb = 24.0;

  double total_mb() const { return scenes_mb + grid_scenes_mb + scene_documents_mb + predictions_mb + figures_mb; }
};

std::size_t megabytes_to_bytes(double mb);

// Bytes a scene holds: its tracks' per-step arrays and ids, and its map's lane polylines
// (counted with each scene that shares it: an upper bound). An estimate of the heap it
// takes, within the allocator's rounding.
std::size_t approximate_bytes(const Scene& scene);
std::size_t approximate_bytes(const std::string& text);
std::size_t approximate_bytes(const Payload& payload);

}  // namespace prime::web
