#include "io/parquet/parquet_writer.h"

#include "io/parquet/thrift_compact.h"

#include <snappy.h>
#ifdef PRIME_HAVE_ZSTD
#include <zstd.h>
#endif

#include <algorithm>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <unordered_map>

namespace prime::io::parquet {

using thrift::CompactType;
using thrift::CompactWriter;

namespace {

void append_u32_le(std::string& out, std::uint32_t value) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>(value >> (8 * i)));
}

void append_varint(std::string& out, std::uint64_t value) {
  while (value >= 0x80) {
    out.push_back(static_cast<char>(value | 0x80));
    value >>= 7;
  }
  out.push_back(static_cast<char>(value));
}

int bits_needed(std::uint64_t max_value) {
  int bits = 0;
  while (max_value > 0) {
    ++bits;
    max_value >>= 1;
  }
  return bits;
}

}  // namespace

std::string encode_rle_hybrid(const std::vector<std::uint32_t>& values, int bit_width) {
  if (bit_width < 0 || bit_width > 32) throw std::invalid_argument("RLE bit width outside 0..32");
  const std::uint64_t limit = bit_width == 32 ? 0xffffffffull : (1ull << bit_width) - 1;
  for (const std::uint32_t v : values)
    if (v > limit) throw std::invalid_argument("RLE value does not fit its bit width");

  std::string out;
  std::vector<std::uint32_t> literals;
  const auto flush_literals = [&] {
    if (literals.empty()) return;
    const std::size_t groups = (literals.size() + 7) / 8;
    literals.resize(groups * 8, 0);
    append_varint(out, groups << 1 | 1);
    std::string packed(groups * static_cast<std::size_t>(bit_width), '\0');
    for (std::size_t i = 0; i < literals.size(); ++i)
      for (int b = 0; b < bit_width; ++b)
        if ((literals[i] >> b) & 1) {
          const std::size_t bit = i * static_cast<std::size_t>(bit_width) + static_cast<std::size_t>(b);
          packed[bit / 8] = static_cast<char>(packed[bit / 8] | (1 << (bit % 8)));
        }
    out += packed;
    literals.clear();
  };
  const std::size_t value_bytes = (static_cast<std::size_t>(bit_width) + 7) / 8;
  std::size_t i = 0;
  while (i < values.size()) {
    // A run may only start between full bit-packed groups: padding is allowed at the end.
    if (literals.size() % 8 == 0) {
      std::size_t run = 1;
      while (i + run < values.size() && values[i + run] == values[i]) ++run;
      if (run >= 8) {
        flush_literals();
        append_varint(out, static_cast<std::uint64_t>(run) << 1);
        for (std::size_t b = 0; b < value_bytes; ++b)
          out.push_back(static_cast<char>(values[i] >> (8 * b)));
        i += run;
        continue;
      }
    }
    literals.push_back(values[i++]);
  }
  flush_literals();
  return out;
}

namespace {

template <class T>
void append_plain(std::string& out, const T& value) {
  if constexpr (std::is_same_v<T, std::string>) {
    append_u32_le(out, static_cast<std::uint32_t>(value.size()));
    out += value;
  } else {
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    out.append(bytes, sizeof(T));
  }
}

template <class T>
std::string plain_values(const std::vector<T>& values) {
  std::string out;
  if constexpr (std::is_same_v<T, std::uint8_t>) {  // booleans: bit-packed, LSB first
    out.assign((values.size() + 7) / 8, '\0');
    for (std::size_t i = 0; i < values.size(); ++i)
      if (values[i]) out[i / 8] = static_cast<char>(out[i / 8] | (1 << (i % 8)));
  } else {
    for (const T& v : values) append_plain(out, v);
  }
  return out;
}

std::string compress(Codec codec, const std::string& raw) {
  switch (codec) {
    case Codec::Uncompressed: return raw;
    case Codec::Snappy: {
      std::string out;
      snappy::Compress(raw.data(), raw.size(), &out);
      return out;
    }
    case Codec::Zstd: {
#ifdef PRIME_HAVE_ZSTD
      std::string out(ZSTD_compressBound(raw.size()), '\0');
      const std::size_t n = ZSTD_compress(out.data(), out.size(), raw.data(), raw.size(), 3);
      if (ZSTD_isError(n)) throw std::invalid_argument("zstd compression failed");
      out.resize(n);
      return out;
#else
      throw std::invalid_argument("this build has no zstd");
#endif
    }
    default: throw std::invalid_argument("codec " + to_string(codec) + " cannot be written");
  }
}

struct ChunkBytes {
  std::string bytes;
  std::int64_t uncompressed_size = 0;
  std::int64_t dictionary_offset = -1;  // relative to the chunk start; -1 none
  std::int64_t data_offset = 0;
  std::vector<Encoding> encodings;
};

std::string page_header(PageType type, std::size_t uncompressed, std::size_t compressed,
                        const std::function<void(CompactWriter&)>& sub_header) {
  CompactWriter w;
  w.begin_struct();
  w.field_i32(1, static_cast<std::int32_t>(type));
  w.field_i32(2, static_cast<std::int32_t>(uncompressed));
  w.field_i32(3, static_cast<std::int32_t>(compressed));
  sub_header(w);
  w.end_struct();
  return w.take();
}

template <class T>
ChunkBytes write_chunk(const std::vector<T>& all_values, const std::vector<std::uint8_t>& valid,
                       bool optional, std::size_t first_row, std::size_t end_row,
                       const ColumnWriteOptions& options) {
  const bool dictionary = options.encoding == Encoding::RleDictionary ||
                          options.encoding == Encoding::PlainDictionary;
  const auto is_valid = [&](std::size_t row) { return valid.empty() || valid[row] != 0; };
  ChunkBytes chunk;

  std::vector<T> entries;
  std::unordered_map<std::string, std::uint32_t> entry_of;  // keyed by PLAIN bytes
  std::vector<std::uint32_t> index_of_row(end_row - first_row, 0);
  if (dictionary) {
    for (std::size_t row = first_row; row < end_row; ++row) {
      if (!is_valid(row)) continue;
      std::string key;
      append_plain(key, all_values[row]);
      const auto [it, inserted] =
          entry_of.emplace(std::move(key), static_cast<std::uint32_t>(entries.size()));
      if (inserted) entries.push_back(all_values[row]);
      index_of_row[row - first_row] = it->second;
    }
    const std::string raw = plain_values(entries);
    const std::string stored = compress(options.codec, raw);
    const std::string header =
        page_header(PageType::DictionaryPage, raw.size(), stored.size(), [&](CompactWriter& w) {
          w.field_struct_begin(7);
          w.field_i32(1, static_cast<std::int32_t>(entries.size()));
          w.field_i32(2, static_cast<std::int32_t>(Encoding::Plain));
          w.end_struct();
        });
    chunk.dictionary_offset = 0;
    chunk.bytes += header + stored;
    chunk.uncompressed_size += static_cast<std::int64_t>(header.size() + raw.size());
    chunk.encodings.push_back(Encoding::Plain);
  }
  chunk.data_offset = static_cast<std::int64_t>(chunk.bytes.size());
  chunk.encodings.push_back(options.encoding);
  if (optional) chunk.encodings.push_back(Encoding::Rle);

  const std::size_t rows = end_row - first_row;
  const std::size_t page_rows = options.rows_per_page == 0 ? std::max<std::size_t>(rows, 1)
                                                           : options.rows_per_page;
  for (std::size_t page_start = first_row; page_start < end_row || (rows == 0 && page_start == first_row);
       page_start += page_rows) {
    const std::size_t page_end = std::min(end_row, page_start + page_rows);
    std::vector<std::uint32_t> levels;
    std::vector<T> present;
    std::vector<std::uint32_t> indices;
    for (std::size_t row = page_start; row < page_end; ++row) {
      levels.push_back(is_valid(row) ? 1 : 0);
      if (!is_valid(row)) continue;
      present.push_back(all_values[row]);
      indices.push_back(index_of_row[row - first_row]);
    }
    std::string values;
    if (dictionary) {
      const int width = entries.size() <= 1 ? 0 : bits_needed(entries.size() - 1);
      values.push_back(static_cast<char>(width));
      values += encode_rle_hybrid(indices, width);
    } else if (options.encoding == Encoding::Rle) {
      if constexpr (std::is_same_v<T, std::uint8_t>) {
        const std::vector<std::uint32_t> bits(present.begin(), present.end());
        const std::string runs = encode_rle_hybrid(bits, 1);
        append_u32_le(values, static_cast<std::uint32_t>(runs.size()));
        values += runs;
      } else {
        throw std::invalid_argument("RLE encoding is for BOOLEAN columns only");
      }
    } else if (options.encoding == Encoding::Plain) {
      values = plain_values(present);
    } else {
      throw std::invalid_argument("encoding " + to_string(options.encoding) + " cannot be written");
    }
    const std::string level_runs = optional ? encode_rle_hybrid(levels, 1) : std::string();
    const std::size_t count = page_end - page_start;
    const std::size_t nulls = count - present.size();

    std::string header, stored;
    std::size_t raw_size = 0;
    if (options.page_version == DataPageVersion::V1) {
      std::string raw;
      if (optional) {
        append_u32_le(raw, static_cast<std::uint32_t>(level_runs.size()));
        raw += level_runs;
      }
      raw += values;
      stored = compress(options.codec, raw);
      raw_size = raw.size();
      header = page_header(PageType::DataPage, raw.size(), stored.size(), [&](CompactWriter& w) {
        w.field_struct_begin(5);
        w.field_i32(1, static_cast<std::int32_t>(count));
        w.field_i32(2, static_cast<std::int32_t>(options.encoding));
        w.field_i32(3, static_cast<std::int32_t>(Encoding::Rle));
        w.field_i32(4, static_cast<std::int32_t>(Encoding::Rle));
        w.end_struct();
      });
    } else {
      const bool compressed = options.codec != Codec::Uncompressed;
      stored = level_runs + compress(options.codec, values);
      raw_size = level_runs.size() + values.size();
      header = page_header(PageType::DataPageV2, raw_size, stored.size(), [&](CompactWriter& w) {
        w.field_struct_begin(8);
        w.field_i32(1, static_cast<std::int32_t>(count));
        w.field_i32(2, static_cast<std::int32_t>(nulls));
        w.field_i32(3, static_cast<std::int32_t>(count));
        w.field_i32(4, static_cast<std::int32_t>(options.encoding));
        w.field_i32(5, static_cast<std::int32_t>(level_runs.size()));
        w.field_i32(6, 0);
        w.field_bool(7, compressed);
        w.end_struct();
      });
    }
    chunk.bytes += header + stored;
    chunk.uncompressed_size += static_cast<std::int64_t>(header.size() + raw_size);
    if (rows == 0) break;
  }
  return chunk;
}

}  // namespace

std::string write_parquet(const std::vector<ColumnToWrite>& columns, const WriteOptions& options) {
  std::size_t rows = 0;
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const Column& column = columns[c].column;
    const std::size_t n = std::visit([](const auto& v) { return v.size(); }, column.values);
    if (c == 0) rows = n;
    if (n != rows) throw std::invalid_argument("column " + column.name + " has a different length");
    if (!column.valid.empty() && column.valid.size() != n)
      throw std::invalid_argument("column " + column.name + " has a validity mask of another length");
    if (!columns[c].optional && std::count(column.valid.begin(), column.valid.end(), 0) > 0)
      throw std::invalid_argument("column " + column.name + " is REQUIRED but has nulls");
    if (columns[c].options.encoding == Encoding::Rle && column.type != PhysicalType::Boolean)
      throw std::invalid_argument("RLE encoding is for BOOLEAN columns only");
  }
  const std::size_t group_rows =
      options.rows_per_row_group == 0 ? std::max<std::size_t>(rows, 1) : options.rows_per_row_group;

  std::string file = "PAR1";
  CompactWriter meta;
  meta.begin_struct();
  meta.field_i32(1, 1);
  meta.field_list_header(2, CompactType::Struct, static_cast<std::uint32_t>(columns.size() + 1));
  meta.begin_struct();
  meta.field_binary(4, "schema");
  meta.field_i32(5, static_cast<std::int32_t>(columns.size()));
  meta.end_struct();
  for (const ColumnToWrite& c : columns) {
    meta.begin_struct();
    meta.field_i32(1, static_cast<std::int32_t>(c.column.type));
    meta.field_i32(3, static_cast<std::int32_t>(c.optional ? Repetition::Optional : Repetition::Required));
    meta.field_binary(4, c.column.name);
    if (c.column.type == PhysicalType::ByteArray) {
      meta.field_i32(6, kConvertedUtf8);
      meta.field_struct_begin(10);  // LogicalType
      meta.field_struct_begin(kLogicalString);  // StringType {}
      meta.end_struct();
      meta.end_struct();
    }
    meta.end_struct();
  }
  meta.field_i64(3, static_cast<std::int64_t>(rows));

  std::vector<std::size_t> group_starts;
  for (std::size_t start = 0; start < rows; start += group_rows) group_starts.push_back(start);
  if (group_starts.empty()) group_starts.push_back(0);
  meta.field_list_header(4, CompactType::Struct, static_cast<std::uint32_t>(group_starts.size()));
  for (const std::size_t start : group_starts) {
    const std::size_t end = std::min(rows, start + group_rows);
    meta.begin_struct();
    meta.field_list_header(1, CompactType::Struct, static_cast<std::uint32_t>(columns.size()));
    std::int64_t group_bytes = 0;
    for (const ColumnToWrite& c : columns) {
      const ChunkBytes chunk = std::visit(
          [&](const auto& values) {
            return write_chunk(values, c.column.valid, c.optional, start, end, c.options);
          },
          c.column.values);
      const auto chunk_start = static_cast<std::int64_t>(file.size());
      file += chunk.bytes;
      group_bytes += chunk.uncompressed_size;
      meta.begin_struct();  // ColumnChunk
      meta.field_i64(2, chunk_start);
      meta.field_struct_begin(3);  // ColumnMetaData
      meta.field_i32(1, static_cast<std::int32_t>(c.column.type));
      meta.field_list_header(2, CompactType::I32, static_cast<std::uint32_t>(chunk.encodings.size()));
      for (const Encoding e : chunk.encodings) meta.zigzag(static_cast<std::int32_t>(e));
      meta.field_list_header(3, CompactType::Binary, 1);
      meta.binary(c.column.name);
      meta.field_i32(4, static_cast<std::int32_t>(c.options.codec));
      meta.field_i64(5, static_cast<std::int64_t>(end - start));
      meta.field_i64(6, chunk.uncompressed_size);
      meta.field_i64(7, static_cast<std::int64_t>(chunk.bytes.size()));
      meta.field_i64(9, chunk_start + chunk.data_offset);
      if (chunk.dictionary_offset >= 0) meta.field_i64(11, chunk_start + chunk.dictionary_offset);
      meta.end_struct();
      meta.end_struct();
    }
    meta.field_i64(2, group_bytes);
    meta.field_i64(3, static_cast<std::int64_t>(end - start));
    meta.end_struct();
  }
  if (!options.key_value_metadata.empty()) {
    meta.field_list_header(5, CompactType::Struct,
                           static_cast<std::uint32_t>(options.key_value_metadata.size()));
    for (const auto& [key, value] : options.key_value_metadata) {
      meta.begin_struct();
      meta.field_binary(1, key);
      meta.field_binary(2, value);
      meta.end_struct();
    }
  }
  meta.field_binary(6, options.created_by);
  meta.end_struct();

  const std::string footer = meta.take();
  file += footer;
  append_u32_le(file, static_cast<std::uint32_t>(footer.size()));
  file += "PAR1";
  return file;
}

}  // namespace prime::io::parquet
