#include "figure_builder.h"

#include "renderer/figure_style.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace prime::figures {

namespace {

using render::Rgba;
using render::Stroke;
using render::WorldPoint;

const render::LayerStyle& style_of(const char* layer) { return render::figure_style().layer(layer); }

WorldPoint wp(const Vec2& v) { return {v.x(), v.y()}; }

std::string number(double v, const char* format = "%.3g") {
  char buf[32];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

Stroke stroke(Rgba colour, double width_px, double opacity = 1.0) {
  Stroke s;
  s.color = colour;
  s.width = width_px;
  s.opacity = opacity;
  return s;
}

// World rectangle with a test for "may show up in the figure".
struct Region {
  Vec2 min{1e300, 1e300}, max{-1e300, -1e300};
  void extend(const Vec2& p) {
    if (!p.allFinite()) return;
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  bool empty() const { return min.x() > max.x(); }
  bool overlaps(const Bounds& b) const {
    return !b.empty() && b.min.x() <= max.x() && b.max.x() >= min.x() && b.min.y() <= max.y() && b.max.y() >= min.y();
  }
};

Region view_region(const render::View& v) {
  const WorldPoint a = v.to_world({0.0, static_cast<double>(v.height_px)});
  const WorldPoint b = v.to_world({static_cast<double>(v.width_px), 0.0});
  Region r;
  r.extend({a.x, a.y});
  r.extend({b.x, b.y});
  return r;
}

// Drops vertices closer than `spacing` to the last kept one (ends kept): detail below a
// fraction of a pixel only inflates the SVG and the triangle count.
std::vector<WorldPoint> thinned(const Polyline& line, double spacing) {
  std::vector<WorldPoint> out;
  out.reserve(line.size());
  Vec2 last(1e300, 1e300);
  for (std::size_t i = 0; i < line.size(); ++i) {
    const Vec2& p = line[i];
    if (!p.allFinite()) continue;
    if (out.empty() || i + 1 == line.size() || (p - last).norm() >= spacing) {
      out.push_back(wp(p));
      last = p;
    }
  }
  if (out.size() == 2 && out[0].x == out[1].x && out[0].y == out[1].y) out.pop_back();
  return out;
}

bool wants(const std::vector<std::string>& layers, const std::string& name) {
  return std::find(layers.begin(), layers.end(), name) != layers.end();
}

// Valid positions of a track over [first, last], oldest first.
Polyline track_points(const Track& track, std::size_t first, std::size_t last) {
  Polyline out;
  for (std::size_t k = first; k <= last && k < track.steps(); ++k)
    if (track.valid[k] && track.position[k].allFinite()) out.push_back(track.position[k]);
  return out;
}

// The agent's footprint at step k, when its heading is known: a rectangle of its size
// (or a car's, for vehicles without one).
std::optional<render::PolygonShape> footprint(const Track& track, std::size_t k, Rgba fill, double fill_opacity) {
  if (k >= track.steps() || !track.valid[k] || !track.has_heading) return std::nullopt;
  AgentSize size = track.size.value_or(AgentSize{4.5, 1.9});
  if (!track.size && !is_vehicle(track.type)) return std::nullopt;
  if (!(size.length > 0.1 && size.width > 0.1)) return std::nullopt;
  const double h = track.heading[k];
  const Vec2 c = track.position[k], f(std::cos(h), std::sin(h)), l(-std::sin(h), std::cos(h));
  const Vec2 df = 0.5 * size.length * f, dl = 0.5 * size.width * l;
  if (!c.allFinite() || !std::isfinite(h)) return std::nullopt;
  render::PolygonShape box;
  box.points = {wp(c + df + dl), wp(c - df + dl), wp(c - df - dl), wp(c + df - dl)};
  box.fill = fill;
  box.fill_opacity = fill_opacity;
  box.stroke = stroke(render::figure_style().outline, 0.8, 0.8);
  box.stroke->join = render::LineJoin::Miter;
  return box;
}

render::Marker dot(const Vec2& at, Rgba colour, double size_px) {
  render::Marker m;
  m.at = wp(at);
  m.size_px = size_px;
  m.fill = colour;
  m.outline = stroke(render::figure_style().outline, 0.8);
  return m;
}

Polyline candidate_line(const Vec2& start, const Candidate& c) {
  Polyline line{start};
  for (const auto& s : c.states) line.push_back(s.position);
  return line;
}

void add_map(render::Figure& figure, const LaneMap& map, const Region& region, double spacing) {
  render::Layer& layer = figure.layer("map");
  for (const auto& lane : map.lanes()) {
    Bounds b = polyline_bounds(lane.left_boundary);
    for (const auto& p : lane.right_boundary) b.extend(p);
    for (const auto& p : lane.centerline) b.extend(p);
    if (!region.overlaps(b)) continue;
    const std::string id = std::to_string(lane.id);
    Polyline outline = lane.left_boundary;
    outline.insert(outline.end(), lane.right_boundary.rbegin(), lane.right_boundary.rend());
    render::PolygonShape surface;
    surface.points = thinned(outline, spacing);
    surface.fill = style_of("map").fill.value_or(style_of("map").colour);
    surface.data = {{"kind", "lane"}, {"lane", id}, {"type", to_string(lane.type)}};
    if (lane.is_intersection) surface.data["intersection"] = "1";
    if (surface.points.size() >= 3) layer.primitives.push_back(std::move(surface));
    for (const auto* side : {&lane.left_boundary, &lane.right_boundary}) {
      render::PolylineShape boundary;
      boundary.points = thinned(*side, spacing);
      boundary.stroke = stroke(style_of("map").colour, style_of("map").width_px);
      boundary.data = {{"kind", "lane-boundary"}, {"lane", id}, {"side", side == &lane.left_boundary ? "left" : "right"}};
      if (boundary.points.size() >= 2) layer.primitives.push_back(std::move(boundary));
    }
  }
}

void add_drivable(render::Figure& figure, const LaneMap& map, const Region& region, double spacing) {
  render::Layer& layer = figure.layer("drivable");
  for (const auto& area : map.drivable_areas()) {
    if (!region.overlaps(polyline_bounds(area.boundary))) continue;
    render::PolygonShape shape;
    shape.points = thinned(area.boundary, spacing);
    shape.fill = style_of("drivable").colour;
    shape.fill_opacity = style_of("drivable").fill_opacity;
    shape.data = {{"kind", "drivable-area"}, {"area", std::to_string(area.id)}};
    if (shape.points.size() >= 3) layer.primitives.push_back(std::move(shape));
  }
}


double scaled_text_px(double given, const FigureOptions& o, double per_side, double lo, double hi) {
  if (given > 0.0) return given;
  return std::clamp(std::min(o.width_px, o.height_px) / per_side, lo, hi);
}

// The target's subject: its box and history, the truth and the chosen modes.
Region subject_region(const Scene& scene, const PredictionSample& sample, std::span<const SelectedTrajectory> selected) {
  Region region;
  if (const Track* target = scene.find_track(sample.target_id)) {
    for (const auto& p : track_points(*target, sample.first_step(), sample.last_step())) region.extend(p);
    if (auto box = footprint(*target, sample.t0, Rgba{}, 1.0))
      for (const auto& p : box->points) region.extend({p.x, p.y});
  }
  for (const auto& s : selected)
    for (const auto& p : s.positions) region.extend(p);
  return region;
}

// Fits `region` (with margin) into the pixel rectangle `plot` of the image.
render::View fit_into(Region region, const Scene& scene, const FigureOptions& options, const render::PixelRect& plot) {
  if (region.empty()) {
    region.extend(Vec2::Zero());
    if (scene.map && !scene.map->bounds().empty()) {
      region.extend(scene.map->bounds().min);
      region.extend(scene.map->bounds().max);
    }
  }
  const Vec2 lo = region.min - Vec2::Constant(options.margin_m), hi = region.max + Vec2::Constant(options.margin_m);
  const Vec2 centre = 0.5 * (lo + hi);
  const double plot_w = std::max(plot.width(), 1.0), plot_h = std::max(plot.height(), 1.0);
  double mpp = 0.0;
  if (options.metres_per_pixel) {
    mpp = *options.metres_per_pixel;
  } else {
    const Vec2 half = (0.5 * (hi - lo)).cwiseMax(Vec2::Constant(0.5 * options.min_extent_m));
    mpp = std::max(2.0 * half.x() / plot_w, 2.0 * half.y() / plot_h);
  }
  // The region's centre lands on the plot's centre.
  const double dx_px = 0.5 * (plot.x0 + plot.x1) - 0.5 * options.width_px;
  const double dy_px = 0.5 * (plot.y0 + plot.y1) - 0.5 * options.height_px;
  return render::View::centred({centre.x() - dx_px * mpp, centre.y() + dy_px * mpp}, mpp, options.width_px,
                               options.height_px);
}

struct LegendStrip {
  double right_px = 0.0, bottom_px = 0.0;
};

// The image minus the title band and, when asked, a strip on the right of or below it
// for the legend.
render::PixelRect plot_area(const FigureOptions& options, LegendStrip strip) {
  render::PixelRect plot{0.0, 0.0, static_cast<double>(options.width_px), static_cast<double>(options.height_px)};
  if (!options.title.empty()) {
    render::Figure probe;
    probe.view = render::View::centred({0, 0}, 1.0, options.width_px, options.height_px);
    probe.title = options.title;
    probe.title_px = scaled_text_px(options.title_text_px, options, 60.0, 9.0, 14.0);
    plot.y0 = std::min(render::title_box_px(probe).y1 + 2.0, 0.5 * options.height_px);
  }
  plot.x1 = std::max(plot.x0 + 0.25 * options.width_px, plot.x1 - strip.right_px);
  plot.y1 = std::max(plot.y0 + 0.25 * options.height_px, plot.y1 - strip.bottom_px);
  return plot;
}

std::string probability_text(double p) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%.2f", p);
  return buf;
}

render::View view_for(const Scene& scene, const PredictionSample& sample, std::span<const SelectedTrajectory> selected,
                      const FigureOptions& options, LegendStrip legend_strip) {
  if (options.view) {
    const double mpp = options.view->width_m / std::max(options.width_px, 1);
    return render::View::centred(wp(options.view->centre), mpp, options.width_px, options.height_px);
  }
  return fit_into(subject_region(scene, sample, selected), scene, options, plot_area(options, legend_strip));
}

render::Figure build_in_view(const Scene& scene, const PredictionSample& sample, const CandidateSet* candidates,
                             std::span<const SelectedTrajectory> selected, const FigureOptions& options,
                             std::span<const double> scores, const std::vector<std::string>& layers, const Track& target_track,
                             const render::View& view);

}  // namespace

const std::vector<std::string>& layer_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& l : render::figure_style().layers) out.push_back(l.name);
    return out;
  }();
  return names;
}

std::vector<std::string> default_layers() {
  std::vector<std::string> out;
  for (const auto& l : render::figure_style().layers)
    if (!l.optional && l.name != "selected") out.push_back(l.name);
  return out;
}

std::vector<std::string> parse_layer_list(const std::string& comma_separated) {
  std::vector<std::string> out;
  for (std::size_t p = 0; p <= comma_separated.size();) {
    std::size_t q = comma_separated.find(',', p);
    if (q == std::string::npos) q = comma_separated.size();
    const std::string name = comma_separated.substr(p, q - p);
    p = q + 1;
    if (name.empty()) continue;
    if (!wants(layer_names(), name)) {
      std::string known;
      for (const auto& n : layer_names()) known += (known.empty() ? "" : ", ") + n;
      throw std::invalid_argument("unknown layer '" + name + "' (known: " + known + ")");
    }
    if (!wants(out, name)) out.push_back(name);
  }
  if (out.empty()) throw std::invalid_argument("no layer named in '" + comma_separated + "'");
  return out;
}

Rgba reject_colour(RejectReason reason) {
  if (reason == RejectReason::None) return style_of("candidates").colour;
  const auto& reasons = render::figure_style().reasons;
  const auto it = reasons.find(to_string(reason));
  return it != reasons.end() ? it->second : style_of("rejected").colour;
}

render::View figure_view(const Scene& scene, const PredictionSample& sample, const CandidateSet* candidates,
                         std::span<const SelectedTrajectory> selected, const FigureOptions& options) {
  return view_for(scene, sample, selected, options, {});
}

render::Figure build_figure(const Scene& scene, const PredictionSample& sample, const CandidateSet* candidates,
                            std::span<const SelectedTrajectory> selected, const FigureOptions& options,
                            std::span<const double> scores) {
  const std::vector<std::string> layers = options.layers.empty() ? default_layers() : options.layers;
  for (const auto& name : layers)
    if (!wants(layer_names(), name)) throw std::invalid_argument("unknown figure layer '" + name + "'");
  const Track* target = scene.find_track(sample.target_id);
  if (!target) throw std::invalid_argument("no track '" + sample.target_id + "' in scene " + scene.id);
  const auto build = [&](LegendStrip strip) {
    return build_in_view(scene, sample, candidates, selected, options, scores, layers, *target,
                         view_for(scene, sample, selected, options, strip));
  };
  render::Figure figure = build({});
  const auto clear = [](const render::Figure& f) {
    const auto placement = render::legend_placement(f);
    return !placement || placement->clear;
  };
  // No corner free of the subject: fit the subject again beside, then below, a strip
  // kept for the legend; a figure too small for either goes without its legend rather
  // than hide what it shows.
  if (!options.view && !clear(figure)) {
    const render::PixelRect size = render::legend_size_px(*figure.legend);
    render::Figure beside = build({size.x1 + 24.0, 0.0});
    if (clear(beside)) return beside;
    render::Figure below = build({0.0, size.y1 + 24.0});
    if (clear(below)) return below;
    figure.legend.reset();
  }
  return figure;
}

namespace {

render::Figure build_in_view(const Scene& scene, const PredictionSample& sample, const CandidateSet* candidates,
                             std::span<const SelectedTrajectory> selected, const FigureOptions& options,
                             std::span<const double> scores, const std::vector<std::string>& layers, const Track& target_track,
                             const render::View& view) {
  const Track* target = &target_track;
  render::Figure figure;
  figure.view = view;
  figure.title = options.title;
  figure.title_px = scaled_text_px(options.title_text_px, options, 60.0, 9.0, 14.0);
  figure.scale_bar.visible = options.scale_bar;
  for (const auto& name : layer_names())
    if (wants(layers, name)) figure.layer(name).keep_clear = name == "history" || name == "selected" || name == "gt";

  const double text_px = scaled_text_px(options.legend_text_px, options, 70.0, 8.0, 12.0);
  Region region = view_region(figure.view);
  const double spacing = 0.5 * figure.view.metres_per_pixel;
  const std::size_t t0 = sample.t0, first = sample.first_step();
  const Vec2 current = t0 < target->steps() && target->valid[t0] ? target->position[t0]
                       : candidates                             ? candidates->state.position
                                                                : Vec2::Zero();
  // Legend order: the sample, what the generator made, the other agents, why it rejected,
  // notes.
  enum LegendGroup { kSample, kGenerator, kContext, kReasons, kNotes, kGroups };
  std::vector<render::LegendEntry> legend_groups[kGroups];

  if (scene.map && wants(layers, "drivable")) add_drivable(figure, *scene.map, region, spacing);
  if (scene.map && wants(layers, "map")) add_map(figure, *scene.map, region, spacing);

  if (wants(layers, "agents")) {
    const render::LayerStyle& st = style_of("agents");
    render::Layer& layer = figure.layer("agents");
    std::size_t drawn = 0;
    for (const auto& track : scene.tracks) {
      if (track.id == target->id) continue;
      const Polyline history = track_points(track, first, t0);
      if (history.empty()) continue;
      Bounds b = polyline_bounds(history);
      if (!region.overlaps(b)) continue;
      const render::DataAttributes data = {{"kind", "agent"}, {"agent", track.id}, {"type", to_string(track.type)}};
      if (auto box = footprint(track, t0, st.colour, st.fill_opacity)) {
        box->data = data;
        layer.primitives.push_back(std::move(*box));
      }
      render::PolylineShape line;
      line.points = thinned(history, spacing);
      line.stroke = stroke(st.colour, st.width_px, st.opacity);
      line.data = data;
      if (line.points.size() >= 2) layer.primitives.push_back(std::move(line));
      if (t0 < track.steps() && track.valid[t0]) {
        render::Marker m = dot(track.position[t0], st.colour, st.marker_px);
        m.data = data;
        layer.primitives.push_back(std::move(m));
      }
      ++drawn;
    }
    if (drawn) legend_groups[kContext].push_back({st.colour, render::LegendStyle::Line, st.label});
  }

  if (candidates && wants(layers, "paths")) {
    const render::LayerStyle& st = style_of("paths");
    render::Layer& layer = figure.layer("paths");
    for (std::size_t i = 0; i < candidates->references.size(); ++i) {
      Polyline line;
      for (const auto& station : candidates->references[i].reference.stations()) line.push_back(station.position);
      render::PolylineShape path;
      path.points = thinned(line, spacing);
      path.stroke = stroke(st.colour, st.width_px, st.opacity);
      path.stroke.dash = st.dash;
      path.stroke.cap = render::LineCap::Butt;
      path.data = {{"kind", "reference-path"}, {"path", std::to_string(i)}};
      if (i < candidates->paths.size()) {
        path.data["reachable"] = candidates->paths[i].reachable() ? "1" : "0";
        path.data["feasible"] = std::to_string(candidates->paths[i].feasible);
      }
      if (path.points.size() >= 2) layer.primitives.push_back(std::move(path));
    }
    if (!layer.primitives.empty())
      legend_groups[kGenerator].push_back({st.colour, render::LegendStyle::DashedLine, st.label});
  }

  if (candidates && wants(layers, "rejected")) {
    const render::LayerStyle& st = style_of("rejected");
    render::Layer& layer = figure.layer("rejected");
    for (RejectReason reason : kRejectReasons) {
      std::vector<std::size_t> of_reason;
      for (std::size_t i = 0; i < candidates->rejected.size(); ++i)
        if (candidates->rejected[i].reason == reason) of_reason.push_back(i);
      if (of_reason.empty()) continue;
      const std::size_t shown = std::min(of_reason.size(), std::max<std::size_t>(options.max_rejected_per_reason, 1));
      for (std::size_t k = 0; k < shown; ++k) {
        const std::size_t i = of_reason[k * of_reason.size() / shown];
        const Candidate& c = candidates->rejected[i];
        render::PolylineShape line;
        line.points = thinned(candidate_line(current, c), spacing);
        line.stroke = stroke(reject_colour(reason), st.width_px, st.opacity);
        line.data = {{"kind", "rejected"},
                     {"candidate", std::to_string(i)},
                     {"reason", to_string(reason)},
                     {"step", std::to_string(c.reject_step)},
                     {"path", std::to_string(c.path)}};
        if (line.points.size() >= 2) layer.primitives.push_back(std::move(line));
      }
      std::string label = std::string(to_string(reason)) + " (" + std::to_string(of_reason.size());
      if (shown < of_reason.size()) label += ", " + std::to_string(shown) + " shown";
      legend_groups[kReasons].push_back({reject_colour(reason), render::LegendStyle::Line, label + ")"});
    }
  }

  const bool draw_scores = candidates && wants(layers, "scores") && !scores.empty() &&
                           scores.size() == candidates->feasible.size();
  if (candidates && wants(layers, "candidates") && !draw_scores) {
    const render::LayerStyle& st = style_of("candidates");
    render::Layer& layer = figure.layer("candidates");
    for (std::size_t i = 0; i < candidates->feasible.size(); ++i) {
      const Candidate& c = candidates->feasible[i];
      render::PolylineShape line;
      line.points = thinned(candidate_line(current, c), spacing);
      line.stroke = stroke(st.colour, st.width_px, st.opacity);
      line.data = {{"kind", "candidate"},
                   {"candidate", std::to_string(i)},
                   {"path", std::to_string(c.path)},
                   {"speed", number(c.end_speed)},
                   {"offset", number(c.end_offset)}};
      if (line.points.size() >= 2) layer.primitives.push_back(std::move(line));
    }
    if (!candidates->feasible.empty())
      legend_groups[kGenerator].insert(legend_groups[kGenerator].begin(),
                                       {st.colour, render::LegendStyle::Line,
                                        st.label + " (" + std::to_string(candidates->feasible.size()) + ")"});
  }

  if (draw_scores) {
    // Log scale from the best score down `decades`: softmax scores over hundreds of
    // candidates span orders of magnitude. Best drawn last, on top.
    const render::LayerStyle& st = style_of("scores");
    const render::ScoreColourMap& map = render::figure_style().score_map;
    render::Layer& layer = figure.layer("scores");
    double best = 0.0;
    for (double v : scores)
      if (std::isfinite(v)) best = std::max(best, v);
    std::vector<std::size_t> order(scores.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return scores[a] < scores[b]; });
    for (std::size_t i : order) {
      const double v = scores[i];
      const double t = best > 0.0 && v > 0.0 ? 1.0 + std::log10(v / best) / map.decades : 0.0;
      render::PolylineShape line;
      line.points = thinned(candidate_line(current, candidates->feasible[i]), spacing);
      line.stroke = stroke(map.colour(t), st.width_px, map.opacity(t));
      line.data = {{"kind", "scored-candidate"}, {"candidate", std::to_string(i)}, {"score", number(v, "%.4g")}};
      if (line.points.size() >= 2) layer.primitives.push_back(std::move(line));
    }
    render::LegendEntry bar{map.colour(1.0), render::LegendStyle::ColourBar,
                            "score (" + map.name + ", log: " + number(best * std::pow(10.0, -map.decades), "%.0e") + " .. " +
                                number(best, "%.2g") + ")",
                            {}};
    for (int k = 0; k < 8; ++k) bar.ramp.push_back(map.colour(k / 7.0));
    legend_groups[kGenerator].insert(legend_groups[kGenerator].begin(), bar);
  }

  if (candidates && (wants(layers, "candidates") || draw_scores) && !candidates->feasible.empty()) {
    std::size_t outside = 0;
    for (const auto& c : candidates->feasible)
      for (const auto& state : c.states)
        if (state.position.x() < region.min.x() || state.position.x() > region.max.x() ||
            state.position.y() < region.min.y() || state.position.y() > region.max.y()) {
          ++outside;
          break;
        }
    if (outside)
      legend_groups[kNotes].push_back({Rgba{}, render::LegendStyle::Note,
                                       std::to_string(outside) + " of " + std::to_string(candidates->feasible.size()) +
                                           " feasible leave the view"});
  }

  if (wants(layers, "history")) {
    const render::LayerStyle& st = style_of("history");
    render::Layer& layer = figure.layer("history");
    const render::DataAttributes data = {{"kind", "target-history"}, {"agent", target->id}};
    if (auto box = footprint(*target, t0, st.colour, st.fill_opacity)) {
      box->data = {{"kind", "target-box"}, {"agent", target->id}};
      layer.primitives.push_back(std::move(*box));
    }
    render::PolylineShape line;
    line.points = thinned(track_points(*target, first, t0), spacing);
    line.stroke = stroke(st.colour, st.width_px, st.opacity);
    line.data = data;
    if (line.points.size() >= 2) layer.primitives.push_back(std::move(line));
    render::Marker m = dot(current, st.colour, st.marker_px);
    m.data = {{"kind", "target-position"}, {"agent", target->id}, {"t0", std::to_string(t0)}};
    layer.primitives.push_back(std::move(m));
    legend_groups[kSample].insert(legend_groups[kSample].begin(), {st.colour, render::LegendStyle::Line, st.label});
  }

  if (wants(layers, "selected") && !selected.empty()) {
    const render::LayerStyle& st = style_of("selected");
    render::Layer& layer = figure.layer("selected");
    double top = 0.0;
    for (const auto& s : selected) top = std::max(top, s.probability);
    const double label_px = text_px + 1.0;
    std::vector<render::PixelRect> label_boxes;
    std::vector<render::Primitive> labels;  // after every mode, so that no line crosses a number
    for (std::size_t i = 0; i < selected.size(); ++i) {
      const SelectedTrajectory& s = selected[i];
      if (s.positions.empty()) continue;
      // Opacity by probability, relative to the best, so K = 6 stays readable.
      const double opacity = top > 0.0 ? 0.3 + 0.7 * std::clamp(s.probability / top, 0.0, 1.0) : 1.0;
      Polyline points{current};
      points.insert(points.end(), s.positions.begin(), s.positions.end());
      render::PolylineShape line;
      line.points = thinned(points, spacing);
      line.stroke = stroke(st.colour, st.width_px, opacity * st.opacity);
      line.data = {{"kind", "selected"}, {"rank", std::to_string(i)}, {"probability", number(s.probability)}};
      render::Marker end = dot(s.positions.back(), st.colour, st.marker_px);
      end.opacity = opacity;
      end.data = line.data;
      end.data["kind"] = "selected-end";
      if (line.points.size() >= 2) layer.primitives.push_back(std::move(line));
      layer.primitives.push_back(std::move(end));
      if (!options.probabilities) continue;
      // Beside the end point, moved down a line while it would overprint an earlier label.
      render::TextLabel label;
      label.text = probability_text(s.probability);
      label.size_px = label_px;
      label.color = st.colour;
      const render::PixelPoint at = figure.view.to_pixel(wp(s.positions.back()));
      render::PixelPoint pos{at.x + 0.5 * st.marker_px + 2.0, at.y - 0.5 * st.marker_px - 1.0};
      const double w = render::text_width_px(label.text, label_px);
      for (int attempt = 0; attempt < 8; ++attempt) {
        const render::PixelRect box{pos.x, pos.y - 0.8 * label_px, pos.x + w, pos.y + 0.25 * label_px};
        if (std::none_of(label_boxes.begin(), label_boxes.end(), [&](const auto& b) { return b.overlaps(box); })) break;
        pos.y += 1.1 * label_px;
      }
      label_boxes.push_back({pos.x, pos.y - 0.8 * label_px, pos.x + w, pos.y + 0.25 * label_px});
      // A paper patch under the digits keeps them legible over a fan of candidates.
      const render::PixelRect& b = label_boxes.back();
      render::PolygonShape patch;
      patch.points = {figure.view.to_world({b.x0 - 1.5, b.y0 - 1.0}), figure.view.to_world({b.x1 + 1.5, b.y0 - 1.0}),
                      figure.view.to_world({b.x1 + 1.5, b.y1 + 1.0}), figure.view.to_world({b.x0 - 1.5, b.y1 + 1.0})};
      patch.fill = Rgba::hex(0xffffff);
      patch.fill_opacity = 0.92;
      patch.data = {{"kind", "probability-patch"}, {"rank", std::to_string(i)}};
      labels.push_back(std::move(patch));
      label.at = figure.view.to_world(pos);
      label.data = {{"kind", "probability"}, {"rank", std::to_string(i)}};
      labels.push_back(std::move(label));
    }
    for (auto& l : labels) layer.primitives.push_back(std::move(l));
    legend_groups[kSample].push_back({st.colour, render::LegendStyle::Line,
                                      "selected (K=" + std::to_string(selected.size()) +
                                          (options.probabilities ? ", p at end)" : ")")});
  }

  if (wants(layers, "gt")) {
    const render::LayerStyle& st = style_of("gt");
    render::Layer& layer = figure.layer("gt");
    Polyline truth{current};  // from the target's own place at t0
    const Polyline future = track_points(*target, t0 + 1, sample.last_step());
    truth.insert(truth.end(), future.begin(), future.end());
    render::PolylineShape line;
    line.points = thinned(truth, spacing);
    line.stroke = stroke(st.colour, st.width_px, st.opacity);
    line.data = {{"kind", "ground-truth"}, {"agent", target->id}};
    if (!future.empty()) {
      if (line.points.size() < 2) line.points = {wp(truth.front()), wp(truth.back())};  // a car that barely moves
      layer.primitives.push_back(std::move(line));
      render::Marker end = dot(truth.back(), st.colour, st.marker_px);
      end.shape = render::MarkerShape::Square;
      end.outline = stroke(st.marker_outline.value_or(render::figure_style().outline), 1.5);
      end.outline->join = render::LineJoin::Miter;
      end.data = {{"kind", "ground-truth-end"}, {"agent", target->id}};
      layer.primitives.push_back(std::move(end));
      legend_groups[kSample].push_back({st.colour, render::LegendStyle::Line, st.label});
    }
  }

  render::Legend legend;
  legend.text_px = text_px;
  legend.auto_place = true;
  for (const auto& group : legend_groups) legend.entries.insert(legend.entries.end(), group.begin(), group.end());
  if (options.legend && !legend.entries.empty()) figure.legend = std::move(legend);
  return figure;
}

}  // namespace

}  // namespace prime::figures
