#include "evaluator/torch_network.h"

#include <cmath>
#include <random>

namespace prime::net {

namespace {

constexpr int64_t kGroups = 4;  // GroupNorm groups, as in the paper

torch::Tensor leaky(const torch::Tensor& x) { return torch::leaky_relu(x, 0.01); }

// GroupNorm over the channels of each position alone ([..., C] flattened to [M, C]), so a
// padded neighbour in time or in the batch never enters another entry's statistics.
torch::Tensor norm_last(torch::nn::GroupNorm& norm, const torch::Tensor& x) {
  const auto shape = x.sizes().vec();
  return norm(x.reshape({-1, shape.back()})).reshape(shape);
}

// encoder(x) on the rows of x listed in rows alone, the other rows of the result zero
// ([M, ...] -> [M, H]): padded paths and agents cost nothing, and nothing downstream reads
// their rows (P2T and A2A are per path, A2A masks padded agents, P2F masks other paths'
// waypoints, and only real paths' target rows are gathered).
template <class Encoder>
torch::Tensor encode_rows(Encoder& encoder, const torch::Tensor& x, const torch::Tensor& rows) {
  const torch::Tensor encoded = encoder(x.index_select(0, rows));
  auto shape = encoded.sizes().vec();
  shape[0] = x.size(0);
  return torch::zeros(shape, encoded.options()).index_copy(0, rows, encoded);
}

torch::Tensor from_floats(const std::vector<float>& v, std::vector<int64_t> shape) {
  return torch::from_blob(const_cast<float*>(v.data()), shape, torch::kFloat32).clone();
}

}  // namespace

TemporalEncoderImpl::TemporalEncoderImpl(int64_t in, int64_t channels_, int64_t hidden, int64_t stride, bool step_norm)
    : channels(channels_) {
  conv = register_module("conv", torch::nn::Conv1d(torch::nn::Conv1dOptions(in, channels, 3).stride(stride).padding(1)));
  if (step_norm) norm = register_module("norm", torch::nn::GroupNorm(torch::nn::GroupNormOptions(kGroups, channels)));
  lstm = register_module("lstm", torch::nn::LSTM(torch::nn::LSTMOptions(channels, hidden).batch_first(true)));
}

torch::Tensor TemporalEncoderImpl::forward(const torch::Tensor& x) {
  auto y = conv(x.transpose(1, 2)).transpose(1, 2);  // [M, T', C]
  y = leaky(norm ? norm_last(norm, y) : y);
  auto out = lstm(y);
  return std::get<0>(std::get<1>(out))[0];  // h_n of the single layer
}

PathEncoderImpl::PathEncoderImpl(int64_t channels_, int64_t hidden, bool step_norm) : channels(channels_) {
  conv = register_module("conv", torch::nn::Conv1d(torch::nn::Conv1dOptions(2, channels, 3).padding(1)));
  if (step_norm) norm = register_module("norm", torch::nn::GroupNorm(torch::nn::GroupNormOptions(kGroups, channels)));
  lstm = register_module("lstm", torch::nn::LSTM(torch::nn::LSTMOptions(channels, hidden / 2).batch_first(true).bidirectional(true)));
}

torch::Tensor PathEncoderImpl::forward(const torch::Tensor& x) {
  auto y = conv(x.transpose(1, 2)).transpose(1, 2);
  y = leaky(norm ? norm_last(norm, y) : y);
  return std::get<0>(lstm(y));  // [M, P, hidden]
}

AttentionImpl::AttentionImpl(int64_t width_) : width(width_) {
  q = register_module("q", torch::nn::Linear(width, width));
  k = register_module("k", torch::nn::Linear(width, width));
  v = register_module("v", torch::nn::Linear(width, width));
  o = register_module("o", torch::nn::Linear(width, width));
  norm = register_module("norm", torch::nn::GroupNorm(torch::nn::GroupNormOptions(kGroups, width)));
}

torch::Tensor AttentionImpl::forward(const torch::Tensor& query, const torch::Tensor& memory, const torch::Tensor& keep) {
  auto scores = torch::matmul(q(query), k(memory).transpose(-2, -1)) / std::sqrt(static_cast<double>(width));
  // A large negative rather than -inf: a row with no key left stays finite.
  if (keep.defined()) scores = scores.masked_fill(keep.logical_not(), -1e9);
  auto attended = torch::matmul(torch::softmax(scores, -1), v(memory));
  return leaky(norm_last(norm, query + o(attended)));
}

BatchTensors to_tensors(const FeatureBatch& b) {
  const auto B = static_cast<int64_t>(b.batch), J = static_cast<int64_t>(b.num_paths),
             A = static_cast<int64_t>(b.num_agents), N = static_cast<int64_t>(b.num_candidates),
             T = static_cast<int64_t>(b.history_steps), F = static_cast<int64_t>(b.future_steps),
             P = static_cast<int64_t>(b.path_points);
  BatchTensors t;
  t.paths = from_floats(b.paths, {B, J, P, 2});
  t.tracks = from_floats(b.tracks, {B, J, A, T, static_cast<int64_t>(kTrackChannels)});
  t.futures = from_floats(b.futures, {B, N, F, static_cast<int64_t>(kFutureChannels)});
  t.summaries = from_floats(b.summaries, {B, N, static_cast<int64_t>(kSummaryChannels)});
  t.candidate_path = torch::from_blob(const_cast<std::int64_t*>(b.candidate_path.data()), {B, N}, torch::kInt64).clone();
  t.path_mask = from_floats(b.path_mask, {B, J}).to(torch::kBool);
  t.agent_mask = from_floats(b.agent_mask, {B, A}).to(torch::kBool);
  t.candidate_mask = from_floats(b.candidate_mask, {B, N}).to(torch::kBool);
  return t;
}

PrimeNetImpl::PrimeNetImpl(const ModelSettings& s) : settings(s) {
  const auto H = static_cast<int64_t>(s.hidden), C = static_cast<int64_t>(s.conv_channels),
             M = static_cast<int64_t>(s.mlp_hidden);
  path_encoder = register_module("path_encoder", PathEncoder(C, H, s.step_norm));
  track_xy = register_module("track_xy", TemporalEncoder(3, C, H, 1, s.step_norm));
  if (s.use_frenet) {
    // Dual representation: a Frenet branch beside the Cartesian one, fused per track.
    track_sd = register_module("track_sd", TemporalEncoder(3, C, H, 1, s.step_norm));
    track_fuse = register_module("track_fuse", torch::nn::Linear(2 * H, H));
    track_fuse_norm = register_module("track_fuse_norm", torch::nn::GroupNorm(torch::nn::GroupNormOptions(kGroups, H)));
  }
  future_encoder = register_module("future_encoder", TemporalEncoder(s.use_frenet ? 4 : 2, C, H, static_cast<int64_t>(s.future_stride), s.step_norm));
  p2t = register_module("p2t", Attention(H));
  a2a = register_module("a2a", Attention(H));
  p2f = register_module("p2f", Attention(H));
  if (s.use_f2f) f2f = register_module("f2f", Attention(H));
  mlp1 = register_module("mlp1", torch::nn::Linear(3 * H, M));
  mlp1_norm = register_module("mlp1_norm", torch::nn::GroupNorm(torch::nn::GroupNormOptions(kGroups, M)));
  mlp2 = register_module("mlp2", torch::nn::Linear(M, M));
  mlp2_norm = register_module("mlp2_norm", torch::nn::GroupNorm(torch::nn::GroupNormOptions(kGroups, M)));
  mlp3 = register_module("mlp3", torch::nn::Linear(M, 1));
  if (s.candidate_summary) summary = register_module("summary", torch::nn::Linear(static_cast<int64_t>(kSummaryChannels), M));
}

torch::Tensor PrimeNetImpl::forward(const BatchTensors& in) {
  const int64_t B = in.tracks.size(0), J = in.tracks.size(1), A = in.tracks.size(2), T = in.tracks.size(3);
  const int64_t N = in.futures.size(1), F = in.futures.size(2), P = in.paths.size(2);
  const auto H = static_cast<int64_t>(settings.hidden);
  const double scale = 1.0 / settings.input_scale_m;
  const auto scaled = [&](const torch::Tensor& x) { return x * scale; };

  // Only real paths, agents and (path, agent) tracks are encoded (encode_rows): in a padded
  // batch a good part of the rows are padding.
  const torch::Tensor path_rows = in.path_mask.reshape({B * J}).nonzero().squeeze(1);
  const torch::Tensor agent_rows = in.agent_mask.reshape({B * A}).nonzero().squeeze(1);
  // Paths: [B*J, P, H].
  const torch::Tensor path_seq = encode_rows(path_encoder, scaled(in.paths).reshape({B * J, P, 2}), path_rows);

  // Tracks: [B*J, A, H], one encoding per (path, agent).
  const torch::Tensor b_flag = in.tracks.narrow(4, 4, 1);
  // A track's (x, y) and flags are the same on every path (only (s, d) depend on the
  // path): the Cartesian branch encodes each agent once, from the first path's copy.
  const auto first = in.tracks.select(1, 0);  // [B, A, T, 5]
  const auto agent_xy = torch::cat({scaled(first.narrow(3, 0, 2)), first.narrow(3, 4, 1)}, 3).reshape({B * A, T, 3});
  const torch::Tensor xy_encoded = encode_rows(track_xy, agent_xy, agent_rows);  // [B*A, H]
  torch::Tensor tracks;
  if (settings.use_frenet) {
    const torch::Tensor track_rows =
        in.path_mask.unsqueeze(2).logical_and(in.agent_mask.unsqueeze(1)).reshape({B * J * A}).nonzero().squeeze(1);
    // Row (b, j, a) of the tracks takes row (b, a) of the Cartesian encoding.
    const torch::Tensor agent_of_track = torch::div(track_rows, J * A, "floor") * A + torch::remainder(track_rows, A);
    const auto sd = torch::cat({scaled(in.tracks.narrow(4, 2, 2)), b_flag}, 4).reshape({B * J * A, T, 3});
    const auto fused = track_fuse(torch::cat({xy_encoded.index_select(0, agent_of_track),
                                              track_sd(sd.index_select(0, track_rows))}, 1));
    const auto real = leaky(norm_last(track_fuse_norm, fused));
    tracks = torch::zeros({B * J * A, H}, real.options()).index_copy(0, track_rows, real).reshape({B * J, A, H});
  } else {
    // Without (s, d) a track reads the same on every path.
    tracks = xy_encoded.reshape({B, 1, A, H}).expand({B, J, A, H}).reshape({B * J, A, H});
  }
  // P2T: each track attends to its path's waypoints; A2A: agents attend to each other.
  const torch::Tensor x = p2t(tracks, path_seq);
  const torch::Tensor agent_keep = in.agent_mask.reshape({B, 1, 1, A}).expand({B, J, 1, A}).reshape({B * J, 1, A});
  const torch::Tensor y = a2a(x, x, agent_keep);
  const torch::Tensor x_target = x.select(1, 0).reshape({B, J, H});
  const torch::Tensor y_target = y.select(1, 0).reshape({B, J, H});

  // Futures: [B, N, H]; P2F attends to the waypoints of the candidate's own path only.
  const torch::Tensor fut_in = settings.use_frenet ? scaled(in.futures) : scaled(in.futures.narrow(3, 0, 2));
  const torch::Tensor candidate_rows = in.candidate_mask.reshape({B * N}).nonzero().squeeze(1);
  const torch::Tensor fut =
      encode_rows(future_encoder, fut_in.reshape({B * N, F, fut_in.size(3)}), candidate_rows).reshape({B, N, H});
  const torch::Tensor waypoint_path = torch::arange(J, torch::kInt64).repeat_interleave(P);  // [J*P]
  const torch::Tensor own_path = in.candidate_path.unsqueeze(-1).eq(waypoint_path.reshape({1, 1, J * P}));  // [B, N, J*P]
  torch::Tensor z = p2f(fut, path_seq.reshape({B, J * P, H}), own_path);
  if (settings.use_f2f) z = f2f(z, z, in.candidate_mask.reshape({B, 1, N}));

  const torch::Tensor index = in.candidate_path.unsqueeze(-1).expand({B, N, H});
  const torch::Tensor u = torch::cat({x_target.gather(1, index), y_target.gather(1, index), z}, 2);
  torch::Tensor h1 = norm_last(mlp1_norm, mlp1(u));
  // After the norm, so the summary's magnitudes reach the score as they are.
  if (summary) h1 = h1 + summary(scaled(in.summaries));
  auto h = leaky(h1);
  h = leaky(norm_last(mlp2_norm, mlp2(h)));
  const torch::Tensor logits = mlp3(h).squeeze(-1).masked_fill(in.candidate_mask.logical_not(), -1e9);
  // Padded candidates end near -1e9 too: exp() of them is exactly 0.
  return torch::log_softmax(logits, 1);
}

void initialise(PrimeNet& net, std::uint64_t seed) {
  torch::NoGradGuard no_grad;
  std::mt19937_64 rng(seed);
  for (auto& item : net->named_parameters(true)) {
    const std::string& name = item.key();
    torch::Tensor& p = item.value();
    const bool is_norm = name.find("norm.") != std::string::npos || name.find("_norm.") != std::string::npos;
    if (name.rfind("summary.", 0) == 0) {
      p.zero_();
      continue;
    }
    if (is_norm) {
      p.fill_(name.size() >= 6 && name.compare(name.size() - 6, 6, "weight") == 0 ? 1.0 : 0.0);
      continue;
    }
    double bound = 0.0;
    if (name.find("lstm.") != std::string::npos) {
      // LSTM weights and biases have 4 * hidden rows (the gates).
      bound = 1.0 / std::sqrt(static_cast<double>(p.size(0) / 4));
    } else if (p.dim() >= 2) {
      const double fan_in = static_cast<double>(p.numel() / p.size(0));
      bound = 1.0 / std::sqrt(fan_in);
    } else {
      bound = 0.0;  // linear / conv biases start at zero
    }
    std::uniform_real_distribution<float> u(static_cast<float>(-bound), static_cast<float>(bound));
    std::vector<float> values(static_cast<std::size_t>(p.numel()));
    for (float& v : values) v = bound > 0.0 ? u(rng) : 0.0f;
    p.copy_(torch::from_blob(values.data(), p.sizes(), torch::kFloat32));
  }
}

std::size_t parameter_count(const PrimeNet& net) {
  std::size_t n = 0;
  for (const auto& p : net->parameters(true)) n += static_cast<std::size_t>(p.numel());
  return n;
}

double forward_flops(const ModelSettings& s, std::size_t paths, std::size_t agents, std::size_t candidates,
                     std::size_t history_steps, std::size_t future_steps) {
  const double H = static_cast<double>(s.hidden), C = static_cast<double>(s.conv_channels),
               M = static_cast<double>(s.mlp_hidden);
  const double J = static_cast<double>(paths), A = static_cast<double>(agents), N = static_cast<double>(candidates);
  const double T = static_cast<double>(history_steps), P = static_cast<double>(s.path_points());
  const double Tf = std::ceil(static_cast<double>(future_steps) / static_cast<double>(s.future_stride));
  const auto lstm = [](double in, double hidden, double steps) { return steps * 4.0 * hidden * (in + hidden); };
  const auto encoder = [&](double in, double steps_out) { return steps_out * 3.0 * in * C + lstm(C, H, steps_out); };
  double macs = 0.0;
  macs += J * (P * 3.0 * 2.0 * C + 2.0 * lstm(C, H / 2.0, P));  // path encoder
  macs += A * encoder(3.0, T);  // the Cartesian branch, once per agent
  if (s.use_frenet) macs += J * A * (encoder(3.0, T) + 2.0 * H * H);
  const auto attention = [&](double lq, double lk) { return 2.0 * lq * H * H + 2.0 * lk * H * H + 2.0 * lq * lk * H; };
  macs += J * attention(A, P);                   // P2T (keys/values of the path's waypoints)
  macs += J * attention(A, A);                   // A2A
  macs += N * encoder(s.use_frenet ? 4.0 : 2.0, Tf);
  macs += attention(N, J * P);                   // P2F over every path's waypoints, masked
  if (s.use_f2f) macs += attention(N, N);        // F2F
  macs += N * (3.0 * H * M + M * M + M);         // scoring MLP
  if (s.candidate_summary) macs += N * static_cast<double>(kSummaryChannels) * M;
  return 2.0 * macs;
}

}  // namespace prime::net
