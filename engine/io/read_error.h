#pragma once
// The one error type every reader throws: which file, where in it, and what was expected.
#include <stdexcept>
#include <string>

namespace prime::io {

class ReadError : public std::runtime_error {
 public:
  // `where` is a line ("line 12"), a JSON path ("/lane_segments/17/centerline/3/x") or an
  // XML element ("<lanelet id=\"5\"> at line 40"); empty when the whole file is at fault.
  ReadError(std::string file, std::string where, std::string what)
      : std::runtime_error(file + (where.empty() ? "" : ": " + where) + ": " + what),
        file_(std::move(file)), where_(std::move(where)), what_(std::move(what)) {}
  const std::string& file() const { return file_; }
  const std::string& where() const { return where_; }
  const std::string& problem() const { return what_; }

 private:
  std::string file_;
  std::string where_;
  std::string what_;
};

}  // namespace prime::io
