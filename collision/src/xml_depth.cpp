#include <sca/collision/xml_depth.hpp>

#include <cstddef>

namespace sca::collision {

int xmlDepthExceededLine(const std::string& xml, int max_depth) {
  int line = 1, depth = 0;
  std::size_t i = 0;
  const std::size_t n = xml.size();
  auto skip_to = [&](std::size_t end) {  // counts newlines on the way; end is one past the last byte
    if (end > n) end = n;
    for (; i < end; ++i)
      if (xml[i] == '\n') ++line;
  };
  auto skip_past = [&](const char* close, std::size_t len) {
    const std::size_t at = xml.find(close, i);
    skip_to(at == std::string::npos ? n : at + len);
  };
  while (i < n) {
    if (xml[i] != '<') {
      skip_to(i + 1);
      continue;
    }
    if (xml.compare(i, 4, "<!--") == 0) {
      skip_past("-->", 3);
      continue;
    }
    if (xml.compare(i, 9, "<![CDATA[") == 0) {
      skip_past("]]>", 3);
      continue;
    }
    if (i + 1 < n && (xml[i + 1] == '?' || xml[i + 1] == '!')) {
      skip_past(">", 1);
      continue;
    }
    const bool closing = i + 1 < n && xml[i + 1] == '/';
    const int tag_line = line;
    // To the end of the tag, over quoted attribute values (which may hold '>').
    char quote = 0;
    std::size_t k = i + 1;
    for (; k < n; ++k) {
      const char c = xml[k];
      if (quote) {
        if (c == quote) quote = 0;
      } else if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == '>') {
        break;
      }
    }
    const bool self_closing = k < n && k > i + 1 && xml[k - 1] == '/';
    skip_to(k + 1);
    if (closing) {
      if (depth > 0) --depth;
    } else if (!self_closing) {
      if (++depth > max_depth) return tag_line;
    } else if (depth + 1 > max_depth) {
      return tag_line;
    }
  }
  return 0;
}

std::string xmlErrorProblem(const std::string& name) {
  const auto is = [&](const char* s) { return name.find(s) != std::string::npos; };
  std::string what = "the text is not well-formed XML";
  if (is("EMPTY_DOCUMENT")) what = "the file holds no XML element";
  else if (is("MISMATCHED_ELEMENT")) what = "a closing tag does not match the element it closes";
  else if (is("PARSING_ATTRIBUTE")) what = "an attribute is broken (a value without quotes?)";
  else if (is("PARSING_ELEMENT")) what = "an element is broken or not closed";
  else if (is("PARSING_COMMENT")) what = "a comment is not closed";
  else if (is("PARSING_CDATA")) what = "a CDATA section is not closed";
  else if (is("PARSING_DECLARATION") || is("PARSING_UNKNOWN")) what = "a declaration is broken";
  else if (is("PARSING_TEXT")) what = "broken text between elements";
  else if (is("DEPTH_EXCEEDED")) what = "elements nested too deeply";
  return "malformed XML: " + what;
}

std::string xmlDepthProblem(int max_depth) {
  return "XML elements nested deeper than " + std::to_string(max_depth) + " levels";
}

}  // namespace sca::collision
