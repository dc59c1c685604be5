#pragma once
// A tolerant scan of a URDF's text: the line and document position of each
// <link> and <joint> element directly under <robot>. urdfdom drops both (it
// keeps links and joints in name-sorted maps), so we read them here to give
// line numbers in error messages and to keep the URDF's own order of children.
#include <string>
#include <unordered_map>
#include <vector>

namespace sca::control::detail {

struct UrdfElement {
  int line = 0;   ///< 1-based line of the start tag
  int order = 0;  ///< position among the elements of the same tag
};

struct UrdfScan {
  std::unordered_map<std::string, UrdfElement> links;   ///< by name
  std::unordered_map<std::string, UrdfElement> joints;  ///< by name
  int syntax_error_line = 0;  ///< first mismatched/unclosed tag, 0 when none seen
};

/// Line of the first attribute value that contains `token` as a whole word, 0 if none.
int lineOfAttributeValue(const std::string& xml, const std::string& token);

/// Never throws on bad XML: what it cannot read it leaves out (urdfdom will
/// report the syntax error itself).
UrdfScan scanUrdf(const std::string& xml);

}  // namespace sca::control::detail
