#include "io/parquet/thrift_compact.h"

#include <cstring>
#include <limits>

namespace prime::io::thrift {

const char* type_name(CompactType type) {
  switch (type) {
    case CompactType::Stop: return "stop";
    case CompactType::BoolTrue:
    case CompactType::BoolFalse: return "bool";
    case CompactType::I8: return "i8";
    case CompactType::I16: return "i16";
    case CompactType::I32: return "i32";
    case CompactType::I64: return "i64";
    case CompactType::Double: return "double";
    case CompactType::Binary: return "binary";
    case CompactType::List: return "list";
    case CompactType::Set: return "set";
    case CompactType::Map: return "map";
    case CompactType::Struct: return "struct";
    case CompactType::Uuid: return "uuid";
  }
  return "unknown";
}

namespace {

CompactType checked_type(std::uint8_t id, std::size_t at) {
  if (id == 0 || id > static_cast<std::uint8_t>(CompactType::Uuid))
    throw DecodeError("invalid thrift type id " + std::to_string(id) + " at byte " +
                      std::to_string(at));
  return static_cast<CompactType>(id);
}

std::string unexpected(const char* wanted, CompactType got) {
  return std::string("expected thrift ") + wanted + ", found " + type_name(got);
}

bool is_integer(CompactType type) {
  return type == CompactType::I8 || type == CompactType::I16 || type == CompactType::I32 ||
         type == CompactType::I64;
}

}  // namespace

void CompactReader::need(std::size_t bytes) const {
  if (bytes > remaining())
    throw DecodeError("thrift data ends early: need " + std::to_string(bytes) +
                      " bytes at byte " + std::to_string(pos_) + ", " +
                      std::to_string(remaining()) + " left");
}

void CompactReader::enter() {
  if (++depth_ > kMaxNesting) {
    --depth_;
    throw DecodeError("thrift nesting deeper than " + std::to_string(kMaxNesting) +
                      " levels at byte " + std::to_string(pos_));
  }
}

std::uint8_t CompactReader::read_byte() {
  need(1);
  return data_[pos_++];
}

std::uint64_t CompactReader::read_varint() {
  const std::size_t start = pos_;
  std::uint64_t value = 0;
  for (int shift = 0; shift < 64; shift += 7) {
    const std::uint8_t byte = read_byte();
    // The tenth byte carries bit 63 only; anything more cannot be a 64-bit value.
    if (shift == 63 && (byte & 0x7e) != 0)
      throw DecodeError("thrift varint overflows 64 bits at byte " + std::to_string(start));
    value |= static_cast<std::uint64_t>(byte & 0x7f) << shift;
    if ((byte & 0x80) == 0) return value;
  }
  throw DecodeError("thrift varint longer than 10 bytes at byte " + std::to_string(start));
}

std::int64_t CompactReader::read_zigzag() {
  const std::uint64_t raw = read_varint();
  return static_cast<std::int64_t>(raw >> 1) ^ -static_cast<std::int64_t>(raw & 1);
}

FieldHeader CompactReader::read_field_header(std::int16_t& last_id) {
  const std::size_t at = pos_;
  const std::uint8_t byte = read_byte();
  FieldHeader header;
  if (byte == 0) return header;
  header.type = checked_type(byte & 0x0f, at);
  const int delta = byte >> 4;
  if (delta == 0) {
    const std::int64_t id = read_zigzag();
    if (id < std::numeric_limits<std::int16_t>::min() ||
        id > std::numeric_limits<std::int16_t>::max())
      throw DecodeError("thrift field id " + std::to_string(id) + " out of i16 range at byte " +
                        std::to_string(at));
    header.id = static_cast<std::int16_t>(id);
  } else {
    const int id = last_id + delta;
    if (id > std::numeric_limits<std::int16_t>::max())
      throw DecodeError("thrift field id overflows i16 at byte " + std::to_string(at));
    header.id = static_cast<std::int16_t>(id);
  }
  header.bool_value = header.type == CompactType::BoolTrue;
  last_id = header.id;
  return header;
}

std::int64_t CompactReader::read_i64(CompactType type) {
  if (!is_integer(type)) throw DecodeError(unexpected("integer", type));
  if (type == CompactType::I8) return static_cast<std::int8_t>(read_byte());
  const std::size_t at = pos_;
  const std::int64_t value = read_zigzag();
  if (type == CompactType::I16 && (value < std::numeric_limits<std::int16_t>::min() ||
                                   value > std::numeric_limits<std::int16_t>::max()))
    throw DecodeError("thrift i16 out of range at byte " + std::to_string(at));
  if (type == CompactType::I32 && (value < std::numeric_limits<std::int32_t>::min() ||
                                   value > std::numeric_limits<std::int32_t>::max()))
    throw DecodeError("thrift i32 out of range at byte " + std::to_string(at));
  return value;
}

std::int32_t CompactReader::read_i32(CompactType type) {
  const std::size_t at = pos_;
  if (type == CompactType::I64) throw DecodeError(unexpected("i32", type));
  const std::int64_t value = read_i64(type);
  if (value < std::numeric_limits<std::int32_t>::min() ||
      value > std::numeric_limits<std::int32_t>::max())
    throw DecodeError("thrift i32 out of range at byte " + std::to_string(at));
  return static_cast<std::int32_t>(value);
}

double CompactReader::read_double(CompactType type) {
  if (type != CompactType::Double) throw DecodeError(unexpected("double", type));
  need(8);
  std::uint64_t bits = 0;
  for (int i = 0; i < 8; ++i) bits |= static_cast<std::uint64_t>(data_[pos_ + i]) << (8 * i);
  pos_ += 8;
  double value;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}

std::string CompactReader::read_binary(CompactType type) {
  if (type != CompactType::Binary) throw DecodeError(unexpected("binary", type));
  const std::uint64_t length = read_varint();
  if (length > remaining())
    throw DecodeError("thrift binary of " + std::to_string(length) + " bytes at byte " +
                      std::to_string(pos_) + " but only " + std::to_string(remaining()) +
                      " left");
  std::string value(reinterpret_cast<const char*>(data_ + pos_), static_cast<std::size_t>(length));
  pos_ += static_cast<std::size_t>(length);
  return value;
}

bool CompactReader::read_bool(const FieldHeader& field) {
  if (field.type != CompactType::BoolTrue && field.type != CompactType::BoolFalse)
    throw DecodeError(unexpected("bool", field.type));
  return field.bool_value;
}

bool CompactReader::read_bool_element(CompactType element_type) {
  if (element_type != CompactType::BoolTrue && element_type != CompactType::BoolFalse)
    throw DecodeError(unexpected("bool", element_type));
  const std::size_t at = pos_;
  const std::uint8_t byte = read_byte();
  // The spec says 1 and 0; older writers used the field ids 1 and 2.
  if (byte == 1) return true;
  if (byte == 0 || byte == 2) return false;
  throw DecodeError("thrift bool element " + std::to_string(byte) + " at byte " +
                    std::to_string(at));
}

ListHeader CompactReader::read_list_header(CompactType type) {
  if (type != CompactType::List && type != CompactType::Set)
    throw DecodeError(unexpected("list", type));
  const std::size_t at = pos_;
  const std::uint8_t byte = read_byte();
  ListHeader header;
  header.element_type = checked_type(byte & 0x0f, at);
  std::uint64_t size = byte >> 4;
  if (size == 15) size = read_varint();
  // Every element takes at least one byte, so a longer list cannot be in the buffer.
  if (size > remaining())
    throw DecodeError("thrift list of " + std::to_string(size) + " elements at byte " +
                      std::to_string(at) + " but only " + std::to_string(remaining()) +
                      " bytes left");
  header.size = static_cast<std::uint32_t>(size);
  return header;
}

MapHeader CompactReader::read_map_header(CompactType type) {
  if (type != CompactType::Map) throw DecodeError(unexpected("map", type));
  const std::size_t at = pos_;
  MapHeader header;
  const std::uint64_t size = read_varint();
  if (size == 0) return header;
  const std::uint8_t types = read_byte();
  header.key_type = checked_type(types >> 4, at);
  header.value_type = checked_type(types & 0x0f, at);
  if (size > remaining() / 2)
    throw DecodeError("thrift map of " + std::to_string(size) + " entries at byte " +
                      std::to_string(at) + " but only " + std::to_string(remaining()) +
                      " bytes left");
  header.size = static_cast<std::uint32_t>(size);
  return header;
}

void CompactReader::skip_element(CompactType element_type) {
  if (element_type == CompactType::BoolTrue || element_type == CompactType::BoolFalse) {
    read_byte();
    return;
  }
  skip(element_type);
}

void CompactReader::skip(CompactType type) {
  switch (type) {
    case CompactType::Stop: throw DecodeError("cannot skip a thrift stop field");
    case CompactType::BoolTrue:
    case CompactType::BoolFalse: return;
    case CompactType::I8: read_byte(); return;
    case CompactType::I16:
    case CompactType::I32:
    case CompactType::I64: read_varint(); return;
    case CompactType::Double: need(8); pos_ += 8; return;
    case CompactType::Uuid: need(16); pos_ += 16; return;
    case CompactType::Binary: {
      const std::uint64_t length = read_varint();
      if (length > remaining())
        throw DecodeError("thrift binary of " + std::to_string(length) + " bytes at byte " +
                          std::to_string(pos_) + " but only " + std::to_string(remaining()) +
                          " left");
      pos_ += static_cast<std::size_t>(length);
      return;
    }
    case CompactType::List:
    case CompactType::Set: {
      const ListHeader header = read_list_header(type);
      enter();
      for (std::uint32_t i = 0; i < header.size; ++i) skip_element(header.element_type);
      leave();
      return;
    }
    case CompactType::Map: {
      const MapHeader header = read_map_header(type);
      enter();
      for (std::uint32_t i = 0; i < header.size; ++i) {
        skip_element(header.key_type);
        skip_element(header.value_type);
      }
      leave();
      return;
    }
    case CompactType::Struct:
      read_struct([](const FieldHeader&) { return false; });
      return;
  }
  throw DecodeError("invalid thrift type");
}

// ---------------------------------------------------------------------------------------

void CompactWriter::end_struct() {
  raw_byte(0);
  if (!last_ids_.empty()) last_ids_.pop_back();
}

void CompactWriter::varint(std::uint64_t value) {
  while (value >= 0x80) {
    raw_byte(static_cast<std::uint8_t>(value | 0x80));
    value >>= 7;
  }
  raw_byte(static_cast<std::uint8_t>(value));
}

void CompactWriter::zigzag(std::int64_t value) {
  varint((static_cast<std::uint64_t>(value) << 1) ^ static_cast<std::uint64_t>(value >> 63));
}

void CompactWriter::binary(const std::string& value) {
  varint(value.size());
  out_ += value;
}

void CompactWriter::field_header(std::int16_t id, CompactType type) {
  if (last_ids_.empty()) last_ids_.push_back(0);
  std::int16_t& last = last_ids_.back();
  const int delta = id - last;
  const auto type_bits = static_cast<std::uint8_t>(type);
  if (delta > 0 && delta <= 15) {
    raw_byte(static_cast<std::uint8_t>(delta << 4 | type_bits));
  } else {
    raw_byte(type_bits);
    zigzag(id);
  }
  last = id;
}

void CompactWriter::field_i32(std::int16_t id, std::int32_t value) {
  field_header(id, CompactType::I32);
  zigzag(value);
}

void CompactWriter::field_i64(std::int16_t id, std::int64_t value) {
  field_header(id, CompactType::I64);
  zigzag(value);
}

void CompactWriter::field_bool(std::int16_t id, bool value) {
  field_header(id, value ? CompactType::BoolTrue : CompactType::BoolFalse);
}

void CompactWriter::field_double(std::int16_t id, double value) {
  field_header(id, CompactType::Double);
  std::uint64_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  for (int i = 0; i < 8; ++i) raw_byte(static_cast<std::uint8_t>(bits >> (8 * i)));
}

void CompactWriter::field_binary(std::int16_t id, const std::string& value) {
  field_header(id, CompactType::Binary);
  binary(value);
}

void CompactWriter::field_list_header(std::int16_t id, CompactType element_type,
                                      std::uint32_t size) {
  field_header(id, CompactType::List);
  list_header(element_type, size);
}

void CompactWriter::field_struct_begin(std::int16_t id) {
  field_header(id, CompactType::Struct);
  begin_struct();
}

void CompactWriter::list_header(CompactType element_type, std::uint32_t size) {
  const auto type_bits = static_cast<std::uint8_t>(element_type);
  if (size < 15) {
    raw_byte(static_cast<std::uint8_t>(size << 4 | type_bits));
  } else {
    raw_byte(static_cast<std::uint8_t>(0xf0 | type_bits));
    varint(size);
  }
}

}  // namespace prime::io::thrift
