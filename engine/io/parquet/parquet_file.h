#pragma once
// A focused Apache Parquet reader for flat tables (a root group of REQUIRED or OPTIONAL
// leaf columns), which is all the Argoverse 2 scenario files need.
//
// Supported: physical types BOOLEAN, INT32, INT64, FLOAT, DOUBLE and BYTE_ARRAY (read as
// bytes into std::string); data pages v1 and v2 and dictionary pages; encodings PLAIN,
// RLE (booleans and levels) and PLAIN_DICTIONARY / RLE_DICTIONARY; codecs UNCOMPRESSED,
// SNAPPY and ZSTD (when built with libzstd). Anything else is reported by a ReadError
// that names it, never misread.
//
// The whole file is held in memory. Every size and offset in the footer and page headers
// is checked against the bytes actually present before it is used (decompressed sizes
// against what the codec could produce from the compressed bytes), so a corrupt or
// truncated file throws ReadError(file, where, what) with `where` "footer" or
// "column X, row group N, page M". Output grows only with values actually decoded; the
// one expansion the file size does not bound is a run-length run (a million nulls take
// five bytes), which the page's and footer's value counts bound instead.
#include "io/read_error.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace prime::io::parquet {

// Thrown by the low-level decoders below; ParquetFile turns it into a ReadError that
// says which file and where.
class FormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Enum values are the ones parquet.thrift puts on the wire.
enum class PhysicalType : std::int32_t {
  Boolean = 0,
  Int32 = 1,
  Int64 = 2,
  Int96 = 3,
  Float = 4,
  Double = 5,
  ByteArray = 6,
  FixedLenByteArray = 7,
};

enum class Repetition : std::int32_t { Required = 0, Optional = 1, Repeated = 2 };

enum class Encoding : std::int32_t {
  Plain = 0,
  PlainDictionary = 2,
  Rle = 3,
  BitPacked = 4,
  DeltaBinaryPacked = 5,
  DeltaLengthByteArray = 6,
  DeltaByteArray = 7,
  RleDictionary = 8,
  ByteStreamSplit = 9,
};

enum class Codec : std::int32_t {
  Uncompressed = 0,
  Snappy = 1,
  Gzip = 2,
  Lzo = 3,
  Brotli = 4,
  Lz4 = 5,
  Zstd = 6,
  Lz4Raw = 7,
};

enum class PageType : std::int32_t {
  DataPage = 0,
  IndexPage = 1,
  DictionaryPage = 2,
  DataPageV2 = 3,
};

// ConvertedType ids (the legacy annotations) that matter for BYTE_ARRAY columns.
inline constexpr std::int32_t kConvertedUtf8 = 0;
inline constexpr std::int32_t kConvertedEnum = 4;
inline constexpr std::int32_t kConvertedJson = 19;
// LogicalType union member ids for the same.
inline constexpr std::int32_t kLogicalString = 1;
inline constexpr std::int32_t kLogicalEnum = 4;
inline constexpr std::int32_t kLogicalJson = 12;

std::string to_string(PhysicalType type);
std::string to_string(Encoding encoding);
std::string to_string(Codec codec);

struct ColumnInfo {
  std::string name;
  PhysicalType type = PhysicalType::Int32;
  Repetition repetition = Repetition::Required;
  std::int32_t type_length = 0;                 // FIXED_LEN_BYTE_ARRAY width
  std::optional<std::int32_t> converted_type;   // ConvertedType id
  std::optional<std::int32_t> logical_type;     // LogicalType union member id
  bool optional() const { return repetition == Repetition::Optional; }
};

struct ColumnChunkInfo {
  PhysicalType type = PhysicalType::Int32;
  Codec codec = Codec::Uncompressed;
  std::vector<Encoding> encodings;
  std::int64_t num_values = 0;
  std::int64_t total_compressed_size = 0;
  std::int64_t data_page_offset = 0;
  std::optional<std::int64_t> dictionary_page_offset;
};

struct RowGroupInfo {
  std::int64_t num_rows = 0;
  std::vector<ColumnChunkInfo> columns;  // in schema order
};

// One value per row; null rows hold a default value (0, "") and valid[row] == 0.
using ColumnValues = std::variant<std::vector<std::uint8_t>,   // BOOLEAN (0/1)
                                  std::vector<std::int32_t>,   // INT32
                                  std::vector<std::int64_t>,   // INT64
                                  std::vector<float>,          // FLOAT
                                  std::vector<double>,         // DOUBLE
                                  std::vector<std::string>>;   // BYTE_ARRAY

struct Column {
  std::string name;
  PhysicalType type = PhysicalType::Int32;
  std::vector<std::uint8_t> valid;  // 1 where the row has a value
  ColumnValues values;

  std::size_t size() const { return valid.size(); }
  bool is_valid(std::size_t row) const { return valid[row] != 0; }
  template <class T>
  const std::vector<T>& as() const { return std::get<std::vector<T>>(values); }
};

class ParquetFile {
 public:
  // Reads the file and decodes its footer; column data is decoded by read_column.
  static ParquetFile open(const std::string& path);
  // `path` only names the bytes in errors.
  static ParquetFile parse(const std::string& path, std::string bytes);

  const std::string& path() const { return path_; }
  std::int64_t num_rows() const { return num_rows_; }
  const std::vector<ColumnInfo>& columns() const { return columns_; }
  const std::vector<RowGroupInfo>& row_groups() const { return row_groups_; }
  const std::vector<std::pair<std::string, std::string>>& key_value_metadata() const {
    return key_value_metadata_;
  }
  const std::string& created_by() const { return created_by_; }

  // Index of the named column, or nullopt.
  std::optional<std::size_t> find_column(const std::string& name) const;

  // All row groups of one column, concatenated. Throws ReadError for a missing column,
  // an unsupported type, encoding or codec, and any structural fault in its pages.
  Column read_column(const std::string& name) const;
  Column read_column(std::size_t index) const;

 private:
  ParquetFile() = default;
  void parse_footer();

  std::string path_;
  std::shared_ptr<const std::string> bytes_;
  std::size_t data_end_ = 0;  // first footer byte: column chunks must end before it
  std::int64_t num_rows_ = 0;
  std::vector<ColumnInfo> columns_;
  std::vector<RowGroupInfo> row_groups_;
  std::vector<std::pair<std::string, std::string>> key_value_metadata_;
  std::string created_by_;
};

// RLE / bit-packing hybrid (levels, booleans, dictionary indices): decodes exactly
// `count` values of `bit_width` (0..32) bits from the run data (no length prefix).
// Throws FormatError when the runs end before `count` values or a value does not fit.
std::vector<std::uint32_t> decode_rle_hybrid(const std::uint8_t* data, std::size_t size,
                                             int bit_width, std::size_t count);

}  // namespace prime::io::parquet
