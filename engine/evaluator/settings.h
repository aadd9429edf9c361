#pragma once
// Tunables of PRIME's learned evaluator E: the network's architecture and inputs
// ("model."), its training ("train.") and inference ("predict."). Plain values: nothing
// here needs torch, so the catalog, the CLI and the web sliders can list them.
#include "params/param_spec.h"

#include <cstdint>
#include <string>
#include <vector>

namespace prime {

struct ModelSettings {
  // Inputs (they shape the tensors, so they belong to the architecture).
  double agent_radius_m = 30.0;     // neighbours within this distance of the target at t0
  std::size_t max_agents = 16;      // target included; vehicles first, then by distance
  std::size_t max_paths = 12;       // reachable reference paths kept, in generator order
  double path_back_m = 20.0;        // path waypoints from target_s - back ...
  double path_ahead_m = 120.0;      // ... to target_s + ahead
  double waypoint_spacing_m = 2.0;  // waypoints every 2 m, as in the paper
  double input_scale_m = 10.0;      // coordinates are divided by this before the first layer
  // GroupNorm over each step's channels right after the input convolutions. With zero
  // initial biases it makes their output blind to the inputs' scale (a candidate at twice
  // the speed reads the same). Off since the models trained on the whole split with the
  // candidate summary (README, Training); files written before the tunable load with it on.
  bool step_norm = false;
  // A per-candidate kinematic summary (end point, start and end speed against the target's
  // current speed, offset from the constant-velocity end point) added after the scoring
  // MLP's first norm: the scale that the per-step norms remove reaches the score this way.
  // Its projection starts at zero, so a model without it is the same function with it.
  bool candidate_summary = true;
  // Sizes.
  std::size_t hidden = 128;         // LSTM hidden size and attention width
  std::size_t conv_channels = 64;   // temporal Conv1d output channels
  std::size_t mlp_hidden = 432;     // width of the scoring MLP's two hidden layers
  std::size_t future_stride = 3;    // Conv1d stride over candidate time steps
  // Ablation switches (paper, table 3).
  bool use_f2f = true;              // future-to-future self-attention
  bool use_frenet = true;           // the (s, d) inputs ("SD")

  static std::vector<ParamSpec> param_specs();
  static ModelSettings from(const ParamSet& params);
  // Every model.* tunable as (name, value), in declaration order: what a model file stores.
  std::vector<std::pair<std::string, double>> values() const;
  std::size_t path_points() const;  // waypoints per path
};

struct TrainSettings {
  double tau = 10.0;                 // label temperature: psi = softmax(-Dist / tau), Dist in m^2
  std::size_t epochs = 20;
  std::size_t batch = 64;            // samples per optimizer step
  std::size_t micro_batch = 8;       // samples per forward pass (gradients accumulate)
  double learning_rate = 1e-3;
  std::size_t lr_step_epochs = 10;   // learning rate divided by 10 every this many epochs
  double scale_min = 0.75;           // random global scaling of every coordinate
  double scale_max = 1.25;
  bool drop_augmentation = true;     // imperfect tracking: pointwise drops of history points
  double drop_rate_max = 0.6;        // per-sample drop rate drawn from [0, drop_rate_max]
  std::size_t max_candidates = 128;  // candidates kept per training sample (0: all)
  // Of the kept candidates, the ones nearest the ground truth. One, not a block: F2F attention
  // sees the whole kept set, and a complete neighbourhood of the truth amid a thin uniform
  // draw is a density cue that exists only in training (validation scores every candidate).
  std::size_t keep_nearest = 1;
  // Training loss weight of a sample: (samples of its initial-speed band)^-speed_balance,
  // mean 1 (balancing_weights). 0 weighs all alike; the freeway windows that dominate the
  // real data then leave slow starts and turns little of the gradient.
  double speed_balance = 0.0;
  double val_fraction = 0.15;        // share of scenes (per source) held out for validation
  std::uint64_t seed = 1;
  bool keep_best = true;             // the model file holds the best-validated epoch, not the last

  static std::vector<ParamSpec> param_specs();
  static TrainSettings from(const ParamSet& params);
};

struct PredictSettings {
  std::size_t k = 6;                 // trajectories returned
  double nms_threshold_m = 2.0;      // endpoints closer than this suppress each other
  // How the K are chosen from the scored candidates: by the probability mass each one's
  // neighbourhood covers (greedy set cover, radius nms_threshold_m), or by peak score
  // (greedy NMS). See select_modes.
  bool cover_mass = true;
  // How far around its endpoint a candidate's probability is counted as spread when mass
  // is covered (greedy_mass_cover's blur_m). Chosen on the training split, see README.
  double cover_blur_m = 0.75;
  // The K's probabilities: p_k proportional to mass_k^mass_power * spread_k^-spread_power
  // (mode_calibration.h); (1, 0) is the covered mass renormalised. These are the fit of
  // `prime experiment calibrate --data ../shared/data --split train` with the shipped av1
  // model (4,728 training samples), see README.
  double mass_power = 0.89;
  double spread_power = 0.85;

  static std::vector<ParamSpec> param_specs();
  static PredictSettings from(const ParamSet& params);
};

struct EvaluatorSettings {
  ModelSettings model;
  TrainSettings train;
  PredictSettings predict;

  static std::vector<ParamSpec> param_specs();  // model.*, train.*, predict.*
  static EvaluatorSettings from(const ParamSet& params);
};

}  // namespace prime
