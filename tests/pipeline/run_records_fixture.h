#pragma once
// A small finished run on the committed samples, written as `prime eval --shard I/N --out DIR`
// writes it (the same header, records and end line, through the pipeline's ShardWriter), with
// methods that need no model (cv, ranker), so the run tests take seconds and no libtorch load.
#include "io/dataset.h"
#include "pipeline/param_catalog.h"
#include "pipeline/forecaster.h"
#include "pipeline/run_settings.h"
#include "pipeline/sample_selection.h"
#include "pipeline/scoring.h"
#include "pipeline/shard_files.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace prime::testing {

struct MadeRun {
  std::vector<nlohmann::json> records;  // every record, in sample order
  nlohmann::json run;                   // the shards' header run object
  std::vector<std::string> methods;
};

// Evaluates the first `limit` samples of data_root with `methods` and writes them to `dir` as
// `shards` shard files; the records are returned in sample order.
inline MadeRun make_shard_run(const std::filesystem::path& dir, const std::string& data_root, std::size_t limit,
                              const ParamSet& params = default_params(), std::size_t shards = 3,
                              const std::vector<std::string>& methods = {"cv", "ranker"}) {
  using nlohmann::json;
  const io::DatasetIndex index = pipeline::index_or_fail(data_root);
  const pipeline::RunSettings settings = pipeline::RunSettings::from(params);
  const pipeline::MethodSet method_set(methods, pipeline::MethodModels{});
  json tunables = json::object();
  for (const auto& spec : params.specs()) tunables[spec.name] = params.get(spec.name);
  MadeRun made;
  made.methods = methods;
  made.run = {{"data", data_root},
              {"model", "no model"},
              {"methods", methods},
              {"setting", {{"history_s", settings.samples.history_s}, {"future_s", settings.samples.future_s}}},
              {"tunables", tunables}};
  for (std::size_t s = 0; s < shards; ++s) {
    pipeline::SampleFilter filter;
    filter.limit = limit;
    filter.shard = {s, shards};
    pipeline::ShardWriter writer(dir.string(), "eval", filter.shard, made.run);
    const auto walk = pipeline::for_each_sample(
        index, filter, settings.samples,
        [&](const Scene& scene, const PredictionSample& sample, std::size_t i) {
          json record = pipeline::evaluate_sample(scene, sample, i, method_set, settings);
          writer.write(record);
          made.records.push_back(std::move(record));
        },
        "test");
    writer.finish(walk.to_json());
  }
  std::sort(made.records.begin(), made.records.end(),
            [](const json& a, const json& b) { return a["index"].get<std::size_t>() < b["index"].get<std::size_t>(); });
  return made;
}

}  // namespace prime::testing
