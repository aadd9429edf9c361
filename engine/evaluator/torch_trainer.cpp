#include "evaluator/model_file.h"
#include "evaluator/torch_evaluator_impl.h"
#include "evaluator/trainer.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <sstream>

namespace prime {

namespace {
constexpr const char* kCheckpointTag = "PRIME-EVALUATOR-CHECKPOINT 1";
using Clock = std::chrono::steady_clock;

// Cross-entropy H(psi, gamma) summed over the batch; labels are padded with zeros.
torch::Tensor batch_cross_entropy(const torch::Tensor& log_gamma, const std::vector<std::vector<float>>& labels,
                                  int64_t width) {
  std::vector<float> flat(labels.size() * static_cast<std::size_t>(width), 0.0f);
  for (std::size_t b = 0; b < labels.size(); ++b)
    std::copy(labels[b].begin(), labels[b].end(), flat.begin() + static_cast<long>(b * static_cast<std::size_t>(width)));
  const torch::Tensor psi =
      torch::from_blob(flat.data(), {static_cast<int64_t>(labels.size()), width}, torch::kFloat32).clone();
  return -(psi * log_gamma).sum();
}

}  // namespace

namespace evaluator_detail {

double step_decay_learning_rate(const TrainSettings& settings, std::size_t epoch) {
  const std::size_t drops = epoch / std::max<std::size_t>(1, settings.lr_step_epochs);
  return settings.learning_rate * std::pow(0.1, static_cast<double>(drops));
}

void set_learning_rate(torch::optim::Adam& optimizer, double learning_rate) {
  for (auto& group : optimizer.param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(learning_rate);
}

std::string serialize_training_state(torch::nn::Module& net, torch::optim::Adam& optimizer) {
  torch::serialize::OutputArchive archive, weights, adam;
  net.save(weights);
  optimizer.save(adam);
  archive.write("model", weights);
  archive.write("optimizer", adam);
  std::ostringstream bytes;
  archive.save_to(bytes);
  return bytes.str();
}

void restore_training_state(torch::nn::Module& net, torch::optim::Adam& optimizer, const std::string& payload,
                            const std::string& path) {
  try {
    std::istringstream in(payload);
    torch::serialize::InputArchive archive, weights, adam;
    archive.load_from(in);
    archive.read("model", weights);
    archive.read("optimizer", adam);
    net.load(weights);
    optimizer.load(adam);
  } catch (const c10::Error& e) {
    throw ModelFileError("checkpoint " + path + " cannot be restored: " + std::string(e.what_without_backtrace()).substr(0, 300));
  }
}

}  // namespace evaluator_detail

struct Trainer::Impl {
  Impl(Evaluator& m, const TrainSettings& s)
      : model(m), settings(s),
        optimizer(m.impl().net->parameters(), torch::optim::AdamOptions(s.learning_rate)) {}
  Evaluator& model;
  TrainSettings settings;
  torch::optim::Adam optimizer;
};

Trainer::Trainer(Evaluator& model, const TrainSettings& settings) : impl_(std::make_unique<Impl>(model, settings)) {}
Trainer::~Trainer() = default;

double Trainer::learning_rate(std::size_t epoch) const {
  return evaluator_detail::step_decay_learning_rate(impl_->settings, epoch);
}

EpochStats Trainer::train_epoch(const std::vector<TrainingExample>& train, std::size_t epoch,
                                const std::function<void(const TrainProgress&)>& progress) {
  const TrainSettings& s = impl_->settings;
  net::PrimeNet& net = impl_->model.impl().net;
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
      std::vector<SampleFeatures> augmented;
      std::vector<std::vector<float>> labels;
      augmented.reserve(m1 - m0);
      for (std::size_t i = m0; i < m1; ++i) {
        const TrainingExample& ex = train[order[i]];
        const std::vector<std::size_t> keep = training_candidates(ex.distance, s.max_candidates, s.keep_nearest, rng);
        SampleFeatures f = select_candidates(ex.features, keep);
        std::vector<float> dist(keep.size());
        for (std::size_t c = 0; c < keep.size(); ++c) dist[c] = ex.distance[keep[c]];
        if (s.drop_augmentation) drop_track_points(f, s.drop_rate_max * unit(rng), rng);
        scale_features(f, s.scale_min + (s.scale_max - s.scale_min) * unit(rng));
        labels.push_back(soft_labels(dist, s.tau));
        stats.candidates += keep.size();
        augmented.push_back(std::move(f));
      }
      std::vector<const SampleFeatures*> ptrs;
      for (const auto& f : augmented) ptrs.push_back(&f);
      const FeatureBatch fb = collate(ptrs);
      const torch::Tensor log_gamma = net->forward(net::to_tensors(fb));
      const torch::Tensor loss = batch_cross_entropy(log_gamma, labels, static_cast<int64_t>(fb.num_candidates));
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
    impl_->optimizer.step();
  }
  net->eval();
  stats.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  stats.loss = stats.samples ? loss_sum / static_cast<double>(stats.samples) : 0.0;
  stats.samples_per_s = stats.seconds > 0 ? static_cast<double>(stats.samples) / stats.seconds : 0.0;
  return stats;
}

ValidationResult Trainer::validate(const std::vector<TrainingExample>& val, const PredictSettings& predict,
                                   double miss_threshold_m) const {
  ValidationResult out;
  const Evaluator& model = impl_->model;
  const std::size_t micro = std::max<std::size_t>(1, impl_->settings.micro_batch);
  // Batches of similar candidate counts: a batch is padded to its largest set, and
  // validation scores every candidate, so mixing a set of 2,000 with sets of 50 would
  // pay for 2,000 in each. Padded candidates are masked, so the scores do not change.
  std::vector<std::size_t> order(val.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return val[a].features.num_candidates < val[b].features.num_candidates;
  });
  out.errors.resize(val.size());
  double loss_sum = 0.0;
  for (std::size_t first = 0; first < order.size(); first += micro) {
    const std::size_t last = std::min(order.size(), first + micro);
    std::vector<const SampleFeatures*> ptrs;
    for (std::size_t i = first; i < last; ++i) ptrs.push_back(&val[order[i]].features);
    const auto scores = model.score_batch(ptrs);
    for (std::size_t i = first; i < last; ++i) {
      const TrainingExample& ex = val[order[i]];
      const std::vector<float>& gamma = scores[i - first];
      const std::vector<float> psi = soft_labels(ex.distance, impl_->settings.tau);
      double ce = 0.0;
      for (std::size_t c = 0; c < psi.size(); ++c)
        if (psi[c] > 0.0f) ce -= psi[c] * std::log(std::max(gamma[c], 1e-30f));
      loss_sum += ce;
      std::vector<Vec2> endpoints(ex.features.num_candidates);
      std::vector<double> score(gamma.begin(), gamma.end());
      for (std::size_t n = 0; n < endpoints.size(); ++n) endpoints[n] = ex.features.endpoint(n);
      const auto picked = greedy_nms(endpoints, score, predict.k, predict.nms_threshold_m);
      out.errors[order[i]] = forecast_errors(ex, picked, miss_threshold_m);
    }
  }
  out.loss = val.empty() ? 0.0 : loss_sum / static_cast<double>(val.size());
  return out;
}

void Trainer::save_checkpoint(const std::string& path, std::size_t epochs_done, const std::string& log_json) const {
  nlohmann::json header;
  header["format"] = "prime-evaluator-checkpoint";
  header["model"] = nlohmann::json::parse(evaluator_detail::settings_json(impl_->model.settings()));
  header["epochs_done"] = epochs_done;
  header["log"] = nlohmann::json::parse(log_json);
  write_model_container(path, kCheckpointTag, header.dump(),
                        evaluator_detail::serialize_training_state(*impl_->model.impl().net, impl_->optimizer));
}

Trainer::Resumed Trainer::load_checkpoint(const std::string& path) {
  const ModelContainer c = read_model_container(path, kCheckpointTag);
  const nlohmann::json header = nlohmann::json::parse(c.header_json);
  const ModelSettings file = evaluator_detail::settings_from_json(header.at("model").dump(), path);
  const auto diff = architecture_differences(file, impl_->model.settings());
  if (!diff.empty()) {
    std::string why;
    for (const auto& d : diff) why += (why.empty() ? "" : "; ") + d;
    throw ModelFileError("checkpoint " + path + " has another architecture: " + why);
  }
  evaluator_detail::restore_training_state(*impl_->model.impl().net, impl_->optimizer, c.payload, path);
  return {header.at("epochs_done").get<std::size_t>(), header.at("log").dump()};
}

}  // namespace prime
