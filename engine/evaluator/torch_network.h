#pragma once
// PRIME's evaluator network in libtorch. Internal to prime_evaluator: include only from
// torch_*.cpp files (a translation unit with torch costs 35-40 s to compile).
#include "evaluator/features.h"
#include "evaluator/settings.h"

#include <torch/torch.h>

#include <cstdint>

namespace prime::net {

// Temporal Conv1d (+ GroupNorm per step where model.step_norm, LeakyReLU) then an LSTM; the
// last hidden state.
struct TemporalEncoderImpl : torch::nn::Module {
  TemporalEncoderImpl(int64_t in, int64_t channels, int64_t hidden, int64_t stride, bool step_norm);
  torch::Tensor forward(const torch::Tensor& x);  // [M, T, in] -> [M, hidden]
  torch::nn::Conv1d conv{nullptr};
  torch::nn::GroupNorm norm{nullptr};
  torch::nn::LSTM lstm{nullptr};
  int64_t channels;
};
TORCH_MODULE(TemporalEncoder);

// Path waypoints: Conv1d then a bidirectional LSTM; its whole hidden sequence.
struct PathEncoderImpl : torch::nn::Module {
  PathEncoderImpl(int64_t channels, int64_t hidden, bool step_norm);
  torch::Tensor forward(const torch::Tensor& x);  // [M, P, 2] -> [M, P, hidden]
  torch::nn::Conv1d conv{nullptr};
  torch::nn::GroupNorm norm{nullptr};
  torch::nn::LSTM lstm{nullptr};
  int64_t channels;
};
TORCH_MODULE(PathEncoder);

// Scaled dot-product attention with linear query/key/value and output projections, a
// residual connection, GroupNorm and LeakyReLU.
struct AttentionImpl : torch::nn::Module {
  explicit AttentionImpl(int64_t width);
  // query [..., Lq, W], memory [..., Lk, W]; keep (bool, broadcastable to [..., Lq, Lk]):
  // true where a key may be attended; undefined attends to every key.
  torch::Tensor forward(const torch::Tensor& query, const torch::Tensor& memory, const torch::Tensor& keep = {});
  torch::nn::Linear q{nullptr}, k{nullptr}, v{nullptr}, o{nullptr};
  torch::nn::GroupNorm norm{nullptr};
  int64_t width;
};
TORCH_MODULE(Attention);

struct BatchTensors {
  torch::Tensor paths, tracks, futures, summaries, candidate_path, path_mask, agent_mask, candidate_mask;
};
BatchTensors to_tensors(const FeatureBatch& batch);

struct PrimeNetImpl : torch::nn::Module {
  explicit PrimeNetImpl(const ModelSettings& settings);
  // Log-probabilities over each sample's candidates [B, N]; padded candidates get -1e9.
  torch::Tensor forward(const BatchTensors& in);

  ModelSettings settings;
  PathEncoder path_encoder{nullptr};
  TemporalEncoder track_xy{nullptr}, track_sd{nullptr}, future_encoder{nullptr};
  torch::nn::Linear track_fuse{nullptr};
  torch::nn::GroupNorm track_fuse_norm{nullptr};
  Attention p2t{nullptr}, a2a{nullptr}, p2f{nullptr}, f2f{nullptr};
  torch::nn::Linear mlp1{nullptr}, mlp2{nullptr}, mlp3{nullptr};
  torch::nn::GroupNorm mlp1_norm{nullptr}, mlp2_norm{nullptr};
  torch::nn::Linear summary{nullptr};  // model.candidate_summary: kSummaryChannels -> mlp_hidden
};
TORCH_MODULE(PrimeNet);

// Deterministic initialisation from our own generator (torch's global one stays untouched):
// weights uniform in +-1/sqrt(fan_in), LSTM parameters +-1/sqrt(hidden), norms 1 and 0, the
// summary projection 0 (so adding it to a trained network leaves its scores unchanged).
void initialise(PrimeNet& net, std::uint64_t seed);
std::size_t parameter_count(const PrimeNet& net);

// Multiply-adds of one forward pass, counted layer by layer, times 2.
double forward_flops(const ModelSettings& settings, std::size_t paths, std::size_t agents, std::size_t candidates,
                     std::size_t history_steps, std::size_t future_steps);

}  // namespace prime::net
