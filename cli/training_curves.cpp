#include "training_curves.h"

#include "renderer/chart.h"
#include "renderer/svg.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace prime::cli {
namespace {

using json = nlohmann::json;
constexpr double kMissing = std::numeric_limits<double>::quiet_NaN();

[[noreturn]] void bad(const std::string& file, const std::string& field, const std::string& expected) {
  throw std::runtime_error(file + ": " + field + ": expected " + expected);
}

double number_or_missing(const json& e, const char* key, const std::string& file, const std::string& where) {
  if (!e.contains(key) || e[key].is_null()) return kMissing;
  if (!e[key].is_number()) bad(file, where + "." + key, "a number");
  return e[key].get<double>();
}

// A series with no epoch measured draws nothing and is left out of its panel.
bool measured_nowhere(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isnan(x); });
}

json nullable(const std::vector<double>& v) {
  json out = json::array();
  for (double x : v) out.push_back(std::isnan(x) ? json(nullptr) : json(x));
  return out;
}

}  // namespace

TrainingCurve training_curve_from_log(const json& log, const std::string& name, const std::string& file) {
  if (!log.is_object()) bad(file, "(top level)", "a JSON object (a prime train log)");
  if (!log.contains("epochs") || !log["epochs"].is_array()) bad(file, "epochs", "an array of epochs");
  TrainingCurve c;
  c.name = name;
  if (log.contains("model_epoch") && log["model_epoch"].is_number_integer()) c.model_epoch = log["model_epoch"].get<int>();
  for (std::size_t i = 0; i < log["epochs"].size(); ++i) {
    const json& e = log["epochs"][i];
    const std::string where = "epochs[" + std::to_string(i) + "]";
    if (!e.is_object()) bad(file, where, "an object");
    // train.epochs' range bounds what a log can hold (and the plot's x axis).
    if (!e.contains("epoch") || !e["epoch"].is_number_integer() || e["epoch"].get<long long>() < 1 ||
        e["epoch"].get<long long>() > 1000)
      bad(file, where + ".epoch", "a whole number in [1, 1000]");
    const int epoch = e["epoch"].get<int>();
    if (!c.epochs.empty() && epoch <= c.epochs.back()) bad(file, where + ".epoch", "epochs in increasing order");
    c.epochs.push_back(epoch);
    c.train_loss.push_back(number_or_missing(e, "train_loss", file, where));
    c.val_loss.push_back(number_or_missing(e, "val_loss", file, where));
    // The real samples' metrics; a run on synthetic scenes only has the synthetic ones.
    const char* source = nullptr;
    for (const char* key : {"val_real", "val_synthetic"}) {
      if (!e.contains(key) || e[key].is_null()) continue;
      if (!e[key].is_object()) bad(file, where + "." + key, "an object");
      if (!source && e[key].contains("minFDE6")) source = key;
    }
    c.val_minFDE6.push_back(source ? number_or_missing(e[source], "minFDE6", file, where + "." + source) : kMissing);
    c.val_MR6.push_back(source ? number_or_missing(e[source], "MR6", file, where + "." + source) : kMissing);
  }
  if (c.epochs.empty()) bad(file, "epochs", "at least one epoch");
  return c;
}

TrainingCurve read_training_curve(const std::string& file, const std::string& name) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file + ": cannot read");
  json log;
  try {
    log = json::parse(in);
  } catch (const json::exception& e) {
    throw std::runtime_error(file + ": not JSON (" + std::string(e.what()) + ")");
  }
  return training_curve_from_log(log, name, file);
}

std::string training_curves_svg(const std::vector<TrainingCurve>& curves) {
  if (curves.empty()) throw std::invalid_argument("training curves: no run");
  int last = 0;
  for (const auto& c : curves) last = std::max(last, c.epochs.back());
  std::vector<std::string> categories;
  for (int e = 1; e <= last; ++e) categories.push_back(std::to_string(e));
  // Values on the 1..last grid: runs that log fewer epochs (or skip some) leave gaps.
  const auto on_grid = [&](const TrainingCurve& c, const std::vector<double>& v) {
    std::vector<double> out(static_cast<std::size_t>(last), kMissing);
    for (std::size_t i = 0; i < c.epochs.size(); ++i) out[static_cast<std::size_t>(c.epochs[i] - 1)] = v[i];
    return out;
  };
  const bool one = curves.size() == 1;
  // Curves differ in the second decimal: the y axis spans the values, not 0 to the top.
  const auto fit_y = [](render::ChartSpec& chart) {
    double lo = INFINITY, hi = -INFINITY;
    for (const auto& s : chart.series)
      for (double v : s.values)
        if (!std::isnan(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    if (!(hi >= lo)) return;
    const double margin = hi > lo ? 0.15 * (hi - lo) : std::max(0.05 * std::abs(lo), 1e-3);
    chart.y_min = lo - margin;
    chart.y_max = hi + margin;
  };
  std::vector<render::Figure> panels;
  {
    // One run: its training and validation loss. Several: their validation losses (their
    // training losses on top would hide them).
    render::ChartSpec chart;
    chart.title = one ? "Loss per epoch" : "Validation loss";
    chart.x_label = "epoch";
    chart.y_label = "loss";
    chart.categories = categories;
    chart.width_px = 560;
    if (one) {
      chart.series.push_back({"training", render::series_colour(0), on_grid(curves[0], curves[0].train_loss)});
      chart.series.push_back({"validation", render::series_colour(1), on_grid(curves[0], curves[0].val_loss)});
    } else {
      for (std::size_t i = 0; i < curves.size(); ++i)
        chart.series.push_back({curves[i].name, render::series_colour(i), on_grid(curves[i], curves[i].val_loss)});
    }
    chart.series.erase(std::remove_if(chart.series.begin(), chart.series.end(),
                                      [](const render::ChartSeries& s) { return measured_nowhere(s.values); }),
                       chart.series.end());
    fit_y(chart);
    if (!chart.series.empty()) panels.push_back(render::line_chart(chart));
  }
  const struct {
    const char* title;
    const char* y_label;
    std::vector<double> TrainingCurve::*values;
    const char* format;
  } validation[] = {{"Validation minFDE6", "minFDE6 (m)", &TrainingCurve::val_minFDE6, "%.2f"},
                    {"Validation MR6", "MR6", &TrainingCurve::val_MR6, "%.3f"}};
  for (const auto& v : validation) {
    render::ChartSpec chart;
    chart.title = v.title;
    chart.x_label = "epoch";
    chart.y_label = v.y_label;
    chart.y_format = v.format;
    chart.categories = categories;
    chart.width_px = 560;
    for (std::size_t i = 0; i < curves.size(); ++i) {
      std::vector<double> values = on_grid(curves[i], curves[i].*v.values);
      if (measured_nowhere(values)) continue;
      chart.series.push_back({curves[i].name, render::series_colour(i), std::move(values)});
    }
    fit_y(chart);
    if (!chart.series.empty()) panels.push_back(render::line_chart(chart));
  }
  if (panels.empty()) throw std::invalid_argument("training curves: no epoch has a loss or a validation metric");
  return render::render_svg_grid(panels, static_cast<int>(panels.size()));
}

json training_curves_json(const std::vector<TrainingCurve>& curves) {
  json runs = json::array();
  for (const auto& c : curves)
    runs.push_back({{"name", c.name},
                    {"epochs", c.epochs},
                    {"model_epoch", c.model_epoch},
                    {"train_loss", nullable(c.train_loss)},
                    {"val_loss", nullable(c.val_loss)},
                    {"val_minFDE6", nullable(c.val_minFDE6)},
                    {"val_MR6", nullable(c.val_MR6)}});
  return {{"runs", runs}};
}

}  // namespace prime::cli
