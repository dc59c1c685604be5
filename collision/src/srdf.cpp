// MoveIt SRDF pair exclusions: every `<disable_collisions link1= link2= reason=/>`
// under the `<robot>` root. Link names are checked later by finalizeModel(),
// because an SRDF routinely names links that carry no collision geometry here.
#include <sca/collision/sidecar.hpp>
#include <sca/collision/utf8.hpp>
#include <sca/collision/xml_depth.hpp>

#include <tinyxml2.h>

#include <sca/collision/input_file.hpp>

#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

namespace sca::collision {

void readSrdfExclusions(const std::string& path, PairExclusions& exclusions) {
  std::string xml;
  const InputCheck c = readInputFile(path, InputKind::srdf, xml);
  if (c.status == InputStatus::refused) throw LoadError(c.problem);
  if (c.status != InputStatus::ok) throw LoadError(printable(path) + ": cannot open file");
  if (const std::size_t bad = invalidUtf8Offset(xml); bad != std::string::npos)
    throw LoadError(path + ":" + std::to_string(lineOf(xml, bad)) + ": " + invalidUtf8Problem(xml, bad));
  if (const int deep = xmlDepthExceededLine(xml)) throw LoadError(path + ":" + std::to_string(deep) + ": " + xmlDepthProblem());
  tinyxml2::XMLDocument doc;
  const tinyxml2::XMLError err = doc.Parse(xml.data(), xml.size());
  if (err != tinyxml2::XML_SUCCESS) {
    const int line = doc.ErrorLineNum() > 0 ? doc.ErrorLineNum() : 1;
    throw LoadError(path + ":" + std::to_string(line) + ": " + xmlErrorProblem(tinyxml2::XMLDocument::ErrorIDToName(err)));
  }
  const tinyxml2::XMLElement* robot = doc.RootElement();
  if (robot == nullptr || std::strcmp(robot->Name(), "robot") != 0) {
    const int line = robot != nullptr ? robot->GetLineNum() : 1;
    throw LoadError(path + ":" + std::to_string(line) + ": SRDF root element must be <robot>");
  }
  std::vector<std::pair<std::string, std::string>> found;
  for (const tinyxml2::XMLElement* e = robot->FirstChildElement("disable_collisions"); e != nullptr;
       e = e->NextSiblingElement("disable_collisions")) {
    const char* l1 = e->Attribute("link1");
    const char* l2 = e->Attribute("link2");
    const std::string where = path + ":" + std::to_string(e->GetLineNum()) + ": ";
    if (l1 == nullptr || *l1 == '\0') throw LoadError(where + "<disable_collisions> without link1");
    if (l2 == nullptr || *l2 == '\0') throw LoadError(where + "<disable_collisions> without link2");
    for (const char* l : {l1, l2})
      for (const char* ch = l; *ch != '\0'; ++ch)
        if (static_cast<unsigned char>(*ch) < 0x20)
          throw LoadError(where + "<disable_collisions> link name '" + printable(l) + "' contains a control character");
    found.emplace_back(l1, l2);
  }
  // Append only after the whole file was read: a bad file leaves `exclusions` untouched.
  exclusions.named.insert(exclusions.named.end(), found.begin(), found.end());
}

}  // namespace sca::collision
