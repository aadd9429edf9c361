#include "evaluator/evaluator.h"
#include "evaluator/model_file.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

namespace prime {

namespace {

std::uint64_t fnv1a(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

}  // namespace

void write_model_container(const std::string& path, const std::string& tag, const std::string& header_json,
                           const std::string& payload) {
  nlohmann::json header = nlohmann::json::parse(header_json);
  header["payload_bytes"] = payload.size();
  header["payload_fnv1a"] = std::to_string(fnv1a(payload));
  // Write beside and rename, so an interrupted save never leaves half a model behind.
  const std::string temporary = path + ".partial";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw ModelFileError("cannot write model file " + path);
    out << tag << "\n" << header.dump() << "\n";
    out.write(payload.data(), static_cast<std::streamsize>(payload.size()));
    if (!out) throw ModelFileError("cannot write model file " + path);
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) throw ModelFileError("cannot write model file " + path + ": " + ec.message());
}

ModelContainer read_model_container(const std::string& path, const std::string& tag) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ModelFileError("model file " + path + " not found (train one with `prime train`, or pass --model)");
  std::string first;
  std::getline(in, first);
  if (first != tag) {
    throw ModelFileError("model file " + path + " is not a " + tag + " file (its first line is '" +
                         first.substr(0, 40) + "')");
  }
  ModelContainer c;
  if (!std::getline(in, c.header_json)) throw ModelFileError("model file " + path + " is truncated: no header");
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(c.header_json);
  } catch (const std::exception& e) {
    throw ModelFileError("model file " + path + " has a damaged header: " + e.what());
  }
  if (!header.is_object() || !header.contains("payload_bytes") || !header.contains("payload_fnv1a"))
    throw ModelFileError("model file " + path + " has a damaged header: no payload size or checksum");
  c.payload.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  const auto expected = header["payload_bytes"].get<std::size_t>();
  if (c.payload.size() < expected) {
    throw ModelFileError("model file " + path + " is truncated: " + std::to_string(c.payload.size()) + " of " +
                         std::to_string(expected) + " weight bytes");
  }
  if (c.payload.size() > expected)
    throw ModelFileError("model file " + path + " has " + std::to_string(c.payload.size() - expected) + " stray bytes at its end");
  if (std::to_string(fnv1a(c.payload)) != header["payload_fnv1a"].get<std::string>())
    throw ModelFileError("model file " + path + " is damaged: the weights' checksum does not match");
  return c;
}

}  // namespace prime
