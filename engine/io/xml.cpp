#include "io/xml.h"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>

namespace prime::io {

const XmlElement* XmlElement::child(std::string_view child_name) const {
  for (const XmlElement& c : children)
    if (c.name == child_name) return &c;
  return nullptr;
}

std::vector<const XmlElement*> XmlElement::children_named(std::string_view child_name) const {
  std::vector<const XmlElement*> found;
  for (const XmlElement& c : children)
    if (c.name == child_name) found.push_back(&c);
  return found;
}

std::optional<std::string_view> XmlElement::attribute(std::string_view attribute_name) const {
  for (const auto& [key, value] : attributes)
    if (key == attribute_name) return std::string_view(value);
  return std::nullopt;
}

namespace {

constexpr std::size_t kMaxDepth = 1000;

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

bool is_name_start(char c) {
  const auto u = static_cast<unsigned char>(c);
  return (u >= 'a' && u <= 'z') || (u >= 'A' && u <= 'Z') || u == '_' || u == ':' || u >= 0x80;
}

bool is_name_char(char c) {
  return is_name_start(c) || (c >= '0' && c <= '9') || c == '-' || c == '.';
}

bool is_xml_char(std::uint32_t cp) {
  return cp == 0x9 || cp == 0xA || cp == 0xD || (cp >= 0x20 && cp <= 0xD7FF) ||
         (cp >= 0xE000 && cp <= 0xFFFD) || (cp >= 0x10000 && cp <= 0x10FFFF);
}

void append_utf8(std::string& out, std::uint32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

class XmlParser {
 public:
  XmlParser(const std::string& file, std::string_view text) : file_(file), text_(text) {}

  XmlElement parse() {
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;  // UTF-8 byte order mark
    skip_misc(/*before_root=*/true);
    if (at_end()) fail(line_at(pos_), "empty document: expected a root element");
    if (text_[pos_] != '<')
      fail(line_at(pos_), "expected '<' starting the root element, found text");
    XmlElement root = parse_tree();
    skip_misc(/*before_root=*/false);
    if (!at_end()) {
      const std::size_t line = line_at(pos_);
      if (text_[pos_] == '<')
        fail(line, "expected end of file after the root element </" + root.name +
                       ">, found another element");
      fail(line, "expected end of file after the root element </" + root.name + ">, found text");
    }
    return root;
  }

 private:
  [[noreturn]] void fail(std::size_t line, const std::string& what) const {
    throw ReadError(file_, "line " + std::to_string(line), what);
  }

  bool at_end() const { return pos_ >= text_.size(); }
  bool starts_with(std::string_view s) const { return text_.substr(pos_, s.size()) == s; }

  // Line of byte offset `pos`. Queries come in increasing order while parsing, so the
  // count continues from the last answer; an earlier offset (only on errors) recounts.
  std::size_t line_at(std::size_t pos) {
    pos = std::min(pos, text_.size());
    if (pos < counted_pos_) {
      counted_pos_ = 0;
      counted_line_ = 1;
    }
    counted_line_ += static_cast<std::size_t>(
        std::count(text_.begin() + static_cast<std::ptrdiff_t>(counted_pos_),
                   text_.begin() + static_cast<std::ptrdiff_t>(pos), '\n'));
    counted_pos_ = pos;
    return counted_line_;
  }

  void skip_space() {
    while (pos_ < text_.size() && is_space(text_[pos_])) ++pos_;
  }

  // Whitespace, comments and processing instructions around the root element (and a
  // DOCTYPE before it). Stops at anything else.
  void skip_misc(bool before_root) {
    for (;;) {
      skip_space();
      if (starts_with("<?")) {
        skip_processing_instruction();
      } else if (starts_with("<!--")) {
        skip_comment();
      } else if (before_root && starts_with("<!DOCTYPE")) {
        skip_doctype();
      } else {
        return;
      }
    }
  }

  void skip_comment() {
    const std::size_t start_line = line_at(pos_);
    const std::size_t end = text_.find("-->", pos_ + 4);
    if (end == std::string_view::npos)
      fail(start_line, "unterminated comment: expected '-->' before end of file");
    pos_ = end + 3;
  }

  void skip_processing_instruction() {
    const std::size_t start_line = line_at(pos_);
    const std::size_t end = text_.find("?>", pos_ + 2);
    if (end == std::string_view::npos)
      fail(start_line, "unterminated processing instruction: expected '?>' before end of file");
    pos_ = end + 2;
  }

  // Skipped, internal subset included: its declarations are not applied.
  void skip_doctype() {
    const std::size_t start_line = line_at(pos_);
    int bracket_depth = 0;
    char quote = 0;
    for (std::size_t i = pos_ + 9; i < text_.size(); ++i) {
      const char c = text_[i];
      if (quote) {
        if (c == quote) quote = 0;
      } else if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == '[') {
        ++bracket_depth;
      } else if (c == ']') {
        --bracket_depth;
      } else if (c == '>' && bracket_depth <= 0) {
        pos_ = i + 1;
        return;
      }
    }
    fail(start_line, "unterminated DOCTYPE: expected '>' before end of file");
  }

  std::string_view parse_name() {
    const std::size_t start = pos_;
    if (pos_ < text_.size() && is_name_start(text_[pos_])) {
      ++pos_;
      while (pos_ < text_.size() && is_name_char(text_[pos_])) ++pos_;
    }
    return text_.substr(start, pos_ - start);
  }

  // Appends `raw` with entity and character references decoded; `raw_offset` is where it
  // starts in the document (for the line of a bad reference). Attribute values also get
  // the XML normalisation of literal tabs and newlines to spaces.
  void decode_into(std::string& out, std::string_view raw, std::size_t raw_offset,
                   bool attribute_value) {
    std::size_t i = 0;
    while (i < raw.size()) {
      const std::size_t amp = raw.find('&', i);
      const std::size_t plain_end = amp == std::string_view::npos ? raw.size() : amp;
      if (attribute_value) {
        for (std::size_t k = i; k < plain_end; ++k) out += is_space(raw[k]) ? ' ' : raw[k];
      } else {
        out.append(raw.data() + i, plain_end - i);
      }
      if (amp == std::string_view::npos) return;
      const std::size_t semi = raw.find(';', amp + 1);
      if (semi == std::string_view::npos || semi - amp > 12)
        fail(line_at(raw_offset + amp), "unterminated entity reference: expected ';' after '&'");
      const std::string_view ref = raw.substr(amp + 1, semi - amp - 1);
      if (ref == "lt") {
        out += '<';
      } else if (ref == "gt") {
        out += '>';
      } else if (ref == "amp") {
        out += '&';
      } else if (ref == "quot") {
        out += '"';
      } else if (ref == "apos") {
        out += '\'';
      } else if (!ref.empty() && ref[0] == '#') {
        const bool hex = ref.size() > 1 && ref[1] == 'x';
        const std::string_view digits = ref.substr(hex ? 2 : 1);
        std::uint32_t cp = 0;
        const auto [end, ec] =
            std::from_chars(digits.data(), digits.data() + digits.size(), cp, hex ? 16 : 10);
        if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size() ||
            !is_xml_char(cp))
          fail(line_at(raw_offset + amp),
               "expected a valid character reference, found '&" + std::string(ref) + ";'");
        append_utf8(out, cp);
      } else {
        fail(line_at(raw_offset + amp),
             "expected one of the predefined entities (&lt; &gt; &amp; &quot; &apos;) or a "
             "character reference, found '&" + std::string(ref) + ";'");
      }
      i = semi + 1;
    }
  }

  // At '<' of a start tag. Leaves pos_ after its '>' and says whether it was `/>`.
  XmlElement parse_start_tag(bool& self_closing) {
    XmlElement element;
    element.line = line_at(pos_);
    ++pos_;
    const std::string_view name = parse_name();
    if (name.empty()) fail(element.line, "expected an element name after '<'");
    element.name = name;
    for (;;) {
      skip_space();
      if (at_end())
        fail(element.line, "unterminated start tag <" + element.name +
                               ">: expected '>' before end of file");
      if (text_[pos_] == '>') {
        ++pos_;
        self_closing = false;
        return element;
      }
      if (starts_with("/>")) {
        pos_ += 2;
        self_closing = true;
        return element;
      }
      const std::size_t attribute_line = line_at(pos_);
      const std::string_view key = parse_name();
      if (key.empty())
        fail(attribute_line, "expected an attribute name, '>' or '/>' in <" + element.name +
                                 ">, found '" + std::string(1, text_[pos_]) + "'");
      skip_space();
      if (at_end() || text_[pos_] != '=')
        fail(attribute_line, "expected '=' after attribute " + std::string(key) + " in <" +
                                 element.name + ">");
      ++pos_;
      skip_space();
      if (at_end() || (text_[pos_] != '"' && text_[pos_] != '\''))
        fail(attribute_line, "expected a quoted value for attribute " + std::string(key) +
                                 " in <" + element.name + ">");
      const char quote = text_[pos_];
      const std::size_t value_start = pos_ + 1;
      const std::size_t value_end = text_.find(quote, value_start);
      const std::string_view value = text_.substr(
          value_start, (value_end == std::string_view::npos ? text_.size() : value_end) - value_start);
      // '<' is not allowed in a value; finding one almost always means the closing quote
      // is missing, and saying so beats reporting the end of file many lines later.
      if (value_end == std::string_view::npos || value.find('<') != std::string_view::npos)
        fail(attribute_line, "unterminated value of attribute " + std::string(key) + " in <" +
                                 element.name + ">: expected a closing " +
                                 (quote == '"' ? "'\"'" : "\"'\""));
      for (const auto& existing : element.attributes)
        if (existing.first == key)
          fail(attribute_line, "duplicate attribute " + std::string(key) + " in <" +
                                   element.name + ">");
      std::string decoded;
      decode_into(decoded, value, value_start, /*attribute_value=*/true);
      element.attributes.emplace_back(std::string(key), std::move(decoded));
      pos_ = value_end + 1;
    }
  }

  // At '<' of the root's start tag; returns the finished root with pos_ after it. The
  // open elements live on an explicit stack, so deep nesting cannot exhaust the C++ stack.
  XmlElement parse_tree() {
    std::vector<XmlElement> open;
    bool self_closing = false;
    XmlElement root = parse_start_tag(self_closing);
    if (self_closing) return root;
    open.push_back(std::move(root));

    for (;;) {
      const std::size_t lt = text_.find('<', pos_);
      const std::size_t text_end = lt == std::string_view::npos ? text_.size() : lt;
      if (text_end > pos_)
        decode_into(open.back().text, text_.substr(pos_, text_end - pos_), pos_, false);
      if (lt == std::string_view::npos) {
        const XmlElement& innermost = open.back();
        std::string what = "unexpected end of file: expected </" + innermost.name +
                           "> closing <" + innermost.name + "> from line " +
                           std::to_string(innermost.line);
        if (open.size() > 1)
          what += " (" + std::to_string(open.size() - 1) + " enclosing element" +
                  (open.size() > 2 ? "s" : "") + " also unclosed, outermost <" +
                  open.front().name + "> from line " + std::to_string(open.front().line) + ")";
        fail(line_at(text_.size()), what);
      }
      pos_ = lt;

      if (starts_with("</")) {
        const std::size_t line = line_at(pos_);
        pos_ += 2;
        const std::string_view name = parse_name();
        skip_space();
        if (at_end() || text_[pos_] != '>')
          fail(line, "unterminated end tag </" + std::string(name) + ">: expected '>'");
        ++pos_;
        if (name != open.back().name)
          fail(line, "expected </" + open.back().name + "> closing <" + open.back().name +
                         "> from line " + std::to_string(open.back().line) + ", found </" +
                         std::string(name) + ">");
        XmlElement done = std::move(open.back());
        open.pop_back();
        if (open.empty()) return done;
        open.back().children.push_back(std::move(done));
      } else if (starts_with("<!--")) {
        skip_comment();
      } else if (starts_with("<![CDATA[")) {
        const std::size_t start_line = line_at(pos_);
        const std::size_t end = text_.find("]]>", pos_ + 9);
        if (end == std::string_view::npos)
          fail(start_line, "unterminated CDATA section: expected ']]>' before end of file");
        open.back().text.append(text_.data() + pos_ + 9, end - pos_ - 9);
        pos_ = end + 3;
      } else if (starts_with("<?")) {
        skip_processing_instruction();
      } else if (starts_with("<!")) {
        fail(line_at(pos_), "expected an element, comment or CDATA section inside <" +
                                open.back().name + ">, found a markup declaration");
      } else {
        XmlElement element = parse_start_tag(self_closing);
        if (self_closing) {
          open.back().children.push_back(std::move(element));
        } else {
          if (open.size() >= kMaxDepth)
            fail(element.line, "elements nested deeper than " + std::to_string(kMaxDepth));
          open.push_back(std::move(element));
        }
      }
    }
  }

  const std::string& file_;
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t counted_pos_ = 0;
  std::size_t counted_line_ = 1;
};

}  // namespace

XmlElement parse_xml(const std::string& file, std::string_view text) {
  return XmlParser(file, text).parse();
}

}  // namespace prime::io
