#pragma once
// Figures of one prediction sample in the style of the PRIME paper's qualitative results:
// grey map, steel-blue agents, yellow target history, thin blue feasible candidates (or
// coloured by the evaluator's score), rejected candidates coloured by the check they
// failed, dashed reference paths, the K selected trajectories in red with their
// probabilities, and the ground truth in green on top. Colours, widths and order come
// from the one style table (renderer/figure_style.h, static/figure_style.json).
//
// The fitted view frames the figure's subject (the target's box and history, the truth,
// the selected modes); candidates may run out of it, and the legend says how many do.
// The legend goes where it covers none of the subject (see render::legend_placement);
// when no corner is free, the view is fitted again beside a strip kept for the legend.
#include "generator/candidates.h"
#include "renderer/figure.h"
#include "scene/samples.h"
#include "scene/scene.h"

#include <optional>
#include <span>
#include <string>
#include <vector>

namespace prime::figures {

// One trajectory chosen by an evaluator, positions at t0 + dt, t0 + 2 dt, ...
struct SelectedTrajectory {
  std::vector<Vec2> positions;
  double probability = 0.0;
};

// Layer names in drawing order (bottom first), from the style table: drivable, map,
// agents, paths, rejected, candidates, scores, history, selected, gt.
const std::vector<std::string>& layer_names();
// Every layer except "selected" (front ends add it whenever an evaluator is loaded) and
// the optional "scores" (feasible candidates coloured by the evaluator's score, drawn
// instead of "candidates" when both are asked for).
std::vector<std::string> default_layers();
// "map,history,gt": std::invalid_argument naming an unknown layer and listing the known.
std::vector<std::string> parse_layer_list(const std::string& comma_separated);

// The colour each rejection reason is drawn in (and shown with in the legend).
render::Rgba reject_colour(RejectReason reason);

struct ExplicitView {
  Vec2 centre = Vec2::Zero();
  double width_m = 100.0;  // the scale follows: width_m / width_px metres per pixel
};

struct FigureOptions {
  std::vector<std::string> layers;  // empty: default_layers(); order does not matter
  int width_px = 1024, height_px = 1024;
  std::optional<ExplicitView> view;  // otherwise fitted to the target's region
  // With the fitted view: keep this scale (centred on the region) so figures of different
  // samples compare at a glance.
  std::optional<double> metres_per_pixel;
  double margin_m = 8.0;        // around history, ground truth, candidates and selections
  double min_extent_m = 30.0;   // a parked target still shows its surroundings
  bool legend = true;
  bool scale_bar = true;
  bool probabilities = true;  // each selected mode's probability at its end point
  std::string title;
  // Legend and title text sizes in pixels; 0: scaled with the figure (a 512-pixel tile
  // gets smaller text than a 1024-pixel figure).
  double legend_text_px = 0.0, title_text_px = 0.0;
  // Rejected sets reach thousands of candidates: draw at most this many per reason,
  // spread evenly over the set; the legend gives the full count.
  std::size_t max_rejected_per_reason = 250;
};

// The region auto-fit frames: the target's box and history, the ground truth and the
// selected trajectories, with margin, below the title.
render::View figure_view(const Scene& scene, const PredictionSample& sample, const CandidateSet* candidates,
                         std::span<const SelectedTrajectory> selected, const FigureOptions& options);

// Layers that need `candidates` (paths, candidates, rejected) stay empty without them, as
// do "selected" without selections and "scores" without `scores` (one per
// candidates->feasible, e.g. Prediction::scores). Throws std::invalid_argument for
// unknown layer names or a target that is not in the scene.
render::Figure build_figure(const Scene& scene, const PredictionSample& sample, const CandidateSet* candidates,
                            std::span<const SelectedTrajectory> selected, const FigureOptions& options,
                            std::span<const double> scores = {});

}  // namespace prime::figures
