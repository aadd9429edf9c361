#include "pipeline/shard_files.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>

namespace prime::pipeline {

using nlohmann::json;
namespace fs = std::filesystem;

ShardSpec parse_shard(const std::optional<std::string>& text) {
  if (!text) return {};
  ShardSpec s;
  char slash = 0;
  std::istringstream in(*text);
  if (!(in >> s.index >> slash >> s.count) || slash != '/' || s.count == 0 || s.index >= s.count || !in.eof() ||
      text->find('-') != std::string::npos)
    throw InputError("shard", "--shard expects I/N with 0 <= I < N, got '" + *text + "'");
  return s;
}

namespace {
constexpr int kShardFormatVersion = 1;

std::string shard_file_name(const std::string& kind, const ShardSpec& s) {
  return kind + "-shard-" + std::to_string(s.index) + "-of-" + std::to_string(s.count) + ".jsonl";
}
}  // namespace

ShardWriter::ShardWriter(const std::string& dir, const std::string& kind, const ShardSpec& shard, const json& run) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create " + dir + ": " + ec.message());
  path_ = (fs::path(dir) / shard_file_name(kind, shard)).string();
  partial_ = path_ + ".partial";
  out_.open(partial_);
  if (!out_) throw std::runtime_error("cannot write " + partial_);
  out_ << json{{"kind", kind}, {"version", kShardFormatVersion}, {"shard", shard.index}, {"shards", shard.count}, {"run", run}}
              .dump()
       << "\n";
}

void ShardWriter::write(const json& record) {
  out_ << record.dump() << "\n";
  ++records_;
}

std::string ShardWriter::finish(const json& walk) {
  out_ << json{{"end", true}, {"records", records_}, {"walk", walk}}.dump() << "\n";
  out_.close();
  if (!out_) throw std::runtime_error("cannot write " + partial_);
  fs::rename(partial_, path_);
  return path_;
}

MergedShards read_shards(const std::string& dir, const std::string& kind) {
  if (!fs::is_directory(dir)) throw std::runtime_error(dir + ": not a folder of shard files");
  std::vector<std::string> files;
  const std::string prefix = kind + "-shard-";
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) == 0 && name.size() > 6 && name.substr(name.size() - 6) == ".jsonl") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw std::runtime_error(dir + ": no " + prefix + "*.jsonl file (written by --shard I/N --out " + dir + ")");

  MergedShards merged;
  std::map<std::size_t, std::string> seen_shards;
  std::string run_file;
  for (const auto& file : files) {
    std::ifstream in(file);
    if (!in) throw std::runtime_error("cannot open " + file);
    std::string text;
    std::size_t line = 0, records = 0;
    bool ended = false;
    while (std::getline(in, text)) {
      ++line;
      const std::string where = file + ": line " + std::to_string(line);
      json j;
      try {
        j = json::parse(text);
      } catch (const json::exception& e) {
        throw std::runtime_error(where + ": not JSON: " + e.what());
      }
      if (ended) throw std::runtime_error(where + ": text after the end line");
      if (line == 1) {
        try {
          if (j.at("kind").get<std::string>() != kind) throw std::runtime_error("kind '" + j["kind"].get<std::string>() + "', expected '" + kind + "'");
          if (j.at("version").get<int>() != kShardFormatVersion)
            throw std::runtime_error("format version " + j["version"].dump() + ", expected " + std::to_string(kShardFormatVersion));
          const auto shard = j.at("shard").get<std::size_t>(), shards = j.at("shards").get<std::size_t>();
          if (shards == 0 || shard >= shards) throw std::runtime_error("shard " + std::to_string(shard) + " of " + std::to_string(shards));
          if (merged.shards == 0) {
            merged.shards = shards;
            merged.run = j.at("run");
            run_file = file;
          } else if (shards != merged.shards) {
            throw std::runtime_error("one of " + std::to_string(shards) + " shards, but " + run_file + " is one of " +
                                     std::to_string(merged.shards));
          } else if (j.at("run") != merged.run) {
            throw std::runtime_error("its run (data, model, tunables) differs from " + run_file + "'s: " + j["run"].dump() +
                                     " vs " + merged.run.dump());
          }
          if (!seen_shards.emplace(shard, file).second)
            throw std::runtime_error("shard " + std::to_string(shard) + " again (also in " + seen_shards[shard] + ")");
        } catch (const json::exception& e) {
          throw std::runtime_error(where + ": expected a shard header {kind, version, shard, shards, run}: " + e.what());
        } catch (const std::runtime_error& e) {
          throw std::runtime_error(where + ": " + e.what());
        }
        continue;
      }
      if (j.contains("end")) {
        if (!j["records"].is_number_unsigned() || j["records"].get<std::size_t>() != records)
          throw std::runtime_error(where + ": end line counts " + j["records"].dump() + " records, the file has " +
                                   std::to_string(records));
        ended = true;
        if (j.contains("walk") && j["walk"].is_object()) {
          const json& w = j["walk"];
          if (merged.files.empty() && w.contains("scenes")) merged.walk["scenes"] = w["scenes"];
          for (const auto& f : w.value("samples_failed", json::array())) merged.walk["samples_failed"].push_back(f);
        }
        continue;
      }
      if (!j.is_object() || !j.contains("index") || !j["index"].is_number_unsigned())
        throw std::runtime_error(where + ": expected a record with an \"index\"");
      ++records;
      merged.records.push_back(std::move(j));
    }
    if (line == 0) throw std::runtime_error(file + ": empty");
    if (!ended) throw std::runtime_error(file + ": no end line: the shard's job did not finish");
    merged.files.push_back(file);
  }
  for (std::size_t i = 0; i < merged.shards; ++i)
    if (!seen_shards.count(i))
      throw std::runtime_error(dir + ": shard " + std::to_string(i) + " of " + std::to_string(merged.shards) + " is missing");
  std::sort(merged.records.begin(), merged.records.end(),
            [](const json& a, const json& b) { return a["index"].get<std::size_t>() < b["index"].get<std::size_t>(); });
  if (merged.walk.contains("samples_failed"))
    std::sort(merged.walk["samples_failed"].begin(), merged.walk["samples_failed"].end(),
              [](const json& a, const json& b) { return a.value("index", 0) < b.value("index", 0); });
  for (std::size_t i = 1; i < merged.records.size(); ++i)
    if (merged.records[i]["index"] == merged.records[i - 1]["index"])
      throw std::runtime_error(dir + ": sample index " + merged.records[i]["index"].dump() + " appears in two shards");
  return merged;
}

}  // namespace prime::pipeline
