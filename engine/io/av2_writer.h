#pragma once
// Writes scenes in the Argoverse 2 motion-forecasting layout, so synthetic scenes go through
// exactly the readers real data does (io/av2.h):
//   <out>/<scenario_id>/scenario_<scenario_id>.csv        the official columns, in order
//   <out>/<scenario_id>/log_map_archive_<scenario_id>.json the official map archive layout
//   <out>/<scenario_id>/scene_meta.json                   what `prime synth` made and why
// Output is a pure function of its input: fixed key order, fixed number formatting.
#include "scene/scene.h"
#include "synth/scene_generator.h"

#include <cstdint>
#include <filesystem>
#include <string>

namespace prime::io {

// Shortest text that reads back as the same double, in the style Python writes floats
// (the style of the official files): "1350.0", "-438.53", "0.0001".
std::string format_av2_number(double value);

// The map archive as the official files have it: one line, keys sorted, ", " and ": "
// separators, coordinates rounded to centimetres, z = 0.
std::string av2_map_json(const synth::RoadNetwork& network);

struct Av2ScenarioHeader {
  std::string scenario_id;
  std::int64_t start_timestamp_ns = 0;
  std::string city;
  std::string map_id;
  std::string slice_id;
};

// One row per valid (track, step), tracks in id order (as strings, so "AV" comes last),
// steps ascending; observed = step < scene.observed_steps.
std::string av2_scenario_csv(const Scene& scene, const Av2ScenarioHeader& header);

// The same table as a parquet file in the official schema (BOOLEAN observed, INT64
// integers, DOUBLE coordinates, STRING text; SNAPPY, dictionary-encoded text columns),
// converted from the CSV text so the two are row-for-row identical. `name` labels errors.
std::string av2_scenario_parquet_from_csv(const std::string& name, const std::string& csv_text);

// The sidecar: generator, seed, road, maneuvers per track id and the defects injected.
std::string synth_scene_meta_json(const synth::SynthScene& scene);

enum class ScenarioFormat { Csv, Parquet, Both };

struct WrittenScene {
  std::filesystem::path folder;
  std::filesystem::path scenario_csv;      // empty when not written
  std::filesystem::path scenario_parquet;  // empty when not written
  std::filesystem::path map_json;
  std::filesystem::path meta_json;
};

// Creates <out_root>/<scenario_id>/ and writes the scenario table(s), the map and the
// sidecar (replacing earlier ones). Throws std::runtime_error when a file cannot be written.
WrittenScene write_synth_scene(const std::filesystem::path& out_root, const synth::SynthScene& scene,
                               ScenarioFormat format = ScenarioFormat::Csv);

}  // namespace prime::io
