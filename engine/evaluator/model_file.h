#pragma once
// The container of model and checkpoint files: a format tag line, a one-line JSON header
// and a binary payload whose size and FNV-1a checksum the header records, so a truncated
// or damaged file is told apart from one of another kind. Internal to prime_evaluator
// (implemented in torch_model_file.cpp: the engine proper does no file I/O).
#include <string>

namespace prime {

struct ModelContainer {
  std::string header_json;  // the header object, payload fields included
  std::string payload;
};

// header_json: a JSON object; payload_bytes and payload_fnv1a are added. Throws
// ModelFileError when the file cannot be written.
void write_model_container(const std::string& path, const std::string& tag, const std::string& header_json,
                           const std::string& payload);
// Throws ModelFileError: missing file, other tag, bad header, short or damaged payload.
ModelContainer read_model_container(const std::string& path, const std::string& tag);

}  // namespace prime
