#include "pipeline/dataset_source.h"

#include <utility>

namespace prime::pipeline {

std::string dataset_source(const Scene& scene) {
  if (scene.source.format == SourceFormat::Av2Forecasting) return "av2-forecasting";
  if (scene.source.format == SourceFormat::Av2Sensor) return "av2-sensor";
  if (scene.source.format == SourceFormat::CommonRoad) {
    for (const auto& [prefix, name] : {std::pair{"USA_US101", "ngsim-us101"}, {"USA_Peach", "ngsim-peachtree"},
                                       {"USA_Lanker", "ngsim-lankershim"}})
      if (scene.id.rfind(prefix, 0) == 0) return name;
    if (scene.id.find("DEU") != std::string::npos) return "commonroad-germany";
  }
  return to_string(scene.source.format);
}

std::string dataset_family(const std::string& source) { return source.substr(0, source.find('-')); }

}  // namespace prime::pipeline
