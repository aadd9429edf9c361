// ParquetFile::parse and read_column / read_list_column on every column: the generic
// Parquet + Thrift compact decoder, from bytes (no file in between, so it runs fastest).
// fuzz-seeds: samples/scenes/*/scenario_*.parquet max=2
// fuzz-seeds: ../shared/data/av2/forecasting/*/scenario_*.parquet max=1 smallest
#include "fuzz/fuzz_support.h"
#include "io/parquet/parquet_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using prime::io::parquet::ParquetFile;
  const std::string path = "fuzz.parquet";
  try {
    const ParquetFile file = ParquetFile::parse(path, prime::fuzz::bytes(data, size));
    for (std::size_t i = 0; i < file.columns().size(); ++i) {
      try {
        if (file.columns()[i].list) {
          const auto column = file.read_list_column(i);
          if (column.offsets.size() != column.size() + 1) std::abort();
        } else {
          const auto column = file.read_column(i);
          if (static_cast<std::int64_t>(column.size()) != file.num_rows()) std::abort();
        }
      } catch (const prime::io::ReadError& e) {
        prime::fuzz::expect_names(e, path);
      }
    }
  } catch (const prime::io::ReadError& e) {
    prime::fuzz::expect_names(e, path);
  }
  return 0;
}
