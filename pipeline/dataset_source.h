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

// The dataset a source belongs to, as papers report them: the source's name up to its first
// '-' ("ngsim-lankershim" -> "ngsim", "av2-sensor" -> "av2"), the whole name otherwise. One
// location of a dataset can be a dozen windows of one platoon; the dataset pools them.
std::string dataset_family(const std::string& source);

}  // namespace prime::pipeline
