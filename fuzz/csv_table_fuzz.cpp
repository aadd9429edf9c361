// CsvTable::parse, the reader under every flat table (AV2 scenario CSV, sensor tracks,
// INTERACTION tracks), and its typed cell accessors.
// fuzz-seeds: samples/scenes/*/scenario_*.csv head=25 max=3
// fuzz-seeds: ../shared/data/av2/sensor/*/tracks_city.csv head=25 max=2
// fuzz-seeds: ../shared/data/interaction/recorded_trackfiles/*/*.csv head=25 max=2
#include "fuzz/fuzz_support.h"
#include "io/csv_table.h"

namespace {
template <typename F>
void expect_value_or_read_error(const std::string& path, F&& read) {
  try {
    (void)read();
  } catch (const prime::io::ReadError& e) {
    prime::fuzz::expect_names(e, path);
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using prime::io::CsvTable;
  const std::string path = "fuzz.csv";
  try {
    const CsvTable table = CsvTable::parse(path, prime::fuzz::bytes(data, size));
    expect_value_or_read_error(path, [&] { return table.column("no such column"); });
    // Columns of the seeds' tables: the typed accessors see every kind of cell text.
    for (const char* name : {"timestep", "position_x", "observed", "track_id", "frame", "timestamp_ns", "x", "heading_city"}) {
      if (!table.has_column(name)) continue;
      const std::size_t col = table.column(name);
      for (std::size_t row = 0; row < table.rows() && row < 64; ++row) {
        (void)table.line_of(row);
        (void)table.is_empty(row, col);
        (void)table.text(row, col);
        expect_value_or_read_error(path, [&] { return table.number(row, col); });
        expect_value_or_read_error(path, [&] { return table.integer(row, col); });
        expect_value_or_read_error(path, [&] { return table.boolean(row, col); });
      }
    }
  } catch (const prime::io::ReadError& e) {
    prime::fuzz::expect_names(e, path);
  }
  return 0;
}
