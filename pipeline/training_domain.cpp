#include "pipeline/training_domain.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace prime::pipeline {

using nlohmann::json;

std::size_t speed_band(double speed_mps) {
  std::size_t band = 0;
  while (band < kSpeedBandEdges.size() && speed_mps >= kSpeedBandEdges[band]) ++band;
  return band;
}

std::string speed_band_label(std::size_t band) {
  if (band >= kSpeedBands) throw std::out_of_range("speed band " + std::to_string(band));
  const auto edge = [](double v) { return std::to_string(static_cast<int>(std::lround(v))); };
  if (band + 1 == kSpeedBands) return edge(kSpeedBandEdges.back()) + "+ m/s";
  return (band == 0 ? std::string("0") : edge(kSpeedBandEdges[band - 1])) + "-" + edge(kSpeedBandEdges[band]) + " m/s";
}

json speed_band_counts_json(const SpeedBandCounts& counts) {
  json out = json::object();
  for (std::size_t b = 0; b < kSpeedBands; ++b) out[speed_band_label(b)] = counts[b];
  return out;
}

SpeedBandCounts speed_band_counts_from_json(const json& j, const std::string& where) {
  if (!j.is_object()) throw std::invalid_argument(where + ": expected an object of sample counts per speed band");
  SpeedBandCounts counts{};
  for (std::size_t b = 0; b < kSpeedBands; ++b) {
    const std::string label = speed_band_label(b);
    if (!j.contains(label) || !j[label].is_number_unsigned())
      throw std::invalid_argument(where + ": \"" + label + "\" is missing or not a count");
    counts[b] = j[label].get<std::size_t>();
  }
  return counts;
}

SampleSpeeds initial_speeds(const io::DatasetIndex& index, const SampleFilter& filter, const SampleSettings& samples,
                            const KalmanSettings& kalman, const SampleKeys* only) {
  SampleSpeeds speeds;
  for_each_sample(
      index, filter, samples,
      [&](const Scene& scene, const PredictionSample& sample, std::size_t) {
        SampleKey key{scene.id, sample.target_id, sample.t0};
        if (only && !only->count(key)) return;
        const Track* target = scene.find_track(sample.target_id);
        if (!target) return;
        speeds[std::move(key)] = estimate_state(*target, sample.first_step(), sample.t0, scene.dt, kalman).speed;
      },
      "training speeds", {}, false);
  return speeds;
}

SpeedBandCounts count_bands(const SampleSpeeds& speeds) {
  SpeedBandCounts counts{};
  for (const auto& [key, speed] : speeds) ++counts[speed_band(speed)];
  return counts;
}

SpeedBandCounts count_speed_bands(const io::DatasetIndex& index, const SampleFilter& filter, const SampleSettings& samples,
                                  const KalmanSettings& kalman, const SampleKeys* only) {
  return count_bands(initial_speeds(index, filter, samples, kalman, only));
}

json compare_speed_bands(const SpeedBandCounts& training, const SpeedBandCounts& scored) {
  std::size_t n_train = 0, n_scored = 0;
  for (std::size_t b = 0; b < kSpeedBands; ++b) {
    n_train += training[b];
    n_scored += scored[b];
  }
  const auto share = [](std::size_t n, std::size_t of) { return of ? static_cast<double>(n) / static_cast<double>(of) : 0.0; };
  json bands = json::array();
  std::string named;
  for (std::size_t b = 0; b < kSpeedBands; ++b) {
    const double train_share = share(training[b], n_train), scored_share = share(scored[b], n_scored);
    const bool under = n_scored > 0 && scored_share >= kFrequentShare && training[b] < kMinTrainingSamples;
    bands.push_back({{"band", speed_band_label(b)},
                     {"training_samples", training[b]},
                     {"training_share", train_share},
                     {"scored_samples", scored[b]},
                     {"scored_share", scored_share},
                     {"under_represented", under}});
    if (!under) continue;
    char part[160];
    std::snprintf(part, sizeof part, "%s holds %.0f %% of the scored samples but only %zu of its training samples (%.1f %%)",
                  speed_band_label(b).c_str(), 100 * scored_share, training[b], 100 * train_share);
    named += (named.empty() ? "" : "; ") + std::string(part);
  }
  json out{{"training_samples", n_train}, {"scored_samples", n_scored}, {"bands", bands}, {"warning", nullptr}};
  if (!named.empty())
    out["warning"] = "targets' initial speed: " + named +
                     ". The model has seen little of this motion, so expect it to rank candidates worse there "
                     "(by_speed breaks the metrics down by band).";
  return out;
}

json run_training_domain(const json& run_header, const json& summary) {
  const json training = run_header.is_object() && run_header.contains("training_speed_bands")
                            ? run_header["training_speed_bands"]
                            : json{{"unknown", "not recorded in this run"}};
  if (!training.is_object() || !training.contains("speed_bands")) return training;
  SpeedBandCounts scored{};
  const json by_speed = summary.value("by_speed", json::object());
  for (std::size_t b = 0; b < kSpeedBands; ++b)
    if (by_speed.contains(speed_band_label(b))) scored[b] = by_speed[speed_band_label(b)].at("samples").get<std::size_t>();
  json out = compare_speed_bands(speed_band_counts_from_json(training["speed_bands"], "run training_speed_bands"), scored);
  out["from"] = training.value("from", json(nullptr));
  return out;
}

}  // namespace prime::pipeline
