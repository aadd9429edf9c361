#pragma once
// XML dataset files (CommonRoad scenarios, Lanelet2 OSM maps) through pugixml, with the line
// numbers its byte offsets stand for, so that every error can name file, line and element.
#include "io/read_error.h"

#include <pugixml.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace prime::io {

class XmlDocument {
 public:
  // Parses `text` (a copy is kept by pugixml). Throws ReadError(file, "line N", what) on
  // malformed XML: what pugixml found, the element still open there and the line it was
  // opened on, or, for a truncated file, "unexpected end of file".
  XmlDocument(std::string file, std::string_view text);
  XmlDocument(const XmlDocument&) = delete;
  XmlDocument& operator=(const XmlDocument&) = delete;

  const std::string& file() const { return file_; }
  pugi::xml_node root() const { return document_.document_element(); }

  // 1-based line of a byte offset into the text, and of an element's start tag.
  std::size_t line_at(std::ptrdiff_t offset) const;
  std::size_t line_of(pugi::xml_node node) const;
  // How errors and warnings name an element: `<lanelet id="5"> at line 40`.
  std::string describe(pugi::xml_node node) const;

  [[noreturn]] void fail(pugi::xml_node at, const std::string& expected) const {
    throw ReadError(file_, describe(at), expected);
  }

 private:
  std::string file_;
  pugi::xml_document document_;
  std::vector<std::size_t> line_starts_;  // byte offset of each line's first character
};

// An attribute's value, or nothing when the element lacks it.
std::optional<std::string_view> attribute(pugi::xml_node node, const char* name);
// The element's own character data (the first text or CDATA child), whitespace trimmed.
std::string_view trimmed_text(pugi::xml_node node);
std::string_view trimmed(std::string_view s);

}  // namespace prime::io
