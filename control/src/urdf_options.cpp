// Text-level edits before parseUrdf (see urdf_options.hpp): the floating root
// joint's type becomes "fixed" in place, the virtual base is appended before
// </robot>; both keep the file's line numbers for error messages.
#include <sca/collision/input_file.hpp>
#include <sca/control/urdf_options.hpp>

#include <tinyxml2.h>

#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

namespace sca::control {

const std::vector<std::string>& virtualBaseJoints() {
  static const std::vector<std::string> names{"virtual_base_x", "virtual_base_y", "virtual_base_yaw"};
  return names;
}

KinematicModel parseUrdf(const std::string& xml_in, const std::string& source, const UrdfOptions& options,
                         std::vector<std::string>* notes) {
  std::string xml = xml_in;
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS) return parseUrdf(xml_in, source);  // its error
  const tinyxml2::XMLElement* robot = doc.RootElement();
  if (!robot) return parseUrdf(xml_in, source);
  std::set<std::string> children;
  std::string root_link;
  for (const auto* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint"))
    if (const auto* c = j->FirstChildElement("child"))
      if (const char* l = c->Attribute("link")) children.insert(l);
  for (const auto* l = robot->FirstChildElement("link"); l && root_link.empty(); l = l->NextSiblingElement("link"))
    if (const char* n = l->Attribute("name"))
      if (!children.count(n)) root_link = n;

  std::string base_link = root_link;  // where the virtual base attaches
  if (options.floating_root_as_fixed) {
    for (const auto* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
      const char* type = j->Attribute("type");
      const auto* p = j->FirstChildElement("parent");
      const char* parent = p ? p->Attribute("link") : nullptr;
      if (!type || std::strcmp(type, "floating") != 0 || !parent || root_link != parent) continue;
      // Rewrite type="floating" in the joint's start tag (same line).
      const int line = j->GetLineNum();
      std::size_t pos = 0;
      for (int l = 1; l < line && pos != std::string::npos; ++l) pos = xml.find('\n', pos) + 1;
      const std::size_t tag = xml.find("<joint", pos);
      const std::size_t end = xml.find('>', tag);
      for (const char* spelling : {"type=\"floating\"", "type='floating'"}) {
        const std::size_t at = xml.find(spelling, tag);
        if (at != std::string::npos && at < end) {
          xml.replace(at, std::strlen(spelling), "type=\"fixed\"");
          break;
        }
      }
      const char* name = j->Attribute("name");
      if (notes)
        notes->push_back(source + ":" + std::to_string(line) + ": joint '" + (name ? name : "") +
                         "' is floating: the base is treated as fixed to the world");
    }
  }
  if (options.virtual_base && !root_link.empty()) {
    const auto& n = virtualBaseJoints();
    std::ostringstream add;
    add << "<link name=\"virtual_base_world\"/><link name=\"virtual_base_x_link\"/><link name=\"virtual_base_y_link\"/>"
        << "<joint name=\"" << n[0] << "\" type=\"prismatic\"><parent link=\"virtual_base_world\"/>"
        << "<child link=\"virtual_base_x_link\"/><axis xyz=\"1 0 0\"/>"
        << "<limit lower=\"-10\" upper=\"10\" effort=\"100\" velocity=\"0.3\"/></joint>"
        << "<joint name=\"" << n[1] << "\" type=\"prismatic\"><parent link=\"virtual_base_x_link\"/>"
        << "<child link=\"virtual_base_y_link\"/><axis xyz=\"0 1 0\"/>"
        << "<limit lower=\"-10\" upper=\"10\" effort=\"100\" velocity=\"0.3\"/></joint>"
        << "<joint name=\"" << n[2] << "\" type=\"revolute\"><parent link=\"virtual_base_y_link\"/>"
        << "<child link=\"" << base_link << "\"/><axis xyz=\"0 0 1\"/>"
        << "<limit lower=\"-3.14159\" upper=\"3.14159\" effort=\"100\" velocity=\"0.5\"/></joint>";
    const std::size_t close = xml.rfind("</robot>");
    if (close != std::string::npos) xml.insert(close, add.str());
    if (notes) notes->push_back(source + ": virtual base joints x, y, yaw added below the root link '" + base_link + "'");
  }
  return parseUrdf(xml, source);
}

KinematicModel loadUrdf(const std::string& path, const UrdfOptions& options, std::vector<std::string>* notes) {
  std::string xml;
  const collision::InputCheck c = collision::readInputFile(path, collision::InputKind::urdf, xml);
  if (c.status == collision::InputStatus::refused) throw ModelError(c.problem);
  if (c.status != collision::InputStatus::ok) throw ModelError(path + ": cannot open file");
  return parseUrdf(xml, path, options, notes);
}

}  // namespace sca::control
