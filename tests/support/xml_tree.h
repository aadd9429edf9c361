#pragma once
// A plain tree of an XML document (read by pugixml), for tests that assert on the structure
// of what the project writes (SVG figures). Header-only: only test programs linking
// pugixml include it.
#include <gtest/gtest.h>
#include <pugixml.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace prime::testing {

struct XmlElement {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attributes;  // in document order
  std::vector<XmlElement> children;                             // elements only
  std::string text;  // all character data directly inside, CDATA included

  const XmlElement* child(std::string_view child_name) const {
    for (const XmlElement& c : children)
      if (c.name == child_name) return &c;
    return nullptr;
  }
  std::vector<const XmlElement*> children_named(std::string_view child_name) const {
    std::vector<const XmlElement*> out;
    for (const XmlElement& c : children)
      if (c.name == child_name) out.push_back(&c);
    return out;
  }
  std::optional<std::string_view> attribute(std::string_view attribute_name) const {
    for (const auto& [k, v] : attributes)
      if (k == attribute_name) return std::string_view(v);
    return std::nullopt;
  }
};

inline XmlElement xml_tree(pugi::xml_node node) {
  XmlElement e;
  e.name = node.name();
  for (const pugi::xml_attribute a : node.attributes()) e.attributes.emplace_back(a.name(), a.value());
  for (const pugi::xml_node c : node.children()) {
    if (c.type() == pugi::node_element) e.children.push_back(xml_tree(c));
    else if (c.type() == pugi::node_pcdata || c.type() == pugi::node_cdata) e.text += c.value();
  }
  return e;
}

// Throws std::runtime_error naming the file and pugixml's finding when `text` is not
// well-formed XML.
inline XmlElement parse_xml(const std::string& file, const std::string& text) {
  pugi::xml_document document;
  const pugi::xml_parse_result result = document.load_buffer(text.data(), text.size());
  if (!result)
    throw std::runtime_error(file + ": byte " + std::to_string(result.offset) + ": " + result.description());
  return xml_tree(document.document_element());
}

}  // namespace prime::testing
