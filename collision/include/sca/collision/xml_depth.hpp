#pragma once
// Element nesting depth of an XML text, found before the text reaches an XML
// library: tinyxml (under urdfdom) and tinyxml2 parse elements recursively,
// so a file nested a hundred thousand deep would exhaust the stack. Robot
// descriptions nest a handful of levels (robot > link > collision > geometry >
// mesh); anything beyond kMaxXmlDepth is refused as an input error.
#include <string>

namespace sca::collision {

/// The deepest element nesting a URDF or SRDF may have.
constexpr int kMaxXmlDepth = 64;

/// 1-based line of the first start tag that opens an element deeper than
/// `max_depth` (the root element is depth 1), 0 when none does. Comments,
/// CDATA, processing instructions, declarations and quoted attribute values
/// are skipped; malformed text is left to the XML parser.
int xmlDepthExceededLine(const std::string& xml, int max_depth = kMaxXmlDepth);

/// "XML elements nested deeper than 64 levels" (the message of that refusal).
std::string xmlDepthProblem(int max_depth = kMaxXmlDepth);

/// "malformed XML: <what>" in our words for a tinyxml2 error name
/// ("XML_ERROR_PARSING_ELEMENT" -> "an element is broken or not closed").
std::string xmlErrorProblem(const std::string& tinyxml2_error_name);

}  // namespace sca::collision
