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
#include "renderer/figure_builder.h"
#include "renderer/png_renderer.h"
#include "renderer/svg.h"
#include "scene_args.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>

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

double parse_double(const std::string& text, const std::string& option) {
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(v))
    throw UsageError(option + " expects a number, got '" + text + "'");
  return v;
}

int parse_int(const std::string& text, const std::string& option) {
  int v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || ptr != text.data() + text.size())
    throw UsageError(option + " expects a whole number, got '" + text + "'");
  return v;
}

// "WxH" with both sides in [1, limit].
std::pair<int, int> parse_extent(const std::string& text, const std::string& option, int limit) {
  const auto x = text.find('x');
  if (x == std::string::npos) throw UsageError(option + " expects WxH, e.g. 1024x768, got '" + text + "'");
  const int w = parse_int(text.substr(0, x), option), h = parse_int(text.substr(x + 1), option);
  if (w < 1 || h < 1 || w > limit || h > limit)
    throw UsageError(option + " " + text + ": each side must lie in 1.." + std::to_string(limit));
  return {w, h};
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
    const auto parts = split(*view, ',');
    if (parts.size() != 3) throw UsageError("--view expects auto or cx,cy,w (metres), got '" + *view + "'");
    figures::ExplicitView v;
    v.centre = Vec2(parse_double(parts[0], "--view"), parse_double(parts[1], "--view"));
    v.width_m = parse_double(parts[2], "--view");
    if (!(v.width_m > 0.0)) throw UsageError("--view: the width must be positive");
    options.view = v;
  }
  if (const auto mpp = args.get("mpp")) {
    options.metres_per_pixel = parse_double(*mpp, "--mpp");
    if (!(*options.metres_per_pixel > 0.0)) throw UsageError("--mpp must be positive");
  }
  options.legend = !args.has("no-legend");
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

// The evaluator's K choices as the figure builder draws them.
std::vector<figures::SelectedTrajectory> selected_trajectories(const Evaluator& model, const Scene& scene,
                                                               const PredictionSample& sample, const CandidateSet& set,
                                                               const ParamSet& params) {
  std::vector<figures::SelectedTrajectory> selected;
  if (set.feasible.empty()) return selected;
  const Prediction p = model.predict(scene, sample, set, PredictSettings::from(params));
  for (const auto& t : p.trajectories) {
    figures::SelectedTrajectory s;
    for (const auto& st : t.candidate.states) s.positions.push_back(st.position);
    s.probability = t.probability;
    selected.push_back(std::move(s));
  }
  return selected;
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
    const auto selected = model ? selected_trajectories(*model, scene, sample, set, params)
                                : std::vector<figures::SelectedTrajectory>{};
    return {figures::build_figure(scene, sample, &set, selected, options), scene.id};
  }
  return {figures::build_figure(scene, sample, nullptr, {}, options), scene.id};
}

Tile build_tile(const io::DatasetIndex& index, const std::string& scene_id, const ParsedArgs& args,
                const ParamSet& params, const figures::FigureOptions& base, bool single, const Evaluator* model) {
  const Scene scene = io::load_scene(find_scene(index, scene_id));
  const PredictionSample sample = choose_sample(scene, SampleSettings::from(params), single ? args.get("target") : std::nullopt,
                                                single ? args.get("t0") : std::nullopt);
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
    left.title = head + "candidate set";
    right.layers = without(base.layers, {"candidates", "rejected", "paths"});
    if (!wants_selected(right.layers)) right.layers.push_back("selected");
    right.title = head + "PRIME, K selected";
    right_k = prime_k;
    left_k.clear();
  } else if (what == "ranker") {
    left.layers = without(base.layers, {"candidates", "rejected"});
    right.layers = left.layers;
    for (auto* o : {&left, &right})
      if (!wants_selected(o->layers)) o->layers.push_back("selected");
    left.title = head + "PRIME";
    right.title = head + "lane-following ranker";
    const PredictSettings predict = PredictSettings::from(params);
    const RankedCandidates ranked = rank_by_lane_following(set, predict.k, predict.nms_threshold_m);
    for (std::size_t i = 0; i < ranked.chosen.size(); ++i) {
      figures::SelectedTrajectory t;
      for (const auto& st : set.feasible[ranked.chosen[i]].states) t.positions.push_back(st.position);
      t.probability = ranked.probabilities[i];
      right_k.push_back(std::move(t));
    }
  } else {
    throw UsageError("--compare expects modes or ranker, got '" + what + "'");
  }
  return {{figures::build_figure(scene, sample, &set, left_k, left), scene.id},
          {figures::build_figure(scene, sample, &set, right_k, right), scene.id}};
}

// The paper's failure-case figure: every sample of the dataset is predicted, those whose
// minFDE6 exceeds the miss threshold are sorted worst first, and the first `count` become
// tiles captioned with scene id and minFDE6.
std::vector<Tile> failure_tiles(const io::DatasetIndex& index, const ParamSet& params, const figures::FigureOptions& base,
                                const Evaluator& model, std::size_t count, std::size_t limit) {
  struct Failure {
    double fde;
    std::size_t scene;
    PredictionSample sample;
  };
  const SampleSettings sample_settings = SampleSettings::from(params);
  const GeneratorSettings generator = GeneratorSettings::from(params);
  const PredictSettings predict = PredictSettings::from(params);
  const MetricSettings metrics = MetricSettings::from(params);
  std::vector<Scene> scenes;
  std::vector<Failure> failures;
  std::size_t seen = 0;
  for (const auto& entry : index.scenes) {
    if (seen >= limit) break;
    scenes.push_back(io::load_scene(entry));
    const Scene& scene = scenes.back();
    for (const auto& sample : select_samples(scene, sample_settings).samples) {
      if (seen++ >= limit) break;
      const CandidateSet set = generate_candidates(scene, sample, generator);
      if (set.feasible.empty()) continue;
      const auto gt = ground_truth(scene, sample);
      if (!gt) continue;
      Forecast forecast;
      for (const auto& t : model.predict(scene, sample, set, predict).trajectories) {
        forecast.trajectories.push_back(positions_at_steps(t.candidate, sample.future_steps, scene.dt));
        forecast.probabilities.push_back(t.probability);
      }
      const SampleMetrics m = forecast_metrics(forecast, *gt, predict.k, metrics);
      if (m.miss) failures.push_back({m.min_fde, scenes.size() - 1, sample});
    }
    std::cerr << "render: " << seen << " samples scanned, " << failures.size() << " failures so far\n";
  }
  std::stable_sort(failures.begin(), failures.end(), [](const Failure& a, const Failure& b) { return a.fde > b.fde; });
  if (failures.size() > count) failures.resize(count);
  std::vector<Tile> tiles;
  for (const Failure& f : failures) {
    char caption[64];
    std::snprintf(caption, sizeof caption, "  minFDE6 %.2f m", f.fde);
    tiles.push_back(tile_for(scenes[f.scene], f.sample, params, base, scenes[f.scene].id + caption, &model));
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
  const int level = args.get("png-level") ? parse_int(*args.get("png-level"), "--png-level") : render::kDefaultPngLevel;
  if (level < 0 || level > 9) throw UsageError("--png-level must lie in 0..9");

  const bool grid = args.has("grid");
  std::vector<std::string> scene_ids;
  int columns = 1, rows = 1;
  if (grid) {
    if (args.has("scene") || args.has("target") || args.has("t0"))
      throw UsageError("--grid draws each scene's default sample: give --scenes a,b,c instead of --scene/--target/--t0");
    std::tie(columns, rows) = parse_extent(args.require("grid"), "--grid", 16);
    if (args.has("failures") == args.has("scenes")) throw UsageError("--grid needs either --scenes a,b,c or --failures");
    if (!args.has("failures")) scene_ids = split(args.require("scenes"), ',');
    if (!args.has("failures") && scene_ids.empty()) throw UsageError("--scenes names no scene");
    if (scene_ids.size() > static_cast<std::size_t>(columns * rows))
      throw UsageError("--scenes names " + std::to_string(scene_ids.size()) + " scenes for a " + args.require("grid") +
                       " grid of " + std::to_string(columns * rows) + " tiles");
  } else {
    if (args.has("scenes") || args.has("failures"))
      throw UsageError("--scenes and --failures go with --grid; for one figure give --scene");
    scene_ids = {args.require("scene")};
  }
  const auto size = parse_extent(args.get("size").value_or(grid ? "512x512" : "1024x1024"), "--size",
                                 render::kMaxFigureSidePx);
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
  if (args.has("model") || wants_selected(options.layers) || args.has("failures") || args.has("compare")) {
    start_torch_program(args);
    model.emplace(load_model_for(resolve_model_path(args.get("model"), params), params));
    // With a model and no explicit layer list, its K choices are drawn too.
    if (!args.has("layers") && !wants_selected(options.layers)) options.layers.push_back("selected");
  }

  const io::DatasetIndex index = index_or_fail(args.require("data"));
  std::vector<render::Figure> figures;
  std::size_t primitives = 0;
  std::vector<Tile> tiles;
  if (args.has("failures")) {
    const std::size_t limit = args.get("limit") ? std::stoul(*args.get("limit")) : SIZE_MAX;
    tiles = failure_tiles(index, params, options, *model, static_cast<std::size_t>(columns * rows), limit);
    if (tiles.empty()) throw std::runtime_error("no sample misses (minFDE6 above the miss threshold): nothing to draw");
  }
  if (args.has("compare")) {
    const Scene scene = io::load_scene(find_scene(index, scene_ids.front()));
    const PredictionSample sample = choose_sample(scene, SampleSettings::from(params), args.get("target"), args.get("t0"));
    tiles = comparison_tiles(scene, sample, params, options, *model, *args.get("compare"));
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
           with_params({{"data", "DIR", "dataset folder"},
                        {"scene", "ID", "scene to draw"},
                        {"target", "ID", "target track (default: the scene's first sample)"},
                        {"t0", "STEP", "current step index (default: the sample's)"},
                        {"layers", "LIST",
                         "comma-separated: drivable,map,agents,paths,rejected,candidates,history,gt "
                         "(default: all of them)"},
                        {"out", "FILE", "output file; .png or .svg chooses the format"},
                        {"size", "WxH", "image size in pixels (default 1024x1024; per tile with --grid: 512x512)"},
                        {"view", "auto|cx,cy,w", "fit the target's region (default) or centre and width in metres"},
                        {"mpp", "M", "with the fitted view: fixed metres per pixel, so figures compare"},
                        {"grid", "CxR", "several scenes as one image, C columns by R rows, captioned"},
                        {"scenes", "A,B,...", "with --grid: the scenes, each at its default sample"},
                        {"compare", "modes|ranker", "one sample twice, side by side: candidate set vs selected modes, or PRIME vs the ranker"},
                        {"failures", "", "with --grid: the worst samples of the dataset (minFDE6 above the miss threshold), worst first"},
                        {"limit", "N", "with --failures: scan at most N samples"},
                        {"png-level", "0-9", "PNG compression level (default 1: fast)"},
                        {"no-legend", "", "leave out the legend"},
                        {"model", "FILE", "learned evaluator for the selected layer (default samples/model/prime.pt)"},
                        {"threads", "N", "torch threads for the evaluator (default 1)"}}),
           render}};
}

}  // namespace prime::cli
