#include "figure_builder.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace prime::figures {

namespace {

using render::Rgba;
using render::Stroke;
using render::WorldPoint;

const Rgba kDrivableFill = Rgba::hex(0xf1f1f1);
const Rgba kLaneFill = Rgba::hex(0xe1e1e1);
const Rgba kLaneBoundary = Rgba::hex(0xb2b2b2);
const Rgba kAgentColour = Rgba::hex(0x4682b4);   // steel blue
const Rgba kHistoryColour = Rgba::hex(0xf2b705);  // yellow, dark enough to read on grey
const Rgba kTruthColour = Rgba::hex(0x2ca02c);
const Rgba kPathColour = Rgba::hex(0x555555);
const Rgba kFeasibleColour = Rgba::hex(0x1f5fd6);
const Rgba kSelectedColour = Rgba::hex(0xd62728);
const Rgba kOutline = Rgba::hex(0x333333);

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
  box.stroke = stroke(kOutline, 0.8, 0.8);
  box.stroke->join = render::LineJoin::Miter;
  return box;
}

render::Marker dot(const Vec2& at, Rgba colour, double size_px) {
  render::Marker m;
  m.at = wp(at);
  m.size_px = size_px;
  m.fill = colour;
  m.outline = stroke(kOutline, 0.8);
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
    surface.fill = kLaneFill;
    surface.data = {{"kind", "lane"}, {"lane", id}, {"type", to_string(lane.type)}};
    if (lane.is_intersection) surface.data["intersection"] = "1";
    if (surface.points.size() >= 3) layer.primitives.push_back(std::move(surface));
    for (const auto* side : {&lane.left_boundary, &lane.right_boundary}) {
      render::PolylineShape boundary;
      boundary.points = thinned(*side, spacing);
      boundary.stroke = stroke(kLaneBoundary, 0.8);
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
    shape.fill = kDrivableFill;
    shape.data = {{"kind", "drivable-area"}, {"area", std::to_string(area.id)}};
    if (shape.points.size() >= 3) layer.primitives.push_back(std::move(shape));
  }
}

}  // namespace

const std::vector<std::string>& layer_names() {
  static const std::vector<std::string> names = {"drivable", "map",  "agents", "paths",   "rejected",
                                                 "candidates", "history", "gt", "selected"};
  return names;
}

std::vector<std::string> default_layers() {
  std::vector<std::string> out = layer_names();
  out.erase(std::remove(out.begin(), out.end(), "selected"), out.end());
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
  switch (reason) {
    case RejectReason::None: return kFeasibleColour;
    case RejectReason::OffRoad: return Rgba::hex(0xff7f0e);
    case RejectReason::Obstacle: return Rgba::hex(0x8c564b);
    case RejectReason::Singular: return Rgba::hex(0xe377c2);
    case RejectReason::Reverse: return Rgba::hex(0x7f7f7f);
    case RejectReason::Speed: return Rgba::hex(0xbcbd22);
    case RejectReason::Acceleration: return Rgba::hex(0x9467bd);
    case RejectReason::Curvature: return Rgba::hex(0x17becf);
  }
  return Rgba::hex(0x000000);
}

render::View figure_view(const Scene& scene, const PredictionSample& sample, const CandidateSet* candidates,
                         std::span<const SelectedTrajectory> selected, const FigureOptions& options) {
  if (options.view) {
    const double mpp = options.view->width_m / std::max(options.width_px, 1);
    return render::View::centred(wp(options.view->centre), mpp, options.width_px, options.height_px);
  }
  Region region;
  if (const Track* target = scene.find_track(sample.target_id))
    for (const auto& p : track_points(*target, sample.first_step(), sample.last_step())) region.extend(p);
  if (candidates)
    for (const auto& c : candidates->feasible)
      for (const auto& s : c.states) region.extend(s.position);
  for (const auto& s : selected)
    for (const auto& p : s.positions) region.extend(p);
  if (region.empty()) {
    region.extend(Vec2::Zero());
    if (scene.map && !scene.map->bounds().empty()) {
      region.extend(scene.map->bounds().min);
      region.extend(scene.map->bounds().max);
    }
  }
  Vec2 lo = region.min - Vec2::Constant(options.margin_m), hi = region.max + Vec2::Constant(options.margin_m);
  const Vec2 centre = 0.5 * (lo + hi);
  if (options.metres_per_pixel)
    return render::View::centred(wp(centre), *options.metres_per_pixel, options.width_px, options.height_px);
  const Vec2 half = (0.5 * (hi - lo)).cwiseMax(Vec2::Constant(0.5 * options.min_extent_m));
  return render::View::fit(wp(centre - half), wp(centre + half), options.width_px, options.height_px);
}

render::Figure build_figure(const Scene& scene, const PredictionSample& sample, const CandidateSet* candidates,
                            std::span<const SelectedTrajectory> selected, const FigureOptions& options) {
  const std::vector<std::string> layers = options.layers.empty() ? default_layers() : options.layers;
  for (const auto& name : layers)
    if (!wants(layer_names(), name)) throw std::invalid_argument("unknown figure layer '" + name + "'");
  const Track* target = scene.find_track(sample.target_id);
  if (!target) throw std::invalid_argument("no track '" + sample.target_id + "' in scene " + scene.id);

  render::Figure figure;
  figure.view = figure_view(scene, sample, candidates, selected, options);
  figure.title = options.title;
  figure.scale_bar.visible = options.scale_bar;
  for (const auto& name : layer_names())
    if (wants(layers, name)) figure.layer(name);

  Region region = view_region(figure.view);
  const double spacing = 0.5 * figure.view.metres_per_pixel;
  const std::size_t t0 = sample.t0, first = sample.first_step();
  const Vec2 current = t0 < target->steps() && target->valid[t0] ? target->position[t0]
                       : candidates                             ? candidates->state.position
                                                                : Vec2::Zero();
  // Legend order: the sample, what the generator made, the other agents, why it rejected.
  enum LegendGroup { kSample, kGenerator, kContext, kReasons, kGroups };
  std::vector<render::LegendEntry> legend_groups[kGroups];

  if (scene.map && wants(layers, "drivable")) add_drivable(figure, *scene.map, region, spacing);
  if (scene.map && wants(layers, "map")) add_map(figure, *scene.map, region, spacing);

  if (wants(layers, "agents")) {
    render::Layer& layer = figure.layer("agents");
    std::size_t drawn = 0;
    for (const auto& track : scene.tracks) {
      if (track.id == target->id) continue;
      const Polyline history = track_points(track, first, t0);
      if (history.empty()) continue;
      Bounds b = polyline_bounds(history);
      if (!region.overlaps(b)) continue;
      const render::DataAttributes data = {{"kind", "agent"}, {"agent", track.id}, {"type", to_string(track.type)}};
      if (auto box = footprint(track, t0, kAgentColour, 0.55)) {
        box->data = data;
        layer.primitives.push_back(std::move(*box));
      }
      render::PolylineShape line;
      line.points = thinned(history, spacing);
      line.stroke = stroke(kAgentColour, 2.0, 0.9);
      line.data = data;
      if (line.points.size() >= 2) layer.primitives.push_back(std::move(line));
      if (t0 < track.steps() && track.valid[t0]) {
        render::Marker m = dot(track.position[t0], kAgentColour, 6.0);
        m.data = data;
        layer.primitives.push_back(std::move(m));
      }
      ++drawn;
    }
    if (drawn) legend_groups[kContext].push_back({kAgentColour, render::LegendStyle::Line, "other agents"});
  }

  if (candidates && wants(layers, "paths")) {
    render::Layer& layer = figure.layer("paths");
    for (std::size_t i = 0; i < candidates->references.size(); ++i) {
      Polyline line;
      for (const auto& st : candidates->references[i].reference.stations()) line.push_back(st.position);
      render::PolylineShape path;
      path.points = thinned(line, spacing);
      path.stroke = stroke(kPathColour, 1.2, 0.85);
      path.stroke.dash = {6.0, 4.0};
      path.stroke.cap = render::LineCap::Butt;
      path.data = {{"kind", "reference-path"}, {"path", std::to_string(i)}};
      if (i < candidates->paths.size()) {
        path.data["reachable"] = candidates->paths[i].reachable() ? "1" : "0";
        path.data["feasible"] = std::to_string(candidates->paths[i].feasible);
      }
      if (path.points.size() >= 2) layer.primitives.push_back(std::move(path));
    }
    if (!layer.primitives.empty())
      legend_groups[kGenerator].push_back({kPathColour, render::LegendStyle::DashedLine, "reference paths"});
  }

  if (candidates && wants(layers, "rejected")) {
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
        line.stroke = stroke(reject_colour(reason), 1.0, 0.5);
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

  if (candidates && wants(layers, "candidates")) {
    render::Layer& layer = figure.layer("candidates");
    for (std::size_t i = 0; i < candidates->feasible.size(); ++i) {
      const Candidate& c = candidates->feasible[i];
      render::PolylineShape line;
      line.points = thinned(candidate_line(current, c), spacing);
      line.stroke = stroke(kFeasibleColour, 1.0, 0.35);
      line.data = {{"kind", "candidate"},
                   {"candidate", std::to_string(i)},
                   {"path", std::to_string(c.path)},
                   {"speed", number(c.end_speed)},
                   {"offset", number(c.end_offset)}};
      if (line.points.size() >= 2) layer.primitives.push_back(std::move(line));
    }
    if (!candidates->feasible.empty())
      legend_groups[kGenerator].insert(legend_groups[kGenerator].begin(), {kFeasibleColour, render::LegendStyle::Line,
                                "feasible (" + std::to_string(candidates->feasible.size()) + ")"});
  }

  if (wants(layers, "history")) {
    render::Layer& layer = figure.layer("history");
    const render::DataAttributes data = {{"kind", "target-history"}, {"agent", target->id}};
    if (auto box = footprint(*target, t0, kHistoryColour, 0.6)) {
      box->data = data;
      layer.primitives.push_back(std::move(*box));
    }
    render::PolylineShape line;
    line.points = thinned(track_points(*target, first, t0), spacing);
    line.stroke = stroke(kHistoryColour, 3.0);
    line.data = data;
    if (line.points.size() >= 2) layer.primitives.push_back(std::move(line));
    render::Marker m = dot(current, kHistoryColour, 8.0);
    m.data = {{"kind", "target-position"}, {"agent", target->id}, {"t0", std::to_string(t0)}};
    layer.primitives.push_back(std::move(m));
    legend_groups[kSample].insert(legend_groups[kSample].begin(), {kHistoryColour, render::LegendStyle::Line, "target history"});
  }

  if (wants(layers, "gt")) {
    render::Layer& layer = figure.layer("gt");
    Polyline truth{current};
    const Polyline future = track_points(*target, t0 + 1, sample.last_step());
    truth.insert(truth.end(), future.begin(), future.end());
    render::PolylineShape line;
    line.points = thinned(truth, spacing);
    line.stroke = stroke(kTruthColour, 3.0);
    line.data = {{"kind", "ground-truth"}, {"agent", target->id}};
    if (line.points.size() >= 2) {
      layer.primitives.push_back(std::move(line));
      render::Marker end = dot(truth.back(), kTruthColour, 7.0);
      end.shape = render::MarkerShape::Square;
      end.data = {{"kind", "ground-truth-end"}, {"agent", target->id}};
      layer.primitives.push_back(std::move(end));
      legend_groups[kSample].push_back({kTruthColour, render::LegendStyle::Line, "ground truth"});
    }
  }

  if (wants(layers, "selected") && !selected.empty()) {
    render::Layer& layer = figure.layer("selected");
    double top = 0.0;
    for (const auto& s : selected) top = std::max(top, s.probability);
    for (std::size_t i = 0; i < selected.size(); ++i) {
      const SelectedTrajectory& s = selected[i];
      if (s.positions.empty()) continue;
      // Opacity by probability, relative to the best, so K = 6 stays readable.
      const double opacity = top > 0.0 ? 0.3 + 0.7 * std::clamp(s.probability / top, 0.0, 1.0) : 1.0;
      Polyline points{current};
      points.insert(points.end(), s.positions.begin(), s.positions.end());
      render::PolylineShape line;
      line.points = thinned(points, spacing);
      line.stroke = stroke(kSelectedColour, 2.5, opacity);
      line.data = {{"kind", "selected"}, {"rank", std::to_string(i)}, {"probability", number(s.probability)}};
      render::Marker end = dot(s.positions.back(), kSelectedColour, 6.0);
      end.opacity = opacity;
      end.data = line.data;
      end.data["kind"] = "selected-end";
      if (line.points.size() >= 2) layer.primitives.push_back(std::move(line));
      layer.primitives.push_back(std::move(end));
    }
    legend_groups[kSample].push_back(
        {kSelectedColour, render::LegendStyle::Line, "selected (K=" + std::to_string(selected.size()) + ")"});
  }

  render::Legend legend;
  for (const auto& group : legend_groups) legend.entries.insert(legend.entries.end(), group.begin(), group.end());
  if (options.legend && !legend.entries.empty()) figure.legend = std::move(legend);
  return figure;
}

}  // namespace prime::figures
