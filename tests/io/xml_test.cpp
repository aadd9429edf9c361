#include "io/xml.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace prime::io {
namespace {

// The ReadError parse_xml throws for `text`; fails the test when it parses.
ReadError xml_error(const std::string& text) {
  try {
    parse_xml("doc.xml", text);
  } catch (const ReadError& e) {
    return e;
  }
  ADD_FAILURE() << "expected a ReadError for:\n" << text;
  return ReadError("", "", "");
}

void expect_error_at(const std::string& text, int line, const std::string& expected_part) {
  const ReadError e = xml_error(text);
  EXPECT_EQ(e.file(), "doc.xml");
  EXPECT_EQ(e.where(), "line " + std::to_string(line)) << e.what();
  EXPECT_NE(std::string(e.what()).find("line " + std::to_string(line)), std::string::npos);
  EXPECT_NE(e.problem().find(expected_part), std::string::npos)
      << "message '" << e.what() << "' lacks '" << expected_part << "'";
}

TEST(Xml, ParsesDeclarationCommentsAttributesAndNesting) {
  const std::string text =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<!-- a comment before the root -->\n"
      "<root a=\"1\" b='two'>\n"
      "  <!-- <ignored> inside -->\n"
      "  <item id=\"7\"/>\n"
      "  <item id = '8' >x</item>\n"
      "  <other/>\n"
      "</root>\n"
      "<!-- and one after -->\n";
  const XmlElement root = parse_xml("doc.xml", text);
  EXPECT_EQ(root.name, "root");
  ASSERT_EQ(root.attributes.size(), 2u);
  EXPECT_EQ(root.attribute("a").value(), "1");
  EXPECT_EQ(root.attribute("b").value(), "two");
  EXPECT_FALSE(root.attribute("c").has_value());
  ASSERT_EQ(root.children.size(), 3u);
  const auto items = root.children_named("item");
  ASSERT_EQ(items.size(), 2u);
  EXPECT_EQ(items[0]->attribute("id").value(), "7");
  EXPECT_TRUE(items[0]->children.empty());
  EXPECT_TRUE(items[0]->text.empty());
  EXPECT_EQ(items[1]->attribute("id").value(), "8");
  EXPECT_EQ(items[1]->text, "x");
  ASSERT_NE(root.child("other"), nullptr);
  EXPECT_EQ(root.child("missing"), nullptr);
  EXPECT_EQ(root.child("item"), items[0]);
}

TEST(Xml, RecordsTheLineOfEachStartTag) {
  const std::string text =
      "<?xml version=\"1.0\"?>\n"  // 1
      "<root>\n"                   // 2
      "\n"                         // 3
      "  <a\n"                     // 4: a start tag spanning lines counts from its '<'
      "     x=\"1\"\n"             // 5
      "  >\n"                      // 6
      "    <b/><c>\n"              // 7
      "    </c>\n"                 // 8
      "  </a>\n"                   // 9
      "  <!--\n"                   // 10
      "  -->\n"                    // 11
      "  <d><![CDATA[\n"           // 12
      "  ]]></d>\n"                // 13
      "  <e/>\n"                   // 14
      "</root>\n";
  const XmlElement root = parse_xml("doc.xml", text);
  EXPECT_EQ(root.line, 2u);
  const XmlElement& a = *root.child("a");
  EXPECT_EQ(a.line, 4u);
  EXPECT_EQ(a.child("b")->line, 7u);
  EXPECT_EQ(a.child("c")->line, 7u);
  EXPECT_EQ(root.child("d")->line, 12u);
  EXPECT_EQ(root.child("e")->line, 14u);
}

TEST(Xml, DecodesEntitiesAndCharacterReferences) {
  const XmlElement root = parse_xml(
      "doc.xml",
      "<r v=\"&lt;&gt;&amp;&quot;&apos; &#65;&#x42;\">a &lt; b &amp;&amp; c &gt; d "
      "&quot;q&quot; &apos;s&apos; &#233;&#x20AC;&#x1F600;</r>");
  EXPECT_EQ(root.attribute("v").value(), "<>&\"' AB");
  EXPECT_EQ(root.text, "a < b && c > d \"q\" 's' \xC3\xA9\xE2\x82\xAC\xF0\x9F\x98\x80");
}

TEST(Xml, KeepsCdataVerbatimAndConcatenatesText) {
  const XmlElement root =
      parse_xml("doc.xml", "<r>one<x/>two<![CDATA[<not> &amp; a tag]]><!-- c -->three</r>");
  EXPECT_EQ(root.text, "onetwo<not> &amp; a tagthree");
  EXPECT_EQ(root.children.size(), 1u);
}

TEST(Xml, NormalisesNewlinesInAttributeValues) {
  const XmlElement root = parse_xml("doc.xml", "<r a=\"x\ny\tz\"/>");
  EXPECT_EQ(root.attribute("a").value(), "x y z");
}

TEST(Xml, SkipsDoctypeAndByteOrderMark) {
  const XmlElement root = parse_xml(
      "doc.xml", "\xEF\xBB\xBF<?xml version='1.0'?>\n<!DOCTYPE r [ <!ELEMENT r ANY> ]>\n<r/>");
  EXPECT_EQ(root.name, "r");
  EXPECT_EQ(root.line, 3u);
}

TEST(Xml, MismatchedCloseTagNamesBoth) {
  expect_error_at("<a>\n  <b>\n  </c>\n</a>\n", 3, "</b>");
  expect_error_at("<a>\n  <b>\n  </c>\n</a>\n", 3, "</c>");
  expect_error_at("<a>\n  <b>\n  </c>\n</a>\n", 3, "from line 2");
}

TEST(Xml, UnterminatedStartTag) {
  expect_error_at("<a>\n  <b x=\"1\"", 2, "unterminated start tag <b>");
  expect_error_at("<a>\n  <b x=\"1\"\n\n", 2, "unterminated start tag <b>");
}

TEST(Xml, UnterminatedEndTag) { expect_error_at("<a>\n</a", 2, "unterminated end tag </a>"); }

TEST(Xml, UnterminatedComment) {
  expect_error_at("<a>\n\n  <!-- never closed\n</a>\n", 3, "unterminated comment");
}

TEST(Xml, UnterminatedCdata) {
  expect_error_at("<a>\n<![CDATA[ text\n</a>\n", 2, "unterminated CDATA");
}

TEST(Xml, UnterminatedAttributeValue) {
  // Running into the next tag says where the value began, not where the file ends.
  expect_error_at("<a>\n  <b x=\"1>\n  </b>\n</a>\n", 2, "unterminated value of attribute x");
  expect_error_at("<a>\n  <b x='1", 2, "unterminated value of attribute x");
}

TEST(Xml, MalformedAttributes) {
  expect_error_at("<a>\n<b x/>\n</a>", 2, "expected '=' after attribute x");
  expect_error_at("<a>\n<b x=1/>\n</a>", 2, "expected a quoted value");
  expect_error_at("<a>\n<b x=\"1\" x=\"2\"/>\n</a>", 2, "duplicate attribute x");
  expect_error_at("<a>\n<b =\"1\"/>\n</a>", 2, "expected an attribute name");
}

TEST(Xml, TruncatedDocumentNamesTheUnclosedElement) {
  const std::string text = "<root>\n  <a>\n    <b>1</b>\n    <c>2";
  expect_error_at(text, 4, "</c> closing <c> from line 4");
  expect_error_at(text, 4, "outermost <root> from line 1");
  expect_error_at("<root>\n  <a>\n", 3, "expected </a> closing <a> from line 2");
}

TEST(Xml, TextOrElementAfterTheRoot) {
  expect_error_at("<a></a>\n\ntrailing", 3, "found text");
  expect_error_at("<a/>\n<b/>\n", 2, "found another element");
}

TEST(Xml, EmptyDocument) {
  expect_error_at("", 1, "empty document");
  expect_error_at("<?xml version=\"1.0\"?>\n<!-- only a comment -->\n", 3, "empty document");
}

TEST(Xml, TextBeforeTheRoot) { expect_error_at("\nhello <a/>", 2, "found text"); }

TEST(Xml, BadEntities) {
  expect_error_at("<a>\n&nbsp;</a>", 2, "&nbsp;");
  expect_error_at("<a>\n&#0;</a>", 2, "character reference");
  expect_error_at("<a>\n&#xD800;</a>", 2, "character reference");
  expect_error_at("<a>\nAT&T rules</a>", 2, "unterminated entity");
  expect_error_at("<a>\n<b v=\"&bogus;\"/></a>", 2, "&bogus;");
}

TEST(Xml, RejectsMarkupDeclarationInsideElements) {
  expect_error_at("<a>\n<!ELEMENT x ANY>\n</a>", 2, "markup declaration");
}

TEST(Xml, RejectsAbsurdNesting) {
  std::string text;
  for (int i = 0; i < 1200; ++i) text += "<a>";
  expect_error_at(text, 1, "nested deeper than 1000");
}

TEST(Xml, ParsesTwoMegabytesQuickly) {
  std::string text = "<?xml version=\"1.0\"?>\n<commonRoad>\n";
  while (text.size() < 2'000'000)
    text += "  <state>\n    <position>\n      <point>\n        <x>12.3456</x>\n"
            "        <y>-7.891</y>\n      </point>\n    </position>\n  </state>\n";
  text += "</commonRoad>\n";
  const auto start = std::chrono::steady_clock::now();
  const XmlElement root = parse_xml("big.xml", text);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::printf("parsed %.1f MB of XML in %.1f ms\n", text.size() / 1e6, ms);
  ASSERT_GT(root.children.size(), 10'000u);
  EXPECT_EQ(root.children.back().child("position")->child("point")->child("y")->text, "-7.891");
#ifdef NDEBUG
  // About 10 ms when optimised; the margin is for busy machines. Unoptimised and sanitizer
  // builds are 100 times slower, so they only print.
  EXPECT_LT(ms, 1000.0);
#endif
}

}  // namespace
}  // namespace prime::io
