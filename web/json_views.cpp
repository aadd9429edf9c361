#include "web/json_views.h"

#include "io/candidate_json.h"
#include "renderer/figure_builder.h"
#include "scene/resample.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>

namespace prime::web {

using nlohmann::json;

double r3(double v) { return std::round(v * 1e3) / 1e3; }

namespace {

json points_json(const Polyline& line) {
  json out = json::array();
  for (const Vec2& p : line) out.push_back({r3(p.x()), r3(p.y())});
  return out;
}

std::size_t steps_of(double seconds) {
  return std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(seconds / kBenchmarkStep)));
}

std::string seconds_text(double s) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.1f s", s);
  return buffer;
}

std::string number_text(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", v);
  return buffer;
}

}  // namespace

json sampling_json(const Scene& grid, const ParamSet& params) {
  const SampleSettings settings = SampleSettings::from(params);
  const SampleSelection selection = select_samples(grid, settings);
  const std::size_t history = steps_of(settings.history_s), future = steps_of(settings.future_s);
  const std::size_t n = grid.num_steps;
  json out{{"dt", kBenchmarkStep}, {"num_steps", n}, {"history_steps", history}, {"future_steps", future}};
  // The scene's own bounds on t0 (what resolve_sample accepts), then each vehicle's.
  const bool fits = history + future <= n;
  out["t0_range"] = fits ? json{{"min", history - 1}, {"max", n - future - 1}} : json(nullptr);
  json targets = json::array();
  if (fits) {
    for (const Track& track : grid.tracks) {
      if (!is_vehicle(track.type)) continue;
      long first = -1, last = -1;
      for (std::size_t t0 = history - 1; t0 + future < n; ++t0) {
        const std::size_t last_needed = grid.has_ground_truth ? t0 + future : t0;
        const bool ok = settings.require_full_window ? track.valid_over(t0 + 1 - history, last_needed)
                                                     : track.valid[t0] && track.valid[last_needed];
        if (!ok) continue;
        if (first < 0) first = static_cast<long>(t0);
        last = static_cast<long>(t0);
      }
      if (first >= 0) targets.push_back({{"id", track.id}, {"t0_min", first}, {"t0_max", last}});
    }
  }
  out["targets"] = targets;
  json samples = json::array();
  for (const auto& s : selection.samples)
    samples.push_back({{"target", s.target_id}, {"t0", s.t0}, {"history_steps", s.history_steps},
                       {"future_steps", s.future_steps}, {"origin", to_string(s.origin)}});
  out["samples"] = samples;
  out["usable"] = !selection.samples.empty();
  std::string hint;
  const double duration = n > 0 ? static_cast<double>(n) * kBenchmarkStep : 0.0;
  if (!fits) {
    // history + future steps must fit into n: t0 = history - 1 and t0 + future <= n - 1.
    const double history_max = n > future ? static_cast<double>(n - future) * kBenchmarkStep : 0.0;
    const double future_max = n > history ? static_cast<double>(n - history) * kBenchmarkStep : 0.0;
    hint = "this scene holds " + std::to_string(n) + " steps (" + seconds_text(duration) +
           ") on the 10 Hz grid, fewer than a sample needs: sample.history_s + sample.future_s = " +
           seconds_text(settings.history_s + settings.future_s) + " (" + std::to_string(history) + " + " +
           std::to_string(future) + " steps). Lower sample.history_s to at most " + seconds_text(history_max) +
           " or sample.future_s to at most " + seconds_text(future_max) + ".";
    if (history_max < kBenchmarkStep && future_max < kBenchmarkStep) hint = "this scene holds " + std::to_string(n) +
        " steps (" + seconds_text(duration) + "): too short for any sample (lower both sample.history_s and sample.future_s)";
  } else if (selection.samples.empty()) {
    std::vector<std::string> ways;
    if (selection.skipped_incomplete && settings.require_full_window)
      ways.push_back(std::to_string(selection.skipped_incomplete) +
                     " windows miss observed steps: turn sample.require_full_window off or lower sample.history_s / sample.future_s");
    if (selection.skipped_static)
      ways.push_back(std::to_string(selection.skipped_static) + " windows move less than sample.min_displacement_m (" +
                     number_text(settings.min_displacement_m) + " m): lower it");
    if (selection.skipped_off_grid) ways.push_back("the scene is not on the 10 Hz grid");
    if (ways.empty()) ways.push_back("no vehicle is observed at any t0 of the window: pick a target and t0 by hand");
    hint = "no sample with these settings: ";
    for (std::size_t i = 0; i < ways.size(); ++i) hint += (i ? "; " : "") + ways[i];
  }
  out["hint"] = hint.empty() ? json(nullptr) : json(hint);
  return out;
}

json scene_document(const Scene& raw, const Scene& grid, const ParamSet& params) {
  json lanes = json::array();
  for (const auto& lane : raw.map->lanes()) {
    lanes.push_back({{"id", lane.id},
                     {"type", to_string(lane.type)},
                     {"intersection", lane.is_intersection},
                     {"centerline", points_json(lane.centerline)},
                     {"left", points_json(lane.left_boundary)},
                     {"right", points_json(lane.right_boundary)},
                     {"successors", lane.successors},
                     {"predecessors", lane.predecessors}});
  }
  json areas = json::array();
  for (const auto& area : raw.map->drivable_areas())
    areas.push_back({{"id", area.id}, {"boundary", points_json(area.boundary)}});
  json tracks = json::array();
  for (const auto& track : raw.tracks) {
    json x = json::array(), y = json::array(), heading = json::array(), valid = json::array();
    for (std::size_t k = 0; k < track.steps(); ++k) {
      const bool ok = track.valid[k] != 0;
      valid.push_back(ok ? 1 : 0);
      x.push_back(ok ? json(r3(track.position[k].x())) : json(nullptr));
      y.push_back(ok ? json(r3(track.position[k].y())) : json(nullptr));
      heading.push_back(ok && track.has_heading ? json(std::round(track.heading[k] * 1e4) / 1e4) : json(nullptr));
    }
    json item{{"id", track.id}, {"type", to_string(track.type)}, {"category", track.category},
              {"role", to_string(track.role)}, {"vehicle", is_vehicle(track.type)},
              {"x", x}, {"y", y}, {"heading", heading}, {"valid", valid}};
    if (track.size) item["size"] = {{"length", track.size->length}, {"width", track.size->width}};
    tracks.push_back(std::move(item));
  }
  const Bounds b = raw.map->bounds();
  json sampling = sampling_json(grid, params);
  json out{{"id", raw.id},
           {"format", to_string(raw.source.format)},
           {"dt", raw.dt},
           {"num_steps", raw.num_steps},
           {"duration_s", raw.duration_s()},
           {"observed_steps", raw.observed_steps},
           {"metadata", raw.metadata},
           {"warnings", raw.warnings},
           {"bounds", b.empty() ? json(nullptr) : json{r3(b.min.x()), r3(b.min.y()), r3(b.max.x()), r3(b.max.y())}},
           {"map", {{"lanes", lanes}, {"drivable_areas", areas}}},
           {"tracks", tracks},
           {"samples", sampling["samples"]},
           {"sampling", sampling}};
  out["focal_track_id"] = raw.focal_track_id ? json(*raw.focal_track_id) : json(nullptr);
  return out;
}

const std::vector<StateColumn> kStateColumns = {
    {"t", 1.0 / 1024}, {"x", 1.0 / 1024}, {"y", 1.0 / 1024}, {"heading", 1.0 / 131072}, {"v", 1.0 / 1024},
    {"a", 1.0 / 1024}, {"kappa", 1.0 / 131072}, {"s", 1.0 / 1024}, {"d", 1.0 / 1024}};

namespace {

double state_field(const TrajectoryState& st, std::size_t column) {
  switch (column) {
    case 0: return st.t;
    case 1: return st.position.x();
    case 2: return st.position.y();
    case 3: return st.heading;
    case 4: return st.speed;
    case 5: return st.accel;
    case 6: return st.kappa;
    case 7: return st.s;
    default: return st.d;
  }
}

void append_number(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  out.append(buffer, end);
}

void append_base64(std::string& out, const std::vector<std::uint8_t>& bytes) {
  static const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3) {
    const std::uint32_t v = (bytes[i] << 16) | (bytes[i + 1] << 8) | bytes[i + 2];
    out += alphabet[(v >> 18) & 63];
    out += alphabet[(v >> 12) & 63];
    out += alphabet[(v >> 6) & 63];
    out += alphabet[v & 63];
  }
  if (i + 1 == bytes.size()) {
    const std::uint32_t v = bytes[i] << 16;
    out += alphabet[(v >> 18) & 63];
    out += alphabet[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == bytes.size()) {
    const std::uint32_t v = (bytes[i] << 16) | (bytes[i + 1] << 8);
    out += alphabet[(v >> 18) & 63];
    out += alphabet[(v >> 12) & 63];
    out += alphabet[(v >> 6) & 63];
    out += '=';
  }
}

}  // namespace

std::vector<std::size_t> all_state_columns() {
  std::vector<std::size_t> out(kStateColumns.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = i;
  return out;
}

std::optional<std::size_t> state_column_index(const std::string& name) {
  for (std::size_t i = 0; i < kStateColumns.size(); ++i)
    if (name == kStateColumns[i].name) return i;
  return std::nullopt;
}

json state_columns_json(const std::vector<std::size_t>& columns) {
  json fields = json::array(), quantum = json::object();
  for (std::size_t i : columns) {
    const auto& c = kStateColumns.at(i);
    fields.push_back(c.name);
    quantum[c.name] = c.quantum;
  }
  return {{"encoding", "float32-le byte-planes base64"}, {"fields", fields}, {"quantum", quantum}};
}

std::string state_columns_text(const std::vector<Candidate>& candidates, const std::vector<std::size_t>& columns) {
  std::size_t total = 0;
  std::string out = "{\"steps\":[";
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (k) out += ',';
    out += std::to_string(candidates[k].states.size());
    total += candidates[k].states.size();
  }
  out += "],\"columns\":{";
  std::vector<std::uint8_t> planes(total * 4);
  bool first = true;
  for (std::size_t column : columns) {
    const double q = kStateColumns.at(column).quantum;
    std::size_t i = 0;
    for (const Candidate& c : candidates)
      for (const TrajectoryState& st : c.states) {
        const double v = state_field(st, column);
        const float f = std::isfinite(v) ? static_cast<float>(std::round(v / q) * q) : std::nanf("");
        std::uint32_t bits = 0;
        std::memcpy(&bits, &f, 4);
        for (int b = 0; b < 4; ++b) planes[b * total + i] = static_cast<std::uint8_t>(bits >> (8 * b));
        ++i;
      }
    if (!first) out += ',';
    first = false;
    out += '"';
    out += kStateColumns[column].name;
    out += "\":\"";
    append_base64(out, planes);
    out += '"';
  }
  out += "}}";
  return out;
}

std::string candidates_text(const std::vector<Candidate>& candidates, bool with_states, StateEncoding encoding) {
  const bool inline_states = with_states && encoding == StateEncoding::Json;
  std::string out = "[";
  out.reserve(inline_states ? candidates.size() * 2600 : candidates.size() * 120);
  const auto column = [&](const char* name, const Candidate& c, auto&& value, double scale) {
    out += '"';
    out += name;
    out += "\":[";
    for (std::size_t i = 0; i < c.states.size(); ++i) {
      if (i) out += ',';
      append_number(out, std::round(value(c.states[i]) * scale) / scale);
    }
    out += ']';
  };
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const Candidate& c = candidates[k];
    if (k) out += ',';
    std::string head = io::candidate_json(c, false).dump();
    if (!inline_states) {
      out += head;
      continue;
    }
    head.pop_back();  // the closing brace: the states go inside
    out += head;
    out += ",\"states\":{";
    column("t", c, [](const TrajectoryState& st) { return st.t; }, 1e3);
    out += ',';
    column("x", c, [](const TrajectoryState& st) { return st.position.x(); }, 1e3);
    out += ',';
    column("y", c, [](const TrajectoryState& st) { return st.position.y(); }, 1e3);
    out += ',';
    column("heading", c, [](const TrajectoryState& st) { return st.heading; }, 1e5);
    out += ',';
    column("v", c, [](const TrajectoryState& st) { return st.speed; }, 1e3);
    out += ',';
    column("a", c, [](const TrajectoryState& st) { return st.accel; }, 1e3);
    out += ',';
    column("kappa", c, [](const TrajectoryState& st) { return st.kappa; }, 1e5);
    out += ',';
    column("s", c, [](const TrajectoryState& st) { return st.s; }, 1e3);
    out += ',';
    column("d", c, [](const TrajectoryState& st) { return st.d; }, 1e3);
    out += "}}";
  }
  out += ']';
  return out;
}

json changed_params_json(const ParamSet& params) {
  json out = json::object();
  for (const auto& spec : params.specs())
    if (!params.is_default(spec.name)) out[spec.name] = params.get(spec.name);
  return out;
}

json metrics_json(const SampleMetrics& m) {
  json out{{"k_used", m.k_used}, {"best", m.best}, {"minADE", m.min_ade}, {"minFDE", m.min_fde}, {"MR", m.miss ? 1 : 0}};
  if (m.p_min_ade) out["p_minADE"] = *m.p_min_ade;
  if (m.p_min_fde) out["p_minFDE"] = *m.p_min_fde;
  if (m.brier_min_fde) out["brier_minFDE"] = *m.brier_min_fde;
  return out;
}

json reasons_json() {
  json reasons = json::array();
  for (RejectReason r : kRejectReasons) {
    const render::Rgba c = figures::reject_colour(r);
    char colour[8];
    std::snprintf(colour, sizeof colour, "#%02x%02x%02x", c.r, c.g, c.b);
    reasons.push_back({{"name", to_string(r)}, {"colour", colour}, {"environmental", is_environmental(r)}});
  }
  return reasons;
}

}  // namespace prime::web
