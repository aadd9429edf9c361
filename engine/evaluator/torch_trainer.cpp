#include "evaluator/model_file.h"
#include "evaluator/torch_evaluator_impl.h"
#include "evaluator/trainer.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <sstream>
#include <time.h>
#include <tuple>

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
  RankGroup* group = nullptr;
  std::size_t tau_reference_steps = 0;  // set_tau_reference_steps

  double tau_for(const SampleFeatures& f) const {
    return label_temperature(settings.tau, f.future_steps, tau_reference_steps);
  }
  int rank() const { return group ? group->rank() : 0; }
  int ranks() const { return group ? group->size() : 1; }

  // Sums every rank's gradients in one all-reduce. A parameter that has no gradient on a
  // rank (it took no sample in this batch before its first backward) counts as zeros
  // there; one flag per parameter tells every rank which ones anybody has, so all ranks
  // hand Adam the same set.
  void all_reduce_gradients() {
    std::vector<torch::Tensor> params = model.impl().net->parameters();
    std::int64_t total = 0;
    for (const auto& p : params) total += p.numel();
    std::vector<float> flat(static_cast<std::size_t>(total) + params.size(), 0.0f);
    std::int64_t at = 0;
    for (std::size_t i = 0; i < params.size(); ++i) {
      const torch::Tensor& g = params[i].grad();
      if (g.defined()) {
        const torch::Tensor c = g.contiguous();
        std::copy(c.data_ptr<float>(), c.data_ptr<float>() + c.numel(), flat.begin() + at);
        flat[static_cast<std::size_t>(total) + i] = 1.0f;
      }
      at += params[i].numel();
    }
    group->sum(flat.data(), flat.size());
    torch::NoGradGuard no_grad;
    at = 0;
    for (std::size_t i = 0; i < params.size(); ++i) {
      const std::int64_t n = params[i].numel();
      if (flat[static_cast<std::size_t>(total) + i] > 0.0f) {
        const torch::Tensor summed =
            torch::from_blob(flat.data() + at, params[i].sizes(), torch::kFloat32).clone();
        if (params[i].grad().defined()) params[i].mutable_grad().copy_(summed);
        else params[i].mutable_grad() = summed;
      }
      at += n;
    }
  }

  // Every rank takes rank 0's weights (an all-reduce of rank 0's values and zeros).
  void broadcast_weights_from_rank0() {
    std::vector<torch::Tensor> params = model.impl().net->parameters();
    std::int64_t total = 0;
    for (const auto& p : params) total += p.numel();
    std::vector<float> flat(static_cast<std::size_t>(total), 0.0f);
    std::int64_t at = 0;
    for (const auto& p : params) {
      const torch::Tensor c = p.detach().contiguous();
      if (rank() == 0) std::copy(c.data_ptr<float>(), c.data_ptr<float>() + c.numel(), flat.begin() + at);
      at += p.numel();
    }
    group->sum(flat.data(), flat.size());
    torch::NoGradGuard no_grad;
    at = 0;
    for (auto& p : params) {
      p.copy_(torch::from_blob(flat.data() + at, p.sizes(), torch::kFloat32));
      at += p.numel();
    }
  }
};

namespace {

// SplitMix64: well-spread seeds for the per-sample generators from (seed, epoch, index).
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The time grid of a sample: one tensor holds one sequence length, so a micro-batch never
// mixes two.
std::pair<std::size_t, std::size_t> grid_of(const SampleFeatures& f) { return {f.history_steps, f.future_steps}; }

// Consecutive runs of at most `micro` entries of `sorted` (sorted with the grid as its first
// key), cut where the grid changes too: for one grid, every `micro` entries as before.
template <class GridOf>
std::vector<std::pair<std::size_t, std::size_t>> micro_batches(const std::vector<std::size_t>& sorted, std::size_t micro,
                                                                const GridOf& grid) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t first = 0; first < sorted.size();) {
    std::size_t last = first + 1;
    while (last < sorted.size() && last - first < micro && grid(sorted[last]) == grid(sorted[first])) ++last;
    out.emplace_back(first, last);
    first = last;
  }
  return out;
}

// A training sample as the network sees it this epoch: its candidate draw, augmented.
struct PreparedSample {
  SampleFeatures features;
  std::vector<float> labels;
};

}  // namespace

double label_temperature(double tau, std::size_t future_steps, std::size_t reference_steps) {
  if (reference_steps == 0 || future_steps == 0) return tau;
  return tau * static_cast<double>(future_steps) / static_cast<double>(reference_steps);
}

namespace {
Evaluator& trainable(Evaluator& model) {
  if (model.members() != 1)
    throw ModelFileError("an ensemble of " + std::to_string(model.members()) +
                         " models cannot be trained: train (or --init-from) one of its members");
  return model;
}
}  // namespace

Trainer::Trainer(Evaluator& model, const TrainSettings& settings)
    : impl_(std::make_unique<Impl>(trainable(model), settings)) {}
Trainer::~Trainer() = default;

double Trainer::learning_rate(std::size_t epoch) const {
  return evaluator_detail::step_decay_learning_rate(impl_->settings, epoch);
}

void Trainer::set_tau_reference_steps(std::size_t future_steps) { impl_->tau_reference_steps = future_steps; }

void Trainer::set_rank_group(RankGroup* group) {
  impl_->group = group && group->size() > 1 ? group : nullptr;
  if (impl_->group) impl_->broadcast_weights_from_rank0();
}

EpochStats Trainer::train_epoch(const std::vector<TrainingExample>& train, std::size_t epoch,
                                const std::function<void(const TrainProgress&)>& progress) {
  const TrainSettings& s = impl_->settings;
  net::PrimeNet& net = impl_->model.impl().net;
  const int rank = impl_->rank(), ranks = impl_->ranks();
  net->train();
  EpochStats stats;
  stats.learning_rate = learning_rate(epoch);
  evaluator_detail::set_learning_rate(impl_->optimizer, stats.learning_rate);

  std::mt19937_64 order_rng(s.seed * 1000003ULL + epoch);
  std::vector<std::size_t> order(train.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::shuffle(order.begin(), order.end(), order_rng);

  const auto start = Clock::now();
  const double cpu_start = process_cpu_seconds();
  const std::size_t batch = std::max<std::size_t>(1, s.batch), micro = std::max<std::size_t>(1, std::min(s.micro_batch, batch));
  const std::uint64_t epoch_seed = mix(mix(s.seed) ^ (epoch + 1));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double loss_sum = 0.0;
  std::size_t local_samples = 0;
  for (std::size_t first = 0; first < order.size(); first += batch) {
    const std::size_t last = std::min(order.size(), first + batch);
    // Micro-batches of samples of one time grid and similar size: a micro-batch is padded
    // to its largest paths, agents and candidates (after subsampling, known before it is
    // drawn), so sorting the batch by them keeps the padding small. With several ranks the
    // micro-batches are dealt out in turn: rank r runs the r-th, (r + R)-th, ... one, so a
    // rank computes exactly the micro-batches one rank would, and the summed gradient is
    // one rank's up to the order of the sum.
    std::vector<std::size_t> members(order.begin() + static_cast<long>(first), order.begin() + static_cast<long>(last));
    const auto size_key = [&](std::size_t i) {
      const SampleFeatures& f = train[i].features;
      const std::size_t n = s.max_candidates == 0 ? f.num_candidates : std::min(f.num_candidates, s.max_candidates);
      return std::make_tuple(grid_of(f), f.num_paths, f.num_agents, n);
    };
    std::stable_sort(members.begin(), members.end(), [&](std::size_t a, std::size_t b) { return size_key(a) > size_key(b); });
    const auto cuts = micro_batches(members, micro, [&](std::size_t i) { return grid_of(train[i].features); });
    std::vector<PreparedSample> prepared;
    std::vector<std::size_t> micro_ends;  // this rank's micro-batches: ends in prepared
    for (std::size_t k = 0; k < cuts.size(); ++k) {
      if (k % static_cast<std::size_t>(ranks) != static_cast<std::size_t>(rank)) continue;
      for (std::size_t i = cuts[k].first; i < cuts[k].second; ++i) {
        const std::size_t index = members[i];
        const TrainingExample& ex = train[index];
        std::mt19937_64 rng(mix(epoch_seed ^ mix(index)));
        const std::vector<std::size_t> keep = training_candidates(ex.distance, s.max_candidates, s.keep_nearest, rng);
        PreparedSample p;
        p.features = select_candidates(ex.features, keep);
        std::vector<float> dist(keep.size());
        for (std::size_t c = 0; c < keep.size(); ++c) dist[c] = ex.distance[keep[c]];
        if (s.drop_augmentation) drop_track_points(p.features, s.drop_rate_max * unit(rng), rng);
        scale_features(p.features, s.scale_min + (s.scale_max - s.scale_min) * unit(rng));
        p.labels = soft_labels(dist, impl_->tau_for(ex.features));
        // A weighted sample's cross-entropy is its labels' times the weight.
        if (ex.weight != 1.0f)
          for (float& l : p.labels) l *= ex.weight;
        stats.candidates += keep.size();
        prepared.push_back(std::move(p));
      }
      micro_ends.push_back(prepared.size());
    }
    impl_->optimizer.zero_grad();
    for (std::size_t k = 0, m0 = 0; k < micro_ends.size(); m0 = micro_ends[k++]) {
      const std::size_t m1 = micro_ends[k];
      std::vector<const SampleFeatures*> ptrs;
      std::vector<std::vector<float>> labels;
      for (std::size_t i = m0; i < m1; ++i) {
        ptrs.push_back(&prepared[i].features);
        labels.push_back(prepared[i].labels);
        stats.tracks_real += prepared[i].features.num_paths * prepared[i].features.num_agents;
      }
      const FeatureBatch fb = collate(ptrs);
      stats.tracks_encoded += fb.batch * fb.num_paths * fb.num_agents;
      stats.candidates_encoded += fb.batch * fb.num_candidates;
      const torch::Tensor log_gamma = net->forward(net::to_tensors(fb));
      const torch::Tensor loss = batch_cross_entropy(log_gamma, labels, static_cast<int64_t>(fb.num_candidates));
      // The batch's mean over every rank's samples: the ranks' summed gradients are the
      // gradient one rank would compute over the whole batch.
      (loss / static_cast<double>(last - first)).backward();
      loss_sum += loss.item<double>();
      local_samples += m1 - m0;
      if (progress && rank == 0) {
        const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
        TrainProgress p;
        p.epoch = epoch;
        p.done = std::min(order.size(), local_samples * static_cast<std::size_t>(ranks));
        p.total = order.size();
        p.loss = loss_sum / static_cast<double>(local_samples);
        p.samples_per_s = elapsed > 0 ? static_cast<double>(p.done) / elapsed : 0.0;
        p.eta_s = p.samples_per_s > 0 ? static_cast<double>(p.total - p.done) / p.samples_per_s : 0.0;
        progress(p);
      }
    }
    if (impl_->group) impl_->all_reduce_gradients();
    impl_->optimizer.step();
    ++stats.steps;
  }
  net->eval();
  stats.samples = local_samples;
  if (impl_->group) {
    std::vector<double> totals = {loss_sum,
                                  static_cast<double>(local_samples),
                                  static_cast<double>(stats.candidates),
                                  static_cast<double>(stats.tracks_encoded),
                                  static_cast<double>(stats.tracks_real),
                                  static_cast<double>(stats.candidates_encoded)};
    impl_->group->sum(totals.data(), totals.size());
    loss_sum = totals[0];
    stats.samples = static_cast<std::size_t>(totals[1]);
    stats.candidates = static_cast<std::size_t>(totals[2]);
    stats.tracks_encoded = static_cast<std::size_t>(totals[3]);
    stats.tracks_real = static_cast<std::size_t>(totals[4]);
    stats.candidates_encoded = static_cast<std::size_t>(totals[5]);
  }
  stats.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  stats.cpu_seconds = process_cpu_seconds() - cpu_start;
  stats.loss = stats.samples ? loss_sum / static_cast<double>(stats.samples) : 0.0;
  stats.samples_per_s = stats.seconds > 0 ? static_cast<double>(stats.samples) / stats.seconds : 0.0;
  return stats;
}

ValidationResult Trainer::validate(const std::vector<TrainingExample>& val, const PredictSettings& predict,
                                   double miss_threshold_m) const {
  ValidationResult out;
  const Evaluator& model = impl_->model;
  const int rank = impl_->rank(), ranks = impl_->ranks();
  const std::size_t micro = std::max<std::size_t>(1, impl_->settings.micro_batch);
  // Batches of similar candidate counts: a batch is padded to its largest set, and
  // validation scores every candidate, so mixing a set of 2,000 with sets of 50 would
  // pay for 2,000 in each. Padded candidates are masked, so the scores do not change.
  std::vector<std::size_t> order(val.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const SampleFeatures &fa = val[a].features, &fb = val[b].features;
    return std::make_tuple(grid_of(fa), fa.num_candidates, fa.num_paths, fa.num_agents) <
           std::make_tuple(grid_of(fb), fb.num_candidates, fb.num_paths, fb.num_agents);
  });
  // This rank's share: micro-batches of the sorted order dealt out in turn, as in
  // training, so every sample is scored in the micro-batch one rank would score it in.
  // Per sample: loss, ADE, FDE, miss, summed over the ranks at the end (zeros where
  // another rank scored it).
  std::vector<std::vector<std::size_t>> batches;
  const auto cuts = micro_batches(order, micro, [&](std::size_t i) { return grid_of(val[i].features); });
  for (std::size_t k = 0; k < cuts.size(); ++k)
    if (k % static_cast<std::size_t>(ranks) == static_cast<std::size_t>(rank))
      batches.emplace_back(order.begin() + static_cast<long>(cuts[k].first),
                           order.begin() + static_cast<long>(cuts[k].second));
  std::vector<double> results(val.size() * 4, 0.0);
  for (const auto& members : batches) {
    std::vector<const SampleFeatures*> ptrs;
    for (std::size_t i : members) ptrs.push_back(&val[i].features);
    const auto scores = model.score_batch(ptrs);
    for (std::size_t m = 0; m < members.size(); ++m) {
      const std::size_t i = members[m];
      const TrainingExample& ex = val[i];
      const std::vector<float>& gamma = scores[m];
      const std::vector<float> psi = soft_labels(ex.distance, impl_->tau_for(ex.features));
      double ce = 0.0;
      for (std::size_t c = 0; c < psi.size(); ++c)
        if (psi[c] > 0.0f) ce -= psi[c] * std::log(std::max(gamma[c], 1e-30f));
      std::vector<Vec2> endpoints(ex.features.num_candidates);
      std::vector<double> score(gamma.begin(), gamma.end());
      for (std::size_t n = 0; n < endpoints.size(); ++n) endpoints[n] = ex.features.endpoint(n);
      const auto picked = select_modes(endpoints, score, predict).picked;
      const ForecastErrors e = forecast_errors(ex, picked, miss_threshold_m);
      double* r = &results[i * 4];
      r[0] = ce;
      r[1] = e.ade;
      r[2] = e.fde;
      r[3] = e.miss ? 1.0 : 0.0;
    }
  }
  if (impl_->group) impl_->group->sum(results.data(), results.size());
  out.errors.resize(val.size());
  double loss_sum = 0.0;
  for (std::size_t i = 0; i < val.size(); ++i) {
    loss_sum += results[i * 4];
    out.errors[i] = {results[i * 4 + 1], results[i * 4 + 2], results[i * 4 + 3] > 0.5};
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
  const std::string why = architecture_difference_text(file, impl_->model.settings());
  if (!why.empty()) throw ModelFileError("checkpoint " + path + " has another architecture: " + why);
  evaluator_detail::restore_training_state(*impl_->model.impl().net, impl_->optimizer, c.payload, path);
  return {header.at("epochs_done").get<std::size_t>(), header.at("log").dump()};
}

}  // namespace prime
