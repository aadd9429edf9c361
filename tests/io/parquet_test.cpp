#include "io/av2.h"
#include "io/av2_parquet.h"
#include "io/parquet/parquet_file.h"
#include "io/parquet/parquet_writer.h"
#include "io/parquet/thrift_compact.h"
#include "support/test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <random>
#include <set>

namespace prime::io {
namespace {

namespace fs = std::filesystem;
using parquet::Codec;
using parquet::Column;
using parquet::ColumnToWrite;
using parquet::DataPageVersion;
using parquet::Encoding;
using parquet::ParquetFile;
using parquet::PhysicalType;
using thrift::CompactReader;
using thrift::CompactType;
using thrift::CompactWriter;
using thrift::DecodeError;
using thrift::FieldHeader;

const char* kForecastId = "0a1e6f0a-1817-4a98-b02e-db8c9327d151";

fs::path scenario_file(const fs::path& data, const std::string& extension) {
  return data / "av2" / "forecasting" / kForecastId /
         ("scenario_" + std::string(kForecastId) + extension);
}

std::vector<std::uint8_t> bytes_of(std::initializer_list<int> values) {
  std::vector<std::uint8_t> out;
  for (const int v : values) out.push_back(static_cast<std::uint8_t>(v));
  return out;
}

std::uint32_t read_u32_le(const std::string& bytes, std::size_t at) {
  std::uint32_t value = 0;
  for (int i = 0; i < 4; ++i)
    value |= static_cast<std::uint32_t>(static_cast<std::uint8_t>(bytes[at + i])) << (8 * i);
  return value;
}

void put_u32_le(std::string& bytes, std::size_t at, std::uint32_t value) {
  for (int i = 0; i < 4; ++i) bytes[at + i] = static_cast<char>(value >> (8 * i));
}

// ---------------------------------------------------------------------------------------
// Thrift compact protocol

TEST(ThriftCompact, VarintsAndZigzag) {
  {
    const auto b = bytes_of({0xDF, 0x89, 0x03});  // the spec's example: 50399
    CompactReader in(b.data(), b.size());
    EXPECT_EQ(in.read_varint(), 50399u);
    EXPECT_EQ(in.remaining(), 0u);
  }
  {
    // zigzag: 0 -> 0, 1 -> -1, 3 -> -2, 4 -> 2; 299 (0xAB 0x02) -> -150;
    // 0xFFFFFFFF (five bytes) -> INT32_MIN; ten bytes of all ones -> INT64_MIN.
    const auto b = bytes_of({0x00, 0x01, 0x03, 0x04, 0xAB, 0x02, 0xFF, 0xFF, 0xFF, 0xFF, 0x0F,
                             0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x01});
    CompactReader in(b.data(), b.size());
    EXPECT_EQ(in.read_zigzag(), 0);
    EXPECT_EQ(in.read_zigzag(), -1);
    EXPECT_EQ(in.read_zigzag(), -2);
    EXPECT_EQ(in.read_zigzag(), 2);
    EXPECT_EQ(in.read_zigzag(), -150);
    EXPECT_EQ(in.read_i32(CompactType::I32), std::numeric_limits<std::int32_t>::min());
    EXPECT_EQ(in.read_i64(CompactType::I64), std::numeric_limits<std::int64_t>::min());
    EXPECT_EQ(in.remaining(), 0u);
  }
  {
    const auto b = bytes_of({0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x01});
    CompactReader in(b.data(), b.size());
    EXPECT_THROW(in.read_varint(), DecodeError);  // 11 bytes
  }
  {
    const auto b = bytes_of({0x80, 0x80});
    CompactReader in(b.data(), b.size());
    EXPECT_THROW(in.read_varint(), DecodeError);  // continuation bit on the last byte
  }
  {
    const auto b = bytes_of({0x80, 0x80, 0x80, 0x80, 0x10});  // zigzag 2^32: not an i32
    CompactReader in(b.data(), b.size());
    EXPECT_THROW(in.read_i32(CompactType::I32), DecodeError);
  }
}

// A struct exercising every header form, hand-encoded:
//   1: i32 -3                 0x15 0x05              (delta 1, type 5; zigzag(-3) = 5)
//   2: bool true              0x11                   (delta 1, type BOOLEAN_TRUE)
//   4: binary "ab"            0x28 0x02 'a' 'b'      (delta 2, type 8)
//   300: i64 1000             0x06 0xD8 0x04 0xD0 0x0F (long form: zigzag(300) = 600)
//   301: bool false           0x12                   (delta 1 after a long-form id)
//   302: struct { 1: double 1.5 }  0x1C 0x17 <00 00 00 00 00 00 F8 3F> 0x00
//   303: list<i32> [1, -1, 64]     0x19 0x35 0x02 0x01 0x80 0x01
//   304: list<bool> [true, false]  0x19 0x22 0x01 0x00
//   320: map<binary,i32> {"k": 7}  0x0B 0x80 0x05 0x01 0x85 0x01 'k' 0x0E  (unknown: skipped)
//   321: list<i8> of 16 bytes      0x19 0xF3 0x10 <0..15>  (long list header)
//   stop                      0x00
std::vector<std::uint8_t> sample_struct_bytes() {
  std::vector<std::uint8_t> b = bytes_of({0x15, 0x05, 0x11, 0x28, 0x02, 'a', 'b', 0x06, 0xD8, 0x04,
                                          0xD0, 0x0F, 0x12, 0x1C, 0x17, 0x00, 0x00, 0x00, 0x00,
                                          0x00, 0x00, 0xF8, 0x3F, 0x00, 0x19, 0x35, 0x02, 0x01,
                                          0x80, 0x01, 0x19, 0x22, 0x01, 0x00, 0x0B, 0x80, 0x05,
                                          0x01, 0x85, 0x01, 'k', 0x0E, 0x19, 0xF3, 0x10});
  for (int i = 0; i < 16; ++i) b.push_back(static_cast<std::uint8_t>(i));
  b.push_back(0x00);
  return b;
}

struct SampleStruct {
  std::int32_t a = 0;
  bool b = false;
  std::string c;
  std::int64_t big_id = 0;
  bool flag = true;
  double nested = 0;
  std::vector<std::int32_t> numbers;
  std::vector<bool> bools;
  std::vector<std::int32_t> bytes16;
  std::vector<std::int16_t> seen_ids;
};

SampleStruct decode_sample(const std::vector<std::uint8_t>& bytes) {
  SampleStruct s;
  CompactReader in(bytes.data(), bytes.size());
  in.read_struct([&](const FieldHeader& f) {
    s.seen_ids.push_back(f.id);
    switch (f.id) {
      case 1: s.a = in.read_i32(f.type); return true;
      case 2: s.b = in.read_bool(f); return true;
      case 4: s.c = in.read_binary(f.type); return true;
      case 300: s.big_id = in.read_i64(f.type); return true;
      case 301: s.flag = in.read_bool(f); return true;
      case 302:
        in.read_struct([&](const FieldHeader& g) {
          if (g.id != 1) return false;
          s.nested = in.read_double(g.type);
          return true;
        });
        return true;
      case 303:
        in.read_list(f.type, [&](CompactType t) { s.numbers.push_back(in.read_i32(t)); });
        return true;
      case 304:
        in.read_list(f.type, [&](CompactType t) { s.bools.push_back(in.read_bool_element(t)); });
        return true;
      case 321:
        in.read_list(f.type, [&](CompactType t) { s.bytes16.push_back(in.read_i32(t)); });
        return true;
      default: return false;
    }
  });
  EXPECT_EQ(in.remaining(), 0u);
  return s;
}

TEST(ThriftCompact, StructWithEveryHeaderForm) {
  const SampleStruct s = decode_sample(sample_struct_bytes());
  EXPECT_EQ(s.a, -3);
  EXPECT_TRUE(s.b);
  EXPECT_EQ(s.c, "ab");
  EXPECT_EQ(s.big_id, 1000);
  EXPECT_FALSE(s.flag);
  EXPECT_EQ(s.nested, 1.5);
  EXPECT_EQ(s.numbers, (std::vector<std::int32_t>{1, -1, 64}));
  EXPECT_EQ(s.bools, (std::vector<bool>{true, false}));
  ASSERT_EQ(s.bytes16.size(), 16u);
  for (int i = 0; i < 16; ++i) EXPECT_EQ(s.bytes16[i], i);
  EXPECT_EQ(s.seen_ids, (std::vector<std::int16_t>{1, 2, 4, 300, 301, 302, 303, 304, 320, 321}));
}

TEST(ThriftCompact, EveryTruncationThrows) {
  const auto full = sample_struct_bytes();
  for (std::size_t cut = 0; cut < full.size(); ++cut) {
    const std::vector<std::uint8_t> part(full.begin(), full.begin() + cut);
    EXPECT_THROW(decode_sample(part), DecodeError) << "cut at " << cut;
  }
}

TEST(ThriftCompact, SkipsUnknownFieldsOfEveryType) {
  const auto full = sample_struct_bytes();
  CompactReader in(full.data(), full.size());
  int fields = 0;
  in.read_struct([&](const FieldHeader&) {
    ++fields;
    return false;
  });
  EXPECT_EQ(fields, 10);
  EXPECT_EQ(in.remaining(), 0u);
}

TEST(ThriftCompact, HostileHeadersThrowInsteadOfAllocatingOrRecursing) {
  {
    // A list claiming 2^31 elements in a 6-byte buffer.
    const auto b = bytes_of({0x19, 0xF5, 0x80, 0x80, 0x80, 0x80, 0x08});
    CompactReader in(b.data(), b.size());
    EXPECT_THROW(in.skip(CompactType::Struct), DecodeError);
  }
  {
    // A binary claiming 1 GiB.
    const auto b = bytes_of({0x18, 0x80, 0x80, 0x80, 0x80, 0x04, 'x'});
    CompactReader in(b.data(), b.size());
    EXPECT_THROW(in.skip(CompactType::Struct), DecodeError);
  }
  {
    // 10000 nested struct headers: a depth error, not a stack overflow.
    std::vector<std::uint8_t> b(10000, 0x1C);
    CompactReader in(b.data(), b.size());
    EXPECT_THROW(in.skip(CompactType::Struct), DecodeError);
  }
  {
    // Type id 14 does not exist.
    const auto b = bytes_of({0x1E, 0x00});
    CompactReader in(b.data(), b.size());
    EXPECT_THROW(in.skip(CompactType::Struct), DecodeError);
  }
  {
    // Asking for an i32 where the wire holds a binary.
    const auto b = bytes_of({0x18, 0x01, 'x', 0x00});
    CompactReader in(b.data(), b.size());
    EXPECT_THROW(in.read_struct([&](const FieldHeader& f) { return in.read_i32(f.type), true; }),
                 DecodeError);
  }
}

TEST(ThriftCompact, WriterProducesTheHandEncodedBytes) {
  CompactWriter w;
  w.begin_struct();
  w.field_i32(1, -3);
  w.field_bool(2, true);
  w.field_binary(4, "ab");
  w.field_i64(300, 1000);
  w.field_bool(301, false);
  w.field_struct_begin(302);
  w.field_double(1, 1.5);
  w.end_struct();
  w.field_list_header(303, CompactType::I32, 3);
  for (const int v : {1, -1, 64}) w.zigzag(v);
  w.field_list_header(304, CompactType::BoolFalse, 2);
  w.raw_byte(1);
  w.raw_byte(0);
  w.field_header(320, CompactType::Map);
  w.varint(1);
  w.raw_byte(0x85);
  w.binary("k");
  w.zigzag(7);
  w.field_list_header(321, CompactType::I8, 16);
  for (int i = 0; i < 16; ++i) w.raw_byte(static_cast<std::uint8_t>(i));
  w.end_struct();
  const auto expected = sample_struct_bytes();
  EXPECT_EQ(w.bytes(), std::string(expected.begin(), expected.end()));
}

// ---------------------------------------------------------------------------------------
// RLE / bit-packing hybrid

using Values = std::vector<std::uint32_t>;

Values rle(std::initializer_list<int> bytes, int bit_width, std::size_t count) {
  const auto b = bytes_of(bytes);
  return parquet::decode_rle_hybrid(b.data(), b.size(), bit_width, count);
}

TEST(RleHybrid, BitWidthOne) {
  // One bit-packed group (header 1 << 1 | 1 = 0x03) of 1,0,1,1,0,0,0,1, LSB first:
  // bits 0, 2, 3 and 7 set = 0x8D.
  EXPECT_EQ(rle({0x03, 0x8D}, 1, 8), (Values{1, 0, 1, 1, 0, 0, 0, 1}));
  // An RLE run of 12 ones (header 12 << 1 = 0x18, value byte 0x01), then 8 zeros packed.
  Values expected(12, 1);
  expected.insert(expected.end(), 8, 0);
  EXPECT_EQ(rle({0x18, 0x01, 0x03, 0x00}, 1, 20), expected);
  // Fewer values than the group holds: the padding is ignored.
  EXPECT_EQ(rle({0x03, 0x8D}, 1, 3), (Values{1, 0, 1}));
}

TEST(RleHybrid, BitWidthThreeSpecExample) {
  // parquet-format Encodings.md: 0..7 at 3 bits pack to 10001000 11000110 11111010.
  EXPECT_EQ(rle({0x03, 0x88, 0xC6, 0xFA}, 3, 8), (Values{0, 1, 2, 3, 4, 5, 6, 7}));
}

TEST(RleHybrid, BitWidthEightAndMixedRuns) {
  // RLE run of 300 x 0xAB (header 600 = 0xD8 0x04), then one packed group 1..8.
  Values expected(300, 0xAB);
  for (std::uint32_t v = 1; v <= 8; ++v) expected.push_back(v);
  EXPECT_EQ(rle({0xD8, 0x04, 0xAB, 0x03, 1, 2, 3, 4, 5, 6, 7, 8}, 8, 308), expected);

  // Width 3: five 6s (header 0x0A, value 0x06), packed 0..7, then two 5s; stop inside
  // the packed group too.
  EXPECT_EQ(rle({0x0A, 0x06, 0x03, 0x88, 0xC6, 0xFA, 0x04, 0x05}, 3, 15),
            (Values{6, 6, 6, 6, 6, 0, 1, 2, 3, 4, 5, 6, 7, 5, 5}));
  EXPECT_EQ(rle({0x0A, 0x06, 0x03, 0x88, 0xC6, 0xFA}, 3, 9), (Values{6, 6, 6, 6, 6, 0, 1, 2, 3}));

  // Width 0: runs carry no value bytes.
  EXPECT_EQ(rle({0x0A}, 0, 5), (Values{0, 0, 0, 0, 0}));
  // Width 32: four value bytes, little endian.
  EXPECT_EQ(rle({0x04, 0x78, 0x56, 0x34, 0x12}, 32, 2), (Values{0x12345678, 0x12345678}));
  // Width 12, one packed group: values 0xABC, 0x123, then zeros.
  // Bits: 0xABC | 0x123 << 12 = 0x123ABC -> bytes BC 3A 12, then 9 zero bytes.
  EXPECT_EQ(rle({0x03, 0xBC, 0x3A, 0x12, 0, 0, 0, 0, 0, 0, 0, 0, 0}, 12, 2),
            (Values{0xABC, 0x123}));
}

TEST(RleHybrid, MalformedRunsThrow) {
  using parquet::FormatError;
  EXPECT_THROW(rle({0x03, 0x88, 0xC6}, 3, 8), FormatError);   // packed group cut short
  EXPECT_THROW(rle({0x0A, 0x09}, 3, 5), FormatError);          // 9 does not fit 3 bits
  EXPECT_THROW(rle({0x0A, 0x01}, 1, 6), FormatError);          // runs end before count
  EXPECT_THROW(rle({0x0A}, 1, 5), FormatError);                // value byte missing
  EXPECT_THROW(rle({0x80, 0x80}, 1, 1), FormatError);          // header cut off
  EXPECT_THROW(rle({0x02, 0x01}, 33, 1), FormatError);         // bit width out of range
  EXPECT_THROW(rle({}, 1, 1), FormatError);
  EXPECT_NO_THROW(rle({}, 1, 0));
  // A final packed run cut after its last needed byte is accepted (writers do that).
  EXPECT_EQ(rle({0x05, 0x88, 0xC6, 0xFA, 0x88}, 3, 10), (Values{0, 1, 2, 3, 4, 5, 6, 7, 0, 1}));
}

TEST(RleHybrid, EncoderRoundTripsEveryWidth) {
  std::mt19937 random(7);
  for (int width = 0; width <= 32; ++width) {
    const std::uint64_t limit = width == 32 ? 0xffffffffull : (1ull << width) - 1;
    std::uniform_int_distribution<std::uint64_t> value(0, limit);
    Values values;
    for (int block = 0; block < 40; ++block) {
      const std::uint32_t v = static_cast<std::uint32_t>(value(random));
      const std::size_t length = random() % 3 == 0 ? 5 + random() % 40 : 1;
      values.insert(values.end(), length, v);
    }
    const std::string encoded = parquet::encode_rle_hybrid(values, width);
    const auto* data = reinterpret_cast<const std::uint8_t*>(encoded.data());
    EXPECT_EQ(parquet::decode_rle_hybrid(data, encoded.size(), width, values.size()), values)
        << "bit width " << width;
  }
}

// ---------------------------------------------------------------------------------------
// Files written here

Column make_column(const std::string& name, PhysicalType type, parquet::ColumnValues values,
                   std::vector<std::uint8_t> valid = {}) {
  Column c;
  c.name = name;
  c.type = type;
  c.values = std::move(values);
  c.valid = std::move(valid);
  return c;
}

ColumnToWrite to_write(Column column, bool optional, Encoding encoding, Codec codec,
                       DataPageVersion version, std::size_t rows_per_page = 0) {
  ColumnToWrite c;
  c.column = std::move(column);
  c.optional = optional;
  c.options.encoding = encoding;
  c.options.codec = codec;
  c.options.page_version = version;
  c.options.rows_per_page = rows_per_page;
  return c;
}

// The dense values a reader must return: nulls hold the default value.
template <class T>
std::vector<T> with_nulls_defaulted(std::vector<T> values, const std::vector<std::uint8_t>& valid) {
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!valid.empty() && !valid[i]) values[i] = T{};
  return values;
}

struct MixedTable {
  std::vector<ColumnToWrite> columns;
  std::size_t rows = 50;
};

MixedTable mixed_table() {
  MixedTable t;
  const std::size_t n = t.rows;
  std::vector<std::int64_t> ids;
  std::vector<double> scores;
  std::vector<std::uint8_t> score_valid, name_valid, flags, flags_plain, flags_plain_valid;
  std::vector<std::string> names;
  std::vector<std::int32_t> small;
  const std::vector<std::string> vocabulary = {"vehicle", "pedestrian", "", "cyclist", "bus"};
  for (std::size_t i = 0; i < n; ++i) {
    ids.push_back(static_cast<std::int64_t>(i) * 1000003 - 7'000'000'000LL);
    scores.push_back(i % 3 == 0 ? 0.0 : std::ldexp(1.0, static_cast<int>(i)) / 3.0 - 1e-300);
    score_valid.push_back(i % 3 == 0 ? 0 : 1);
    names.push_back(vocabulary[(i * 7) % vocabulary.size()]);
    name_valid.push_back(i % 11 == 4 ? 0 : 1);
    flags.push_back(i < 20 ? 1 : (i < 30 ? 0 : static_cast<std::uint8_t>((i * 5) % 3 == 0)));
    flags_plain.push_back(static_cast<std::uint8_t>(i % 2));
    flags_plain_valid.push_back(i % 4 == 1 ? 0 : 1);
    small.push_back(42);
  }
  t.columns.push_back(to_write(make_column("id", PhysicalType::Int64, ids), false, Encoding::Plain,
                               Codec::Snappy, DataPageVersion::V1, 7));
  t.columns.push_back(to_write(make_column("score", PhysicalType::Double, scores, score_valid), true,
                               Encoding::Plain, Codec::Uncompressed, DataPageVersion::V1));
  t.columns.push_back(to_write(make_column("name", PhysicalType::ByteArray, names, name_valid), true,
                               Encoding::RleDictionary, Codec::Snappy, DataPageVersion::V2, 6));
  t.columns.push_back(to_write(make_column("flag", PhysicalType::Boolean, flags), false, Encoding::Rle,
                               Codec::Uncompressed, DataPageVersion::V2));
  t.columns.push_back(to_write(make_column("flag_plain", PhysicalType::Boolean, flags_plain,
                                           flags_plain_valid),
                               true, Encoding::Plain, Codec::Snappy, DataPageVersion::V1, 9));
  t.columns.push_back(to_write(make_column("small", PhysicalType::Int32, small), false,
                               Encoding::PlainDictionary, Codec::Uncompressed, DataPageVersion::V1));
  t.columns.push_back(to_write(make_column("flag_rle_v1", PhysicalType::Boolean, flags, name_valid),
                               true, Encoding::Rle, Codec::Snappy, DataPageVersion::V1, 16));
  t.columns.push_back(to_write(make_column("ratio", PhysicalType::Float,
                                           std::vector<float>(n, 0.25f), score_valid),
                               true, Encoding::RleDictionary, Codec::Uncompressed,
                               DataPageVersion::V2, 13));
  return t;
}

template <class T>
void expect_column_round_trips(const ParquetFile& file, const ColumnToWrite& written) {
  SCOPED_TRACE(written.column.name);
  const Column read = file.read_column(written.column.name);
  EXPECT_EQ(read.name, written.column.name);
  EXPECT_EQ(read.type, written.column.type);
  const auto& original = std::get<std::vector<T>>(written.column.values);
  std::vector<std::uint8_t> expected_valid = written.column.valid;
  if (expected_valid.empty()) expected_valid.assign(original.size(), 1);
  EXPECT_EQ(read.valid, expected_valid);
  const std::vector<T> expected = with_nulls_defaulted(original, written.column.valid);
  const auto& actual = read.as<T>();
  ASSERT_EQ(actual.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    if constexpr (std::is_floating_point_v<T>) {
      using Bits = std::conditional_t<sizeof(T) == 8, std::uint64_t, std::uint32_t>;
      EXPECT_EQ(std::bit_cast<Bits>(actual[i]), std::bit_cast<Bits>(expected[i])) << "row " << i;
    } else {
      EXPECT_EQ(actual[i], expected[i]) << "row " << i;
    }
  }
}

void expect_table_round_trips(const ParquetFile& file, const MixedTable& t) {
  ASSERT_EQ(file.columns().size(), t.columns.size());
  EXPECT_EQ(file.num_rows(), static_cast<std::int64_t>(t.rows));
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    const ColumnToWrite& w = t.columns[c];
    EXPECT_EQ(file.columns()[c].name, w.column.name);
    EXPECT_EQ(file.columns()[c].type, w.column.type);
    EXPECT_EQ(file.columns()[c].optional(), w.optional);
    std::visit(
        [&](const auto& values) {
          using T = typename std::decay_t<decltype(values)>::value_type;
          expect_column_round_trips<T>(file, w);
        },
        w.column.values);
  }
}

TEST(ParquetWriter, MixedTableRoundTripsThroughEveryPagePath) {
  const MixedTable t = mixed_table();
  parquet::WriteOptions options;
  options.rows_per_row_group = 20;  // 20 + 20 + 10 rows
  options.key_value_metadata = {{"origin", "parquet_test"}, {"empty", ""}};
  const std::string bytes = parquet::write_parquet(t.columns, options);
  const fs::path path = prime::testing::scratch_dir("parquet_mixed") / "mixed.parquet";
  prime::testing::write_file(path, bytes);

  const ParquetFile file = ParquetFile::open(path.string());
  ASSERT_EQ(file.row_groups().size(), 3u);
  EXPECT_EQ(file.row_groups()[2].num_rows, 10);
  EXPECT_EQ(file.key_value_metadata(), options.key_value_metadata);
  EXPECT_EQ(file.created_by(), options.created_by);
  const parquet::ColumnInfo& name = file.columns()[2];
  EXPECT_EQ(name.logical_type, parquet::kLogicalString);
  EXPECT_EQ(name.converted_type, parquet::kConvertedUtf8);
  EXPECT_EQ(file.row_groups()[0].columns[2].codec, Codec::Snappy);
  EXPECT_TRUE(file.row_groups()[0].columns[2].dictionary_page_offset.has_value());
  EXPECT_EQ(file.find_column("flag"), 3u);
  EXPECT_FALSE(file.find_column("nope"));
  expect_table_round_trips(file, t);

  // The same table in one row group and one page per column.
  expect_table_round_trips(ParquetFile::parse("mixed-one-group", parquet::write_parquet(t.columns)), t);
}

TEST(ParquetWriter, NullOnlyAndEmptyTables) {
  const std::vector<std::uint8_t> none(30, 0);
  std::vector<ColumnToWrite> columns = {
      to_write(make_column("all_null", PhysicalType::ByteArray, std::vector<std::string>(30), none),
               true, Encoding::RleDictionary, Codec::Snappy, DataPageVersion::V1),
      to_write(make_column("all_null_v2", PhysicalType::Double, std::vector<double>(30), none), true,
               Encoding::Plain, Codec::Snappy, DataPageVersion::V2)};
  const ParquetFile file = ParquetFile::parse("nulls", parquet::write_parquet(columns));
  for (const auto& name : {"all_null", "all_null_v2"}) {
    const Column c = file.read_column(name);
    EXPECT_EQ(c.valid, none) << name;
  }

  for (auto& c : columns) {
    std::visit([](auto& v) { v.clear(); }, c.column.values);
    c.column.valid.clear();
  }
  const ParquetFile empty = ParquetFile::parse("empty", parquet::write_parquet(columns));
  EXPECT_EQ(empty.num_rows(), 0);
  EXPECT_EQ(empty.read_column("all_null").size(), 0u);
}

TEST(ParquetWriter, ZstdColumnRoundTrips) {
  std::vector<std::int64_t> values(1000);
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = static_cast<std::int64_t>(i / 10);
  const std::vector<ColumnToWrite> columns = {
      to_write(make_column("z1", PhysicalType::Int64, values), false, Encoding::Plain, Codec::Zstd,
               DataPageVersion::V1, 300),
      to_write(make_column("z2", PhysicalType::Int64, values), false, Encoding::RleDictionary,
               Codec::Zstd, DataPageVersion::V2, 300)};
  std::string bytes;
  try {
    bytes = parquet::write_parquet(columns);
  } catch (const std::invalid_argument&) {
    GTEST_SKIP() << "built without libzstd";
  }
  const ParquetFile file = ParquetFile::parse("zstd", bytes);
  EXPECT_EQ(file.read_column("z1").as<std::int64_t>(), values);
  EXPECT_EQ(file.read_column("z2").as<std::int64_t>(), values);
}

// A file holding only a footer with the given schema (no row groups), for schema checks.
std::string footer_only_file(const std::function<void(CompactWriter&)>& schema_leaves, int leaves) {
  CompactWriter w;
  w.begin_struct();
  w.field_i32(1, 1);
  w.field_list_header(2, CompactType::Struct, static_cast<std::uint32_t>(leaves + 1));
  w.begin_struct();
  w.field_binary(4, "schema");
  w.field_i32(5, 1);
  w.end_struct();
  schema_leaves(w);
  w.field_i64(3, 0);
  w.field_list_header(4, CompactType::Struct, 0);
  w.end_struct();
  std::string file = "PAR1" + w.bytes();
  std::string length(4, '\0');
  put_u32_le(length, 0, static_cast<std::uint32_t>(w.bytes().size()));
  return file + length + "PAR1";
}

std::string leaf_file(int physical_type, int repetition) {
  return footer_only_file(
      [&](CompactWriter& w) {
        w.begin_struct();
        w.field_i32(1, physical_type);
        w.field_i32(2, 12);
        w.field_i32(3, repetition);
        w.field_binary(4, "legacy");
        w.end_struct();
      },
      1);
}

template <class F>
std::string read_error_of(F&& action) {
  try {
    action();
  } catch (const ReadError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ParquetFile, UnsupportedSchemasAreNamed) {
  // INT96 and FIXED_LEN_BYTE_ARRAY open but refuse to decode.
  for (const int type : {3, 7}) {
    const ParquetFile file = ParquetFile::parse("legacy.parquet", leaf_file(type, 1));
    const std::string message = read_error_of([&] { file.read_column("legacy"); });
    EXPECT_NE(message.find("legacy.parquet: column legacy"), std::string::npos) << message;
    EXPECT_NE(message.find(type == 3 ? "INT96" : "FIXED_LEN_BYTE_ARRAY"), std::string::npos) << message;
    EXPECT_NE(message.find("not supported"), std::string::npos) << message;
  }
  // A REPEATED leaf.
  const std::string repeated =
      read_error_of([&] { ParquetFile::parse("rep.parquet", leaf_file(1, 2)); });
  EXPECT_NE(repeated.find("column \"legacy\" is REPEATED"), std::string::npos) << repeated;
  // A nested group with one leaf inside.
  const std::string nested_file = footer_only_file(
      [](CompactWriter& w) {
        w.begin_struct();
        w.field_i32(3, 1);
        w.field_binary(4, "pose");
        w.field_i32(5, 1);
        w.end_struct();
        w.begin_struct();
        w.field_i32(1, 5);
        w.field_i32(3, 0);
        w.field_binary(4, "x");
        w.end_struct();
      },
      2);
  const std::string nested = read_error_of([&] { ParquetFile::parse("nested.parquet", nested_file); });
  EXPECT_NE(nested.find("column \"pose\" is a nested group"), std::string::npos) << nested;
  const std::string missing = read_error_of([&] {
    ParquetFile::parse("legacy.parquet", leaf_file(3, 1)).read_column("nope");
  });
  EXPECT_NE(missing.find("no column \"nope\""), std::string::npos) << missing;
}

// Writes a one-column UNCOMPRESSED table and returns the bytes plus the offset of its
// first data page, whose header the writer lays out as
//   0x15 <type> 0x15 <uncompressed size> 0x15 <compressed size> <sub-header...>
// with one-byte zigzag sizes while pages stay under 64 bytes.
struct SmallFile {
  std::string bytes;
  std::size_t page = 0;
};

SmallFile small_file(Encoding encoding, Codec codec) {
  const std::vector<std::string> values = {"c", "c", "c", "a", "b", "c", "c", "c", "c", "c"};
  const std::vector<ColumnToWrite> columns = {to_write(
      make_column("s", PhysicalType::ByteArray, values), false, encoding, codec, DataPageVersion::V1)};
  SmallFile f;
  f.bytes = parquet::write_parquet(columns);
  f.page = static_cast<std::size_t>(
      ParquetFile::parse("small", f.bytes).row_groups()[0].columns[0].data_page_offset);
  return f;
}

TEST(ParquetMalformed, TargetedHeaderFaultsNameTheirPlace) {
  const auto expect_fault = [](const std::string& bytes, const std::string& where,
                               const std::string& what) {
    const std::string message = read_error_of([&] {
      ParquetFile::parse("fault.parquet", bytes).read_column("s");
    });
    EXPECT_NE(message.find("fault.parquet: " + where), std::string::npos) << message;
    EXPECT_NE(message.find(what), std::string::npos) << message;
  };
  const SmallFile plain = small_file(Encoding::Plain, Codec::Uncompressed);
  ASSERT_EQ(static_cast<std::uint8_t>(plain.bytes[plain.page]), 0x15);
  ASSERT_EQ(static_cast<std::uint8_t>(plain.bytes[plain.page + 4]), 0x15);
  EXPECT_EQ(ParquetFile::parse("ok", plain.bytes).read_column("s").as<std::string>()[3], "a");
  {
    std::string b = plain.bytes;
    b[plain.page + 5] = 0x7E;  // compressed size 63: beyond the chunk
    expect_fault(b, "column s, row group 0, page 0", "left in the column chunk");
  }
  {
    std::string b = plain.bytes;
    b[plain.page + 3] = static_cast<char>(b[plain.page + 3] + 2);  // uncompressed size + 1
    expect_fault(b, "column s, row group 0, page 0", "uncompressed page declares");
  }
  {
    // DataPageHeader.num_values is the first field of the sub-header: 0x2C 0x15 <count>.
    std::string b = plain.bytes;
    ASSERT_EQ(static_cast<std::uint8_t>(b[plain.page + 6]), 0x2C);
    b[plain.page + 8] = 2 * 11;  // 11 values in a 10-row chunk
    expect_fault(b, "column s, row group 0, page 0", "page holds 11 values");
    b[plain.page + 8] = 2 * 9;  // 9: the chunk then runs out one value short
    expect_fault(b, "column s, row group 0", "column chunk ends after 9 of 10 values");
  }
  {
    std::string b = plain.bytes;
    b[plain.page + 1] = 2 * 9;  // page type 9 does not exist
    expect_fault(b, "column s, row group 0, page 0", "unknown page type 9");
  }
  {
    std::string b = plain.bytes;
    b[plain.page + 10] = 2 * 5;  // encoding DELTA_BINARY_PACKED
    expect_fault(b, "column s, row group 0, page 0", "DELTA_BINARY_PACKED is not supported");
  }

  // Dictionary {c, a, b}: shrink the dictionary page's declared size from 3 to 2 so
  // index 2 ("b") points past it. Its sub-header is field 7, four after field 3:
  // 0x4C 0x15 <zigzag 3 = 6>.
  const SmallFile dict = small_file(Encoding::RleDictionary, Codec::Uncompressed);
  const std::size_t dict_page = static_cast<std::size_t>(
      *ParquetFile::parse("dict", dict.bytes).row_groups()[0].columns[0].dictionary_page_offset);
  ASSERT_EQ(static_cast<std::uint8_t>(dict.bytes[dict_page + 6]), 0x4C);
  ASSERT_EQ(static_cast<std::uint8_t>(dict.bytes[dict_page + 8]), 6);
  {
    std::string b = dict.bytes;
    b[dict_page + 8] = 4;
    expect_fault(b, "column s, row group 0, page 1",
                 "dictionary index 2 out of range (dictionary has 2 entries)");
  }

  // Snappy: garbage in the compressed body.
  const SmallFile snappy = small_file(Encoding::Plain, Codec::Snappy);
  {
    std::string b = snappy.bytes;
    ASSERT_EQ(static_cast<std::uint8_t>(b[snappy.page + 6]), 0x2C);
    const std::size_t header_bytes = 6 + 1 + 8 + 2;  // sizes, sub-header, both stops
    for (std::size_t i = snappy.page + header_bytes; i < snappy.page + header_bytes + 6; ++i)
      b[i] = static_cast<char>(0xFF);
    expect_fault(b, "column s, row group 0, page 0", "snappy");
  }

  // Footer length beyond the file.
  {
    std::string b = plain.bytes;
    put_u32_le(b, b.size() - 8, static_cast<std::uint32_t>(b.size()));
    const std::string message = read_error_of([&] { ParquetFile::parse("fault.parquet", b); });
    EXPECT_NE(message.find("fault.parquet: footer: footer length"), std::string::npos) << message;
  }
}

// ---------------------------------------------------------------------------------------
// The real Argoverse 2 file

std::string read_bytes(const fs::path& path) { return prime::testing::read_file(path); }

TEST(ParquetAv2, FooterDescribesTheOfficialSchema) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const ParquetFile file = ParquetFile::open(scenario_file(data, ".parquet").string());
  EXPECT_EQ(file.num_rows(), 2434);
  std::vector<std::string> names;
  for (const auto& c : file.columns()) names.push_back(c.name);
  EXPECT_EQ(names, (std::vector<std::string>{
                       "observed", "track_id", "object_type", "object_category", "timestep",
                       "position_x", "position_y", "heading", "velocity_x", "velocity_y",
                       "scenario_id", "start_timestamp", "end_timestamp", "num_timestamps",
                       "focal_track_id", "city", "map_id", "slice_id"}));
  const auto type_of = [&](const std::string& name) { return file.columns()[*file.find_column(name)].type; };
  EXPECT_EQ(type_of("observed"), PhysicalType::Boolean);
  EXPECT_EQ(type_of("track_id"), PhysicalType::ByteArray);
  EXPECT_EQ(type_of("timestep"), PhysicalType::Int64);
  EXPECT_EQ(type_of("position_x"), PhysicalType::Double);
  EXPECT_EQ(type_of("start_timestamp"), PhysicalType::Double);  // float64 in this file
  for (const auto& group : file.row_groups())
    for (const auto& chunk : group.columns) {
      EXPECT_EQ(chunk.codec, Codec::Snappy);
      EXPECT_NE(std::find(chunk.encodings.begin(), chunk.encodings.end(), Encoding::Plain),
                chunk.encodings.end());
    }
  bool has_pandas = false;
  for (const auto& [key, value] : file.key_value_metadata()) has_pandas |= key == "pandas";
  EXPECT_TRUE(has_pandas);
  EXPECT_NE(file.created_by().find("fastparquet"), std::string::npos);
  // Every column decodes, including the ones the scenario adapter ignores.
  for (std::size_t c = 0; c < file.columns().size(); ++c)
    EXPECT_EQ(file.read_column(c).size(), 2434u) << file.columns()[c].name;
}

TEST(ParquetAv2, RowsMatchTheCsvTwinExactly) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const Av2ScenarioRows pq = read_av2_scenario_parquet(scenario_file(data, ".parquet").string());
  const Av2ScenarioRows csv = read_av2_scenario_csv(scenario_file(data, ".csv").string());
  ASSERT_EQ(pq.size(), 2434u);
  ASSERT_EQ(csv.size(), pq.size());
  const auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
  // Every row, every column; doubles compared bit for bit (stricter than ==).
  std::size_t mismatched_rows = 0;
  for (std::size_t i = 0; i < pq.size(); ++i) {
    std::string differing;
    const auto check = [&](bool same, const char* column) {
      if (!same) differing += std::string(differing.empty() ? "" : ", ") + column;
    };
    check(pq.observed[i] == csv.observed[i], "observed");
    check(pq.track_id[i] == csv.track_id[i], "track_id");
    check(pq.object_type[i] == csv.object_type[i], "object_type");
    check(pq.object_category[i] == csv.object_category[i], "object_category");
    check(pq.timestep[i] == csv.timestep[i], "timestep");
    check(bits(pq.position_x[i]) == bits(csv.position_x[i]), "position_x");
    check(bits(pq.position_y[i]) == bits(csv.position_y[i]), "position_y");
    check(bits(pq.heading[i]) == bits(csv.heading[i]), "heading");
    check(bits(pq.velocity_x[i]) == bits(csv.velocity_x[i]), "velocity_x");
    check(bits(pq.velocity_y[i]) == bits(csv.velocity_y[i]), "velocity_y");
    check(pq.scenario_id[i] == csv.scenario_id[i], "scenario_id");
    check(pq.start_timestamp[i] == csv.start_timestamp[i], "start_timestamp");
    check(pq.end_timestamp[i] == csv.end_timestamp[i], "end_timestamp");
    check(pq.num_timestamps[i] == csv.num_timestamps[i], "num_timestamps");
    check(pq.focal_track_id[i] == csv.focal_track_id[i], "focal_track_id");
    check(pq.city[i] == csv.city[i], "city");
    check(pq.where[i] == "row " + std::to_string(i), "where");
    if (!differing.empty() && ++mismatched_rows <= 10)
      ADD_FAILURE() << "row " << i << " (" << csv.where[i] << "): " << differing << " differ";
  }
  EXPECT_EQ(mismatched_rows, 0u);

  const std::set<std::string> tracks(pq.track_id.begin(), pq.track_id.end());
  EXPECT_EQ(tracks.size(), 58u);
  const std::set<std::int64_t> steps(pq.timestep.begin(), pq.timestep.end());
  EXPECT_EQ(steps.size(), 110u);
  EXPECT_EQ(*steps.begin(), 0);
  EXPECT_EQ(*steps.rbegin(), 109);
  EXPECT_EQ(pq.num_timestamps.front(), 110);
  EXPECT_EQ(pq.focal_track_id.front(), "138951");
  EXPECT_EQ(pq.city.front(), "austin");
  EXPECT_EQ(pq.start_timestamp.front(), 315986559459579000);
}

TEST(ParquetAv2, TimestampsStoredAsDoublesBecomeTheirDecimalIntegers) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const ParquetFile file = ParquetFile::open(scenario_file(data, ".parquet").string());
  const double stored = file.read_column("start_timestamp").as<double>().front();
  // The float64 nearest 315986559459579000 is 315986559459579008 (doubles are 64 apart
  // there); its shortest decimal, 3.15986559459579e17, is the value the CSV carries.
  EXPECT_EQ(static_cast<std::int64_t>(stored), 315986559459579008);
  const Av2ScenarioRows rows = read_av2_scenario_parquet(scenario_file(data, ".parquet").string());
  EXPECT_EQ(rows.start_timestamp.front(), 315986559459579000);
  EXPECT_EQ(rows.end_timestamp.front(), 315986570359579000);
}

TEST(ParquetAv2, AdapterAcceptsOtherIntegerWidthsAndReportsGaps) {
  PRIME_REQUIRE_SHARED_DATA(data);
  // Rebuild the table with INT32 timesteps/categories, INT64 timestamps and integer
  // focal track ids, then with a column missing and with a null.
  const ParquetFile original = ParquetFile::open(scenario_file(data, ".parquet").string());
  const Av2ScenarioRows reference = read_av2_scenario_parquet(original.path());
  std::vector<ColumnToWrite> columns;
  for (const auto& info : original.columns()) {
    Column c = original.read_column(info.name);
    if (info.name == "timestep" || info.name == "object_category") {
      const auto& wide = c.as<std::int64_t>();
      c = make_column(info.name, PhysicalType::Int32, std::vector<std::int32_t>(wide.begin(), wide.end()));
    } else if (info.name == "start_timestamp" || info.name == "end_timestamp") {
      c = make_column(info.name, PhysicalType::Int64,
                      info.name == "start_timestamp" ? reference.start_timestamp : reference.end_timestamp);
    } else if (info.name == "focal_track_id") {  // track_id has "AV", not a number
      std::vector<std::int64_t> ids;
      for (const auto& s : c.as<std::string>()) ids.push_back(std::stoll(s));
      c = make_column(info.name, PhysicalType::Int64, ids);
    }
    columns.push_back(to_write(std::move(c), info.optional(), Encoding::Plain, Codec::Snappy,
                               DataPageVersion::V2, 500));
  }
  const fs::path dir = prime::testing::scratch_dir("parquet_av2_widths");
  prime::testing::write_file(dir / "narrow.parquet", parquet::write_parquet(columns));
  const Av2ScenarioRows narrow = read_av2_scenario_parquet((dir / "narrow.parquet").string());
  EXPECT_EQ(narrow.timestep, reference.timestep);
  EXPECT_EQ(narrow.object_category, reference.object_category);
  EXPECT_EQ(narrow.start_timestamp, reference.start_timestamp);
  EXPECT_EQ(narrow.focal_track_id, reference.focal_track_id);
  EXPECT_EQ(narrow.position_x, reference.position_x);

  std::vector<ColumnToWrite> without_heading;
  for (const auto& c : columns)
    if (c.column.name != "heading") without_heading.push_back(c);
  prime::testing::write_file(dir / "missing.parquet", parquet::write_parquet(without_heading));
  const std::string missing = read_error_of([&] { read_av2_scenario_parquet((dir / "missing.parquet").string()); });
  EXPECT_NE(missing.find("missing.parquet"), std::string::npos) << missing;
  EXPECT_NE(missing.find("missing column \"heading\""), std::string::npos) << missing;

  std::vector<ColumnToWrite> fractional = columns;
  for (auto& c : fractional)
    if (c.column.name == "end_timestamp") {
      std::vector<double> stamps(2434, 3.15986570359579e17);
      stamps[7] = 1.5;
      c.column = make_column("end_timestamp", PhysicalType::Double, stamps);
    }
  prime::testing::write_file(dir / "fraction.parquet", parquet::write_parquet(fractional));
  try {
    const Av2ScenarioRows rows = read_av2_scenario_parquet((dir / "fraction.parquet").string());
    ADD_FAILURE() << "a fractional timestamp was accepted";
  } catch (const ReadError& e) {
    EXPECT_EQ(e.where(), "row 7");
    EXPECT_NE(e.problem().find("end_timestamp holds 1.5, expected an integer"), std::string::npos)
        << e.what();
  }

  std::vector<ColumnToWrite> with_null = columns;
  for (auto& c : with_null)
    if (c.column.name == "velocity_x") {
      c.optional = true;
      c.column.valid.assign(2434, 1);
      c.column.valid[1234] = 0;
    }
  prime::testing::write_file(dir / "null.parquet", parquet::write_parquet(with_null));
  try {
    read_av2_scenario_parquet((dir / "null.parquet").string());
    ADD_FAILURE() << "a null velocity_x was accepted";
  } catch (const ReadError& e) {
    EXPECT_EQ(e.where(), "row 1234");
    EXPECT_NE(e.problem().find("velocity_x"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------
// Malformed copies of the real file

void expect_read_error_naming(const std::string& name, const std::string& bytes, const std::string& note) {
  try {
    const ParquetFile file = ParquetFile::parse(name, bytes);
    for (std::size_t c = 0; c < file.columns().size(); ++c) file.read_column(c);
    ADD_FAILURE() << note << ": no error";
  } catch (const ReadError& e) {
    EXPECT_EQ(e.file(), name) << note;
    EXPECT_EQ(std::string(e.what()).rfind(name + ": ", 0), 0u) << note << ": " << e.what();
  }
}

TEST(ParquetMalformed, TruncatedAtManyOffsets) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const std::string name = scenario_file(data, ".parquet").string();
  const std::string bytes = read_bytes(name);
  std::vector<std::size_t> cuts;
  for (std::size_t cut = 0; cut < bytes.size(); cut += 61) cuts.push_back(cut);
  for (std::size_t k = 1; k <= 64; ++k) cuts.push_back(bytes.size() - k);
  for (const std::size_t cut : cuts)
    expect_read_error_naming(name, bytes.substr(0, cut), "cut at " + std::to_string(cut));
}

TEST(ParquetMalformed, FooterCutShortInsideItsThrift) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const std::string name = scenario_file(data, ".parquet").string();
  const std::string bytes = read_bytes(name);
  const std::uint32_t footer_length = read_u32_le(bytes, bytes.size() - 8);
  const std::size_t footer_start = bytes.size() - 8 - footer_length;
  // Keep the magic and a consistent length, but only the first k footer bytes.
  for (std::uint32_t k = 0; k < footer_length; k += (k < 300 ? 1 : 13)) {
    std::string cut = bytes.substr(0, footer_start + k) + std::string(4, '\0') + "PAR1";
    put_u32_le(cut, footer_start + k, k);
    try {
      ParquetFile::parse(name, cut);
      ADD_FAILURE() << "footer cut to " << k << " bytes parsed";
    } catch (const ReadError& e) {
      EXPECT_EQ(e.file(), name);
      EXPECT_EQ(e.where(), "footer") << e.what();
    }
  }
}

TEST(ParquetMalformed, DataCutShortInsidePages) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const std::string name = scenario_file(data, ".parquet").string();
  const std::string bytes = read_bytes(name);
  const ParquetFile original = ParquetFile::parse(name, bytes);
  std::vector<Column> reference;
  for (std::size_t c = 0; c < original.columns().size(); ++c) reference.push_back(original.read_column(c));
  const std::uint32_t footer_length = read_u32_le(bytes, bytes.size() - 8);
  const std::size_t footer_start = bytes.size() - 8 - footer_length;
  const std::string tail = bytes.substr(footer_start);
  // Drop the data from `cut` on, keeping the footer: chunks that ended before the cut
  // still read identically, every other one must fail.
  for (std::size_t cut = 4; cut < footer_start; cut += 97) {
    const ParquetFile file = ParquetFile::parse(name, bytes.substr(0, cut) + tail);
    for (std::size_t c = 0; c < file.columns().size(); ++c) {
      const auto& chunk = file.row_groups()[0].columns[c];
      const std::int64_t start = chunk.dictionary_page_offset.value_or(chunk.data_page_offset);
      const bool intact = static_cast<std::size_t>(start + chunk.total_compressed_size) <= cut;
      try {
        const Column column = file.read_column(c);
        EXPECT_TRUE(intact) << "cut " << cut << " column " << c;
        EXPECT_EQ(column.valid, reference[c].valid);
        EXPECT_TRUE(column.values == reference[c].values) << "cut " << cut << " column " << c;
      } catch (const ReadError& e) {
        EXPECT_FALSE(intact) << e.what();
        EXPECT_EQ(e.file(), name);
      }
    }
  }
}

TEST(ParquetMalformed, WrongMagic) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const std::string name = scenario_file(data, ".parquet").string();
  const std::string bytes = read_bytes(name);
  std::string head = bytes;
  head[3] = '2';
  const std::string head_error = read_error_of([&] { ParquetFile::parse(name, head); });
  EXPECT_NE(head_error.find(name + ": no PAR1 magic at the start"), std::string::npos) << head_error;
  std::string tail = bytes;
  tail[tail.size() - 1] = 'X';
  const std::string tail_error = read_error_of([&] { ParquetFile::parse(name, tail); });
  EXPECT_NE(tail_error.find(name + ": footer: no PAR1 magic at the end"), std::string::npos) << tail_error;
  EXPECT_NE(read_error_of([&] { ParquetFile::parse(name, ""); }).find("too short"), std::string::npos);
  EXPECT_NE(read_error_of([&] { ParquetFile::open("/nonexistent/x.parquet"); })
                .find("/nonexistent/x.parquet: cannot open"),
            std::string::npos);
  EXPECT_NE(read_error_of([&] { read_av2_scenario_parquet(scenario_file(data, ".csv").string()); })
                .find("not a Parquet file"),
            std::string::npos);
}

TEST(ParquetMalformed, FlippedPageHeaderBytesNeverYieldWrongData) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const std::string name = scenario_file(data, ".parquet").string();
  const std::string bytes = read_bytes(name);
  const ParquetFile original = ParquetFile::parse(name, bytes);
  std::size_t flips = 0, errors = 0;
  for (std::size_t c = 0; c < original.columns().size(); ++c) {
    const Column reference = original.read_column(c);
    const auto& chunk = original.row_groups()[0].columns[c];
    const auto page = static_cast<std::size_t>(chunk.data_page_offset);
    const auto* raw = reinterpret_cast<const std::uint8_t*>(bytes.data());
    CompactReader header(raw + page, bytes.size() - page);
    header.skip(CompactType::Struct);
    for (std::size_t at = page; at < page + header.position(); ++at)
      for (const int mask : {0xFF, 0x01, 0x10, 0x80}) {
        std::string flipped = bytes;
        flipped[at] = static_cast<char>(flipped[at] ^ mask);
        ++flips;
        try {
          const Column column = ParquetFile::parse(name, flipped).read_column(c);
          // Survivable only where the byte does not matter to the data (statistics).
          EXPECT_TRUE(column.values == reference.values && column.valid == reference.valid)
              << "flip at " << at << " mask " << mask << " silently changed column "
              << original.columns()[c].name;
        } catch (const ReadError& e) {
          ++errors;
          EXPECT_EQ(e.file(), name);
          EXPECT_NE(e.where().find("column " + original.columns()[c].name), std::string::npos)
              << e.what();
        }
      }
  }
  std::cout << "[ flips  ] " << flips << " page-header byte flips, " << errors << " ReadErrors\n";
  EXPECT_GT(errors, flips / 2);
}

TEST(ParquetMalformed, RandomByteCorruptionOnlyEverThrowsReadError) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const std::string name = scenario_file(data, ".parquet").string();
  const std::string bytes = read_bytes(name);
  std::mt19937 random(2024);
  for (int trial = 0; trial < 1500; ++trial) {
    std::string corrupt = bytes;
    const int changes = 1 + static_cast<int>(random() % 4);
    for (int k = 0; k < changes; ++k) {
      // Half the trials aim at the footer, where most structure lives.
      const std::size_t footer = bytes.size() - 8 - read_u32_le(bytes, bytes.size() - 8);
      const std::size_t at = trial % 2 ? footer + random() % (bytes.size() - footer)
                                       : random() % bytes.size();
      corrupt[at] = static_cast<char>(random());
    }
    try {
      const ParquetFile file = ParquetFile::parse(name, corrupt);
      for (std::size_t c = 0; c < file.columns().size(); ++c) {
        try {
          file.read_column(c);
        } catch (const ReadError& e) {
          EXPECT_EQ(e.file(), name);
        }
      }
    } catch (const ReadError& e) {
      EXPECT_EQ(e.file(), name);
    }
  }
}

TEST(ParquetMalformed, RandomCorruptionOfEveryPagePathOnlyThrowsReadError) {
  // The written table covers what the real file does not: dictionary pages, v2 pages,
  // RLE booleans, several pages and row groups.
  const MixedTable t = mixed_table();
  parquet::WriteOptions options;
  options.rows_per_row_group = 20;
  const std::string bytes = parquet::write_parquet(t.columns, options);
  std::mt19937 random(99);
  std::size_t errors = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string corrupt = bytes;
    const int changes = 1 + static_cast<int>(random() % 3);
    for (int k = 0; k < changes; ++k) corrupt[random() % corrupt.size()] = static_cast<char>(random());
    try {
      const ParquetFile file = ParquetFile::parse("written.parquet", corrupt);
      for (std::size_t c = 0; c < file.columns().size(); ++c) {
        try {
          file.read_column(c);
        } catch (const ReadError& e) {
          ++errors;
          EXPECT_EQ(e.file(), "written.parquet");
        }
      }
    } catch (const ReadError& e) {
      ++errors;
      EXPECT_EQ(e.file(), "written.parquet");
    }
  }
  EXPECT_GT(errors, 0u);
}

// ---------------------------------------------------------------------------------------
// LIST columns

using parquet::ListColumn;
using parquet::Repetition;

ListColumn make_list(const std::string& name, PhysicalType type, parquet::ColumnValues values,
                     std::vector<std::size_t> offsets, std::vector<std::uint8_t> valid = {},
                     std::vector<std::uint8_t> element_valid = {}) {
  ListColumn l;
  l.name = name;
  l.type = type;
  l.values = std::move(values);
  l.offsets = std::move(offsets);
  l.valid = std::move(valid);
  l.element_valid = std::move(element_valid);
  return l;
}

ColumnToWrite list_to_write(ListColumn list, bool optional, bool element_optional,
                            Encoding encoding, Codec codec, DataPageVersion version,
                            std::size_t rows_per_page = 0) {
  ColumnToWrite c;
  c.list = std::move(list);
  c.optional = optional;
  c.element_optional = element_optional;
  c.options.encoding = encoding;
  c.options.codec = codec;
  c.options.page_version = version;
  c.options.rows_per_page = rows_per_page;
  return c;
}

// Row lengths, null rows and null elements chosen so every level combination occurs:
// null lists, empty lists, null elements, long and one-element lists.
struct ListTable {
  std::vector<ColumnToWrite> columns;
  std::size_t rows = 40;
};

ListTable list_table() {
  ListTable t;
  const std::size_t n = t.rows;
  std::vector<std::size_t> traj_offsets{0}, id_offsets{0}, tag_offsets{0}, bit_offsets{0};
  std::vector<std::uint8_t> traj_valid, tag_valid, traj_element_valid, bit_element_valid;
  std::vector<double> traj;
  std::vector<std::int32_t> ids;
  std::vector<std::string> tags;
  std::vector<std::uint8_t> bits;
  std::vector<std::int64_t> row_ids;
  const std::vector<std::string> vocabulary = {"left", "right", "", "straight"};
  for (std::size_t r = 0; r < n; ++r) {
    const bool traj_null = r % 9 == 4;
    traj_valid.push_back(traj_null ? 0 : 1);
    const std::size_t traj_length = traj_null ? 0 : r % 7;
    for (std::size_t k = 0; k < traj_length; ++k) {
      traj.push_back(std::ldexp(1.0, static_cast<int>(r + k)) / 3.0 - static_cast<double>(k));
      traj_element_valid.push_back((traj.size() % 13) == 5 ? 0 : 1);
      if (!traj_element_valid.back()) traj.back() = 0.0;
    }
    traj_offsets.push_back(traj.size());
    for (std::size_t k = 0; k < (r * 3) % 5; ++k) ids.push_back(static_cast<std::int32_t>(k % 3) - 1);
    id_offsets.push_back(ids.size());
    const bool tag_null = r % 6 == 1;
    tag_valid.push_back(tag_null ? 0 : 1);
    for (std::size_t k = 0; !tag_null && k < 1 + r % 3; ++k)
      tags.push_back(vocabulary[(r + k) % vocabulary.size()]);
    tag_offsets.push_back(tags.size());
    for (std::size_t k = 0; k < (r % 4 == 0 ? 12 : r % 2); ++k) {
      bits.push_back(static_cast<std::uint8_t>((r + k) % 2));
      bit_element_valid.push_back(k % 5 == 3 ? 0 : 1);
      if (!bit_element_valid.back()) bits.back() = 0;
    }
    bit_offsets.push_back(bits.size());
    row_ids.push_back(static_cast<std::int64_t>(r) * 7);
  }
  t.columns.push_back(to_write(make_column("row", PhysicalType::Int64, row_ids), false,
                               Encoding::Plain, Codec::Snappy, DataPageVersion::V1, 8));
  t.columns.push_back(list_to_write(make_list("traj", PhysicalType::Double, traj, traj_offsets,
                                              traj_valid, traj_element_valid),
                                    true, true, Encoding::Plain, Codec::Snappy, DataPageVersion::V1, 6));
  t.columns.push_back(list_to_write(make_list("ids", PhysicalType::Int32, ids, id_offsets), false,
                                    false, Encoding::RleDictionary, Codec::Uncompressed,
                                    DataPageVersion::V2, 7));
  t.columns.push_back(list_to_write(make_list("tags", PhysicalType::ByteArray, tags, tag_offsets,
                                              tag_valid),
                                    true, false, Encoding::RleDictionary, Codec::Snappy,
                                    DataPageVersion::V2));
  t.columns.push_back(list_to_write(make_list("bits", PhysicalType::Boolean, bits, bit_offsets, {},
                                              bit_element_valid),
                                    false, true, Encoding::Rle, Codec::Uncompressed,
                                    DataPageVersion::V1, 5));
  t.columns.push_back(list_to_write(make_list("traj_v2", PhysicalType::Double, traj, traj_offsets,
                                              traj_valid, traj_element_valid),
                                    true, true, Encoding::PlainDictionary, Codec::Snappy,
                                    DataPageVersion::V2, 4));
  return t;
}

template <class T>
void expect_list_round_trips(const ParquetFile& file, const ColumnToWrite& written) {
  const ListColumn& in = *written.list;
  SCOPED_TRACE(in.name);
  const ListColumn out = file.read_list_column(in.name);
  EXPECT_EQ(out.name, in.name);
  EXPECT_EQ(out.type, in.type);
  std::vector<std::uint8_t> valid = in.valid, element_valid = in.element_valid;
  if (valid.empty()) valid.assign(in.offsets.size() - 1, 1);
  const auto& values = std::get<std::vector<T>>(in.values);
  if (element_valid.empty()) element_valid.assign(values.size(), 1);
  EXPECT_EQ(out.size(), valid.size());
  EXPECT_EQ(out.valid, valid);
  EXPECT_EQ(out.offsets, in.offsets);
  EXPECT_EQ(out.element_valid, element_valid);
  const std::vector<T> expected = with_nulls_defaulted(values, element_valid);
  const auto& actual = out.as<T>();
  ASSERT_EQ(actual.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    if constexpr (std::is_same_v<T, double>) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(actual[i]), std::bit_cast<std::uint64_t>(expected[i]))
          << "element " << i;
    } else {
      EXPECT_EQ(actual[i], expected[i]) << "element " << i;
    }
  }
}

void expect_list_table_round_trips(const ParquetFile& file, const ListTable& t) {
  ASSERT_EQ(file.columns().size(), t.columns.size());
  EXPECT_EQ(file.num_rows(), static_cast<std::int64_t>(t.rows));
  for (const ColumnToWrite& w : t.columns) {
    if (!w.list) {
      expect_column_round_trips<std::int64_t>(file, w);
      continue;
    }
    std::visit(
        [&](const auto& values) {
          using T = typename std::decay_t<decltype(values)>::value_type;
          expect_list_round_trips<T>(file, w);
        },
        w.list->values);
  }
}

// Reads a column whichever kind it is, for the fuzz loops.
void read_any(const ParquetFile& file, std::size_t c) {
  if (file.columns()[c].list)
    file.read_list_column(c);
  else
    file.read_column(c);
}

TEST(ParquetList, RoundTripsEveryLevelCombinationAndPagePath) {
  const ListTable t = list_table();
  parquet::WriteOptions options;
  options.rows_per_row_group = 15;  // 15 + 15 + 10 rows
  const std::string bytes = parquet::write_parquet(t.columns, options);
  const ParquetFile file = ParquetFile::parse("lists.parquet", bytes);
  ASSERT_EQ(file.row_groups().size(), 3u);
  expect_list_table_round_trips(file, t);
  // One row group, one page per column.
  expect_list_table_round_trips(ParquetFile::parse("lists-one-group", parquet::write_parquet(t.columns)), t);
  // An empty table keeps its LIST schema and reads as zero rows.
  std::vector<ColumnToWrite> empty = t.columns;
  for (auto& c : empty) {
    if (!c.list) {
      c.column.values = std::vector<std::int64_t>{};
      continue;
    }
    std::visit([](auto& v) { v.clear(); }, c.list->values);
    c.list->offsets = {0};
    c.list->valid.clear();
    c.list->element_valid.clear();
  }
  const ParquetFile none = ParquetFile::parse("no-rows", parquet::write_parquet(empty));
  EXPECT_EQ(none.num_rows(), 0);
  const ListColumn traj = none.read_list_column("traj");
  EXPECT_EQ(traj.size(), 0u);
  EXPECT_EQ(traj.offsets, std::vector<std::size_t>{0});
}

TEST(ParquetList, SchemaShowsTheStandardThreeLevelForm) {
  const ListTable t = list_table();
  const ParquetFile file = ParquetFile::parse("lists.parquet", parquet::write_parquet(t.columns));
  // root, row, then (group, list, element) for each of the five LIST columns.
  const auto& schema = file.schema();
  ASSERT_EQ(schema.size(), 1u + 1u + 5u * 3u);
  EXPECT_EQ(schema[0].num_children, 6);
  EXPECT_EQ(schema[1].name, "row");
  EXPECT_FALSE(schema[1].is_group());
  const parquet::SchemaNode& group = schema[2];
  const parquet::SchemaNode& repeated = schema[3];
  const parquet::SchemaNode& element = schema[4];
  EXPECT_EQ(group.name, "traj");
  EXPECT_TRUE(group.is_group());
  EXPECT_EQ(group.num_children, 1);
  EXPECT_EQ(group.repetition, Repetition::Optional);
  EXPECT_EQ(group.converted_type, parquet::kConvertedList);
  EXPECT_EQ(group.logical_type, parquet::kLogicalList);
  EXPECT_FALSE(group.type);
  EXPECT_EQ(repeated.name, "list");
  EXPECT_TRUE(repeated.is_group());
  EXPECT_EQ(repeated.num_children, 1);
  EXPECT_EQ(repeated.repetition, Repetition::Repeated);
  EXPECT_FALSE(repeated.converted_type);
  EXPECT_EQ(element.name, "element");
  EXPECT_FALSE(element.is_group());
  EXPECT_EQ(element.type, PhysicalType::Double);
  EXPECT_EQ(element.repetition, Repetition::Optional);
  // A REQUIRED list of REQUIRED elements, and text elements annotated STRING.
  EXPECT_EQ(schema[5].name, "ids");
  EXPECT_EQ(schema[5].repetition, Repetition::Required);
  EXPECT_EQ(schema[7].repetition, Repetition::Required);
  EXPECT_EQ(schema[10].type, PhysicalType::ByteArray);
  EXPECT_EQ(schema[10].logical_type, parquet::kLogicalString);

  const parquet::ColumnInfo& traj = file.columns()[1];
  EXPECT_TRUE(traj.list);
  EXPECT_EQ(traj.name, "traj");
  EXPECT_EQ(traj.type, PhysicalType::Double);
  EXPECT_TRUE(traj.optional());
  EXPECT_EQ(traj.element_repetition, Repetition::Optional);
  EXPECT_EQ(traj.path, (std::vector<std::string>{"traj", "list", "element"}));
  EXPECT_EQ(traj.max_repetition_level, 1);
  EXPECT_EQ(traj.max_definition_level, 3);
  EXPECT_EQ(file.columns()[2].max_definition_level, 1);  // ids: only the repeated level
  EXPECT_EQ(file.columns()[3].max_definition_level, 2);  // tags: optional list
  EXPECT_EQ(file.columns()[4].max_definition_level, 2);  // bits: optional elements
  EXPECT_FALSE(file.columns()[0].list);
  EXPECT_EQ(file.columns()[0].path, std::vector<std::string>{"row"});
  // A chunk counts level entries: one per element, one per null or empty list.
  const ListColumn read = file.read_list_column("traj");
  std::int64_t entries = 0;
  for (std::size_t r = 0; r < read.size(); ++r) entries += std::max<std::int64_t>(1, read.length(r));
  EXPECT_EQ(file.row_groups()[0].columns[1].num_values, entries);
  EXPECT_NE(std::find(file.row_groups()[0].columns[1].encodings.begin(),
                      file.row_groups()[0].columns[1].encodings.end(), Encoding::Rle),
            file.row_groups()[0].columns[1].encodings.end());

  // Flat and LIST columns are read by their own calls.
  const std::string as_flat = read_error_of([&] { file.read_column("traj"); });
  EXPECT_NE(as_flat.find("lists.parquet: column traj: is a LIST column"), std::string::npos) << as_flat;
  const std::string as_list = read_error_of([&] { file.read_list_column("row"); });
  EXPECT_NE(as_list.find("lists.parquet: column row: is a flat column"), std::string::npos) << as_list;
  EXPECT_NE(read_error_of([&] { file.read_list_column("nope"); }).find("no column \"nope\""),
            std::string::npos);
}

TEST(ParquetList, ElementAndListNamesDoNotMatter) {
  // pyarrow before 13.0 named the element "item", parquet-mr "array": any names read.
  const ListTable t = list_table();
  std::string bytes = parquet::write_parquet(t.columns);
  const std::uint32_t footer_length = read_u32_le(bytes, bytes.size() - 8);
  const std::size_t footer_start = bytes.size() - 8 - footer_length;
  const auto rename = [&](const std::string& from, const std::string& to) {
    ASSERT_EQ(from.size(), to.size());
    std::size_t renamed = 0;
    for (std::size_t at = bytes.find(from, footer_start); at != std::string::npos && at < bytes.size() - 8;
         at = bytes.find(from, at + 1)) {
      bytes.replace(at, from.size(), to);
      ++renamed;
    }
    EXPECT_GT(renamed, 0u) << from;
  };
  rename("element", "itemXYZ");
  rename("list", "bag_");
  const ParquetFile file = ParquetFile::parse("renamed.parquet", bytes);
  EXPECT_EQ(file.columns()[1].path, (std::vector<std::string>{"traj", "bag_", "itemXYZ"}));
  expect_list_table_round_trips(file, t);
}

// A one-column file written by hand (not by parquet_writer), so the reader is checked
// against the format rather than against its own writer:
//   three-level: optional group v (LIST) { repeated group list { optional int32 element; } }
//   two-level:   optional group v (LIST) { repeated int32 array; }
// holding one UNCOMPRESSED data page v1 with the given levels and PLAIN values.
std::string hand_list_file(const std::vector<std::uint32_t>& rep, const std::vector<std::uint32_t>& def,
                           const std::vector<std::int32_t>& values, std::int64_t num_rows,
                           bool two_level = false) {
  const int def_width = 2;  // max definition level 3 (three-level) or 2 (two-level)
  std::string body;
  const std::string rep_runs = parquet::encode_rle_hybrid(rep, 1);
  const std::string def_runs = parquet::encode_rle_hybrid(def, def_width);
  std::string length(4, '\0');
  put_u32_le(length, 0, static_cast<std::uint32_t>(rep_runs.size()));
  body += length + rep_runs;
  put_u32_le(length, 0, static_cast<std::uint32_t>(def_runs.size()));
  body += length + def_runs;
  for (const std::int32_t v : values) {
    put_u32_le(length, 0, static_cast<std::uint32_t>(v));
    body += length;
  }
  CompactWriter page;
  page.begin_struct();
  page.field_i32(1, 0);  // DATA_PAGE
  page.field_i32(2, static_cast<std::int32_t>(body.size()));
  page.field_i32(3, static_cast<std::int32_t>(body.size()));
  page.field_struct_begin(5);
  page.field_i32(1, static_cast<std::int32_t>(rep.size()));
  page.field_i32(2, 0);  // PLAIN
  page.field_i32(3, 3);  // RLE definition levels
  page.field_i32(4, 3);  // RLE repetition levels
  page.end_struct();
  page.end_struct();
  const std::string chunk = page.bytes() + body;

  const std::vector<std::string> path =
      two_level ? std::vector<std::string>{"v", "array"} : std::vector<std::string>{"v", "list", "element"};
  CompactWriter w;
  w.begin_struct();
  w.field_i32(1, 1);
  w.field_list_header(2, CompactType::Struct, two_level ? 3 : 4);
  w.begin_struct();
  w.field_binary(4, "schema");
  w.field_i32(5, 1);
  w.end_struct();
  w.begin_struct();
  w.field_i32(3, 1);
  w.field_binary(4, "v");
  w.field_i32(5, 1);
  w.field_i32(6, 3);  // ConvertedType LIST only, as older writers annotate
  w.end_struct();
  if (two_level) {
    w.begin_struct();
    w.field_i32(1, 1);  // INT32
    w.field_i32(3, 2);
    w.field_binary(4, "array");
    w.end_struct();
  } else {
    w.begin_struct();
    w.field_i32(3, 2);
    w.field_binary(4, "list");
    w.field_i32(5, 1);
    w.end_struct();
    w.begin_struct();
    w.field_i32(1, 1);
    w.field_i32(3, 1);
    w.field_binary(4, "element");
    w.end_struct();
  }
  w.field_i64(3, num_rows);
  w.field_list_header(4, CompactType::Struct, 1);
  w.begin_struct();  // RowGroup
  w.field_list_header(1, CompactType::Struct, 1);
  w.begin_struct();  // ColumnChunk
  w.field_i64(2, 4);
  w.field_struct_begin(3);
  w.field_i32(1, 1);
  w.field_list_header(2, CompactType::I32, 2);
  w.zigzag(0);
  w.zigzag(3);
  w.field_list_header(3, CompactType::Binary, static_cast<std::uint32_t>(path.size()));
  for (const auto& part : path) w.binary(part);
  w.field_i32(4, 0);
  w.field_i64(5, static_cast<std::int64_t>(rep.size()));
  w.field_i64(6, static_cast<std::int64_t>(chunk.size()));
  w.field_i64(7, static_cast<std::int64_t>(chunk.size()));
  w.field_i64(9, 4);
  w.end_struct();
  w.end_struct();
  w.field_i64(2, static_cast<std::int64_t>(chunk.size()));
  w.field_i64(3, num_rows);
  w.end_struct();
  w.end_struct();
  put_u32_le(length, 0, static_cast<std::uint32_t>(w.bytes().size()));
  return "PAR1" + chunk + w.bytes() + length + "PAR1";
}

TEST(ParquetList, HandWrittenLevelsDecodeAsTheSpecSays) {
  // Rows: [10, null, 11], null, [], [12, 13].
  const std::vector<std::uint32_t> rep = {0, 1, 1, 0, 0, 0, 1};
  const std::vector<std::uint32_t> def = {3, 2, 3, 0, 1, 3, 3};
  const ParquetFile file = ParquetFile::parse("hand.parquet", hand_list_file(rep, def, {10, 11, 12, 13}, 4));
  ASSERT_TRUE(file.columns()[0].list);
  EXPECT_EQ(file.columns()[0].max_definition_level, 3);
  const ListColumn v = file.read_list_column("v");
  EXPECT_EQ(v.valid, (std::vector<std::uint8_t>{1, 0, 1, 1}));
  EXPECT_EQ(v.offsets, (std::vector<std::size_t>{0, 3, 3, 3, 5}));
  EXPECT_EQ(v.element_valid, (std::vector<std::uint8_t>{1, 0, 1, 1, 1}));
  EXPECT_EQ(v.as<std::int32_t>(), (std::vector<std::int32_t>{10, 0, 11, 12, 13}));

  // Two-level: the repeated primitive is the element. Rows: [1, 2], null, [], [3].
  const ParquetFile legacy = ParquetFile::parse(
      "two-level.parquet", hand_list_file({0, 1, 0, 0, 0}, {2, 2, 0, 1, 2}, {1, 2, 3}, 4, true));
  EXPECT_EQ(legacy.columns()[0].path, (std::vector<std::string>{"v", "array"}));
  EXPECT_EQ(legacy.columns()[0].max_definition_level, 2);
  EXPECT_EQ(legacy.columns()[0].element_repetition, Repetition::Required);
  const ListColumn l = legacy.read_list_column("v");
  EXPECT_EQ(l.valid, (std::vector<std::uint8_t>{1, 0, 1, 1}));
  EXPECT_EQ(l.offsets, (std::vector<std::size_t>{0, 2, 2, 2, 3}));
  EXPECT_EQ(l.as<std::int32_t>(), (std::vector<std::int32_t>{1, 2, 3}));
}

TEST(ParquetList, InconsistentLevelsNameTheirPlace) {
  const auto expect_fault = [](const std::string& bytes, const std::string& where,
                               const std::string& what) {
    const std::string message = read_error_of([&] {
      ParquetFile::parse("levels.parquet", bytes).read_list_column("v");
    });
    EXPECT_NE(message.find("levels.parquet: " + where), std::string::npos) << message;
    EXPECT_NE(message.find(what), std::string::npos) << message;
  };
  const std::string page = "column v, row group 0, page 0";
  expect_fault(hand_list_file({1, 0}, {3, 3}, {1, 2}, 2), page, "no row has begun");
  expect_fault(hand_list_file({0, 1}, {1, 3}, {1}, 1), page, "the row is null or empty");
  expect_fault(hand_list_file({0, 1}, {3, 1}, {1}, 1), page, "below the element's 2");
  expect_fault(hand_list_file({0, 0}, {3, 3}, {1}, 2), page, "PLAIN values: 2 values");
  expect_fault(hand_list_file({0, 1, 0}, {2, 3, 2}, {5, 6}, 1, true), page,
               "definition level 3 at value 1 exceeds the column's maximum 2");
  expect_fault(hand_list_file({0, 1, 0}, {3, 3, 3}, {1, 2, 3}, 3), "column v, row group 0",
               "column chunk holds 2 rows, its row group 3");
  const std::string footer = read_error_of([&] {
    ParquetFile::parse("levels.parquet", hand_list_file({0, 1}, {3, 3}, {1, 2}, 3));
  });
  EXPECT_NE(footer.find("levels.parquet: footer: row group 0, column \"v\" holds 2 values for 3 rows"),
            std::string::npos)
      << footer;
}

TEST(ParquetList, UnsupportedNestingIsNamed) {
  const auto schema_error = [](const std::function<void(CompactWriter&)>& leaves, int count) {
    return read_error_of([&] { ParquetFile::parse("nest.parquet", footer_only_file(leaves, count)); });
  };
  const auto group = [](CompactWriter& w, const char* name, int repetition, int children,
                        bool list_annotation) {
    w.begin_struct();
    w.field_i32(3, repetition);
    w.field_binary(4, name);
    w.field_i32(5, children);
    if (list_annotation) w.field_i32(6, 3);
    w.end_struct();
  };
  const auto leaf = [](CompactWriter& w, const char* name, int repetition) {
    w.begin_struct();
    w.field_i32(1, 5);
    w.field_i32(3, repetition);
    w.field_binary(4, name);
    w.end_struct();
  };
  // A LIST of structs (the repeated group has two fields).
  const std::string structs = schema_error([&](CompactWriter& w) {
    group(w, "pts", 1, 1, true);
    group(w, "list", 2, 2, false);
    leaf(w, "x", 1);
    leaf(w, "y", 1);
  }, 4);
  EXPECT_NE(structs.find("column \"pts\" is a LIST of structs"), std::string::npos) << structs;
  // A LIST whose only child is not REPEATED.
  const std::string flat_child = schema_error([&](CompactWriter& w) {
    group(w, "pts", 1, 1, true);
    leaf(w, "element", 1);
  }, 2);
  EXPECT_NE(flat_child.find("child \"element\" is not REPEATED"), std::string::npos) << flat_child;
  // A LIST of LISTs.
  const std::string nested = schema_error([&](CompactWriter& w) {
    group(w, "pts", 1, 1, true);
    group(w, "list", 2, 1, false);
    group(w, "element", 1, 1, true);
    group(w, "list", 2, 1, false);
    leaf(w, "element", 1);
  }, 5);
  EXPECT_NE(nested.find("column \"pts\" is a LIST of nested values"), std::string::npos) << nested;
  // A LIST group with two children, and a schema that ends inside a LIST.
  const std::string two = schema_error([&](CompactWriter& w) {
    group(w, "pts", 1, 2, true);
    leaf(w, "a", 2);
    leaf(w, "b", 2);
  }, 3);
  EXPECT_NE(two.find("is a LIST group with 2 children"), std::string::npos) << two;
  const std::string cut = schema_error([&](CompactWriter& w) {
    group(w, "pts", 1, 1, true);
    group(w, "list", 2, 1, false);
  }, 2);
  EXPECT_NE(cut.find("the schema ends inside the LIST group"), std::string::npos) << cut;
  // An unannotated group stays a nested group, however list-like.
  const std::string plain = schema_error([&](CompactWriter& w) {
    group(w, "pts", 1, 1, false);
    group(w, "list", 2, 1, false);
    leaf(w, "element", 1);
  }, 3);
  EXPECT_NE(plain.find("column \"pts\" is a nested group"), std::string::npos) << plain;
}

TEST(ParquetList, EveryTruncationOnlyThrowsReadError) {
  const ListTable t = list_table();
  parquet::WriteOptions options;
  options.rows_per_row_group = 15;
  const std::string bytes = parquet::write_parquet(t.columns, options);
  std::size_t errors = 0;
  for (std::size_t cut = 0; cut < bytes.size(); ++cut) {
    try {
      const ParquetFile file = ParquetFile::parse("cut.parquet", bytes.substr(0, cut));
      for (std::size_t c = 0; c < file.columns().size(); ++c) read_any(file, c);
      ADD_FAILURE() << "cut at " << cut << " read without error";
    } catch (const ReadError& e) {
      ++errors;
      EXPECT_EQ(e.file(), "cut.parquet");
    }
  }
  EXPECT_EQ(errors, bytes.size());
}

TEST(ParquetList, DataCutShortKeepsIntactChunksAndFailsTheRest) {
  const ListTable t = list_table();
  parquet::WriteOptions options;
  options.rows_per_row_group = 15;
  const std::string bytes = parquet::write_parquet(t.columns, options);
  const ParquetFile original = ParquetFile::parse("lists.parquet", bytes);
  const std::uint32_t footer_length = read_u32_le(bytes, bytes.size() - 8);
  const std::size_t footer_start = bytes.size() - 8 - footer_length;
  const std::string tail = bytes.substr(footer_start);
  for (std::size_t cut = 4; cut < footer_start; cut += 11) {
    const ParquetFile file = ParquetFile::parse("lists.parquet", bytes.substr(0, cut) + tail);
    for (std::size_t c = 0; c < file.columns().size(); ++c) {
      bool intact = true;
      for (const auto& group : file.row_groups()) {
        const auto& chunk = group.columns[c];
        const std::int64_t start = chunk.dictionary_page_offset.value_or(chunk.data_page_offset);
        intact &= static_cast<std::size_t>(start + chunk.total_compressed_size) <= cut;
      }
      try {
        if (file.columns()[c].list) {
          const ListColumn got = file.read_list_column(c), want = original.read_list_column(c);
          EXPECT_TRUE(got.valid == want.valid && got.offsets == want.offsets &&
                      got.element_valid == want.element_valid && got.values == want.values)
              << "cut " << cut << " column " << c;
        } else {
          EXPECT_TRUE(file.read_column(c).values == original.read_column(c).values);
        }
        EXPECT_TRUE(intact) << "cut " << cut << " column " << c;
      } catch (const ReadError& e) {
        EXPECT_FALSE(intact) << e.what();
        EXPECT_EQ(e.file(), "lists.parquet");
      }
    }
  }
}

TEST(ParquetList, FlippedPageHeaderBytesNeverYieldWrongData) {
  const ListTable t = list_table();
  const std::string bytes = parquet::write_parquet(t.columns);
  const ParquetFile original = ParquetFile::parse("lists.parquet", bytes);
  std::size_t flips = 0, errors = 0;
  for (std::size_t c = 1; c < original.columns().size(); ++c) {
    const ListColumn reference = original.read_list_column(c);
    const auto& chunk = original.row_groups()[0].columns[c];
    // The dictionary page header (when there is one) and the first data page header.
    std::vector<std::size_t> headers = {static_cast<std::size_t>(chunk.data_page_offset)};
    if (chunk.dictionary_page_offset) headers.push_back(static_cast<std::size_t>(*chunk.dictionary_page_offset));
    for (const std::size_t page : headers) {
      const auto* raw = reinterpret_cast<const std::uint8_t*>(bytes.data());
      CompactReader header(raw + page, bytes.size() - page);
      header.skip(CompactType::Struct);
      for (std::size_t at = page; at < page + header.position(); ++at)
        for (const int mask : {0xFF, 0x01, 0x02, 0x10, 0x80}) {
          std::string flipped = bytes;
          flipped[at] = static_cast<char>(flipped[at] ^ mask);
          ++flips;
          try {
            const ListColumn got = ParquetFile::parse("lists.parquet", flipped).read_list_column(c);
            EXPECT_TRUE(got.valid == reference.valid && got.offsets == reference.offsets &&
                        got.element_valid == reference.element_valid &&
                        got.values == reference.values)
                << "flip at " << at << " mask " << mask << " silently changed column "
                << original.columns()[c].name;
          } catch (const ReadError& e) {
            ++errors;
            EXPECT_EQ(e.file(), "lists.parquet");
            EXPECT_NE(e.where().find("column " + original.columns()[c].name), std::string::npos)
                << e.what();
          }
        }
    }
  }
  std::cout << "[ flips  ] " << flips << " LIST page-header byte flips, " << errors << " ReadErrors\n";
  EXPECT_GT(errors, flips / 2);
}

TEST(ParquetList, RandomCorruptionOnlyEverThrowsReadError) {
  const ListTable t = list_table();
  parquet::WriteOptions options;
  options.rows_per_row_group = 15;
  const std::string bytes = parquet::write_parquet(t.columns, options);
  const std::size_t footer = bytes.size() - 8 - read_u32_le(bytes, bytes.size() - 8);
  std::mt19937 random(4242);
  std::size_t errors = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    std::string corrupt = bytes;
    const int changes = 1 + static_cast<int>(random() % 3);
    for (int k = 0; k < changes; ++k) {
      // Half the trials aim at the footer, where the LIST schema lives.
      const std::size_t at = trial % 2 ? footer + random() % (bytes.size() - footer)
                                       : random() % bytes.size();
      corrupt[at] = static_cast<char>(random());
    }
    try {
      const ParquetFile file = ParquetFile::parse("written.parquet", corrupt);
      for (std::size_t c = 0; c < file.columns().size(); ++c) {
        try {
          read_any(file, c);
        } catch (const ReadError& e) {
          ++errors;
          EXPECT_EQ(e.file(), "written.parquet");
        }
      }
    } catch (const ReadError& e) {
      ++errors;
      EXPECT_EQ(e.file(), "written.parquet");
    }
  }
  EXPECT_GT(errors, 0u);
}

TEST(ParquetList, WriterRefusesInconsistentLists) {
  const auto refuses = [](ColumnToWrite c, const std::string& what) {
    try {
      parquet::write_parquet({c});
      ADD_FAILURE() << "accepted: " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  const auto list = [](std::vector<std::size_t> offsets, std::vector<std::uint8_t> valid = {},
                       std::vector<std::uint8_t> element_valid = {}) {
    return make_list("v", PhysicalType::Double, std::vector<double>{1, 2, 3}, std::move(offsets),
                     std::move(valid), std::move(element_valid));
  };
  const auto plain = [](ListColumn l, bool optional, bool element_optional) {
    return list_to_write(std::move(l), optional, element_optional, Encoding::Plain, Codec::Snappy,
                         DataPageVersion::V1);
  };
  refuses(plain(list({0, 2}), false, false), "offsets must run from 0 to the element count");
  refuses(plain(list({0, 2, 1, 3}), false, false), "offsets decrease");
  refuses(plain(list({0, 1, 3}, {1, 0}), true, false), "null row 1 has elements");
  refuses(plain(list({0, 1, 3}, {1, 0}), false, false), "REQUIRED but has null rows");
  refuses(plain(list({0, 3}, {}, {1, 0, 1}), false, false), "REQUIRED elements but null ones");
  refuses(plain(list({0, 3}, {1, 1}), true, false), "validity mask of another length");
  std::vector<ColumnToWrite> mixed = {
      to_write(make_column("a", PhysicalType::Int64, std::vector<std::int64_t>{1, 2, 3}), false,
               Encoding::Plain, Codec::Snappy, DataPageVersion::V1),
      plain(list({0, 3}), false, false)};
  EXPECT_THROW(parquet::write_parquet(mixed), std::invalid_argument);
}

}  // namespace
}  // namespace prime::io
