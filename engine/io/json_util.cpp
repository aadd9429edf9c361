#include "io/json_util.h"

#include <cmath>
#include <fstream>
#include <sstream>

namespace prime::io {

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ReadError(path, "", "cannot open file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::json parse_json_document(const std::string& file, const std::string& text) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    const std::size_t byte = std::min<std::size_t>(e.byte > 0 ? e.byte - 1 : 0, text.size());
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i < byte; ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    std::string what = e.what();
    // nlohmann prefixes "[json.exception.parse_error.101] parse error at line 1, column 2: ".
    if (const auto colon = what.rfind(": "); colon != std::string::npos) what = what.substr(colon + 2);
    throw ReadError(file, "line " + std::to_string(line) + ", column " + std::to_string(column),
                    "invalid JSON (" + what + ")");
  } catch (const nlohmann::json::exception& e) {
    // Numbers outside double range ("1e999") are reported without a position.
    std::string what = e.what();
    if (const auto bracket = what.find("] "); bracket != std::string::npos) what = what.substr(bracket + 2);
    throw ReadError(file, "", "invalid JSON (" + what + ")");
  }
}

JsonCursor JsonCursor::at(const std::string& key) const {
  expect_object();
  const auto it = value_->find(key);
  if (it == value_->end()) throw ReadError(*file_, path_.empty() ? "/" : path_, "missing field '" + key + "'");
  return JsonCursor(*file_, *it, path_ + "/" + key);
}

JsonCursor JsonCursor::at(std::size_t index) const {
  expect_array();
  return JsonCursor(*file_, value_->at(index), path_ + "/" + std::to_string(index));
}

void JsonCursor::fail(const std::string& expected) const {
  std::string found = value_->dump();
  if (found.size() > 40) found = found.substr(0, 37) + "...";
  throw ReadError(*file_, path_.empty() ? "/" : path_, "expected " + expected + ", found " + found);
}

void JsonCursor::expect_object() const {
  if (!value_->is_object()) fail("an object");
}

void JsonCursor::expect_array() const {
  if (!value_->is_array()) fail("an array");
}

double JsonCursor::number() const {
  if (!value_->is_number()) fail("a number");
  const double v = value_->get<double>();
  if (!std::isfinite(v)) fail("a finite number");
  return v;
}

std::int64_t JsonCursor::integer() const {
  if (value_->is_number_integer()) return value_->get<std::int64_t>();
  fail("an integer");
}

bool JsonCursor::boolean() const {
  if (!value_->is_boolean()) fail("true or false");
  return value_->get<bool>();
}

std::string JsonCursor::string() const {
  if (!value_->is_string()) fail("a string");
  return value_->get<std::string>();
}

}  // namespace prime::io
