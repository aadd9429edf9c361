#include "io/csv_table.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace prime::io {

CsvTable CsvTable::read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ReadError(path, "", "cannot open file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return parse(path, buffer.str());
}

namespace {
// Splits one record; returns false on an unterminated quote.
bool split_record(std::string_view line, std::vector<std::string>& out) {
  out.clear();
  std::string field;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.push_back(std::move(field));
      field.clear();
    } else {
      field += c;
    }
  }
  out.push_back(std::move(field));
  return !quoted;
}
}  // namespace

CsvTable CsvTable::parse(const std::string& path, std::string_view text) {
  CsvTable t;
  t.path_ = path;
  std::size_t pos = 0;
  std::size_t line_no = 0;
  std::vector<std::string> fields;
  bool have_header = false;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    const bool last_line = end == std::string_view::npos;
    if (last_line) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty()) continue;
    if (!split_record(line, fields))
      throw ReadError(path, "line " + std::to_string(line_no), "unterminated quoted field");
    if (!have_header) {
      t.header_ = fields;
      have_header = true;
      continue;
    }
    if (fields.size() != t.header_.size())
      throw ReadError(path, "line " + std::to_string(line_no),
                      "expected " + std::to_string(t.header_.size()) + " fields, found " +
                          std::to_string(fields.size()) + (last_line ? " (truncated file?)" : ""));
    t.rows_.push_back(fields);
    t.lines_.push_back(line_no);
  }
  if (!have_header) throw ReadError(path, "", "empty file: expected a header row");
  return t;
}

bool CsvTable::has_column(const std::string& name) const {
  for (const auto& h : header_)
    if (h == name) return true;
  return false;
}

std::size_t CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header_.size(); ++i)
    if (header_[i] == name) return i;
  throw ReadError(path_, "line 1", "missing column '" + name + "'");
}

void CsvTable::fail(std::size_t row, std::size_t col, const std::string& expected) const {
  throw ReadError(path_, "line " + std::to_string(lines_[row]) + ", column " + header_[col],
                  "expected " + expected + ", found '" + rows_[row][col] + "'");
}

double CsvTable::number(std::size_t row, std::size_t col) const {
  const std::string& s = rows_[row][col];
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || ptr != s.data() + s.size() || !std::isfinite(v))
    fail(row, col, "a finite number");
  return v;
}

std::int64_t CsvTable::integer(std::size_t row, std::size_t col) const {
  const std::string& s = rows_[row][col];
  std::int64_t v = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || ptr != s.data() + s.size()) fail(row, col, "an integer");
  return v;
}

bool CsvTable::boolean(std::size_t row, std::size_t col) const {
  const std::string& s = rows_[row][col];
  if (s == "True" || s == "true" || s == "1") return true;
  if (s == "False" || s == "false" || s == "0") return false;
  fail(row, col, "True or False");
}

}  // namespace prime::io
