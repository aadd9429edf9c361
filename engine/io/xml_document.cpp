#include "io/xml_document.h"

#include <algorithm>

namespace prime::io {

namespace {

// The element that was open where parsing stopped: pugixml keeps the partial tree, and the
// elements still open lie on the chain of last children.
pugi::xml_node innermost_open_element(const pugi::xml_document& document) {
  pugi::xml_node open;
  for (pugi::xml_node node = document.last_child(); node; node = node.last_child()) {
    if (node.type() == pugi::node_element) open = node;
  }
  return open;
}

}  // namespace

std::string_view trimmed(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

std::optional<std::string_view> attribute(pugi::xml_node node, const char* name) {
  const pugi::xml_attribute a = node.attribute(name);
  if (!a) return std::nullopt;
  return std::string_view(a.value());
}

std::string_view trimmed_text(pugi::xml_node node) { return trimmed(node.text().get()); }

XmlDocument::XmlDocument(std::string file, std::string_view text) : file_(std::move(file)) {
  line_starts_.push_back(0);
  for (std::size_t i = 0; i < text.size(); ++i)
    if (text[i] == '\n') line_starts_.push_back(i + 1);

  // Entities and end-of-line normalisation as the XML standard has them; no DOCTYPE
  // interpretation (pugixml never expands declared entities).
  const pugi::xml_parse_result result =
      document_.load_buffer(text.data(), text.size(), pugi::parse_default | pugi::parse_declaration,
                            pugi::encoding_utf8);
  if (!result) {
    const auto offset = std::min(static_cast<std::size_t>(std::max<std::ptrdiff_t>(result.offset, 0)), text.size());
    // pugixml stops at (or just before) the end of a truncated file: only whitespace follows.
    if (trimmed(text.substr(offset)).empty()) {
      std::string open;
      std::vector<pugi::xml_node> chain;
      for (pugi::xml_node node = document_.last_child(); node; node = node.last_child())
        if (node.type() == pugi::node_element) chain.push_back(node);
      for (const pugi::xml_node node : chain)
        open += (open.empty() ? "" : ", ") + std::string("<") + node.name() + "> from line " +
                std::to_string(line_of(node));
      throw ReadError(file_, "line " + std::to_string(line_at(static_cast<std::ptrdiff_t>(text.size()))),
                      "unexpected end of file" + (open.empty() ? std::string() : "; still open: " + open));
    }
    std::string what = result.description();
    if (result.status == pugi::status_end_element_mismatch) {
      // pugixml points at the closing tag's name: name it and the element it should close.
      std::size_t name_end = offset;
      while (name_end < text.size() && text[name_end] != '>' && text[name_end] != ' ' &&
             text[name_end] != '\n' && text[name_end] != '\t' && text[name_end] != '\r')
        ++name_end;
      what += ": found </" + std::string(text.substr(offset, name_end - offset)) + ">";
    }
    if (const pugi::xml_node open = innermost_open_element(document_))
      what += std::string(", inside <") + open.name() + "> from line " + std::to_string(line_of(open));
    throw ReadError(file_, "line " + std::to_string(line_at(static_cast<std::ptrdiff_t>(offset))), what);
  }
  if (!document_.document_element())
    throw ReadError(file_, "", "expected an XML document with a root element, found none");
}

std::size_t XmlDocument::line_at(std::ptrdiff_t offset) const {
  if (offset < 0) return 0;
  const auto it = std::upper_bound(line_starts_.begin(), line_starts_.end(),
                                   static_cast<std::size_t>(offset));
  return static_cast<std::size_t>(it - line_starts_.begin());
}

std::size_t XmlDocument::line_of(pugi::xml_node node) const {
  // offset_debug points at the element's name, just after its '<'.
  return line_at(node.offset_debug());
}

std::string XmlDocument::describe(pugi::xml_node node) const {
  std::string out = "<" + std::string(node.name());
  if (const auto id = attribute(node, "id")) out += " id=\"" + std::string(*id) + "\"";
  return out + "> at line " + std::to_string(line_of(node));
}

}  // namespace prime::io
