#include "io/av2_writer.h"

#include "io/csv_table.h"
#include "io/parquet/parquet_writer.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <stdexcept>

namespace prime::io {

std::string format_av2_number(double value) {
  if (!std::isfinite(value)) throw std::invalid_argument("format_av2_number: not a finite number");
  value += 0.0;  // -0.0 becomes 0.0
  char buf[64];
  // Fixed notation, shortest digits that round-trip; Python adds ".0" to integral values.
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::fixed);
  if (ec != std::errc()) {
    const auto [end2, ec2] = std::to_chars(buf, buf + sizeof buf, value);
    if (ec2 != std::errc()) throw std::runtime_error("format_av2_number: cannot format");
    return std::string(buf, end2);
  }
  std::string text(buf, end);
  if (text.find('.') == std::string::npos) text += ".0";
  return text;
}

namespace {

std::string centimetres(double v) { return format_av2_number(std::round(v * 100.0) / 100.0); }

std::string points_json(const Polyline& line) {
  std::string out = "[";
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (i) out += ", ";
    out += "{\"x\": " + centimetres(line[i].x()) + ", \"y\": " + centimetres(line[i].y()) + ", \"z\": 0.0}";
  }
  return out + "]";
}

std::string ids_json(const std::vector<LaneId>& ids) {
  std::string out = "[";
  for (std::size_t i = 0; i < ids.size(); ++i) out += (i ? ", " : "") + std::to_string(ids[i]);
  return out + "]";
}

std::string lane_type_name(LaneType t) {
  switch (t) {
    case LaneType::Bike: return "BIKE";
    case LaneType::Bus: return "BUS";
    default: return "VEHICLE";
  }
}

// Objects of the archive as {"key": value} pairs; written with keys in the string order
// Python's sort_keys gives.
std::string object_json(std::vector<std::pair<std::string, std::string>> members) {
  std::sort(members.begin(), members.end());
  std::string out = "{";
  for (std::size_t i = 0; i < members.size(); ++i)
    out += (i ? ", \"" : "\"") + members[i].first + "\": " + members[i].second;
  return out + "}";
}

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

}  // namespace

std::string av2_map_json(const synth::RoadNetwork& network) {
  std::vector<std::pair<std::string, std::string>> areas, lanes, crossings;
  for (const auto& area : network.drivable_areas)
    areas.push_back({std::to_string(area.id),
                     object_json({{"area_boundary", points_json(area.boundary)}, {"id", std::to_string(area.id)}})});
  for (const auto& lane : network.lanes) {
    const LaneSegment& s = lane.segment;
    auto neighbour = [](const std::optional<LaneNeighbour>& n) { return n ? std::to_string(n->id) : std::string("null"); };
    lanes.push_back({std::to_string(s.id),
                     object_json({{"centerline", points_json(s.centerline)},
                                  {"id", std::to_string(s.id)},
                                  {"is_intersection", s.is_intersection ? "true" : "false"},
                                  {"lane_type", quoted(lane_type_name(s.type))},
                                  {"left_lane_boundary", points_json(s.left_boundary)},
                                  {"left_lane_mark_type", quoted(lane.left_mark)},
                                  {"left_neighbor_id", neighbour(s.left_neighbour)},
                                  {"predecessors", ids_json(s.predecessors)},
                                  {"right_lane_boundary", points_json(s.right_boundary)},
                                  {"right_lane_mark_type", quoted(lane.right_mark)},
                                  {"right_neighbor_id", neighbour(s.right_neighbour)},
                                  {"successors", ids_json(s.successors)}})});
  }
  for (const auto& c : network.crossings)
    crossings.push_back({std::to_string(c.id), object_json({{"edge1", points_json(c.edge1)},
                                                            {"edge2", points_json(c.edge2)},
                                                            {"id", std::to_string(c.id)}})});
  return object_json({{"drivable_areas", object_json(areas)},
                      {"lane_segments", object_json(lanes)},
                      {"pedestrian_crossings", object_json(crossings)}});
}

std::string av2_scenario_csv(const Scene& scene, const Av2ScenarioHeader& header) {
  const std::int64_t end_ns =
      header.start_timestamp_ns +
      static_cast<std::int64_t>(std::llround(scene.dt * 1e9)) * static_cast<std::int64_t>(scene.num_steps - 1);
  const std::string tail = "," + header.scenario_id + "," + std::to_string(header.start_timestamp_ns) + "," +
                           std::to_string(end_ns) + "," + std::to_string(scene.num_steps) + "," +
                           scene.focal_track_id.value_or("") + "," + header.city + "," + header.map_id + "," +
                           header.slice_id + "\n";
  std::vector<const Track*> tracks;
  for (const auto& t : scene.tracks) tracks.push_back(&t);
  std::sort(tracks.begin(), tracks.end(), [](const Track* a, const Track* b) { return a->id < b->id; });
  std::string out =
      "observed,track_id,object_type,object_category,timestep,position_x,position_y,heading,velocity_x,velocity_y,"
      "scenario_id,start_timestamp,end_timestamp,num_timestamps,focal_track_id,city,map_id,slice_id\n";
  for (const Track* t : tracks) {
    const int category = static_cast<int>(t->role);  // Fragment 0 .. Focal 3, as AV2 numbers them
    const std::string head = "," + t->id + "," + t->category + "," + std::to_string(category) + ",";
    for (std::size_t k = 0; k < t->steps(); ++k) {
      if (!t->valid[k]) continue;
      out += k < scene.observed_steps ? "True" : "False";
      out += head + std::to_string(k) + "," + format_av2_number(t->position[k].x()) + "," +
             format_av2_number(t->position[k].y()) + "," + format_av2_number(t->heading[k]) + "," +
             format_av2_number(t->velocity[k].x()) + "," + format_av2_number(t->velocity[k].y()) + tail;
    }
  }
  return out;
}

std::string synth_scene_meta_json(const synth::SynthScene& s) {
  nlohmann::ordered_json meta;
  meta["generator"] = "prime synth";
  meta["generator_version"] = synth::kGeneratorVersion;
  meta["seed"] = s.seed;
  meta["index"] = s.index;
  meta["scenario_id"] = s.scenario_id;
  meta["road"] = synth::to_string(s.road);
  meta["focal_track_id"] = s.scene.focal_track_id.value_or("");
  meta["focal_maneuver"] = synth::to_string(s.focal_maneuver);
  meta["focal_as_planned"] = s.focal_as_planned;
  nlohmann::ordered_json maneuvers = nlohmann::ordered_json::object();
  for (const auto& [id, m] : s.maneuvers) maneuvers[id] = m;
  meta["maneuvers"] = maneuvers;
  nlohmann::ordered_json defects = nlohmann::ordered_json::array();
  for (const auto& d : s.defects) {
    nlohmann::ordered_json j;
    j["type"] = d.type;
    j["tracks"] = d.tracks;
    j["step"] = d.step;
    j["last_step"] = d.last_step;
    if (d.type == "position_oscillation") j["amplitude_m"] = d.amplitude_m;
    if (d.type == "dropped_detections") j["steps"] = d.steps;
    defects.push_back(j);
  }
  meta["defects"] = defects;
  nlohmann::ordered_json noise;
  noise["position_sigma_m"] = s.options.position_sigma_m;
  noise["position_correlation"] = s.options.position_correlation;
  noise["heading_sigma_rad"] = s.options.heading_sigma_rad;
  noise["velocity_sigma_mps"] = s.options.velocity_sigma_mps;
  noise["drop_rate"] = s.options.drop_rate;
  noise["defects"] = s.options.inject_defects;
  meta["noise"] = noise;
  meta["num_steps"] = s.scene.num_steps;
  meta["observed_steps"] = s.scene.observed_steps;
  meta["dt"] = s.scene.dt;
  return meta.dump(2) + "\n";
}

namespace {

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace

std::string av2_scenario_parquet_from_csv(const std::string& name, const std::string& csv_text) {
  const CsvTable table = CsvTable::parse(name, csv_text);
  enum class Kind { Boolean, Integer, Double, Text };
  const std::vector<std::pair<std::string, Kind>> schema = {
      {"observed", Kind::Boolean},       {"track_id", Kind::Text},        {"object_type", Kind::Text},
      {"object_category", Kind::Integer}, {"timestep", Kind::Integer},     {"position_x", Kind::Double},
      {"position_y", Kind::Double},      {"heading", Kind::Double},       {"velocity_x", Kind::Double},
      {"velocity_y", Kind::Double},      {"scenario_id", Kind::Text},     {"start_timestamp", Kind::Integer},
      {"end_timestamp", Kind::Integer},  {"num_timestamps", Kind::Integer}, {"focal_track_id", Kind::Text},
      {"city", Kind::Text},              {"map_id", Kind::Integer},       {"slice_id", Kind::Text}};
  std::vector<parquet::ColumnToWrite> columns;
  for (const auto& [column_name, kind] : schema) {
    const std::size_t c = table.column(column_name);
    parquet::ColumnToWrite out;
    out.column.name = column_name;
    out.optional = true;  // as in the official files, every column is OPTIONAL (no nulls)
    out.column.valid.assign(table.rows(), 1);
    switch (kind) {
      case Kind::Boolean: {
        std::vector<std::uint8_t> v;
        for (std::size_t r = 0; r < table.rows(); ++r) v.push_back(table.boolean(r, c) ? 1 : 0);
        out.column.type = parquet::PhysicalType::Boolean;
        out.column.values = std::move(v);
        out.options.encoding = parquet::Encoding::Rle;
        break;
      }
      case Kind::Integer: {
        std::vector<std::int64_t> v;
        for (std::size_t r = 0; r < table.rows(); ++r) v.push_back(table.integer(r, c));
        out.column.type = parquet::PhysicalType::Int64;
        out.column.values = std::move(v);
        break;
      }
      case Kind::Double: {
        std::vector<double> v;
        for (std::size_t r = 0; r < table.rows(); ++r) v.push_back(table.number(r, c));
        out.column.type = parquet::PhysicalType::Double;
        out.column.values = std::move(v);
        break;
      }
      case Kind::Text: {
        std::vector<std::string> v;
        for (std::size_t r = 0; r < table.rows(); ++r) v.push_back(table.text(r, c));
        out.column.type = parquet::PhysicalType::ByteArray;
        out.column.values = std::move(v);
        out.options.encoding = parquet::Encoding::RleDictionary;
        break;
      }
    }
    columns.push_back(std::move(out));
  }
  parquet::WriteOptions options;
  options.created_by = "prime synth";
  return parquet::write_parquet(columns, options);
}

WrittenScene write_synth_scene(const std::filesystem::path& out_root, const synth::SynthScene& scene,
                               ScenarioFormat format) {
  WrittenScene w;
  w.folder = out_root / scene.scenario_id;
  std::error_code ec;
  std::filesystem::create_directories(w.folder, ec);
  if (ec) throw std::runtime_error("cannot create " + w.folder.string() + ": " + ec.message());
  w.map_json = w.folder / ("log_map_archive_" + scene.scenario_id + ".json");
  w.meta_json = w.folder / "scene_meta.json";
  const Av2ScenarioHeader header{scene.scenario_id, scene.start_timestamp_ns, scene.city, scene.map_id, scene.slice_id};
  const std::string csv = av2_scenario_csv(scene.scene, header);
  if (format != ScenarioFormat::Parquet) {
    w.scenario_csv = w.folder / ("scenario_" + scene.scenario_id + ".csv");
    write_text(w.scenario_csv, csv);
  }
  if (format != ScenarioFormat::Csv) {
    w.scenario_parquet = w.folder / ("scenario_" + scene.scenario_id + ".parquet");
    write_text(w.scenario_parquet, av2_scenario_parquet_from_csv(w.scenario_parquet.string(), csv));
  }
  write_text(w.map_json, av2_map_json(scene.network));
  write_text(w.meta_json, synth_scene_meta_json(scene));
  return w;
}

}  // namespace prime::io
