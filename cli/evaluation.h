#pragma once
// What `prime eval` and the experiment commands share on the command line: the baselines'
// models loaded once from the options, and the report printed as Table 1. The work itself
// (walking samples, forecasting, scoring) is the pipeline's.
#include "options.h"
#include "baselines/nearest_neighbour.h"
#include "baselines/regressor.h"
#include "io/dataset.h"
#include "pipeline/forecaster.h"
#include "pipeline/run_settings.h"
#include "pipeline/sample_selection.h"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace prime::cli {

// The baselines' models a method list needs: the regressor's file (--regressor, default
// samples/model/regressor.pt) and NN+map's library of the scenes the run does not evaluate.
struct BaselineModels {
  std::optional<Regressor> regressor;
  std::optional<std::string> regressor_path;
  std::optional<NearestNeighbourLibrary> nn;
};
BaselineModels load_baselines(const ParsedArgs& args, const std::vector<std::string>& methods, const io::DatasetIndex& index,
                              const pipeline::SampleFilter& filter, const ParamSet& params,
                              const pipeline::RunSettings& settings);

// Table 1 as text: one block per source, real first (the headline), then which methods fell
// back to constant velocity, by source, and the samples that failed, by name.
void print_method_tables(const nlohmann::json& report, const std::vector<std::string>& methods);

}  // namespace prime::cli
