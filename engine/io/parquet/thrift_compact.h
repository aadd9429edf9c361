#pragma once
// Thrift compact protocol, the encoding of every Parquet footer and page header.
// The reader is bounds-checked throughout: reading past the end of its buffer, an
// over-long varint, a list longer than the bytes left or nesting deeper than
// kMaxNesting throws DecodeError, so corrupt metadata can neither crash nor make it
// allocate more than the buffer it was given. The writer exists for tests and for tools
// that emit Parquet files.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace prime::io::thrift {

class DecodeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Wire type ids as they appear in field headers. List, set and map headers use the same
// ids for their elements, except that booleans are BoolTrue (some writers) or BoolFalse
// (the spec's element id 2) and each element is one byte.
enum class CompactType : std::uint8_t {
  Stop = 0,
  BoolTrue = 1,
  BoolFalse = 2,
  I8 = 3,
  I16 = 4,
  I32 = 5,
  I64 = 6,
  Double = 7,
  Binary = 8,
  List = 9,
  Set = 10,
  Map = 11,
  Struct = 12,
  Uuid = 13,
};

const char* type_name(CompactType type);

struct FieldHeader {
  CompactType type = CompactType::Stop;
  std::int16_t id = 0;
  // Field booleans travel in the header's type id; this is that value.
  bool bool_value = false;
};

struct ListHeader {
  CompactType element_type = CompactType::Stop;
  std::uint32_t size = 0;
};

struct MapHeader {
  CompactType key_type = CompactType::Stop;
  CompactType value_type = CompactType::Stop;
  std::uint32_t size = 0;
};

class CompactReader {
 public:
  static constexpr int kMaxNesting = 64;

  CompactReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  std::size_t position() const { return pos_; }
  std::size_t remaining() const { return size_ - pos_; }

  // Raw wire primitives.
  std::uint64_t read_varint();
  std::int64_t read_zigzag();
  std::uint8_t read_byte();

  // Reads a struct's fields until its stop byte. `on_field` is called with each header
  // and returns true when it consumed the value, false to have it skipped; either way
  // the field-id delta chain is tracked here.
  template <class OnField>
  void read_struct(OnField&& on_field) {
    enter();
    std::int16_t last_id = 0;
    while (true) {
      const FieldHeader header = read_field_header(last_id);
      if (header.type == CompactType::Stop) break;
      if (!on_field(header)) skip(header.type);
    }
    leave();
  }
  FieldHeader read_field_header(std::int16_t& last_id);

  // Typed values; `type` is the wire type of the field or element about to be read,
  // checked against what the caller expects. Integers accept any narrower wire width
  // and throw when the value does not fit the requested one.
  std::int64_t read_i64(CompactType type);
  std::int32_t read_i32(CompactType type);
  double read_double(CompactType type);
  std::string read_binary(CompactType type);
  bool read_bool(const FieldHeader& field);
  bool read_bool_element(CompactType element_type);

  ListHeader read_list_header(CompactType type);  // list or set
  MapHeader read_map_header(CompactType type);

  template <class OnElement>
  void read_list(CompactType type, OnElement&& on_element) {
    const ListHeader header = read_list_header(type);
    enter();
    for (std::uint32_t i = 0; i < header.size; ++i) on_element(header.element_type);
    leave();
  }

  // Consumes one value of the given wire type (field or element), recursing into
  // containers; booleans given as a field type consume nothing.
  void skip(CompactType type);

 private:
  void need(std::size_t bytes) const;
  void enter();
  void leave() { --depth_; }
  void skip_element(CompactType element_type);

  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  int depth_ = 0;
};

// Builds compact-protocol bytes. Structs nest with begin_struct/end_struct; each struct
// tracks its own last field id so headers use the short delta form where they can.
class CompactWriter {
 public:
  const std::string& bytes() const { return out_; }
  std::string take() { return std::move(out_); }

  void begin_struct() { last_ids_.push_back(0); }
  void end_struct();  // writes the stop byte

  void field_header(std::int16_t id, CompactType type);
  void field_i32(std::int16_t id, std::int32_t value);
  void field_i64(std::int16_t id, std::int64_t value);
  void field_bool(std::int16_t id, bool value);
  void field_double(std::int16_t id, double value);
  void field_binary(std::int16_t id, const std::string& value);
  void field_list_header(std::int16_t id, CompactType element_type, std::uint32_t size);
  void field_struct_begin(std::int16_t id);  // header then begin_struct

  void list_header(CompactType element_type, std::uint32_t size);
  void varint(std::uint64_t value);
  void zigzag(std::int64_t value);
  void binary(const std::string& value);
  void raw_byte(std::uint8_t value) { out_.push_back(static_cast<char>(value)); }

 private:
  std::string out_;
  std::vector<std::int16_t> last_ids_;
};

}  // namespace prime::io::thrift
