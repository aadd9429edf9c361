// prime predict: PRIME's whole pipeline on one sample — generator G, then the learned
// evaluator E (scores, greedy NMS, K trajectories) — printed as JSON.
#include "commands.h"
#include "evaluator/evaluator.h"
#include "evaluator/settings.h"
#include "generator/candidates.h"
#include "io/candidate_json.h"
#include "model_args.h"
#include "param_args.h"
#include "scene_args.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <iostream>

namespace prime::cli {

namespace {

using nlohmann::json;

double rounded(double v, double unit) { return std::round(v / unit) * unit; }

json prediction_json(const Prediction& p, const Evaluator& model, const std::string& model_path, double score_ms) {
  json trajectories = json::array();
  for (const auto& t : p.trajectories) {
    json j = io::candidate_json(t.candidate, true);
    j["candidate_index"] = t.candidate_index;
    j["score"] = t.score;
    j["probability"] = t.probability;
    j["mass"] = t.mass;          // the model's probability the pick covers (select_modes)
    j["spread_m"] = t.spread_m;  // its expected endpoint distance to the scored candidates
    trajectories.push_back(std::move(j));
  }
  json scores = json::array();
  for (double s : p.scores) scores.push_back(rounded(s, 1e-7));
  return {{"scene_id", p.scene_id},
          {"target_id", p.target_id},
          {"t0", p.t0},
          {"k", p.trajectories.size()},
          {"nms_threshold_m", p.nms_threshold_m},
          {"model", {{"path", model_path}, {"parameters", model.parameter_count()}}},
          {"evaluator_ms", score_ms},
          {"trajectories", trajectories},
          {"scores", scores}};
}

int predict(const ParsedArgs& args) {
  start_torch_program(args);
  const ParamSet params = params_from_args(args);  // --k included (a predict.k shortcut)
  const std::string model_path = resolve_model_path(args.get("model"), params);
  const Evaluator model = load_model_for(model_path, params);

  const io::DatasetIndex index = index_or_fail(args.require("data"));
  const Scene scene = pipeline::load_sample_scene(find_scene(index, args.require("scene")));
  const PredictionSample sample =
      sample_from_args(scene, SampleSettings::from(params), args.get("target"), args.get_count("t0"));
  const CandidateSet set = generate_candidates(scene, sample, GeneratorSettings::from(params));
  if (set.feasible.empty())
    throw std::runtime_error("no feasible candidate for target " + sample.target_id + ": " +
                             (set.failure.empty() ? std::string("every path unreachable") : set.failure));
  const auto start = std::chrono::steady_clock::now();
  const Prediction prediction = model.predict(scene, sample, set, PredictSettings::from(params));
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::cout << prediction_json(prediction, model, model_path, ms).dump() << "\n";
  return 0;
}

}  // namespace

std::vector<CommandSpec> predict_commands() {
  return {{"predict",
           "predict K trajectories with probabilities for one sample (generator + learned evaluator) as JSON",
           with_params({text("data", "DIR", "dataset folder").needed(),
                        text("scene", "ID", "scene id").needed(),
                        text("target", "ID", "target track (default: the scene's first sample)"),
                        count("t0", "STEP", "current step index (default: the sample's)"),
                        text("model", "PATH", "model file, or A.pt+B.pt to score an ensemble of them (default: samples/model/prime.pt of the source tree)"),
                        tunable("k", "predict.k"),
                        threads_option("torch threads (default 1: more only pays on otherwise idle cores)"),
                        flag("json", "print one JSON document (what predict always prints; accepted like every report command's)")}),
           predict}};
}

}  // namespace prime::cli
