#include "evaluator/settings.h"

#include "params/param_binding.h"

#include <cmath>

namespace prime {

namespace {
std::vector<ParamBinding<ModelSettings>> model_bindings() {
  using S = ModelSettings;
  return {
      {"model.agent_radius_m", &S::agent_radius_m, 0.0, 200.0, 1.0, "m", "Neighbours within this distance of the target at t0 are encoded"},
      {"model.max_agents", &S::max_agents, 1.0, 128.0, 1.0, "count", "Tracks encoded per sample, target included (vehicles first, then nearest)"},
      {"model.max_paths", &S::max_paths, 1.0, 64.0, 1.0, "count", "Reachable reference paths scored per sample, in generator order"},
      {"model.path_back_m", &S::path_back_m, 0.0, 100.0, 2.0, "m", "Path waypoints start this far behind the target's station"},
      {"model.path_ahead_m", &S::path_ahead_m, 10.0, 300.0, 2.0, "m", "Path waypoints end this far ahead of the target's station"},
      {"model.waypoint_spacing_m", &S::waypoint_spacing_m, 0.5, 10.0, 0.5, "m", "Distance between path waypoints"},
      {"model.input_scale_m", &S::input_scale_m, 1.0, 100.0, 1.0, "m", "Coordinates are divided by this before the first layer"},
      {"model.step_norm", &S::step_norm, 0, 1, 1, "bool", "GroupNorm per step after the input convolutions (makes the encoders blind to their inputs' scale; off since the models of the whole split)"},
      {"model.candidate_summary", &S::candidate_summary, 0, 1, 1, "bool", "Kinematic summary per candidate (end point, speeds, offset from constant velocity) beside the learned encoding"},
      {"model.hidden", &S::hidden, 8.0, 512.0, 4.0, "count", "LSTM hidden size and attention width (a multiple of 4 for GroupNorm)"},
      {"model.conv_channels", &S::conv_channels, 4.0, 512.0, 4.0, "count", "Output channels of the temporal Conv1d layers"},
      {"model.mlp_hidden", &S::mlp_hidden, 8.0, 2048.0, 4.0, "count", "Width of the scoring MLP's two hidden layers"},
      {"model.future_stride", &S::future_stride, 1.0, 10.0, 1.0, "count", "Stride of the Conv1d over candidate time steps (shortens the LSTM)"},
      {"model.use_f2f", &S::use_f2f, 0, 1, 1, "bool", "Future-to-future self-attention over all candidates (ablation switch)"},
      {"model.use_frenet", &S::use_frenet, 0, 1, 1, "bool", "Frenet (s, d) inputs next to (x, y) (ablation switch \"SD\")"},
  };
}

std::vector<ParamBinding<TrainSettings>> train_bindings() {
  using S = TrainSettings;
  return {
      {"train.tau", &S::tau, 0.01, 1000.0, 0.5, "m^2", "Label temperature: psi = softmax(-Dist / tau), Dist the summed squared distance to the truth"},
      {"train.epochs", &S::epochs, 1.0, 1000.0, 1.0, "count", "Passes over the training samples"},
      {"train.batch", &S::batch, 1.0, 1024.0, 1.0, "count", "Samples per optimizer step"},
      {"train.micro_batch", &S::micro_batch, 1.0, 1024.0, 1.0, "count", "Samples per forward pass; gradients accumulate up to train.batch"},
      {"train.learning_rate", &S::learning_rate, 1e-6, 1.0, 1e-4, "1", "Adam's initial learning rate"},
      {"train.lr_step_epochs", &S::lr_step_epochs, 1.0, 1000.0, 1.0, "count", "The learning rate is divided by 10 every this many epochs"},
      {"train.scale_min", &S::scale_min, 0.1, 1.0, 0.05, "1", "Smallest factor of the random global scaling"},
      {"train.scale_max", &S::scale_max, 1.0, 10.0, 0.05, "1", "Largest factor of the random global scaling"},
      {"train.drop_augmentation", &S::drop_augmentation, 0, 1, 1, "bool", "Imperfect-tracking augmentation: drop history points at random (last observed kept)"},
      {"train.drop_rate_max", &S::drop_rate_max, 0.0, 0.95, 0.05, "1", "Per-sample drop rate drawn uniformly from [0, this]"},
      {"train.max_candidates", &S::max_candidates, 0.0, 100000.0, 1.0, "count", "Candidates kept per training sample, for speed (0: all)"},
      {"train.keep_nearest", &S::keep_nearest, 1.0, 10000.0, 1.0, "count", "Of the kept candidates, this many nearest the ground truth are always in (more than a few leaves a density cue that only training has)"},
      {"train.speed_balance", &S::speed_balance, 0.0, 1.0, 0.05, "1", "Training loss weight of a sample: (training samples in its band of initial speed)^-this, mean 1; 0 weighs all alike, 1 gives each speed band equal weight"},
      {"train.val_fraction", &S::val_fraction, 0.0, 0.9, 0.01, "1", "Share of scenes held out for validation, per source (real, synthetic)"},
      {"train.seed", &S::seed, 0.0, 1e9, 1.0, "count", "Seed of initialisation, split, shuffling and augmentation"},
      {"train.keep_best", &S::keep_best, 0, 1, 1, "bool", "The model file holds the validated epoch with the lowest validation minFDE6 (0: the last epoch)"},
  };
}

std::vector<ParamBinding<PredictSettings>> predict_bindings() {
  using S = PredictSettings;
  return {
      {"predict.k", &S::k, 1.0, 100.0, 1.0, "count", "Trajectories returned per target (K)"},
      {"predict.nms_threshold_m", &S::nms_threshold_m, 0.0, 20.0, 0.1, "m", "Endpoints this close count as one mode: a kept one suppresses (NMS) or covers (cover_mass) the others"},
      {"predict.cover_mass", &S::cover_mass, 0, 1, 1, "bool", "Pick the K modes whose endpoint neighbourhoods cover the most probability mass, each with its covered share (0: greedy NMS by peak score)"},
      {"predict.cover_blur_m", &S::cover_blur_m, 0.0, 5.0, 0.05, "m", "With cover_mass: each candidate's probability counts as spread this far around its endpoint (itself and 6 points on this circle), so mass just beyond a pick's radius is partly covered (0: at the endpoint only)"},
      {"predict.mass_power", &S::mass_power, 0.0, 4.0, 0.01, "1", "Mode probabilities: the exponent of each pick's covered mass (p_k ~ mass^a * spread^-b; fitted by `prime experiment calibrate`)"},
      {"predict.spread_power", &S::spread_power, 0.0, 4.0, 0.01, "1", "Mode probabilities: the exponent of each pick's spread, its expected endpoint distance to the scored candidates (0: mass alone; larger: the most probable mode leans to the central pick)"},
  };
}
}  // namespace

std::vector<ParamSpec> ModelSettings::param_specs() { return specs_of(model_bindings()); }
ModelSettings ModelSettings::from(const ParamSet& params) { return settings_from(params, model_bindings()); }

std::vector<std::pair<std::string, double>> ModelSettings::values() const {
  std::vector<std::pair<std::string, double>> out;
  for (const auto& b : model_bindings()) out.emplace_back(b.name, bound_value(*this, b));
  return out;
}

std::size_t ModelSettings::path_points() const {
  return static_cast<std::size_t>(std::floor((path_back_m + path_ahead_m) / waypoint_spacing_m + 1e-9)) + 1;
}

std::vector<ParamSpec> TrainSettings::param_specs() { return specs_of(train_bindings()); }
TrainSettings TrainSettings::from(const ParamSet& params) { return settings_from(params, train_bindings()); }
std::vector<ParamSpec> PredictSettings::param_specs() { return specs_of(predict_bindings()); }
PredictSettings PredictSettings::from(const ParamSet& params) { return settings_from(params, predict_bindings()); }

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
