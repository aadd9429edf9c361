#pragma once
// Reading JSON documents with errors that name the file and the JSON path at fault.
#include "io/read_error.h"

#include <nlohmann/json.hpp>

#include <string>

namespace prime::io {

// Parses `text`; a syntax error becomes a ReadError naming the line and column.
nlohmann::json parse_json_document(const std::string& file, const std::string& text);
std::string read_text_file(const std::string& path);  // ReadError when unreadable

// A cursor into a document that remembers its JSON path, so every error can say where.
class JsonCursor {
 public:
  JsonCursor(const std::string& file, const nlohmann::json& value, std::string path = "")
      : file_(&file), value_(&value), path_(std::move(path)) {}

  const nlohmann::json& value() const { return *value_; }
  const std::string& path() const { return path_; }
  bool has(const std::string& key) const { return value_->is_object() && value_->contains(key); }
  bool is_null() const { return value_->is_null(); }
  JsonCursor at(const std::string& key) const;  // required member
  JsonCursor at(std::size_t index) const;
  std::size_t size() const { return value_->size(); }

  void expect_object() const;
  void expect_array() const;
  double number() const;  // finite
  std::int64_t integer() const;
  bool boolean() const;
  std::string string() const;
  [[noreturn]] void fail(const std::string& expected) const;

 private:
  const std::string* file_;
  const nlohmann::json* value_;
  std::string path_;
};

}  // namespace prime::io
