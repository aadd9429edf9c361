// The learning-only regressor in libtorch: network, winner-takes-all training, model and
// checkpoint files. Shapes: B samples, T_P history steps, J paths of P waypoints, K modes
// of T_F steps, H hidden, C conv channels, M decoder width.
#include "baselines/regressor.h"
#include "evaluator/model_file.h"
#include "evaluator/torch_evaluator_impl.h"  // evaluator_detail: model.* JSON, module (de)serialisation
#include "evaluator/torch_network.h"         // TemporalEncoder, PathEncoder

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <sstream>

namespace prime {

namespace {

constexpr const char* kModelTag = "PRIME-REGRESSOR 1";
constexpr const char* kCheckpointTag = "PRIME-REGRESSOR-CHECKPOINT 1";
constexpr int64_t kGroups = 4;  // GroupNorm groups, as in PRIME's network
using Clock = std::chrono::steady_clock;

torch::Tensor leaky(const torch::Tensor& x) { return torch::leaky_relu(x, 0.01); }

struct RegressorNetImpl : torch::nn::Module {
  RegressorNetImpl(const RegressorSettings& s, const ModelSettings& in) : settings(s), inputs(in) {
    const auto H = static_cast<int64_t>(s.hidden), C = static_cast<int64_t>(s.conv_channels),
               M = static_cast<int64_t>(s.mlp_hidden), K = static_cast<int64_t>(s.modes),
               F = static_cast<int64_t>(s.future_steps);
    history_encoder = register_module("history_encoder", net::TemporalEncoder(kRegressorHistoryChannels, C, H, 1, true));
    path_encoder = register_module("path_encoder", net::PathEncoder(C, H, true));
    path_summary = register_module("path_summary", torch::nn::Linear(2 * H, H));
    q = register_module("q", torch::nn::Linear(H, H));
    k = register_module("k", torch::nn::Linear(H, H));
    v = register_module("v", torch::nn::Linear(H, H));
    // [h, c, has_path]: the flag tells "no lane known" apart from a context that is zero.
    mlp1 = register_module("mlp1", torch::nn::Linear(2 * H + 1, M));
    mlp1_norm = register_module("mlp1_norm", torch::nn::GroupNorm(torch::nn::GroupNormOptions(kGroups, M)));
    mlp2 = register_module("mlp2", torch::nn::Linear(M, M));
    mlp2_norm = register_module("mlp2_norm", torch::nn::GroupNorm(torch::nn::GroupNormOptions(kGroups, M)));
    trajectory_head = register_module("trajectory_head", torch::nn::Linear(M, K * F * 2));
    probability_head = register_module("probability_head", torch::nn::Linear(M, K));
  }

  // history [B, T_P, 3] and paths [B, J, P, 2] in metres, path_mask [B, J] (bool) ->
  // positions [B, K, T_F, 2] in units of model.input_scale_m and logits [B, K].
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& history, const torch::Tensor& paths,
                                                  const torch::Tensor& path_mask) {
    const int64_t B = history.size(0), J = paths.size(1), P = paths.size(2);
    const auto H = static_cast<int64_t>(settings.hidden);
    const double scale = 1.0 / inputs.input_scale_m;
    const torch::Tensor h_in = torch::cat({history.narrow(2, 0, 2) * scale, history.narrow(2, 2, 1)}, 2);
    const torch::Tensor h = history_encoder(h_in);  // [B, H]

    torch::Tensor context = torch::zeros({B, H});
    torch::Tensor has_path = torch::zeros({B, 1});
    if (J > 0) {
      const torch::Tensor seq = path_encoder((paths * scale).reshape({B * J, P, 2}));  // [B*J, P, H]
      // Whole-path summary (max over waypoints) beside the encoding at the target's own
      // station, where the path's relation to the target is read.
      const int64_t here = std::clamp<int64_t>(
          static_cast<int64_t>(std::llround(inputs.path_back_m / inputs.waypoint_spacing_m)), 0, P - 1);
      const torch::Tensor pooled = std::get<0>(seq.max(1));
      const torch::Tensor summary = leaky(path_summary(torch::cat({pooled, seq.select(1, here)}, 1))).reshape({B, J, H});
      const torch::Tensor scores =
          torch::matmul(q(h).unsqueeze(1), k(summary).transpose(1, 2)).squeeze(1) / std::sqrt(static_cast<double>(H));
      // A large negative rather than -inf keeps a sample without paths finite; its weights
      // are then zeroed, so padded paths never leak into its context.
      has_path = path_mask.any(1, true).to(torch::kFloat32);  // [B, 1]
      const torch::Tensor weights = torch::softmax(scores.masked_fill(path_mask.logical_not(), -1e9), 1) * has_path;
      context = torch::matmul(weights.unsqueeze(1), v(summary)).squeeze(1);
    }
    auto x = torch::cat({h, context, has_path}, 1);
    x = leaky(mlp1_norm(mlp1(x)));
    x = leaky(mlp2_norm(mlp2(x)));
    const auto K = static_cast<int64_t>(settings.modes), F = static_cast<int64_t>(settings.future_steps);
    // Positions directly, one output pair per step and mode, as Argoverse's regression
    // baselines do. (Regressing per-step displacements and summing them was tried: no
    // smoother, and less accurate.)
    return {trajectory_head(x).reshape({B, K, F, 2}), probability_head(x)};
  }

  RegressorSettings settings;
  ModelSettings inputs;
  net::TemporalEncoder history_encoder{nullptr};
  net::PathEncoder path_encoder{nullptr};
  torch::nn::Linear path_summary{nullptr}, q{nullptr}, k{nullptr}, v{nullptr};
  torch::nn::Linear mlp1{nullptr}, mlp2{nullptr}, trajectory_head{nullptr}, probability_head{nullptr};
  torch::nn::GroupNorm mlp1_norm{nullptr}, mlp2_norm{nullptr};
};
TORCH_MODULE(RegressorNet);

// As net::initialise for PRIME's network: our own generator, weights uniform in
// +-1/sqrt(fan_in), LSTM parameters +-1/sqrt(hidden), biases 0, norms 1 and 0.
void initialise(RegressorNet& net, std::uint64_t seed) {
  torch::NoGradGuard no_grad;
  std::mt19937_64 rng(seed);
  for (auto& item : net->named_parameters(true)) {
    const std::string& name = item.key();
    torch::Tensor& p = item.value();
    if (name.find("norm.") != std::string::npos) {
      p.fill_(name.size() >= 6 && name.compare(name.size() - 6, 6, "weight") == 0 ? 1.0 : 0.0);
      continue;
    }
    double bound = 0.0;
    if (name.find("lstm.") != std::string::npos) bound = 1.0 / std::sqrt(static_cast<double>(p.size(0) / 4));
    else if (p.dim() >= 2) bound = 1.0 / std::sqrt(static_cast<double>(p.numel() / p.size(0)));
    std::uniform_real_distribution<float> u(static_cast<float>(-bound), static_cast<float>(bound));
    std::vector<float> values(static_cast<std::size_t>(p.numel()));
    for (float& x : values) x = bound > 0.0 ? u(rng) : 0.0f;
    p.copy_(torch::from_blob(values.data(), p.sizes(), torch::kFloat32));
  }
}

struct BatchInputs {
  torch::Tensor history, paths, path_mask;
};

// Pads to the largest J in the batch; mask true marks real paths.
BatchInputs collate(const std::vector<const RegressorFeatures*>& samples, const RegressorSettings& s,
                    const ModelSettings& inputs) {
  const auto B = static_cast<int64_t>(samples.size()), T = static_cast<int64_t>(s.history_steps),
             P = static_cast<int64_t>(inputs.path_points());
  std::size_t J = 0;
  for (const RegressorFeatures* f : samples) {
    if (f->history_steps != s.history_steps)
      throw std::invalid_argument("regressor: the model takes " + std::to_string(s.history_steps) +
                                  " history steps (T_P), the sample has " + std::to_string(f->history_steps));
    if (f->num_paths > 0 && f->path_points != static_cast<std::size_t>(P))
      throw std::invalid_argument("regressor: the model takes " + std::to_string(P) + " waypoints per path, the sample has " +
                                  std::to_string(f->path_points));
    J = std::max(J, f->num_paths);
  }
  std::vector<float> history(static_cast<std::size_t>(B * T) * kRegressorHistoryChannels);
  std::vector<float> paths(static_cast<std::size_t>(B) * J * static_cast<std::size_t>(P) * 2, 0.0f);
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(B) * J, 0);
  for (std::size_t b = 0; b < samples.size(); ++b) {
    const RegressorFeatures& f = *samples[b];
    std::copy(f.history.begin(), f.history.end(), history.begin() + static_cast<long>(b * f.history.size()));
    std::copy(f.paths.begin(), f.paths.end(), paths.begin() + static_cast<long>(b * J * static_cast<std::size_t>(P) * 2));
    for (std::size_t j = 0; j < f.num_paths; ++j) mask[b * J + j] = 1;
  }
  BatchInputs in;
  in.history = torch::from_blob(history.data(), {B, T, static_cast<int64_t>(kRegressorHistoryChannels)}, torch::kFloat32).clone();
  in.paths = torch::from_blob(paths.data(), {B, static_cast<int64_t>(J), P, 2}, torch::kFloat32).clone();
  in.path_mask = torch::from_blob(mask.data(), {B, static_cast<int64_t>(J)}, torch::kUInt8).clone().to(torch::kBool);
  return in;
}

std::string values_json(const std::vector<std::pair<std::string, double>>& values) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [name, value] : values) j[name] = value;
  return j.dump();
}

// regressor.* values of a header, every declared one present and in range, no other.
RegressorSettings regressor_settings_from_json(const nlohmann::json& j, const std::string& path) {
  ParamSet params(RegressorSettings::param_specs());
  std::string why;
  for (const auto& spec : params.specs()) {
    if (!j.contains(spec.name) || !j[spec.name].is_number()) {
      why += " missing " + spec.name + ";";
      continue;
    }
    try {
      params.set(spec.name, j[spec.name].get<double>());
    } catch (const ParamError& e) {
      throw ModelFileError("regressor model file " + path + " is incompatible: " + e.what());
    }
  }
  for (const auto& [name, value] : j.items()) {
    bool known = false;
    for (const auto& spec : params.specs()) known = known || spec.name == name;
    if (!known) why += " unknown " + name + ";";
  }
  if (!why.empty())
    throw ModelFileError("regressor model file " + path + " is incompatible with this build's regressor tunables:" + why);
  return RegressorSettings::from(params);
}

// The header's architecture: regressor.* tunables, the inputs' model.* values, T_P and T_F.
nlohmann::json architecture_json(const RegressorSettings& s, const ModelSettings& inputs) {
  nlohmann::json j;
  j["regressor"] = nlohmann::json::parse(values_json(s.values()));
  j["inputs"] = nlohmann::json::parse(evaluator_detail::settings_json(inputs));
  j["history_steps"] = s.history_steps;
  j["future_steps"] = s.future_steps;
  return j;
}

std::pair<RegressorSettings, ModelSettings> architecture_from_json(const nlohmann::json& header, const std::string& path) {
  try {
    for (const char* field : {"regressor", "inputs", "history_steps", "future_steps"})
      if (!header.contains(field)) throw ModelFileError("regressor model file " + path + " has no '" + field + "' in its header");
    RegressorSettings s = regressor_settings_from_json(header.at("regressor"), path);
    const ModelSettings inputs = evaluator_detail::settings_from_json(header.at("inputs").dump(), path);
    s.history_steps = header.at("history_steps").get<std::size_t>();
    s.future_steps = header.at("future_steps").get<std::size_t>();
    if (s.history_steps == 0 || s.future_steps == 0)
      throw ModelFileError("regressor model file " + path + " has an empty history_steps or future_steps");
    return {s, inputs};
  } catch (const nlohmann::json::exception& e) {
    throw ModelFileError("regressor model file " + path + " has a damaged header: " + e.what());
  }
}

// Per sample [B]: the winners' smooth-L1 (mean over valid coordinates) and the head's
// cross-entropy towards them; the loss is regression + classification_weight * classification.
struct WtaLoss {
  torch::Tensor regression, classification, total;
};

// positions in units of model.input_scale_m, as the network outputs them; the loss is in
// metres (truth, like the features, is), so regression weighs as much as in Argoverse's baselines.
WtaLoss wta_loss(const torch::Tensor& positions, const torch::Tensor& logits,
                       const std::vector<const RegressorExample*>& examples, const RegressorSettings& s,
                       const ModelSettings& inputs) {
  const auto B = static_cast<int64_t>(examples.size()), F = static_cast<int64_t>(s.future_steps);
  const auto K = static_cast<std::size_t>(s.modes);
  const torch::Tensor metres = positions * inputs.input_scale_m;
  const torch::Tensor detached = metres.detach().contiguous();
  const float* p = detached.data_ptr<float>();
  const std::size_t per_sample = K * static_cast<std::size_t>(F) * 2;
  std::vector<float> truth(static_cast<std::size_t>(B * F) * 2), valid(static_cast<std::size_t>(B * F));
  std::vector<int64_t> winners(static_cast<std::size_t>(B));
  for (std::size_t b = 0; b < examples.size(); ++b) {
    const RegressorExample& ex = *examples[b];
    const std::vector<float> modes(p + b * per_sample, p + (b + 1) * per_sample);
    winners[b] = static_cast<int64_t>(wta_winner(modes, K, ex.truth, ex.truth_valid));
    std::copy(ex.truth.begin(), ex.truth.end(), truth.begin() + static_cast<long>(b * ex.truth.size()));
    for (std::size_t t = 0; t < ex.truth_valid.size(); ++t) valid[b * static_cast<std::size_t>(F) + t] = ex.truth_valid[t];
  }
  const torch::Tensor truth_t = torch::from_blob(truth.data(), {B, F, 2}, torch::kFloat32).clone();
  const torch::Tensor valid_t = torch::from_blob(valid.data(), {B, F, 1}, torch::kFloat32).clone();
  const torch::Tensor winner_t = torch::from_blob(winners.data(), {B}, torch::kInt64).clone();
  // Smooth-L1 of every mode [B, K], mean over the valid coordinates.
  const torch::Tensor d = (metres - truth_t.unsqueeze(1)).abs();  // [B, K, F, 2]
  const double beta = s.smooth_l1_beta;
  const torch::Tensor l1 = torch::where(d < beta, 0.5 * d * d / beta, d - 0.5 * beta) * valid_t.unsqueeze(1);
  const torch::Tensor per_mode = l1.sum({2, 3}) / (2.0 * valid_t.sum({1, 2}).clamp_min(1.0)).unsqueeze(1);
  // The winner takes 1 - eps, the others eps / (K - 1) each (all of it with one mode).
  const double eps = K > 1 ? s.relaxed_wta : 0.0;
  const torch::Tensor won = torch::one_hot(winner_t, static_cast<int64_t>(K)).to(torch::kFloat32);
  const torch::Tensor weights = won * (1.0 - eps) + (1.0 - won) * (K > 1 ? eps / static_cast<double>(K - 1) : 0.0);
  const torch::Tensor regression = (weights * per_mode).sum(1);
  const torch::Tensor ce = -torch::log_softmax(logits, 1).gather(1, winner_t.unsqueeze(1)).squeeze(1);
  return {regression, ce, regression + s.classification_weight * ce};
}

}  // namespace

struct Regressor::Impl {
  Impl(const RegressorSettings& s, const ModelSettings& in) : settings(s), inputs(in), net(s, in) {}
  RegressorSettings settings;
  ModelSettings inputs;
  RegressorNet net;
  std::string notes_json = "{}";
  ModelSetting trained_setting;
};

Regressor::Regressor(const RegressorSettings& settings, const ModelSettings& inputs, std::uint64_t seed) {
  if (settings.hidden % 4 != 0 || settings.conv_channels % 4 != 0 || settings.mlp_hidden % 4 != 0)
    throw ParamError("regressor.hidden, regressor.conv_channels and regressor.mlp_hidden must be multiples of 4 (GroupNorm with 4 groups)");
  if (settings.modes == 0 || settings.history_steps == 0 || settings.future_steps == 0)
    throw ParamError("regressor: modes, history steps and future steps must be at least 1");
  impl_ = std::make_unique<Impl>(settings, inputs);
  initialise(impl_->net, seed);
  impl_->net->eval();
}

Regressor::Regressor(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Regressor::~Regressor() = default;
Regressor::Regressor(Regressor&&) noexcept = default;
Regressor& Regressor::operator=(Regressor&&) noexcept = default;

const RegressorSettings& Regressor::settings() const { return impl_->settings; }
const ModelSettings& Regressor::inputs() const { return impl_->inputs; }
const std::string& Regressor::notes_json() const { return impl_->notes_json; }
const ModelSetting& Regressor::trained_setting() const { return impl_->trained_setting; }
void Regressor::set_trained_setting(const ModelSetting& setting) {
  impl_->trained_setting = setting;
  impl_->trained_setting.recorded = true;
}

std::size_t Regressor::parameter_count() const {
  std::size_t n = 0;
  for (const auto& p : impl_->net->parameters(true)) n += static_cast<std::size_t>(p.numel());
  return n;
}

void Regressor::save(const std::string& path, const std::string& notes_json) const {
  nlohmann::json header = architecture_json(impl_->settings, impl_->inputs);
  header["format"] = "prime-regressor";
  header["setting"] = nlohmann::json::parse(impl_->trained_setting.to_json());
  header["parameters"] = parameter_count();
  header["notes"] = nlohmann::json::parse(notes_json);
  write_model_container(path, kModelTag, header.dump(), evaluator_detail::serialize_module(*impl_->net));
}

Regressor Regressor::load(const std::string& path) {
  const ModelContainer c = read_model_container(path, kModelTag);
  const nlohmann::json header = nlohmann::json::parse(c.header_json);
  const auto [settings, inputs] = architecture_from_json(header, path);
  auto impl = std::make_unique<Impl>(settings, inputs);
  evaluator_detail::deserialize_module(*impl->net, c.payload, path);
  impl->net->eval();
  if (header.contains("notes")) impl->notes_json = header["notes"].dump();
  impl->trained_setting = evaluator_detail::setting_from_header(c.header_json, path);
  Regressor r(std::move(impl));
  if (header.contains("parameters") && header["parameters"].is_number() &&
      header["parameters"].get<std::size_t>() != r.parameter_count())
    throw ModelFileError("regressor model file " + path + " says " + header["parameters"].dump() +
                         " parameters, its network has " + std::to_string(r.parameter_count()));
  return r;
}

std::vector<Regressor::Output> Regressor::forward(const std::vector<const RegressorFeatures*>& samples) const {
  std::vector<Output> out(samples.size());
  if (samples.empty()) return out;
  torch::InferenceMode guard;
  const BatchInputs in = collate(samples, impl_->settings, impl_->inputs);
  auto [positions, logits] = impl_->net->forward(in.history, in.paths, in.path_mask);
  positions = (positions * impl_->inputs.input_scale_m).contiguous();
  const torch::Tensor probs = torch::softmax(logits.to(torch::kFloat64), 1).contiguous();
  const std::size_t K = impl_->settings.modes, per_sample = K * impl_->settings.future_steps * 2;
  const float* p = positions.data_ptr<float>();
  const double* q = probs.data_ptr<double>();
  for (std::size_t b = 0; b < samples.size(); ++b) {
    out[b].modes.assign(p + b * per_sample, p + (b + 1) * per_sample);
    out[b].probabilities.assign(q + b * K, q + (b + 1) * K);
  }
  return out;
}

Forecast Regressor::predict(const Scene& scene, const PredictionSample& sample, const CandidateSet& set) const {
  const RegressorSettings& s = impl_->settings;
  if (sample.future_steps != s.future_steps)
    throw std::invalid_argument("regressor: the model predicts " + std::to_string(s.future_steps) +
                                " future steps (T_F), the sample asks for " + std::to_string(sample.future_steps));
  if (sample.history_steps != s.history_steps)
    throw std::invalid_argument("regressor: the model takes " + std::to_string(s.history_steps) +
                                " history steps (T_P), the sample has " + std::to_string(sample.history_steps));
  const RegressorFeatures f = build_regressor_features(scene, sample, set, impl_->inputs);
  const Output o = forward({&f})[0];
  std::vector<std::size_t> order(s.modes);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return o.probabilities[a] > o.probabilities[b]; });
  Forecast forecast;
  double total = 0.0;
  for (std::size_t m : order) total += o.probabilities[m];
  for (std::size_t m : order) {
    Polyline line;
    line.reserve(s.future_steps);
    for (std::size_t t = 0; t < s.future_steps; ++t) {
      const std::size_t i = (m * s.future_steps + t) * 2;
      line.push_back(f.to_world({o.modes[i], o.modes[i + 1]}));
    }
    forecast.trajectories.push_back(std::move(line));
    forecast.probabilities.push_back(o.probabilities[m] / total);
  }
  return forecast;
}

struct RegressorTrainer::Impl {
  Impl(Regressor& m, const TrainSettings& s)
      : model(m), settings(s), optimizer(m.impl().net->parameters(), torch::optim::AdamOptions(s.learning_rate)) {}
  Regressor& model;
  TrainSettings settings;
  torch::optim::Adam optimizer;
};

RegressorTrainer::RegressorTrainer(Regressor& model, const TrainSettings& settings)
    : impl_(std::make_unique<Impl>(model, settings)) {}
RegressorTrainer::~RegressorTrainer() = default;

double RegressorTrainer::learning_rate(std::size_t epoch) const {
  return evaluator_detail::step_decay_learning_rate(impl_->settings, epoch);
}

EpochStats RegressorTrainer::train_epoch(const std::vector<RegressorExample>& train, std::size_t epoch,
                                         const std::function<void(const TrainProgress&)>& progress) {
  const TrainSettings& s = impl_->settings;
  const RegressorSettings& rs = impl_->model.settings();
  const ModelSettings& inputs = impl_->model.inputs();
  RegressorNet& net = impl_->model.impl().net;
  net->train();
  EpochStats stats;
  stats.learning_rate = learning_rate(epoch);
  evaluator_detail::set_learning_rate(impl_->optimizer, stats.learning_rate);

  std::mt19937_64 rng(s.seed * 1000003ULL + epoch);
  std::vector<std::size_t> order(train.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::shuffle(order.begin(), order.end(), rng);

  const auto start = Clock::now();
  const std::size_t batch = std::max<std::size_t>(1, s.batch), micro = std::max<std::size_t>(1, std::min(s.micro_batch, batch));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double loss_sum = 0.0;
  for (std::size_t first = 0; first < order.size(); first += batch) {
    const std::size_t last = std::min(order.size(), first + batch);
    impl_->optimizer.zero_grad();
    for (std::size_t m0 = first; m0 < last; m0 += micro) {
      const std::size_t m1 = std::min(last, m0 + micro);
      std::vector<RegressorExample> augmented;
      augmented.reserve(m1 - m0);
      for (std::size_t i = m0; i < m1; ++i) {
        RegressorExample ex = train[order[i]];
        if (ex.future_steps() != rs.future_steps)
          throw std::invalid_argument("regressor training: the model predicts " + std::to_string(rs.future_steps) +
                                      " future steps, sample " + ex.scene_id + " has " + std::to_string(ex.future_steps()));
        if (s.drop_augmentation) drop_history_points(ex.features, s.drop_rate_max * unit(rng), rng);
        scale_example(ex, s.scale_min + (s.scale_max - s.scale_min) * unit(rng));
        augmented.push_back(std::move(ex));
      }
      std::vector<const RegressorFeatures*> features;
      std::vector<const RegressorExample*> examples;
      for (const auto& ex : augmented) features.push_back(&ex.features), examples.push_back(&ex);
      const BatchInputs in = collate(features, rs, inputs);
      const auto [positions, logits] = net->forward(in.history, in.paths, in.path_mask);
      std::vector<float> weight;
      for (const RegressorExample* ex : examples) weight.push_back(ex->weight);
      const torch::Tensor w = torch::from_blob(weight.data(), {static_cast<int64_t>(weight.size())}, torch::kFloat32).clone();
      const torch::Tensor loss = (wta_loss(positions, logits, examples, rs, inputs).total * w).sum();
      (loss / static_cast<double>(last - first)).backward();
      loss_sum += loss.item<double>();
      stats.samples += m1 - m0;
      if (progress) {
        const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
        TrainProgress p;
        p.epoch = epoch;
        p.done = stats.samples;
        p.total = order.size();
        p.loss = loss_sum / static_cast<double>(stats.samples);
        p.samples_per_s = elapsed > 0 ? static_cast<double>(stats.samples) / elapsed : 0.0;
        p.eta_s = p.samples_per_s > 0 ? static_cast<double>(p.total - p.done) / p.samples_per_s : 0.0;
        progress(p);
      }
    }
    if (rs.grad_clip_norm > 0.0) torch::nn::utils::clip_grad_norm_(net->parameters(), rs.grad_clip_norm);
    impl_->optimizer.step();
  }
  net->eval();
  stats.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  stats.loss = stats.samples ? loss_sum / static_cast<double>(stats.samples) : 0.0;
  stats.samples_per_s = stats.seconds > 0 ? static_cast<double>(stats.samples) / stats.seconds : 0.0;
  return stats;
}

RegressorTrainer::Validation RegressorTrainer::validate(const std::vector<RegressorExample>& val,
                                                        double miss_threshold_m) const {
  Validation out;
  const RegressorSettings& rs = impl_->model.settings();
  const ModelSettings& inputs = impl_->model.inputs();
  RegressorNet& net = impl_->model.impl().net;
  torch::InferenceMode guard;
  const std::size_t chunk = 64;
  double loss_sum = 0.0, regression_sum = 0.0, classification_sum = 0.0;
  for (std::size_t first = 0; first < val.size(); first += chunk) {
    const std::size_t last = std::min(val.size(), first + chunk);
    std::vector<const RegressorFeatures*> features;
    std::vector<const RegressorExample*> examples;
    for (std::size_t i = first; i < last; ++i) features.push_back(&val[i].features), examples.push_back(&val[i]);
    const BatchInputs in = collate(features, rs, inputs);
    const auto [positions, logits] = net->forward(in.history, in.paths, in.path_mask);
    const WtaLoss loss = wta_loss(positions, logits, examples, rs, inputs);
    loss_sum += loss.total.sum().item<double>();
    regression_sum += loss.regression.sum().item<double>();
    classification_sum += loss.classification.sum().item<double>();
    const torch::Tensor metres = (positions * inputs.input_scale_m).contiguous();
    const float* p = metres.data_ptr<float>();
    const std::size_t per_sample = rs.modes * rs.future_steps * 2;
    for (std::size_t i = first; i < last; ++i) {
      const std::vector<float> modes(p + (i - first) * per_sample, p + (i - first + 1) * per_sample);
      out.errors.push_back(mode_errors(modes, rs.modes, val[i].truth, val[i].truth_valid, miss_threshold_m));
    }
  }
  const double n = std::max<double>(1.0, static_cast<double>(val.size()));
  out.loss = loss_sum / n;
  out.regression = regression_sum / n;
  out.classification = classification_sum / n;
  return out;
}

void RegressorTrainer::save_checkpoint(const std::string& path, std::size_t epochs_done, const std::string& log_json) const {
  nlohmann::json header = architecture_json(impl_->model.settings(), impl_->model.inputs());
  header["format"] = "prime-regressor-checkpoint";
  header["epochs_done"] = epochs_done;
  header["log"] = nlohmann::json::parse(log_json);
  write_model_container(path, kCheckpointTag, header.dump(),
                        evaluator_detail::serialize_training_state(*impl_->model.impl().net, impl_->optimizer));
}

RegressorTrainer::Resumed RegressorTrainer::load_checkpoint(const std::string& path) {
  const ModelContainer c = read_model_container(path, kCheckpointTag);
  const nlohmann::json header = nlohmann::json::parse(c.header_json);
  const auto [file_settings, file_inputs] = architecture_from_json(header, path);
  const nlohmann::json file = architecture_json(file_settings, file_inputs);
  const nlohmann::json mine = architecture_json(impl_->model.settings(), impl_->model.inputs());
  if (file != mine) {
    std::string why;
    for (const auto& [group, values] : mine.items()) {
      if (!values.is_object()) {
        if (file[group] != values) why += (why.empty() ? "" : "; ") + group + ": file " + file[group].dump() + ", expected " + values.dump();
        continue;
      }
      for (const auto& [name, value] : values.items())
        if (file[group][name] != value)
          why += (why.empty() ? "" : "; ") + name + ": file " + file[group][name].dump() + ", expected " + value.dump();
    }
    throw ModelFileError("checkpoint " + path + " has another architecture: " + why);
  }
  evaluator_detail::restore_training_state(*impl_->model.impl().net, impl_->optimizer, c.payload, path);
  if (!header.contains("epochs_done") || !header.contains("log"))
    throw ModelFileError("checkpoint " + path + " has no epochs_done or log in its header");
  return {header.at("epochs_done").get<std::size_t>(), header.at("log").dump()};
}

}  // namespace prime
