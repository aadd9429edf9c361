#pragma once
// Which recording a scene comes from, so that results are reported per source: a freeway, an
// urban intersection and a German roundabout fail in different ways, and a model that looks
// fine on the pooled numbers can lose on one of them.
#include "scene/scene.h"

#include <string>

namespace prime::pipeline {

// "av2-forecasting", "av2-sensor", "ngsim-us101", "ngsim-peachtree", "ngsim-lankershim",
// "commonroad-germany", otherwise the scene's format ("interaction", "synthetic", ...).
std::string dataset_source(const Scene& scene);

}  // namespace prime::pipeline
