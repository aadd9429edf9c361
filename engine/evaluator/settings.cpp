#include "evaluator/settings.h"

#include <cmath>

namespace prime {

namespace {
std::size_t count(const ParamSet& params, const std::string& name) {
  return static_cast<std::size_t>(std::llround(params.get(name)));
}
double as_double(std::size_t v) { return static_cast<double>(v); }
}  // namespace

std::vector<ParamSpec> ModelSettings::param_specs() {
  const ModelSettings d;
  return {
      {"model.agent_radius_m", d.agent_radius_m, 0.0, 200.0, 1.0, "m", "Neighbours within this distance of the target at t0 are encoded"},
      {"model.max_agents", as_double(d.max_agents), 1.0, 128.0, 1.0, "count", "Tracks encoded per sample, target included (vehicles first, then nearest)"},
      {"model.max_paths", as_double(d.max_paths), 1.0, 64.0, 1.0, "count", "Reachable reference paths scored per sample, in generator order"},
      {"model.path_back_m", d.path_back_m, 0.0, 100.0, 2.0, "m", "Path waypoints start this far behind the target's station"},
      {"model.path_ahead_m", d.path_ahead_m, 10.0, 300.0, 2.0, "m", "Path waypoints end this far ahead of the target's station"},
      {"model.waypoint_spacing_m", d.waypoint_spacing_m, 0.5, 10.0, 0.5, "m", "Distance between path waypoints"},
      {"model.input_scale_m", d.input_scale_m, 1.0, 100.0, 1.0, "m", "Coordinates are divided by this before the first layer"},
      {"model.hidden", as_double(d.hidden), 8.0, 512.0, 4.0, "count", "LSTM hidden size and attention width (a multiple of 4 for GroupNorm)"},
      {"model.conv_channels", as_double(d.conv_channels), 4.0, 512.0, 4.0, "count", "Output channels of the temporal Conv1d layers"},
      {"model.mlp_hidden", as_double(d.mlp_hidden), 8.0, 2048.0, 4.0, "count", "Width of the scoring MLP's two hidden layers"},
      {"model.future_stride", as_double(d.future_stride), 1.0, 10.0, 1.0, "count", "Stride of the Conv1d over candidate time steps (shortens the LSTM)"},
      {"model.use_f2f", 1.0, 0.0, 1.0, 1.0, "bool", "Future-to-future self-attention over all candidates (ablation switch)"},
      {"model.use_frenet", 1.0, 0.0, 1.0, 1.0, "bool", "Frenet (s, d) inputs next to (x, y) (ablation switch \"SD\")"},
  };
}

ModelSettings ModelSettings::from(const ParamSet& params) {
  ModelSettings m;
  m.agent_radius_m = params.get("model.agent_radius_m");
  m.max_agents = count(params, "model.max_agents");
  m.max_paths = count(params, "model.max_paths");
  m.path_back_m = params.get("model.path_back_m");
  m.path_ahead_m = params.get("model.path_ahead_m");
  m.waypoint_spacing_m = params.get("model.waypoint_spacing_m");
  m.input_scale_m = params.get("model.input_scale_m");
  m.hidden = count(params, "model.hidden");
  m.conv_channels = count(params, "model.conv_channels");
  m.mlp_hidden = count(params, "model.mlp_hidden");
  m.future_stride = count(params, "model.future_stride");
  m.use_f2f = params.get_bool("model.use_f2f");
  m.use_frenet = params.get_bool("model.use_frenet");
  return m;
}

std::vector<std::pair<std::string, double>> ModelSettings::values() const {
  return {
      {"model.agent_radius_m", agent_radius_m},
      {"model.max_agents", as_double(max_agents)},
      {"model.max_paths", as_double(max_paths)},
      {"model.path_back_m", path_back_m},
      {"model.path_ahead_m", path_ahead_m},
      {"model.waypoint_spacing_m", waypoint_spacing_m},
      {"model.input_scale_m", input_scale_m},
      {"model.hidden", as_double(hidden)},
      {"model.conv_channels", as_double(conv_channels)},
      {"model.mlp_hidden", as_double(mlp_hidden)},
      {"model.future_stride", as_double(future_stride)},
      {"model.use_f2f", use_f2f ? 1.0 : 0.0},
      {"model.use_frenet", use_frenet ? 1.0 : 0.0},
  };
}

std::size_t ModelSettings::path_points() const {
  return static_cast<std::size_t>(std::floor((path_back_m + path_ahead_m) / waypoint_spacing_m + 1e-9)) + 1;
}

std::vector<ParamSpec> TrainSettings::param_specs() {
  const TrainSettings d;
  return {
      {"train.tau", d.tau, 0.01, 1000.0, 0.5, "m^2", "Label temperature: psi = softmax(-Dist / tau), Dist the summed squared distance to the truth"},
      {"train.epochs", as_double(d.epochs), 1.0, 1000.0, 1.0, "count", "Passes over the training samples"},
      {"train.batch", as_double(d.batch), 1.0, 1024.0, 1.0, "count", "Samples per optimizer step"},
      {"train.micro_batch", as_double(d.micro_batch), 1.0, 1024.0, 1.0, "count", "Samples per forward pass; gradients accumulate up to train.batch"},
      {"train.learning_rate", d.learning_rate, 1e-6, 1.0, 1e-4, "1", "Adam's initial learning rate"},
      {"train.lr_step_epochs", as_double(d.lr_step_epochs), 1.0, 1000.0, 1.0, "count", "The learning rate is divided by 10 every this many epochs"},
      {"train.scale_min", d.scale_min, 0.1, 1.0, 0.05, "1", "Smallest factor of the random global scaling"},
      {"train.scale_max", d.scale_max, 1.0, 10.0, 0.05, "1", "Largest factor of the random global scaling"},
      {"train.drop_augmentation", 1.0, 0.0, 1.0, 1.0, "bool", "Imperfect-tracking augmentation: drop history points at random (last observed kept)"},
      {"train.drop_rate_max", d.drop_rate_max, 0.0, 0.95, 0.05, "1", "Per-sample drop rate drawn uniformly from [0, this]"},
      {"train.max_candidates", as_double(d.max_candidates), 0.0, 100000.0, 1.0, "count", "Candidates kept per training sample, for speed (0: all)"},
      {"train.keep_nearest", as_double(d.keep_nearest), 1.0, 10000.0, 1.0, "count", "Of the kept candidates, this many nearest the ground truth are always in"},
      {"train.val_fraction", d.val_fraction, 0.0, 0.9, 0.01, "1", "Share of scenes held out for validation, per source (real, synthetic)"},
      {"train.seed", as_double(d.seed), 0.0, 1e9, 1.0, "count", "Seed of initialisation, split, shuffling and augmentation"},
  };
}

TrainSettings TrainSettings::from(const ParamSet& params) {
  TrainSettings t;
  t.tau = params.get("train.tau");
  t.epochs = count(params, "train.epochs");
  t.batch = count(params, "train.batch");
  t.micro_batch = count(params, "train.micro_batch");
  t.learning_rate = params.get("train.learning_rate");
  t.lr_step_epochs = count(params, "train.lr_step_epochs");
  t.scale_min = params.get("train.scale_min");
  t.scale_max = params.get("train.scale_max");
  t.drop_augmentation = params.get_bool("train.drop_augmentation");
  t.drop_rate_max = params.get("train.drop_rate_max");
  t.max_candidates = count(params, "train.max_candidates");
  t.keep_nearest = count(params, "train.keep_nearest");
  t.val_fraction = params.get("train.val_fraction");
  t.seed = static_cast<std::uint64_t>(std::llround(params.get("train.seed")));
  return t;
}

std::vector<ParamSpec> PredictSettings::param_specs() {
  const PredictSettings d;
  return {
      {"predict.k", as_double(d.k), 1.0, 100.0, 1.0, "count", "Trajectories returned per target (K)"},
      {"predict.nms_threshold_m", d.nms_threshold_m, 0.0, 20.0, 0.1, "m", "Greedy NMS: a candidate whose endpoint lies this close to a kept one is skipped"},
      {"predict.miss_threshold_m", d.miss_threshold_m, 0.1, 20.0, 0.1, "m", "Miss rate: no trajectory's endpoint within this of the truth"},
  };
}

PredictSettings PredictSettings::from(const ParamSet& params) {
  PredictSettings p;
  p.k = count(params, "predict.k");
  p.nms_threshold_m = params.get("predict.nms_threshold_m");
  p.miss_threshold_m = params.get("predict.miss_threshold_m");
  return p;
}

std::vector<ParamSpec> EvaluatorSettings::param_specs() {
  std::vector<ParamSpec> all = ModelSettings::param_specs();
  for (auto group : {TrainSettings::param_specs(), PredictSettings::param_specs()})
    all.insert(all.end(), group.begin(), group.end());
  return all;
}

EvaluatorSettings EvaluatorSettings::from(const ParamSet& params) {
  return {ModelSettings::from(params), TrainSettings::from(params), PredictSettings::from(params)};
}

}  // namespace prime
