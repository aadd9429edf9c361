// prime train: fit PRIME's learned evaluator E on the candidate sets of one or more
// datasets. Features are computed once per run (the generator is deterministic), scenes
// are split into training and validation (--split: the committed scene-level split; else
// per source, real and synthetic), and every epoch is validated with minADE_K / minFDE_K /
// MR_K, checkpointed and logged as JSON. --method regressor trains the learning-only
// baseline (baselines/regressor.h) instead, on the same samples, with the same split and
// the same training run (run_training).
#include "baselines/regressor.h"
#include "commands.h"
#include "distributed_training.h"
#include "feature_cache.h"
#include "evaluation.h"
#include "evaluator/evaluator.h"
#include "evaluator/settings.h"
#include "evaluator/trainer.h"
#include "evaluator/training_example.h"
#include "generator/candidates.h"
#include "metrics/forecast_metrics.h"
#include "io/dataset.h"
#include "model_args.h"
#include "pipeline/input_error.h"
#include "pipeline/run_settings.h"
#include "pipeline/sample_selection.h"
#include "pipeline/training_domain.h"
#include "param_args.h"
#include "scene_args.h"
#include "training_curves.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <time.h>

namespace prime::cli {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

std::string duration_text(double seconds) {
  const auto s = static_cast<long>(seconds + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

struct SourceCounts {
  std::size_t scenes = 0, samples = 0, skipped = 0;
};

// Scene-level split per source: shuffled scene ids go to validation until the source's
// share is reached; a scene that would overshoot it twice over is left in training.
// Works on any example type with scene_id and synthetic (PRIME's and the regressor's), so
// both methods split the same samples into the same scenes.
template <class Example>
std::set<std::string> validation_scenes(const std::vector<Example>& examples, double fraction, std::uint64_t seed) {
  std::set<std::string> val;
  for (bool synthetic : {false, true}) {
    std::map<std::string, std::size_t> per_scene;
    std::size_t total = 0;
    for (const auto& ex : examples)
      if (ex.synthetic == synthetic) ++per_scene[ex.scene_id], ++total;
    std::vector<std::string> ids;
    for (const auto& [id, n] : per_scene) ids.push_back(id);
    std::mt19937_64 rng(seed * 7919 + (synthetic ? 1 : 0));
    std::shuffle(ids.begin(), ids.end(), rng);
    const double target = fraction * static_cast<double>(total);
    double taken = 0;
    for (const auto& id : ids) {
      if (taken >= target) break;
      const double n = static_cast<double>(per_scene[id]);
      if (taken > 0 && taken + n > 2.0 * target) continue;
      val.insert(id);
      taken += n;
    }
  }
  return val;
}

// The fixed scene-level split of --split-file (samples/splits/shared_data.json by default):
// the scene ids of the list --split names train, the other list's validate.
struct FixedSplit {
  std::string file, name;
  std::set<std::string> train, val;
};

std::string resolve_split_file(const std::optional<std::string>& file) {
  return file ? *file : repository_file(pipeline::kDefaultSplitFile);
}

std::optional<FixedSplit> fixed_split(const ParsedArgs& args) {
  const auto name = args.get("split");
  if (!name) {
    if (args.get("split-file")) throw UsageError("--split-file needs --split train|val");
    return std::nullopt;
  }
  if (*name != "train" && *name != "val") throw UsageError("--split expects train or val, got '" + *name + "'");
  FixedSplit split;
  split.file = resolve_split_file(args.get("split-file"));
  split.name = *name;
  // The one split-file reader every dataset command uses (its errors name the file).
  for (const auto& id : pipeline::read_split(split.file, "train")) split.train.insert(id);
  for (const auto& id : pipeline::read_split(split.file, "val")) split.val.insert(id);
  for (const auto& id : split.train)
    if (split.val.count(id)) throw std::runtime_error("split file " + split.file + ": scene " + id + " is on both sides");
  if (split.name == "val") std::swap(split.train, split.val);
  return split;
}

template <class Example>
json metrics_json(const std::vector<Example>& val, const std::vector<ForecastErrors>& errors, bool synthetic, std::size_t k) {
  double ade = 0, fde = 0, miss = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < val.size(); ++i) {
    if (val[i].synthetic != synthetic) continue;
    ade += errors[i].ade;
    fde += errors[i].fde;
    miss += errors[i].miss;
    ++n;
  }
  const std::string K = std::to_string(k);
  if (n == 0) return {{"samples", 0}};
  const double d = static_cast<double>(n);
  return {{"samples", n}, {"minADE" + K, ade / d}, {"minFDE" + K, fde / d}, {"MR" + K, miss / d}};
}

// The log's curves as an SVG beside it (training_log.json -> training_log.svg), the run named
// by its model file, redrawn every epoch; a figure that cannot be written costs a warning,
// never the run.
void write_curves_beside(const std::string& log_path, const std::string& model_path, const json& log) {
  const std::string svg = std::filesystem::path(log_path).replace_extension(".svg").string();
  try {
    const std::string name = std::filesystem::path(model_path).stem().string();
    const std::string text = training_curves_svg({training_curve_from_log(log, name, log_path)});
    std::ofstream out(svg);
    if (!out || !(out << text)) throw std::runtime_error("cannot write " + svg);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "train: warning: no training curves (%s)\n", e.what());
  }
}

void write_json(const std::string& path, const json& j) {
  const std::string temporary = path + ".partial";
  {
    std::ofstream out(temporary);
    if (!out) throw std::runtime_error("cannot write " + path);
    out << j.dump(2) << "\n";
  }
  std::filesystem::rename(temporary, path);
}

// What one run over the data gives, whichever method trains.
template <class Example>
struct FeaturePass {
  std::vector<Example> examples;
  std::map<std::string, SourceCounts> counts;  // "real", "synthetic"
  std::vector<std::string> roots;
  double seconds = 0.0;
};

// Every selected sample of every scene of --data through the generator; make(scene,
// sample, set) gives the method's example or nothing (the sample is then counted skipped).
template <class Example, class Make>
FeaturePass<Example> feature_pass(const ParsedArgs& args, const SampleSettings& sample_settings,
                                  const GeneratorSettings& generator, bool quiet, const Make& make) {
  FeaturePass<Example> pass;
  const auto feature_start = Clock::now();
  pass.roots = split_list(args.require("data"));
  const std::size_t scene_limit = args.get_count("limit-scenes", SIZE_MAX);
  for (const auto& root : pass.roots) {
    const io::DatasetIndex index = index_or_fail(root);
    std::size_t done = 0;
    for (const auto& entry : index.scenes) {
      if (done >= scene_limit) break;
      ++done;
      Scene scene;
      try {
        scene = pipeline::load_sample_scene(entry);
      } catch (const std::exception& e) {
        std::cerr << "train: " << e.what() << " (scene skipped)\n";
        continue;
      }
      SourceCounts& c = pass.counts[scene.metadata.count("generator") ? "synthetic" : "real"];
      ++c.scenes;
      for (const auto& sample : select_samples(scene, sample_settings).samples) {
        const CandidateSet set = generate_candidates(scene, sample, generator);
        std::optional<Example> ex = make(scene, sample, set);
        if (!ex) {
          ++c.skipped;
          continue;
        }
        ++c.samples;
        pass.examples.push_back(std::move(*ex));
      }
      if (!quiet)
        std::cerr << "\rtrain: features " << root << ": " << done << "/" << std::min(scene_limit, index.scenes.size())
                  << " scenes, " << pass.examples.size() << " samples   " << std::flush;
    }
    if (!quiet) std::cerr << "\n";
  }
  pass.seconds = std::chrono::duration<double>(Clock::now() - feature_start).count();
  if (pass.examples.empty())
    throw std::runtime_error("no training sample with feasible candidates and ground truth in " + args.require("data"));
  return pass;
}

template <class Example>
struct Split {
  std::vector<Example> train, val;
  json summary = json::object();
};

// The scene-level split (validation_scenes) of the pass's examples, and its summary for the log.
// With a fixed split, its lists decide; scenes in neither (synthetic ones, say) are split
// by validation_scenes as without one.
template <class Example>
Split<Example> split_examples(FeaturePass<Example>& pass, double fraction, std::uint64_t seed,
                              const std::optional<FixedSplit>& fixed) {
  Split<Example> out;
  std::set<std::string> val_ids;
  if (fixed) {
    std::vector<Example> unlisted;
    for (auto& ex : pass.examples)
      if (!fixed->train.count(ex.scene_id) && !fixed->val.count(ex.scene_id)) unlisted.push_back(ex);
    val_ids = validation_scenes(unlisted, fraction, seed);
    val_ids.insert(fixed->val.begin(), fixed->val.end());
    out.summary["fixed_split"] = {{"file", fixed->file}, {"trained_on", fixed->name},
                                  {"validated_on", fixed->name == "train" ? "val" : "train"}};
  } else {
    val_ids = validation_scenes(pass.examples, fraction, seed);
  }
  json& split = out.summary;
  for (auto& ex : pass.examples) {
    const bool is_val = val_ids.count(ex.scene_id) > 0;
    json& slot = split[ex.synthetic ? "synthetic" : "real"];
    if (!slot.is_object()) slot = {{"train_samples", 0}, {"val_samples", 0}};
    slot[is_val ? "val_samples" : "train_samples"] = slot[is_val ? "val_samples" : "train_samples"].get<int>() + 1;
    (is_val ? out.val : out.train).push_back(std::move(ex));
  }
  pass.examples.clear();
  for (auto& [source, c] : pass.counts) {
    std::set<std::string> val_scenes, train_scenes;
    for (const auto& ex : out.val)
      if ((source == "synthetic") == ex.synthetic) val_scenes.insert(ex.scene_id);
    for (const auto& ex : out.train)
      if ((source == "synthetic") == ex.synthetic) train_scenes.insert(ex.scene_id);
    split[source]["scenes"] = c.scenes;
    split[source]["samples"] = c.samples;
    split[source]["samples_skipped_no_candidate_or_truth"] = c.skipped;
    split[source]["train_scenes"] = train_scenes.size();
    split[source]["val_scene_ids"] = val_scenes;
  }
  return out;
}

// "0.759/1.144/0.115" for the progress line, "-" without samples.
std::string metrics_text(const json& m, const std::string& K) {
  if (m.value("samples", 0) == 0) return std::string("-");
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.3f/%.3f/%.3f", m["minADE" + K].get<double>(), m["minFDE" + K].get<double>(),
                m["MR" + K].get<double>());
  return std::string(buf);
}

// What both methods share once the options are read.
struct RunContext {
  explicit RunContext(ParamSet p) : params(std::move(p)) {}
  ParamSet params;
  EvaluatorSettings settings;
  SampleSettings sample_settings;
  GeneratorSettings generator;
  std::string out_path, checkpoint_path, log_path, command;
  bool quiet = false, resume = false;
  std::size_t validate_every = 1;  // --validate-every
  std::optional<FixedSplit> split;  // --split
  // Data parallel (distributed_training.h): every rank runs the same command; rank 0 alone
  // writes the model, the checkpoint and the log.
  RankGroup* ranks = nullptr;
  int rank = 0, world_size = 1, threads = 1;
  double cache_mb = 8192;                        // --cache-mb
  std::optional<std::string> feature_cache_dir;  // --feature-cache
  std::optional<std::string> init_from = std::nullopt;  // --init-from
  std::vector<std::string> mix_settings;                 // --mix-settings
};

// Every rank's value summed (a world of one: the value itself).
double summed_over_ranks(const RunContext& run, double value) {
  if (run.ranks) run.ranks->sum(&value, 1);
  return value;
}

// The machine's load over the last minute (/proc/loadavg), logged beside every timing: on
// a shared machine a rate means little without it. -1 where it cannot be read.
double load_average() {
  std::ifstream in("/proc/loadavg");
  double one_minute = -1.0;
  if (!(in >> one_minute)) return -1.0;
  return one_minute;
}

// This process's CPU time (every thread), for rates that mean something on a shared machine.
double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The progress line on stderr (never stdout): this epoch's bar, its ETA, and the run's
// ETA (the rest of this epoch, then each epoch left at this rate plus the last validation
// and file writing seen, overhead_s).
std::function<void(const TrainProgress&)> progress_bar(const RunContext& run, std::size_t epoch, double overhead_s) {
  return [&run, epoch, overhead_s](const TrainProgress& p) {
    if (run.quiet) return;
    const int width = 30;
    const int filled = p.total ? static_cast<int>(width * p.done / p.total) : width;
    const double epochs_after = static_cast<double>(run.settings.train.epochs - epoch - 1);
    const double epoch_s = p.samples_per_s > 0 ? static_cast<double>(p.total) / p.samples_per_s : 0.0;
    const double run_eta = p.eta_s + overhead_s + epochs_after * (epoch_s + overhead_s);
    std::fprintf(stderr, "\repoch %zu/%zu [%s%s] %zu/%zu loss %.3f %.1f samples/s ETA %s, run %s   ", epoch + 1,
                 run.settings.train.epochs, std::string(static_cast<std::size_t>(filled), '=').c_str(),
                 std::string(static_cast<std::size_t>(width - filled), ' ').c_str(), p.done, p.total, p.loss,
                 p.samples_per_s, duration_text(p.eta_s).c_str(), duration_text(run_eta).c_str());
  };
}

// One method's side of a training run: PRIME's Trainer and the RegressorTrainer each
// fill these in, and run_training does everything else the same way for both.
template <class Example>
struct MethodHooks {
  std::string name;  // "prime", "regressor"
  std::function<EpochStats(const std::vector<Example>&, std::size_t, const std::function<void(const TrainProgress&)>&)>
      train_epoch;
  // The method's fields of the epoch's log entry (val_loss, val_real, ...) and its summary
  // for the epoch line.
  std::function<std::pair<json, std::string>(const std::vector<Example>&)> validate;
  std::function<void(const std::string&, std::size_t, const std::string&)> save_checkpoint;
  std::function<std::pair<std::size_t, std::string>(const std::string&)> load_checkpoint;  // epochs done, log
  std::function<void(const std::string&, const json&)> save_model;                          // path, notes
  std::size_t parameters = 0;
};

// An epoch's validation minFDE6 over every validation sample (real and synthetic weighed by
// their counts), the metric the model file is chosen on: the validation loss is not, since
// the regressor's classification term grows (over-confidence) while its trajectories still
// improve. Empty when the epoch was not validated.
std::optional<double> validation_min_fde6(const json& entry) {
  double sum = 0.0, samples = 0.0;
  for (const char* part : {"val_real", "val_synthetic"}) {
    if (!entry.contains(part) || !entry[part].contains("minFDE6") || !entry[part]["minFDE6"].is_number()) continue;
    const double n = entry[part].value("samples", 0.0);
    sum += n * entry[part]["minFDE6"].get<double>();
    samples += n;
  }
  if (samples <= 0.0) return std::nullopt;
  return sum / samples;
}

// The training side's targets' initial speeds (pipeline/training_domain.h), from the scenes
// of --data at params' sample settings, since a cached example keeps no state estimate;
// cheap beside the feature pass.
template <class Example>
pipeline::SampleSpeeds training_speeds(const ParsedArgs& args, const ParamSet& params, const std::vector<Example>& train) {
  pipeline::SampleKeys keys;
  std::set<std::string> scenes;
  for (const Example& ex : train) {
    keys.insert({ex.scene_id, ex.target_id, ex.t0});
    scenes.insert(ex.scene_id);
  }
  pipeline::SampleFilter filter;
  filter.scenes.assign(scenes.begin(), scenes.end());
  pipeline::SampleSpeeds speeds;
  if (!scenes.empty())
    for (const auto& root : split_list(args.require("data")))
      speeds.merge(pipeline::initial_speeds(index_or_fail(root), filter, SampleSettings::from(params),
                                            KalmanSettings::from(params), &keys));
  return speeds;
}

// Recorded in the split summary (so in the log and the model's notes): `prime eval` then says
// where the samples it scores lie outside what the model learned from.
template <class Example>
void record_training_domain(const pipeline::SampleSpeeds& speeds, Split<Example>& parts) {
  parts.summary["training_domain"] = {
      {"speed_bands", pipeline::speed_band_counts_json(pipeline::count_bands(speeds))},
      {"of", "the training samples at this run's setting: the target's estimated speed at t0 (the generator's state)"}};
}

// train.speed_balance: every training sample's loss weight from its initial-speed band
// (balancing_weights over the bands of all of parts.train, mixed-in settings included); a
// sample whose speed is unknown is a band of its own. The weight of each band goes in the
// summary.
template <class Example>
void weigh_by_speed_band(const pipeline::SampleSpeeds& speeds, double power, Split<Example>& parts) {
  if (power <= 0.0) return;
  constexpr std::size_t unknown = pipeline::kSpeedBands;
  std::vector<std::size_t> band;
  for (const Example& ex : parts.train) {
    const auto it = speeds.find({ex.scene_id, ex.target_id, ex.t0});
    band.push_back(it == speeds.end() ? unknown : pipeline::speed_band(it->second));
  }
  const std::vector<float> weight = balancing_weights(band, power);
  std::map<std::size_t, std::pair<std::size_t, float>> per_band;  // band -> samples, their weight
  for (std::size_t i = 0; i < parts.train.size(); ++i) {
    parts.train[i].weight = weight[i];
    per_band[band[i]] = {per_band[band[i]].first + 1, weight[i]};
  }
  json bands = json::object();
  for (const auto& [b, entry] : per_band)
    bands[b == unknown ? std::string("unknown") : pipeline::speed_band_label(b)] = {{"samples", entry.first},
                                                                                   {"weight", entry.second}};
  parts.summary["loss_weights"] = {
      {"by", "the target's initial-speed band (train.speed_balance " + json(power).dump() +
                 "): weight = samples of the band ^ -train.speed_balance, mean 1 over the training samples"},
      {"bands", bands}};
}

// The shared training run: resume from the checkpoint, then per epoch train (the learning
// rate schedule is the trainers' shared step decay), validate, checkpoint, save the model
// and the log. Checkpoints and models are written beside and renamed (model_file.h), so
// a run killed at any moment resumes from its last whole epoch and, since every epoch's
// order and augmentation are seeded by (train.seed, epoch), ends with the same weights as
// an uninterrupted run.
template <class Example>
int run_training(const RunContext& run, const Split<Example>& parts, json log, const MethodHooks<Example>& method,
                 const Clock::time_point run_start) {
  const json& split = parts.summary;
  log["split"] = split;
  log["parameters"] = method.parameters;
  log["epochs"] = json::array();
  std::size_t first_epoch = 0;
  // Every rank resumes from the same checkpoint (a folder every rank sees) or none does.
  const bool have_checkpoint = run.resume && std::filesystem::exists(run.checkpoint_path);
  const double ranks_with_checkpoint = summed_over_ranks(run, have_checkpoint ? 1.0 : 0.0);
  if (ranks_with_checkpoint != 0.0 && ranks_with_checkpoint != static_cast<double>(run.world_size))
    throw std::runtime_error("rank " + std::to_string(run.rank) + (have_checkpoint ? " has " : " has no ") +
                             run.checkpoint_path + " but another rank " + (have_checkpoint ? "has not" : "has") +
                             ": --resume with several ranks needs the checkpoint in a folder every rank sees");
  if (have_checkpoint) {
    const auto [epochs_done, log_json] = method.load_checkpoint(run.checkpoint_path);
    first_epoch = epochs_done;
    const json previous = json::parse(log_json);
    if (previous.contains("epochs")) log["epochs"] = previous["epochs"];
    log["resumed_at_epoch"] = first_epoch;
    std::cerr << "train: resumed from " << run.checkpoint_path << " after epoch " << first_epoch << "\n";
  } else if (run.resume) {
    std::cerr << "train: no checkpoint " << run.checkpoint_path << ": starting afresh\n";
  }
  // The ranks must hold the same samples in the same order (the same command on the same data).
  const double train_total = summed_over_ranks(run, static_cast<double>(parts.train.size()));
  if (train_total != static_cast<double>(parts.train.size()) * run.world_size)
    throw std::runtime_error("rank " + std::to_string(run.rank) + " has " + std::to_string(parts.train.size()) +
                             " training samples, other ranks another count: run the same command on the same data");
  if (run.rank == 0)
  std::cerr << "train: " << (method.name == "prime" ? "" : method.name + ", ") << parts.train.size() << " training and "
            << parts.val.size() << " validation samples (" << split.dump() << "), " << method.parameters
            << " parameters, features in " << duration_text(log.value("feature_seconds", 0.0)) << "\n";
  // The model file holds the epoch chosen on validation minFDE6 (train.keep_best): training
  // past the best epoch overfits or wanders, and the checkpoint keeps the latest weights
  // for --resume. On resume the best so far is read back from the log, so a resumed run
  // chooses the same epoch as an uninterrupted one.
  double best_val = std::numeric_limits<double>::infinity();
  for (const auto& previous : log["epochs"])
    if (const auto fde = validation_min_fde6(previous)) best_val = std::min(best_val, *fde);
  std::size_t samples_trained = 0;
  double overhead_s = 0.0;  // validation and files of the last epoch, for the run's ETA
  for (std::size_t epoch = first_epoch; epoch < run.settings.train.epochs; ++epoch) {
    const auto epoch_start = Clock::now();
    const double epoch_cpu_start = process_cpu_seconds();
    const EpochStats stats = method.train_epoch(parts.train, epoch, progress_bar(run, epoch, overhead_s));
    const auto val_start = Clock::now();
    // Validation scores every candidate of every validation sample: on big sets it costs a
    // good part of an epoch, so --validate-every N skips it between (never on the last).
    const bool validate_now = (epoch + 1) % run.validate_every == 0 || epoch + 1 == run.settings.train.epochs;
    auto [fields, summary] = validate_now ? method.validate(parts.val)
                                          : std::make_pair(json::object(), std::string("not validated this epoch"));
    const double val_seconds = std::chrono::duration<double>(Clock::now() - val_start).count();
    json entry = {{"epoch", epoch + 1},
                  {"learning_rate", stats.learning_rate},
                  {"train_loss", stats.loss},
                  {"train_samples", stats.samples},
                  {"train_seconds", stats.seconds},
                  {"train_samples_per_s", stats.samples_per_s},
                  {"val_seconds", val_seconds}};
    if (stats.candidates > 0)
      entry["train_candidates_per_sample"] = static_cast<double>(stats.candidates) / static_cast<double>(std::max<std::size_t>(1, stats.samples));
    if (stats.cpu_seconds > 0) {
      entry["train_cpu_seconds"] = stats.cpu_seconds;  // rank 0's process
      entry["train_samples_per_cpu_s"] = static_cast<double>(stats.samples) / run.world_size / stats.cpu_seconds;
    }
    if (stats.tracks_encoded > 0) {
      // Of the padded micro-batches' tracks and candidates, the share that was real.
      entry["padding"] = {{"tracks_real_share", static_cast<double>(stats.tracks_real) / static_cast<double>(stats.tracks_encoded)},
                          {"candidates_real_share",
                           static_cast<double>(stats.candidates) / static_cast<double>(std::max<std::size_t>(1, stats.candidates_encoded))}};
    }
    entry["load_average_1min"] = load_average();
    for (auto& [key, value] : fields.items()) entry[key] = value;
    log["epochs"].push_back(entry);
    const std::optional<double> val_fde = validation_min_fde6(entry);
    const bool best = val_fde && *val_fde < best_val;
    if (best) best_val = *val_fde;
    const bool write_model = !run.settings.train.keep_best || best ||
                             (!std::isfinite(best_val) && !val_fde);  // nothing validated yet: the latest
    if (write_model) log["model_epoch"] = epoch + 1;
    log["epochs"].back()["model_written"] = write_model;
    if (run.rank == 0) {
      method.save_checkpoint(run.checkpoint_path, epoch + 1, log.dump());
      if (write_model)
        method.save_model(run.out_path, {{"command", run.command}, {"epochs_done", epoch + 1}, {"split", split}, {"last_epoch", entry},
                                         {"chosen_on", run.settings.train.keep_best ? "lowest validation minFDE6" : "last epoch"}});
    }
    // End to end: the epoch's training samples over everything the epoch took (training,
    // validation, checkpoint and model files); the run's figure adds the feature pass.
    samples_trained += stats.samples;
    const double epoch_seconds = std::chrono::duration<double>(Clock::now() - epoch_start).count();
    const double run_seconds = std::chrono::duration<double>(Clock::now() - run_start).count();
    log["epochs"].back()["epoch_seconds"] = epoch_seconds;
    log["epochs"].back()["end_to_end_samples_per_s"] = static_cast<double>(stats.samples) / epoch_seconds;
    // Per CPU second of this rank (training, validation, files): the rate on otherwise idle
    // cores is about this times the ranks, whatever the machine's load was.
    const double epoch_cpu_seconds = process_cpu_seconds() - epoch_cpu_start;
    log["epochs"].back()["epoch_cpu_seconds"] = epoch_cpu_seconds;
    if (epoch_cpu_seconds > 0)
      log["epochs"].back()["end_to_end_samples_per_cpu_s"] =
          static_cast<double>(stats.samples) / run.world_size / epoch_cpu_seconds;
    log["run_seconds"] = run_seconds;
    log["run_samples_per_s"] = static_cast<double>(samples_trained) / run_seconds;
    overhead_s = epoch_seconds - stats.seconds;
    if (run.rank != 0) continue;
    write_json(run.log_path, log);
    write_curves_beside(run.log_path, run.out_path, log);
    if (!run.quiet) std::fprintf(stderr, "\n");
    std::fprintf(stderr, "epoch %zu: train loss %.4f, %s (%.0f s, %.1f samples/s end to end, %.1f per CPU second of a rank, load %.1f)\n",
                 epoch + 1, stats.loss, summary.c_str(), epoch_seconds, static_cast<double>(stats.samples) / epoch_seconds,
                 epoch_cpu_seconds > 0 ? static_cast<double>(stats.samples) / run.world_size / epoch_cpu_seconds : 0.0,
                 entry["load_average_1min"].get<double>());
  }
  if (run.rank == 0)
    std::cerr << "train: wrote " << run.out_path << " (epoch " << log.value("model_epoch", 0)
              << (run.settings.train.keep_best ? ", the lowest validation minFDE6" : ", the last") << "), " << run.log_path
              << " and " << run.checkpoint_path << "\n";
  return 0;
}

// Everything both methods log about the run before its first epoch.
json run_log(const RunContext& run, const std::vector<std::string>& roots, double feature_seconds,
             const std::vector<std::string>& tunable_prefixes) {
  const TrainSettings& t = run.settings.train;
  json log = {{"command", run.command},
              {"data", roots},
              {"setting", json::parse(ModelSetting::requested(run.params).to_json())},
              {"feature_seconds", feature_seconds},
              {"ranks", run.world_size},
              {"threads_per_rank", run.threads},
              {"augmentation",
               {{"global_scaling", {t.scale_min, t.scale_max}}, {"drop", t.drop_augmentation}, {"drop_rate_max", t.drop_rate_max}}}};
  json tunables = json::object();
  for (const auto& spec : run.params.specs()) {
    bool logged = spec.name == "metrics.miss_threshold_m" || spec.name.rfind("sample.", 0) == 0 || spec.name == "sampling.dt";
    for (const auto& prefix : tunable_prefixes) logged = logged || spec.name.rfind(prefix, 0) == 0;
    if (logged) tunables[spec.name] = run.params.get(spec.name);
  }
  log["tunables"] = tunables;
  return log;
}

// The training examples of one setting: every selected sample of --data through the
// generator at that setting's lengths, from the feature cache where it holds them.
struct SettingPass {
  FeaturePass<TrainingExample> pass;
  std::size_t other_grid = 0;  // samples of scenes whose time step gives another grid
  std::size_t cache_bytes = 0;
  json cache_log;
};

// params: the run's tunables with the setting's sample.history_s and sample.future_s.
// cache_bytes_before: what earlier settings' examples already hold of --cache-mb.
SettingPass collect_setting(const ParsedArgs& args, const RunContext& run, const ParamSet& params,
                            std::size_t cache_bytes_before) {
  const EvaluatorSettings settings = EvaluatorSettings::from(params);
  const SampleSettings sample_settings = SampleSettings::from(params);
  const GeneratorSettings generator = GeneratorSettings::from(params);
  // One tensor holds one time grid: samples of scenes at another rate (until they are
  // resampled to the setting's step) are counted and left out.
  const ModelSetting setting = ModelSetting::requested(params);
  const auto grid_history = static_cast<std::size_t>(std::llround(setting.history_s / setting.step_s));
  const auto grid_future = static_cast<std::size_t>(std::llround(setting.future_s / setting.step_s));
  SettingPass out;
  out.cache_log = {{"budget_mb", run.cache_mb}};
  // The cache (feature_cache.h): in memory within --cache-mb, on disk with --feature-cache.
  const double budget_mb = run.cache_mb;
  std::size_t cached_samples = 0;
  const auto make = [&](const Scene& scene, const PredictionSample& sample,
                        const CandidateSet& set) -> std::optional<TrainingExample> {
    if (sample.history_steps != grid_history || sample.future_steps != grid_future) {
      ++out.other_grid;
      return std::nullopt;
    }
    auto ex = make_training_example(scene, sample, set, settings.model);
    if (ex) {
      out.cache_bytes += example_bytes(*ex);
      ++cached_samples;
      if (static_cast<double>(cache_bytes_before + out.cache_bytes) > budget_mb * 1048576.0)
        throw std::runtime_error("the cached candidate sets and features of " + std::to_string(cached_samples) +
                                 " samples pass --cache-mb " + json(run.cache_mb).dump() +
                                 " MB: raise it (as the machine's memory allows) or train on fewer scenes (--split, "
                                 "--limit-scenes)");
    }
    return ex;
  };
  FeaturePass<TrainingExample>& pass = out.pass;
  json& cache_log = out.cache_log;
  std::string cache_key;
  const auto cache_start = Clock::now();
  if (run.feature_cache_dir) {
    std::vector<io::SceneEntry> entries;
    for (const auto& root : split_list(args.require("data"))) {
      const io::DatasetIndex index = index_or_fail(root);
      const std::size_t limit = args.get_count("limit-scenes", SIZE_MAX);
      for (std::size_t i = 0; i < std::min(limit, index.scenes.size()); ++i) entries.push_back(index.scenes[i]);
    }
    cache_key = feature_cache_key(entries, params, {"train.", "predict.", "regressor.", "metrics."});
    cache_log["file"] = feature_cache_path(*run.feature_cache_dir, cache_key);
    std::string why;
    if (auto cached = read_feature_cache(*run.feature_cache_dir, cache_key, why)) {
      pass.examples = std::move(cached->examples);
      pass.roots = split_list(args.require("data"));
      for (const auto& [name, n] : cached->counts) {
        const auto dot = name.find('.');
        if (name == "other_grid") out.other_grid = n;
        else if (name.substr(dot + 1) == "scenes") pass.counts[name.substr(0, dot)].scenes = n;
        else if (name.substr(dot + 1) == "samples") pass.counts[name.substr(0, dot)].samples = n;
        else if (name.substr(dot + 1) == "skipped") pass.counts[name.substr(0, dot)].skipped = n;
      }
      for (const auto& ex : pass.examples) out.cache_bytes += example_bytes(ex);
      pass.seconds = std::chrono::duration<double>(Clock::now() - cache_start).count();
      cache_log["hit"] = true;
      std::cerr << "train: features of " << pass.examples.size() << " samples from " << cache_log["file"].get<std::string>() << "\n";
    } else {
      cache_log["hit"] = false;
      cache_log["miss"] = why;
      if (std::filesystem::exists(cache_log["file"].get<std::string>()))
        std::cerr << "train: feature cache " << why << ": computing the features again\n";
    }
  }
  if (pass.examples.empty()) {
    pass = feature_pass<TrainingExample>(args, sample_settings, generator, run.quiet, make);
    if (run.feature_cache_dir && run.rank == 0) {
      CachedPass cached;
      cached.examples = pass.examples;
      for (const auto& [source, c] : pass.counts) {
        cached.counts[source + ".scenes"] = c.scenes;
        cached.counts[source + ".samples"] = c.samples;
        cached.counts[source + ".skipped"] = c.skipped;
      }
      cached.counts["other_grid"] = out.other_grid;
      const auto write_start = Clock::now();
      write_feature_cache(*run.feature_cache_dir, cache_key, cached);
      cache_log["write_seconds"] = std::chrono::duration<double>(Clock::now() - write_start).count();
    }
  }
  cache_log["samples"] = pass.examples.size();
  cache_log["mb"] = static_cast<double>(out.cache_bytes) / 1048576.0;
  if (out.other_grid > 0)
    std::cerr << "train: " << out.other_grid << " samples skipped: their scene's time step gives another number of steps than "
              << grid_history << " + " << grid_future << " (" << setting.describe() << ")\n";
  return out;
}

int train_prime(const ParsedArgs& args, const RunContext& run) {
  const auto run_start = Clock::now();
  const EvaluatorSettings& settings = run.settings;
  // Features once per run: the generator is deterministic, so every epoch reuses each
  // sample's candidate set and features; only subsampling and augmentation are redrawn.
  SettingPass primary = collect_setting(args, run, run.params, 0);
  FeaturePass<TrainingExample>& pass = primary.pass;
  const std::size_t other_grid = primary.other_grid;
  const json cache_log = primary.cache_log;
  Split<TrainingExample> parts = split_examples(pass, settings.train.val_fraction, settings.train.seed, run.split);
  pipeline::SampleSpeeds speeds = training_speeds(args, run.params, parts.train);
  record_training_domain(speeds, parts);
  // --mix-settings: the training side of other settings' samples joins this one's (the
  // network reads sequences of any length); validation, the chosen epoch and the model's
  // recorded setting stay --setting's. Their validation side is dropped, so no validation
  // scene is trained on at any horizon.
  json mixed = json::array();
  std::size_t cache_bytes = primary.cache_bytes;
  const ModelSetting setting = ModelSetting::requested(run.params);
  const std::size_t primary_future_steps = static_cast<std::size_t>(std::llround(setting.future_s / setting.step_s));
  for (const auto& name : run.mix_settings) {
    ParamSet params = run.params;
    pipeline::apply_setting(params, name);
    SettingPass extra = collect_setting(args, run, params, cache_bytes);
    cache_bytes += extra.cache_bytes;
    Split<TrainingExample> extra_parts =
        split_examples(extra.pass, settings.train.val_fraction, settings.train.seed, run.split);
    mixed.push_back({{"setting", json::parse(ModelSetting::requested(params).to_json())},
                     {"train_samples", extra_parts.train.size()},
                     {"val_samples_left_out", extra_parts.val.size()},
                     {"samples_skipped_other_steps", extra.other_grid},
                     {"feature_seconds", extra.pass.seconds},
                     {"feature_cache", extra.cache_log}});
    if (!run.quiet)
      std::cerr << "train: + " << extra_parts.train.size() << " training samples at " << ModelSetting::requested(params).describe()
                << " (--mix-settings; their " << extra_parts.val.size() << " validation samples left out)\n";
    if (settings.train.speed_balance > 0.0) speeds.merge(training_speeds(args, params, extra_parts.train));
    for (auto& ex : extra_parts.train) parts.train.push_back(std::move(ex));
  }
  weigh_by_speed_band(speeds, settings.train.speed_balance, parts);

  // --init-from: fine-tune another model's weights (same architecture, or one that adds
  // zero-started parts such as model.candidate_summary; any setting). The network reads
  // sequences of any length, so a model of a short horizon is a start for a longer one where
  // that horizon has few samples.
  Evaluator model = run.init_from ? Evaluator::load_extended(*run.init_from, settings.model)
                                  : Evaluator(settings.model, settings.train.seed);
  const ModelSetting init_setting = model.trained_setting();
  model.set_trained_setting(ModelSetting::requested(run.params));
  Trainer trainer(model, settings.train);
  trainer.set_rank_group(run.ranks);
  // train.tau is the temperature of --setting's horizon; a mixed-in horizon's samples get
  // it scaled by their future steps (label_temperature).
  if (!run.mix_settings.empty()) trainer.set_tau_reference_steps(primary_future_steps);
  json log = run_log(run, pass.roots, pass.seconds, {"model.", "train.", "predict."});
  log["samples_skipped_other_steps"] = other_grid;
  log["feature_cache"] = cache_log;
  if (!run.mix_settings.empty()) log["mixed_settings"] = mixed;
  if (run.init_from)
    log["initialised_from"] = {{"model", *run.init_from}, {"setting", json::parse(init_setting.to_json())}};
  log["candidate_subsampling"] =
      settings.train.max_candidates == 0
          ? std::string("none: every feasible candidate is scored in training")
          : "training scores at most " + std::to_string(settings.train.max_candidates) + " candidates per sample: the " +
                std::to_string(settings.train.keep_nearest) +
                " nearest the ground truth plus a uniform draw of the rest, redrawn every epoch; validation scores every "
                "candidate";

  const PredictSettings predict = settings.predict;
  const double miss_threshold = MetricSettings::from(run.params).miss_threshold_m;
  const std::string K = std::to_string(predict.k);
  MethodHooks<TrainingExample> hooks;
  hooks.name = "prime";
  hooks.parameters = model.parameter_count();
  hooks.train_epoch = [&](const auto& train, std::size_t epoch, const auto& progress) {
    return trainer.train_epoch(train, epoch, progress);
  };
  hooks.validate = [&](const std::vector<TrainingExample>& val) {
    const ValidationResult v = trainer.validate(val, predict, miss_threshold);
    json fields = {{"val_loss", v.loss},
                   {"val_real", metrics_json(val, v.errors, false, predict.k)},
                   {"val_synthetic", metrics_json(val, v.errors, true, predict.k)}};
    char line[256];
    std::snprintf(line, sizeof line, "val loss %.4f, minADE%s/minFDE%s/MR%s real %s synthetic %s", v.loss, K.c_str(),
                  K.c_str(), K.c_str(), metrics_text(fields["val_real"], K).c_str(),
                  metrics_text(fields["val_synthetic"], K).c_str());
    return std::make_pair(fields, std::string(line));
  };
  hooks.save_checkpoint = [&](const std::string& path, std::size_t done, const std::string& log_json) {
    trainer.save_checkpoint(path, done, log_json);
  };
  hooks.load_checkpoint = [&](const std::string& path) {
    const Trainer::Resumed r = trainer.load_checkpoint(path);
    return std::make_pair(r.epochs_done, r.log_json);
  };
  hooks.save_model = [&](const std::string& path, const json& notes) { model.save(path, notes.dump()); };
  return run_training(run, parts, log, hooks, run_start);
}

// The learning-only baseline on exactly PRIME's samples: a sample enters only where PRIME
// would train on it too (feasible candidates and ground truth), so both models see the
// same data and the same split.
int train_regressor(const ParsedArgs& args, const RunContext& run) {
  const auto run_start = Clock::now();
  const EvaluatorSettings& settings = run.settings;
  RegressorSettings rs = RegressorSettings::from(run.params);
  std::optional<std::pair<std::size_t, std::size_t>> shape;  // (T_P, T_F) of the first sample
  std::size_t other_shape = 0;
  FeaturePass<RegressorExample> pass = feature_pass<RegressorExample>(
      args, run.sample_settings, run.generator, run.quiet,
      [&](const Scene& scene, const PredictionSample& sample, const CandidateSet& set) -> std::optional<RegressorExample> {
        if (!make_training_example(scene, sample, set, settings.model)) return std::nullopt;
        auto ex = make_regressor_example(scene, sample, set, settings.model);
        if (!ex) return std::nullopt;
        const std::pair<std::size_t, std::size_t> s{ex->features.history_steps, ex->future_steps()};
        if (!shape) shape = s;
        if (s != *shape) {
          // One output layer predicts one horizon: scenes at another rate cannot share it.
          ++other_shape;
          return std::nullopt;
        }
        return ex;
      });
  rs.history_steps = shape->first;
  rs.future_steps = shape->second;
  if (other_shape > 0)
    std::cerr << "train: " << other_shape << " samples skipped: their history or horizon has another number of steps than "
              << rs.history_steps << " + " << rs.future_steps << "\n";
  Split<RegressorExample> parts = split_examples(pass, settings.train.val_fraction, settings.train.seed, run.split);
  const pipeline::SampleSpeeds speeds = training_speeds(args, run.params, parts.train);
  record_training_domain(speeds, parts);
  weigh_by_speed_band(speeds, settings.train.speed_balance, parts);

  Regressor model(rs, settings.model, settings.train.seed);
  model.set_trained_setting(ModelSetting::requested(run.params));
  RegressorTrainer trainer(model, settings.train);
  json log = run_log(run, pass.roots, pass.seconds, {"model.", "train.", "regressor."});
  log["method"] = "regressor";
  log["samples_skipped_other_steps"] = other_shape;
  log["history_steps"] = rs.history_steps;
  log["future_steps"] = rs.future_steps;
  log["samples"] =
      "the samples PRIME trains on (feasible candidates and ground truth), so both models see the same data and "
      "the same validation scenes; paths: the first model.max_paths searched reference paths, reachable or not";
  log["loss"] =
      "winner-takes-all: the mode with the smallest ADE takes a smooth-L1 loss on its positions (in m, mean "
      "over valid coordinates, regressor.smooth_l1_beta; epsilon-relaxed: the winner weighs 1 - "
      "regressor.relaxed_wta, the other modes share regressor.relaxed_wta), plus "
      "regressor.classification_weight times the cross-entropy of the probability head towards the winner; "
      "train_loss and val_loss are means per sample";

  const double miss_threshold = MetricSettings::from(run.params).miss_threshold_m;
  const std::string K = std::to_string(rs.modes);
  MethodHooks<RegressorExample> hooks;
  hooks.name = "regressor";
  hooks.parameters = model.parameter_count();
  hooks.train_epoch = [&](const auto& train, std::size_t epoch, const auto& progress) {
    return trainer.train_epoch(train, epoch, progress);
  };
  hooks.validate = [&](const std::vector<RegressorExample>& val) {
    const RegressorTrainer::Validation v = trainer.validate(val, miss_threshold);
    json fields = {{"val_loss", v.loss},
                   {"val_regression_loss", v.regression},
                   {"val_classification_loss", v.classification},
                   {"val_real", metrics_json(val, v.errors, false, rs.modes)},
                   {"val_synthetic", metrics_json(val, v.errors, true, rs.modes)}};
    char line[320];
    std::snprintf(line, sizeof line,
                  "val loss %.4f (regression %.4f, classification %.4f), minADE%s/minFDE%s/MR%s real %s synthetic %s",
                  v.loss, v.regression, v.classification, K.c_str(), K.c_str(), K.c_str(),
                  metrics_text(fields["val_real"], K).c_str(), metrics_text(fields["val_synthetic"], K).c_str());
    return std::make_pair(fields, std::string(line));
  };
  hooks.save_checkpoint = [&](const std::string& path, std::size_t done, const std::string& log_json) {
    trainer.save_checkpoint(path, done, log_json);
  };
  hooks.load_checkpoint = [&](const std::string& path) {
    const RegressorTrainer::Resumed r = trainer.load_checkpoint(path);
    return std::make_pair(r.epochs_done, r.log_json);
  };
  hooks.save_model = [&](const std::string& path, json notes) {
    notes["method"] = "regressor";
    model.save(path, notes.dump());
  };
  return run_training(run, parts, log, hooks, run_start);
}

int train(const ParsedArgs& args) {
  start_torch_program(args);
  // --epochs is a train.epochs shortcut: params_from_args applies it.
  const DistributedConfig dist = distributed_config(args);
  RunContext run(params_from_args(args));
  const std::string method = args.get("method").value_or("prime");
  if (method != "prime" && method != "regressor")
    throw UsageError("--method expects prime or regressor, got '" + method + "'");
  run.settings = EvaluatorSettings::from(run.params);
  run.sample_settings = SampleSettings::from(run.params);
  run.generator = GeneratorSettings::from(run.params);
  run.out_path = args.require("out");
  run.checkpoint_path = run.out_path + ".checkpoint";
  run.log_path = args.get("log").value_or(
      (std::filesystem::path(run.out_path).parent_path() /
       (method == "prime" ? "training_log.json" : "regressor_training_log.json"))
          .string());
  run.quiet = args.has("quiet");
  run.split = fixed_split(args);
  run.resume = args.has("resume");
  run.validate_every = args.get_count("validate-every", 1);
  run.threads = static_cast<int>(args.get_count("threads", 1));
  run.feature_cache_dir = args.get("feature-cache");
  run.init_from = args.get("init-from");
  if (run.init_from && method != "prime")
    throw UsageError("--init-from is for --method prime (the regressor's output layer is sized by its horizon)");
  if (const auto mix = args.get("mix-settings")) {
    if (method != "prime")
      throw UsageError("--mix-settings is for --method prime (the regressor's output layer is sized by one horizon)");
    const std::string own = ModelSetting::requested(run.params).preset_name();
    for (const auto& name : split_list(*mix)) {
      try {
        ParamSet probe = run.params;
        pipeline::apply_setting(probe, name);  // the one place that knows the settings' names
      } catch (const pipeline::InputError& e) {
        throw UsageError(std::string("--mix-settings: ") + e.what());
      }
      if (name == own) throw UsageError("--mix-settings: '" + name + "' is the run's own setting (--setting)");
      if (std::find(run.mix_settings.begin(), run.mix_settings.end(), name) == run.mix_settings.end())
        run.mix_settings.push_back(name);
    }
  }
  if (const auto mb = args.get_number("cache-mb")) run.cache_mb = *mb;
  std::unique_ptr<RankGroup> ranks;
  if (dist.world_size > 1) {
    if (method != "prime")
      throw UsageError("data-parallel training (WORLD_SIZE / --world-size " + std::to_string(dist.world_size) +
                       ") is for --method prime; train the regressor with one rank");
    ranks = connect_ranks(dist);
    run.ranks = ranks.get();
    run.rank = dist.rank;
    run.world_size = dist.world_size;
    if (run.rank != 0) run.quiet = true;  // one progress line: rank 0's
    std::cerr << "train: rank " << dist.rank << " of " << dist.world_size << " (Gloo over " << dist.master_addr << ":"
              << dist.master_port << ")\n";
  }
  run.command = "prime train";
  for (const auto& [name, values] : args.values_)
    for (const auto& v : values) run.command += " --" + name + (name == "resume" || name == "quiet" ? "" : " " + v);
  return method == "prime" ? train_prime(args, run) : train_regressor(args, run);
}

}  // namespace

std::vector<CommandSpec> train_commands() {
  return {{"train",
           "train the learned evaluator (or, with --method regressor, the learning-only baseline) on the candidate sets "
           "of datasets; writes the model, a checkpoint and a JSON log",
           with_params({text("data", "DIR[,DIR...]", "dataset folders (real and synthetic scenes are told apart and split separately)").needed(),
                        text("out", "PATH", "model file to write (after every epoch)").needed(),
                        choice("method", {"prime", "regressor"},
                               "prime (default): PRIME's evaluator; regressor: the learning-only trajectory regressor "
                               "(regressor.* tunables) on the same samples and split"),
                        tunable("epochs", "train.epochs"),
                        flag("resume", "continue from PATH.checkpoint when it exists"),
                        text("log", "PATH",
                             "JSON log of every epoch (default: training_log.json beside --out; regressor_training_log.json "
                             "with --method regressor)"),
                        choice("split", {"train", "val"},
                               "train on the scenes of this list of --split-file, validate every epoch on the other list's "
                               "(scenes in neither are split by train.val_fraction as without --split)"),
                        text("split-file", "PATH", "scene-level split (default samples/splits/shared_data.json)"),
                        count("validate-every", "N", "validate every N epochs and after the last (default 1: every epoch)", 1),
                        count("limit-scenes", "N", "use at most N scenes of each dataset folder"),
                        threads_option("torch threads per rank (default 1: more only pays on otherwise idle cores)"),
                        count("world-size", "N",
                              "data-parallel ranks (default WORLD_SIZE, else 1): every rank runs the same command, trains "
                              "on its share of each batch, gradients are summed over the ranks (Gloo); rank 0 writes",
                              1, 4096),
                        count("rank", "R", "this process's rank in [0, world size) (default RANK, else 0)", 0, 4095),
                        text("master-addr", "HOST", "where rank 0 hosts the rendezvous store (default MASTER_ADDR, else 127.0.0.1)"),
                        count("master-port", "PORT", "its TCP port (default MASTER_PORT, else 29500)", 1, 65535),
                        number("dist-timeout", "S", "seconds to wait for the other ranks (default 600)", 1),
                        number("cache-mb", "MB",
                               "memory budget of the cached candidate sets and features, reused every epoch (default "
                               "8192; the run stops, saying so, before passing it)",
                               1),
                        text("feature-cache", "DIR",
                             "also keep them on disk in DIR, keyed by data, tunables and executable: a rerun, a resume or "
                             "another rank with the same key skips the generator"),
                        text("init-from", "MODEL",
                             "start from this PRIME model's weights instead of a fresh initialisation (fine-tuning; same "
                             "model.* architecture, or one adding the zero-started model.candidate_summary; any setting: e.g. an av1 "
                             "model as the start of an av2 one); the log "
                             "records it; a --resume checkpoint takes precedence"),
                        text("mix-settings", "NAME[,NAME]",
                             "also train on the training scenes' samples at these settings (e.g. av1 beside --setting av2, "
                             "where long windows are few; the network reads sequences of any length); validation, the "
                             "chosen epoch and the setting the model records stay --setting's, and train.tau scales with "
                             "each sample's future steps"),
                        flag("quiet", "no progress bar")}),
           train}};
}

}  // namespace prime::cli
