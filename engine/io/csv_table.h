#pragma once
// A small CSV reader for the flat tables the datasets use: a header row, comma separated,
// optional double quotes. Every value error names file, line and column.
#include "io/read_error.h"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace prime::io {

class CsvTable {
 public:
  // Throws ReadError when the file cannot be opened, has no header, or a row has the wrong
  // number of fields (a truncated last line included).
  static CsvTable read(const std::string& path);
  static CsvTable parse(const std::string& path, std::string_view text);

  const std::string& path() const { return path_; }
  std::size_t rows() const { return rows_.size(); }
  // Column index by header name; throws ReadError naming the missing column.
  std::size_t column(const std::string& name) const;
  bool has_column(const std::string& name) const;

  const std::string& text(std::size_t row, std::size_t col) const { return rows_[row][col]; }
  double number(std::size_t row, std::size_t col) const;  // finite only
  std::int64_t integer(std::size_t row, std::size_t col) const;
  bool boolean(std::size_t row, std::size_t col) const;  // True/False/true/false/1/0
  bool is_empty(std::size_t row, std::size_t col) const { return rows_[row][col].empty(); }
  std::size_t line_of(std::size_t row) const { return lines_[row]; }
  [[noreturn]] void fail(std::size_t row, std::size_t col, const std::string& expected) const;

 private:
  std::string path_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<std::size_t> lines_;  // 1-based file line of each row
};

}  // namespace prime::io
