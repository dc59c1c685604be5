// The nesting pre-scan that runs before any XML parser sees a URDF or SRDF.
#include <sca/collision/xml_depth.hpp>

#include <gtest/gtest.h>

#include <string>

namespace {

using sca::collision::xmlDepthExceededLine;

std::string open(int n) {
  std::string s;
  for (int i = 0; i < n; ++i) s += "<a>";
  return s;
}
std::string close(int n) {
  std::string s;
  for (int i = 0; i < n; ++i) s += "</a>";
  return s;
}

TEST(XmlDepth, AtTheBoundPassesOneBeyondFailsOnItsLine) {
  EXPECT_EQ(xmlDepthExceededLine(open(64) + close(64)), 0);
  EXPECT_EQ(xmlDepthExceededLine("<r>\n" + open(63) + "\n<b/>" + close(63) + "</r>"), 3);  // the 65th level is the empty <b/>
  EXPECT_EQ(xmlDepthExceededLine(open(64) + "\n\n<a>"), 3);
}

TEST(XmlDepth, SiblingsDoNotAddUp) {
  std::string s = "<robot>";
  for (int i = 0; i < 1000; ++i) s += "<link name=\"l\"><visual/></link>";
  EXPECT_EQ(xmlDepthExceededLine(s + "</robot>"), 0);
}

TEST(XmlDepth, CommentsCdataDeclarationsAndQuotedValuesAreSkipped) {
  const std::string deep = open(100);
  EXPECT_EQ(xmlDepthExceededLine("<?xml version=\"1.0\"?><!DOCTYPE r><r><!--" + deep + "--></r>"), 0);
  EXPECT_EQ(xmlDepthExceededLine("<r><![CDATA[" + deep + "]]></r>"), 0);
  EXPECT_EQ(xmlDepthExceededLine("<r a=\"" + deep + "\" b='>" + deep + "'/>"), 0);
  // A '>' inside a value does not end the tag: the tag below is self-closing.
  std::string many;
  for (int i = 0; i < 100; ++i) many += "<e v=\"a>b\"/>";
  EXPECT_EQ(xmlDepthExceededLine("<r>" + many + "</r>"), 0);
}

TEST(XmlDepth, UnclosedAndMalformedTextTerminates) {
  EXPECT_EQ(xmlDepthExceededLine(open(100000)), 1);
  EXPECT_EQ(xmlDepthExceededLine("<a"), 0);
  EXPECT_EQ(xmlDepthExceededLine("<!--"), 0);
  EXPECT_EQ(xmlDepthExceededLine("</a></a></a>" + open(3)), 0);
  EXPECT_EQ(xmlDepthExceededLine(""), 0);
}

}  // namespace
