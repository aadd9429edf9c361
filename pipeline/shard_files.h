#pragma once
// Dataset-scale runs as job arrays: `--shard I/N` takes every N-th sample starting at I (in
// the fixed order of the index and of select_samples), `--out DIR` writes that shard's
// per-sample records to DIR/<kind>-shard-I-of-N.jsonl, and `--merge DIR` reads every shard
// back. A report is always computed from records in sample order, whether they come from
// one run or from N files, so a merged report equals the single run's exactly (JSON
// numbers round-trip doubles).
//
// File form: line 1 a header object {"kind", "version", "shard", "shards", "run": {...}},
// then one record object per sample with a global "index", then {"end": true, "records": n}.
// The file is written as NAME.partial and renamed at the end: a killed job leaves no file
// that looks complete.
#include "pipeline/input_error.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <fstream>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace prime::pipeline {

struct ShardSpec {
  std::size_t index = 0, count = 1;
  bool takes(std::size_t sample_index) const { return sample_index % count == index; }
  std::string text() const { return std::to_string(index) + "/" + std::to_string(count); }
};

// "I/N" with 0 <= I < N; absent: the whole dataset (0/1). InputError("shard") otherwise.
ShardSpec parse_shard(const std::optional<std::string>& text);

class ShardWriter {
 public:
  // run: what must agree between shards to merge them (data, model, tunables...).
  ShardWriter(const std::string& dir, const std::string& kind, const ShardSpec& shard, const nlohmann::json& run);
  void write(const nlohmann::json& record);
  // Writes the end line (with what every shard of the run saw alike: the dataset walk's
  // scene counts) and renames the file into place; returns its path.
  std::string finish(const nlohmann::json& walk = nlohmann::json::object());

 private:
  std::string path_, partial_;
  std::ofstream out_;
  std::size_t records_ = 0;
};

struct MergedShards {
  nlohmann::json run;                  // the shards' common run object
  std::size_t shards = 0;
  std::vector<nlohmann::json> records; // every shard's records, by "index"
  std::vector<std::string> files;
  // The end lines' walk summaries: "scenes" (alike in every shard) from the first,
  // "samples_failed" of every shard, by index.
  nlohmann::json walk = nlohmann::json::object();
};

// Every DIR/<kind>-shard-*-of-N.jsonl. Throws std::runtime_error naming the file (and line)
// for: no shard file, shards of different N, a missing or duplicated shard, a file
// without its end line (a job that did not finish), run objects that differ (other data,
// model or tunables), malformed lines, duplicated sample indices.
MergedShards read_shards(const std::string& dir, const std::string& kind);

}  // namespace prime::pipeline
