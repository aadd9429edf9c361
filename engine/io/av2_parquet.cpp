#include "io/av2_parquet.h"

#include "io/parquet/parquet_file.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>

namespace prime::io {

namespace {

using parquet::Column;
using parquet::ParquetFile;
using parquet::PhysicalType;

std::string row_where(std::size_t row) { return "row " + std::to_string(row); }

// A double that holds an integer becomes the integer its shortest round-trip decimal
// spells: 3.15986559459579e17 gives 315986559459579000, the nanosecond timestamp the
// writer had before it was stored as float64, where the double's exact binary value
// would be 315986559459579008.
std::optional<std::int64_t> integer_from_double(double value) {
  if (!std::isfinite(value) || value != std::trunc(value)) return std::nullopt;
  char text[64];
  const auto printed = std::to_chars(text, text + sizeof text, value, std::chars_format::scientific);
  if (printed.ec != std::errc()) return std::nullopt;
  const std::string_view shortest(text, static_cast<std::size_t>(printed.ptr - text));
  const std::size_t exponent_at = shortest.find('e');
  if (exponent_at == std::string_view::npos) return std::nullopt;
  std::string digits;
  for (const char c : shortest.substr(0, exponent_at))
    if (c == '-' || (c >= '0' && c <= '9')) digits.push_back(c);
  int exponent = 0;
  const std::string_view exponent_text = shortest.substr(exponent_at + 1);
  const char* exponent_begin = exponent_text.data() + (exponent_text.front() == '+' ? 1 : 0);
  if (std::from_chars(exponent_begin, exponent_text.data() + exponent_text.size(), exponent).ec !=
      std::errc())
    return std::nullopt;
  const int significant = static_cast<int>(digits.size()) - (digits.front() == '-' ? 1 : 0);
  const int zeros = exponent - (significant - 1);
  if (zeros < 0 || zeros > 19) return std::nullopt;
  digits.append(static_cast<std::size_t>(zeros), '0');
  std::int64_t result = 0;
  if (std::from_chars(digits.data(), digits.data() + digits.size(), result).ec != std::errc())
    return std::nullopt;
  return result;
}

class ScenarioTable {
 public:
  explicit ScenarioTable(const std::string& path) : file_(ParquetFile::open(path)) {}

  std::size_t rows() const { return static_cast<std::size_t>(file_.num_rows()); }

  std::vector<std::uint8_t> booleans(const std::string& name) const {
    const Column column = required(name);
    if (column.type == PhysicalType::Boolean) return column.as<std::uint8_t>();
    const std::vector<std::int64_t> numbers = integers_of(column);
    std::vector<std::uint8_t> out;
    out.reserve(numbers.size());
    for (std::size_t row = 0; row < numbers.size(); ++row) {
      if (numbers[row] != 0 && numbers[row] != 1)
        fail(row, name, "holds " + std::to_string(numbers[row]) + ", expected a boolean (0 or 1)");
      out.push_back(static_cast<std::uint8_t>(numbers[row]));
    }
    return out;
  }

  std::vector<std::string> strings(const std::string& name) const {
    const Column column = required(name);
    if (column.type == PhysicalType::ByteArray) return column.as<std::string>();
    if (column.type != PhysicalType::Int32 && column.type != PhysicalType::Int64)
      fail_type(name, column, "a string or integer");
    // Some exports store track ids as integers; the table keeps them as text.
    std::vector<std::string> out;
    for (const std::int64_t number : integers_of(column)) out.push_back(std::to_string(number));
    return out;
  }

  std::vector<std::int64_t> integers(const std::string& name) const {
    return integers_of(required(name));
  }

  std::vector<double> reals(const std::string& name) const {
    const Column column = required(name);
    switch (column.type) {
      case PhysicalType::Double: return column.as<double>();
      case PhysicalType::Float: {
        const auto& floats = column.as<float>();
        return std::vector<double>(floats.begin(), floats.end());
      }
      case PhysicalType::Int32:
      case PhysicalType::Int64: {
        std::vector<double> out;
        for (const std::int64_t number : integers_of(column))
          out.push_back(static_cast<double>(number));
        return out;
      }
      default: fail_type(name, column, "a number");
    }
  }

 private:
  [[noreturn]] void fail(std::size_t row, const std::string& name, const std::string& what) const {
    throw ReadError(file_.path(), row_where(row), "column " + name + " " + what);
  }
  [[noreturn]] void fail_type(const std::string& name, const Column& column,
                              const std::string& expected) const {
    throw ReadError(file_.path(), "", "column " + name + " is " + parquet::to_string(column.type) +
                                          ", expected " + expected);
  }

  // The column with every row present; the scenario schema has no nullable fields.
  Column required(const std::string& name) const {
    if (!file_.find_column(name))
      throw ReadError(file_.path(), "",
                      "missing column \"" + name + "\" (required in an Argoverse 2 scenario)");
    Column column = file_.read_column(name);
    for (std::size_t row = 0; row < column.size(); ++row)
      if (!column.is_valid(row)) fail(row, name, "is null");
    return column;
  }

  std::vector<std::int64_t> integers_of(const Column& column) const {
    switch (column.type) {
      case PhysicalType::Int64: return column.as<std::int64_t>();
      case PhysicalType::Int32: {
        const auto& narrow = column.as<std::int32_t>();
        return std::vector<std::int64_t>(narrow.begin(), narrow.end());
      }
      case PhysicalType::Double:
      case PhysicalType::Float: {
        std::vector<std::int64_t> out;
        out.reserve(column.size());
        for (std::size_t row = 0; row < column.size(); ++row) {
          const double value = column.type == PhysicalType::Double
                                   ? column.as<double>()[row]
                                   : static_cast<double>(column.as<float>()[row]);
          const auto integer = integer_from_double(value);
          if (!integer) {
            char text[64];
            const auto printed = std::to_chars(text, text + sizeof text, value);
            fail(row, column.name,
                 "holds " + std::string(text, printed.ptr) + ", expected an integer");
          }
          out.push_back(*integer);
        }
        return out;
      }
      default: fail_type(column.name, column, "an integer");
    }
  }

  ParquetFile file_;
};

}  // namespace

Av2ScenarioRows read_av2_scenario_parquet(const std::string& path) {
  const ScenarioTable table(path);
  Av2ScenarioRows rows;
  rows.observed = table.booleans("observed");
  rows.track_id = table.strings("track_id");
  rows.object_type = table.strings("object_type");
  rows.object_category = table.integers("object_category");
  rows.timestep = table.integers("timestep");
  rows.position_x = table.reals("position_x");
  rows.position_y = table.reals("position_y");
  rows.heading = table.reals("heading");
  rows.velocity_x = table.reals("velocity_x");
  rows.velocity_y = table.reals("velocity_y");
  rows.scenario_id = table.strings("scenario_id");
  rows.start_timestamp = table.integers("start_timestamp");
  rows.end_timestamp = table.integers("end_timestamp");
  rows.num_timestamps = table.integers("num_timestamps");
  rows.focal_track_id = table.strings("focal_track_id");
  rows.city = table.strings("city");
  rows.where.reserve(table.rows());
  for (std::size_t row = 0; row < table.rows(); ++row) rows.where.push_back(row_where(row));
  return rows;
}

}  // namespace prime::io
