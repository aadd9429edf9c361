#pragma once
// A small non-validating XML reader for dataset files (CommonRoad scenarios): it builds the
// whole document as a tree, which is fine for files of a few megabytes.
//
// Understood: the XML declaration and other processing instructions, comments, CDATA
// sections, a DOCTYPE before the root (skipped, never interpreted), start/end/self-closing
// tags, single- or double-quoted attributes, the five predefined entities and numeric
// character references. Not understood: namespaces (a prefixed name is just a name),
// entities declared in a DTD, encodings other than UTF-8/ASCII.
#include "io/read_error.h"

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace prime::io {

struct XmlElement {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attributes;  // in document order
  std::vector<XmlElement> children;
  // All character data directly inside this element, entities decoded, CDATA included,
  // whitespace kept (the indentation between children too): trim before reading a number.
  std::string text;
  std::size_t line = 0;  // 1-based line of the start tag's '<'

  // The first child with this name, or null.
  const XmlElement* child(std::string_view child_name) const;
  // Every child with this name, in document order. (Not an overload of `children`: that
  // name is the member holding all of them.)
  std::vector<const XmlElement*> children_named(std::string_view child_name) const;
  std::optional<std::string_view> attribute(std::string_view attribute_name) const;
};

// Throws ReadError(file, "line N", expected) on malformed input: mismatched or unclosed
// tags (with the line each was opened on), unterminated comments, CDATA, tags or attribute
// values, unknown entities, text or a second element after the root, and documents with
// no root element. Elements may nest at most 1000 deep.
XmlElement parse_xml(const std::string& file, std::string_view text);

}  // namespace prime::io
