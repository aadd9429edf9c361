// prime render: one sample as a paper-style figure (PNG or SVG), or several samples as a
// captioned grid. Runs the generator when a candidate layer is asked for.
#include "baselines/baselines.h"
#include "commands.h"
#include "evaluator/evaluator.h"
#include "evaluator/settings.h"
#include "model_args.h"
#include "generator/candidates.h"
#include "generator/coverage.h"
#include "metrics/forecast_metrics.h"
#include "param_args.h"
#include "pipeline/failure_scan.h"
#include "renderer/figure_builder.h"
#include "renderer/png_renderer.h"
#include "renderer/svg.h"
#include "scene_args.h"

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <tuple>

namespace prime::cli {

namespace {

enum class OutputFormat { Png, Svg };

OutputFormat output_format(const std::string& path) {
  const auto ends_with = [&](const std::string& suffix) {
    return path.size() >= suffix.size() && path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (ends_with(".png") || ends_with(".PNG")) return OutputFormat::Png;
  if (ends_with(".svg") || ends_with(".SVG")) return OutputFormat::Svg;
  throw UsageError("--out must end in .png or .svg, got '" + path + "'");
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> out;
  for (std::size_t p = 0; p <= text.size();) {
    std::size_t q = text.find(separator, p);
    if (q == std::string::npos) q = text.size();
    if (q > p) out.push_back(text.substr(p, q - p));
    p = q + 1;
  }
  return out;
}

figures::FigureOptions figure_options(const ParsedArgs& args, std::pair<int, int> size) {
  figures::FigureOptions options;
  options.width_px = size.first;
  options.height_px = size.second;
  options.layers = figures::default_layers();
  if (const auto layers = args.get("layers")) {
    try {
      options.layers = figures::parse_layer_list(*layers);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--layers: ") + e.what());
    }
  }
  if (const auto view = args.get("view"); view && *view != "auto") {
    const std::vector<double> parts = *args.get_numbers("view");  // three, checked by its declaration
    figures::ExplicitView v;
    v.centre = Vec2(parts[0], parts[1]);
    v.width_m = parts[2];
    if (!(v.width_m > 0.0)) throw UsageError("--view: the width must be positive");
    options.view = v;
  }
  if (const auto mpp = args.get_number("mpp")) {
    options.metres_per_pixel = *mpp;
    if (!(*options.metres_per_pixel > 0.0)) throw UsageError("--mpp must be positive");
  }
  options.legend = !args.has("no-legend");
  options.probabilities = !args.has("no-probs");
  return options;
}

bool needs_candidates(const std::vector<std::string>& layers) {
  for (const auto& l : layers)
    if (l == "paths" || l == "candidates" || l == "rejected") return true;
  return false;
}

bool wants_selected(const std::vector<std::string>& layers) {
  return std::find(layers.begin(), layers.end(), "selected") != layers.end();
}

// Layers only the evaluator can fill.
bool wants_model(const std::vector<std::string>& layers) {
  return wants_selected(layers) || std::find(layers.begin(), layers.end(), "scores") != layers.end();
}

// The evaluator's K choices as the figure builder draws them, and its score of every
// feasible candidate (the scores layer).
struct ModelChoice {
  std::vector<figures::SelectedTrajectory> selected;
  std::vector<double> scores;
};

ModelChoice model_choice(const Evaluator& model, const Scene& scene, const PredictionSample& sample,
                         const CandidateSet& set, const ParamSet& params) {
  ModelChoice out;
  if (set.feasible.empty()) return out;
  const Prediction p = model.predict(scene, sample, set, PredictSettings::from(params));
  for (const auto& t : p.trajectories) {
    figures::SelectedTrajectory s;
    for (const auto& st : t.candidate.states) s.positions.push_back(st.position);
    s.probability = t.probability;
    out.selected.push_back(std::move(s));
  }
  out.scores = p.scores;
  return out;
}

std::vector<figures::SelectedTrajectory> selected_trajectories(const Evaluator& model, const Scene& scene,
                                                               const PredictionSample& sample, const CandidateSet& set,
                                                               const ParamSet& params) {
  return model_choice(model, scene, sample, set, params).selected;
}

struct Tile {
  render::Figure figure;
  std::string scene_id;
};

Tile tile_for(const Scene& scene, const PredictionSample& sample, const ParamSet& params,
              const figures::FigureOptions& base, const std::string& title, const Evaluator* model) {
  figures::FigureOptions options = base;
  options.title = title;
  if (needs_candidates(options.layers) || model) {
    const CandidateSet set = generate_candidates(scene, sample, GeneratorSettings::from(params));
    if (!set.failure.empty()) std::cerr << "warning: " << scene.id << ": no candidates: " << set.failure << "\n";
    const ModelChoice choice = model ? model_choice(*model, scene, sample, set, params) : ModelChoice{};
    return {figures::build_figure(scene, sample, &set, choice.selected, options, choice.scores), scene.id};
  }
  return {figures::build_figure(scene, sample, nullptr, {}, options), scene.id};
}

Tile build_tile(const io::DatasetIndex& index, const std::string& scene_id, const ParsedArgs& args,
                const ParamSet& params, const figures::FigureOptions& base, bool single, const Evaluator* model) {
  const Scene scene = pipeline::load_sample_scene(find_scene(index, scene_id));
  const PredictionSample sample = sample_from_args(scene, SampleSettings::from(params), single ? args.get("target") : std::nullopt,
                                                single ? args.get_count("t0") : std::nullopt);
  const std::string title =
      single ? scene.id + "  target " + sample.target_id + "  t0 " + std::to_string(sample.t0) : scene.id;
  return tile_for(scene, sample, params, base, title, model);
}

// Two views of one sample side by side: "modes" puts the candidate set beside the K
// selected modes; "ranker" puts PRIME's K beside the lane-following ranker's K.
std::vector<Tile> comparison_tiles(const Scene& scene, const PredictionSample& sample, const ParamSet& params,
                                   const figures::FigureOptions& base, const Evaluator& model, const std::string& what) {
  const CandidateSet set = generate_candidates(scene, sample, GeneratorSettings::from(params));
  const std::string head = scene.id + "  " + sample.target_id + "  ";
  const auto prime_k = selected_trajectories(model, scene, sample, set, params);
  auto without = [](std::vector<std::string> layers, const std::vector<std::string>& drop) {
    for (const auto& d : drop) layers.erase(std::remove(layers.begin(), layers.end(), d), layers.end());
    return layers;
  };
  figures::FigureOptions left = base, right = base;
  std::vector<figures::SelectedTrajectory> left_k = prime_k, right_k;
  if (what == "modes") {
    left.layers = without(base.layers, {"selected"});
    left.title = head + "candidate set: " + std::to_string(set.feasible.size()) + " feasible";
    right.layers = without(base.layers, {"candidates", "rejected", "paths"});
    if (!wants_selected(right.layers)) right.layers.push_back("selected");
    right.title = head + "PRIME, K selected: " + std::to_string(prime_k.size()) + " of " + std::to_string(set.feasible.size());
    right_k = prime_k;
    left_k.clear();
  } else if (what == "ranker") {
    left.layers = without(base.layers, {"candidates", "rejected"});
    right.layers = left.layers;
    for (auto* o : {&left, &right})
      if (!wants_selected(o->layers)) o->layers.push_back("selected");
    const PredictSettings predict = PredictSettings::from(params);
    // The two sides share candidates, K and NMS radius; only the scoring differs.
    char shared[64];
    std::snprintf(shared, sizeof shared, "  (K=%zu, NMS %.3g m)", static_cast<std::size_t>(predict.k), predict.nms_threshold_m);
    left.title = head + "scored by PRIME's learned evaluator" + shared;
    right.title = head + "scored by lane-following ranker" + shared;
    const RankedCandidates ranked = rank_by_lane_following(set, predict.k, predict.nms_threshold_m);
    for (std::size_t i = 0; i < ranked.chosen.size(); ++i) {
      figures::SelectedTrajectory t;
      for (const auto& st : set.feasible[ranked.chosen[i]].states) t.positions.push_back(st.position);
      t.probability = ranked.probabilities[i];
      right_k.push_back(std::move(t));
    }
  } else {
    throw UsageError("--compare expects modes, ranker or params, got '" + what + "'");
  }
  return {{figures::build_figure(scene, sample, &set, left_k, left), scene.id},
          {figures::build_figure(scene, sample, &set, right_k, right), scene.id}};
}

// Why a sample was missed, for its caption. The oracle within the miss threshold: the
// set held a good candidate and the evaluator ranked it out ("evaluator miss"). Otherwise
// the generator never produced one; when a rejected candidate ended within the threshold
// of the truth, the check that rejected the nearest such is the reason.
std::string miss_stage(const CandidateSet& set, const Polyline& truth, std::optional<double> oracle_fde,
                       double miss_threshold_m) {
  if (oracle_fde && *oracle_fde <= miss_threshold_m) return "evaluator miss";
  if (truth.empty()) return "generator miss";
  const Vec2 end = truth.back();
  const Candidate* nearest = nullptr;
  double nearest_m = miss_threshold_m;
  for (const auto& c : set.rejected)
    if (!c.states.empty())
      if (const double d = (c.states.back().position - end).norm(); d <= nearest_m) {
        nearest_m = d;
        nearest = &c;
      }
  return nearest ? std::string("generator miss: ") + to_string(nearest->reason) : "generator miss: none sampled near";
}

// One sample under two parameter sets, side by side (--compare params --against ...):
// each side runs the generator and the evaluator with its own set, and each caption
// states the values in which the sets differ.
std::vector<Tile> parameter_comparison_tiles(const Scene& scene, const PredictionSample& sample, const ParamSet& a,
                                             const std::string& against, const figures::FigureOptions& base,
                                             const Evaluator& model) {
  ParamSet b = a;
  for (const auto& assignment : split(against, ',')) {
    try {
      b.set_from_assignment(assignment);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--against: ") + e.what());
    }
  }
  std::string left_diff, right_diff;
  for (const auto& spec : a.specs()) {
    if (a.get(spec.name) == b.get(spec.name)) continue;
    char one[160];
    std::snprintf(one, sizeof one, "%s%s=%g", left_diff.empty() ? "" : ", ", spec.name.c_str(), a.get(spec.name));
    left_diff += one;
    std::snprintf(one, sizeof one, "%s%s=%g", right_diff.empty() ? "" : ", ", spec.name.c_str(), b.get(spec.name));
    right_diff += one;
  }
  if (left_diff.empty()) throw UsageError("--against " + against + " changes no parameter: both sides would be the same");
  std::vector<Tile> tiles;
  for (const auto& [params, diff, name] : {std::tuple<const ParamSet*, std::string, const char*>{&a, left_diff, "A"}, {&b, right_diff, "B"}}) {
    const CandidateSet set = generate_candidates(scene, sample, GeneratorSettings::from(*params));
    const ModelChoice choice = model_choice(model, scene, sample, set, *params);
    figures::FigureOptions options = base;
    options.title = scene.id + "  " + sample.target_id + "  " + name + ": " + diff;
    tiles.push_back({figures::build_figure(scene, sample, &set, choice.selected, options, choice.scores), scene.id});
  }
  return tiles;
}

// The paper's failure-case figure: the pipeline's failure scan over the selected samples
// (default metric minFDE6), those above the threshold (the miss threshold for distances,
// 0 for MR and fallback) worst first, and the first `count` become tiles captioned with
// scene id, value, the oracle's FDE and which stage missed.
std::vector<Tile> failure_tiles(const io::DatasetIndex& index, const pipeline::SampleFilter& filter, const ParamSet& params,
                                const figures::FigureOptions& base, const Evaluator& model, std::size_t count,
                                const std::string& metric_name) {
  const pipeline::RunSettings settings = pipeline::RunSettings::from(params);
  const pipeline::FailureMetric& metric = pipeline::find_failure_metric(metric_name);
  const pipeline::MethodSet prime({"prime"}, pipeline::MethodModels{&model});
  std::size_t scanned = 0, above = 0;
  const double threshold =
      metric.kind == pipeline::FailureMetric::Ade || metric.kind == pipeline::FailureMetric::Fde ? settings.metrics.miss_threshold_m : 0.0;
  pipeline::FailureScanHooks hooks;
  hooks.on_sample = [&](const pipeline::FailureRow* row) {
    above += row && row->value > threshold;
    if (++scanned % 100 == 0) std::cerr << "render: " << scanned << " samples scanned, " << above << " failures so far\n";
  };
  const pipeline::FailureScan scan = pipeline::scan_failures(index, filter, settings, metric, &prime.at("prime"), hooks);
  std::vector<Tile> tiles;
  for (const pipeline::FailureRow& row : scan.rows) {
    if (tiles.size() >= count || !(row.value > threshold)) break;
    const Scene scene = pipeline::load_sample_scene(find_scene(index, row.scene));
    const PredictionSample sample = pipeline::resolve_sample(scene, settings.samples, row.target, row.t0);
    // Could the candidate set have done it? The oracle's FDE and the stage that missed.
    const CandidateSet set = generate_candidates(scene, sample, settings.generator);
    const auto gt = ground_truth(scene, sample);
    const auto best = oracle(set, scene, sample, settings.metrics.miss_threshold_m);
    const std::optional<double> oracle_fde = best ? std::optional(best->fde) : std::nullopt;
    char caption[96];
    if (oracle_fde)
      std::snprintf(caption, sizeof caption, "  %s %.2f  oracle %.2f m", metric.name.c_str(), row.value, *oracle_fde);
    else
      std::snprintf(caption, sizeof caption, "  %s %.2f", metric.name.c_str(), row.value);
    const std::string why = gt ? "  " + miss_stage(set, *gt, oracle_fde, settings.metrics.miss_threshold_m) : "";
    tiles.push_back(tile_for(scene, sample, params, base, scene.id + caption + why, &model));
  }
  return tiles;
}

void write_bytes(const std::string& path, const char* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error("cannot write " + path);
  out.write(data, static_cast<std::streamsize>(size));
  if (!out) throw std::runtime_error("failed writing " + path);
}

int render(const ParsedArgs& args) {
  const auto start = std::chrono::steady_clock::now();
  const ParamSet params = params_from_args(args);
  const std::string out_path = args.require("out");
  const OutputFormat format = output_format(out_path);
  const int level = static_cast<int>(args.get_count("png-level", render::kDefaultPngLevel));

  const bool grid = args.has("grid");
  std::vector<std::string> scene_ids;
  int columns = 1, rows = 1;
  if (grid) {
    if (args.has("scene") || args.has("target") || args.has("t0"))
      throw UsageError("--grid draws each scene's default sample: give --scenes a,b,c instead of --scene/--target/--t0");
    std::tie(columns, rows) = *args.get_extent("grid");
    if (!args.has("failures") && !args.has("scenes") && !args.has("split"))
      throw UsageError("--grid needs either --scenes a,b,c or --failures");
    if (!args.has("failures")) scene_ids = filter_from_args(args).scenes;
    if (!args.has("failures") && scene_ids.empty()) throw UsageError("--scenes names no scene");
    if (scene_ids.size() > static_cast<std::size_t>(columns * rows))
      throw UsageError("--scenes names " + std::to_string(scene_ids.size()) + " scenes for a " + args.require("grid") +
                       " grid of " + std::to_string(columns * rows) + " tiles");
  } else {
    for (const char* o : {"scenes", "failures", "split", "limit", "shard", "metric"})
      if (args.has(o)) throw UsageError(std::string("--") + o + " goes with --grid; for one figure give --scene");
    scene_ids = {args.require("scene")};
  }
  const auto size = args.get_extent("size").value_or(grid ? std::pair(512, 512) : std::pair(1024, 1024));
  if (static_cast<long>(size.first) * columns > render::kMaxFigureSidePx ||
      static_cast<long>(size.second) * rows > render::kMaxFigureSidePx)
    throw UsageError("--grid " + std::to_string(columns) + "x" + std::to_string(rows) + " of --size " +
                     std::to_string(size.first) + "x" + std::to_string(size.second) + " exceeds " +
                     std::to_string(render::kMaxFigureSidePx) + " px on a side");
  figures::FigureOptions options = figure_options(args, size);
  // The evaluator is loaded when its layer is drawn or a model is named; a missing or
  // incompatible model file fails here, before any scene is loaded.
  std::optional<Evaluator> model;
  if (args.has("compare") && grid) throw UsageError("--compare draws one sample: leave out --grid");
  // Without --layers the default model is loaded too, so that the first figure shows
  // what PRIME predicted; only when that file is absent does it fall back to the
  // candidates alone.
  const bool model_needed = args.has("model") || wants_model(options.layers) || args.has("failures") || args.has("compare");
  const std::string model_path = resolve_model_path(args.get("model"), params);
  if (model_needed || (!args.has("layers") && std::filesystem::exists(model_path))) {
    start_torch_program(args);
    model.emplace(load_model_for(model_path, params));
    // With a model and no explicit layer list, its K choices are drawn too.
    if (!args.has("layers") && !wants_selected(options.layers)) options.layers.push_back("selected");
  } else if (!args.has("layers")) {
    std::cerr << "render: no model at " << model_path << ": drawing the candidates without the selected modes\n";
  }

  const io::DatasetIndex index = index_or_fail(args.require("data"));
  std::vector<render::Figure> figures;
  std::size_t primitives = 0;
  std::vector<Tile> tiles;
  if (args.has("failures")) {
    const std::string metric = args.get("metric").value_or("minFDE6");
    tiles = failure_tiles(index, filter_from_args(args), params, options, *model, static_cast<std::size_t>(columns * rows), metric);
    if (tiles.empty()) throw std::runtime_error("no sample above the threshold of " + metric + ": nothing to draw");
  }
  if (args.has("compare")) {
    const Scene scene = pipeline::load_sample_scene(find_scene(index, scene_ids.front()));
    const PredictionSample sample = sample_from_args(scene, SampleSettings::from(params), args.get("target"), args.get_count("t0"));
    if (*args.get("compare") == "params") {
      if (!args.has("against")) throw UsageError("--compare params needs --against NAME=VALUE[,NAME=VALUE...]");
      tiles = parameter_comparison_tiles(scene, sample, params, args.require("against"), options, *model);
    } else {
      if (args.has("against")) throw UsageError("--against goes with --compare params");
      tiles = comparison_tiles(scene, sample, params, options, *model, *args.get("compare"));
    }
    scene_ids.clear();
    columns = 2;
  }
  for (const auto& id : scene_ids) tiles.push_back(build_tile(index, id, args, params, options, !grid, model ? &*model : nullptr));
  for (Tile& tile : tiles) {
    primitives += tile.figure.primitive_count();
    figures.push_back(std::move(tile.figure));
  }

  int width = size.first, height = size.second;
  if (format == OutputFormat::Svg) {
    const std::string svg = figures.size() > 1 ? render::render_svg_grid(figures, columns) : render::render_svg(figures[0]);
    write_bytes(out_path, svg.data(), svg.size());
  } else {
    render::PngRenderer renderer;
    const render::RgbaImage image =
        figures.size() > 1 ? renderer.render_grid_rgba(figures, columns) : renderer.render_rgba(figures[0]);
    const std::vector<std::uint8_t> png = render::encode_png(image, level);
    write_bytes(out_path, reinterpret_cast<const char*>(png.data()), png.size());
  }
  if (figures.size() > 1) {
    width *= columns;
    height *= static_cast<int>((figures.size() + static_cast<std::size_t>(columns) - 1) / static_cast<std::size_t>(columns));
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::printf("wrote %s (%dx%d, %zu figure%s, %zu primitives, %.0f ms)\n", out_path.c_str(), width, height,
              figures.size(), figures.size() == 1 ? "" : "s", primitives, ms);
  return 0;
}

}  // namespace

std::vector<CommandSpec> render_commands() {
  return {{"render",
           "draw one sample (or a grid of scenes) as a paper-style figure: PNG or SVG",
           with_params(with_selection({text("data", "DIR", "dataset folder"),
                        text("scene", "ID", "scene to draw"),
                        text("target", "ID", "target track (default: the scene's first sample)"),
                        count("t0", "STEP", "current step index (default: the sample's)"),
                        text("layers", "LIST",
                             "comma-separated, from: drivable,map,agents,paths,rejected,candidates,scores,history,"
                             "selected,gt (default: all but scores; selected when a model is loaded, which the "
                             "default model is)"),
                        text("out", "FILE", "output file; .png or .svg chooses the format").needed(),
                        extent("size", "image size in pixels (default 1024x1024; per tile with --grid: 512x512)", render::kMaxFigureSidePx),
                        numbers("view", "auto|cx,cy,w", "fit the target's region (default) or centre and width in metres", -kUnbounded,
                                kUnbounded, 3, {"auto"}),
                        number("mpp", "M", "with the fitted view: fixed metres per pixel, so figures compare", 0),
                        extent("grid", "several scenes as one image, C columns by R rows, captioned", 16, "CxR"),
                        choice("compare", {"modes", "ranker", "params"},
                               "one sample twice, side by side: candidate set vs selected modes, PRIME vs the ranker, or "
                               "two parameter sets (--against), each caption stating where they differ"),
                        text("against", "NAME=VALUE,...", "with --compare params: the second set, the first changed by these"),
                        flag("failures", "with --grid: the worst selected samples (minFDE6 above the miss threshold), worst first; without it --scenes/--split name the tiles"),
                        text("metric", "NAME", "with --failures: minFDE6 (default), minADE6, MR6, minFDE1, oracleFDE, fallback..."),
                        count("png-level", "0-9", "PNG compression level (default 1: fast)", 0, 9),
                        flag("no-legend", "leave out the legend"),
                        flag("no-probs", "leave out the selected modes' probabilities at their end points"),
                        text("model", "FILE", "learned evaluator for the selected layer (default samples/model/prime.pt)"),
                        threads_option("torch threads for the evaluator (default 1)")})),
           render}};
}

}  // namespace prime::cli
