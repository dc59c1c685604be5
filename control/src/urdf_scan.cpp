#include "urdf_scan.hpp"

#include <cctype>
#include <cstddef>

namespace sca::control::detail {
namespace {

// Value of attribute `name` inside a start tag's text ("joint name='a' ..."), or "".
std::string attribute(const std::string& tag, const std::string& name) {
  std::size_t pos = 0;
  while ((pos = tag.find(name, pos)) != std::string::npos) {
    const bool starts = pos > 0 && std::isspace(static_cast<unsigned char>(tag[pos - 1]));
    std::size_t k = pos + name.size();
    while (k < tag.size() && std::isspace(static_cast<unsigned char>(tag[k]))) ++k;
    if (starts && k < tag.size() && tag[k] == '=') {
      ++k;
      while (k < tag.size() && std::isspace(static_cast<unsigned char>(tag[k]))) ++k;
      if (k < tag.size() && (tag[k] == '"' || tag[k] == '\'')) {
        const std::size_t end = tag.find(tag[k], k + 1);
        if (end != std::string::npos) return tag.substr(k + 1, end - k - 1);
      }
      return "";
    }
    pos += name.size();
  }
  return "";
}

}  // namespace

UrdfScan scanUrdf(const std::string& xml) {
  UrdfScan scan;
  int line = 1;
  std::vector<std::pair<std::string, int>> open;  // element name, line; size() = depth
  auto syntax_error = [&](int l) {
    if (scan.syntax_error_line == 0) scan.syntax_error_line = l;
  };
  int n_links = 0, n_joints = 0;
  std::size_t i = 0;
  auto advance_to = [&](std::size_t end) {  // counts newlines on the way
    for (; i < end && i < xml.size(); ++i)
      if (xml[i] == '\n') ++line;
  };
  while (i < xml.size()) {
    if (xml[i] != '<') {
      advance_to(i + 1);
      continue;
    }
    const int tag_line = line;
    if (xml.compare(i, 4, "<!--") == 0) {
      const std::size_t end = xml.find("-->", i);
      advance_to(end == std::string::npos ? xml.size() : end + 3);
      continue;
    }
    if (xml.compare(i, 9, "<![CDATA[") == 0) {
      const std::size_t end = xml.find("]]>", i);
      advance_to(end == std::string::npos ? xml.size() : end + 3);
      continue;
    }
    const std::size_t end = xml.find('>', i);
    if (end == std::string::npos) {
      syntax_error(tag_line);
      break;
    }
    const std::string tag = xml.substr(i + 1, end - i - 1);
    advance_to(end + 1);
    if (tag.empty() || tag[0] == '?' || tag[0] == '!') continue;
    if (tag[0] == '/') {
      std::size_t k = 1;
      while (k < tag.size() && !std::isspace(static_cast<unsigned char>(tag[k]))) ++k;
      if (open.empty())
        syntax_error(tag_line);
      else if (open.back().first != tag.substr(1, k - 1))
        syntax_error(open.back().second);  // the element left open is the likely culprit
      else
        open.pop_back();
      continue;
    }
    const bool self_closing = tag.back() == '/';
    std::size_t name_end = 0;
    while (name_end < tag.size() && !std::isspace(static_cast<unsigned char>(tag[name_end])) &&
           tag[name_end] != '/')
      ++name_end;
    const std::string element = tag.substr(0, name_end);
    if (open.size() == 1 && (element == "link" || element == "joint")) {
      const std::string name = attribute(tag, "name");
      auto& map = element == "link" ? scan.links : scan.joints;
      int& counter = element == "link" ? n_links : n_joints;
      if (!name.empty() && map.find(name) == map.end()) map[name] = UrdfElement{tag_line, counter};
      ++counter;
    }
    if (!self_closing) open.emplace_back(element, tag_line);
  }
  if (!open.empty()) syntax_error(open.back().second);
  return scan;
}

int lineOfAttributeValue(const std::string& xml, const std::string& token) {
  if (token.empty()) return 0;
  auto boundary = [](char c) { return c == '"' || c == '\'' || std::isspace(static_cast<unsigned char>(c)); };
  std::size_t pos = 0;
  while ((pos = xml.find(token, pos)) != std::string::npos) {
    const std::size_t end = pos + token.size();
    const bool word = pos > 0 && boundary(xml[pos - 1]) && end < xml.size() && boundary(xml[end]);
    if (word) {
      // Inside a quoted value: an '=' then a quote precede it on the same line.
      const std::size_t line_start = xml.rfind('\n', pos);
      const std::size_t from = line_start == std::string::npos ? 0 : line_start + 1;
      const std::size_t quote = xml.find_last_of("\"'", pos - 1);
      if (quote != std::string::npos && quote >= from && quote > 0 && xml.find('=', from) < quote) {
        int line = 1;
        for (std::size_t k = 0; k < pos; ++k)
          if (xml[k] == '\n') ++line;
        return line;
      }
    }
    pos = end;
  }
  return 0;
}

}  // namespace sca::control::detail
