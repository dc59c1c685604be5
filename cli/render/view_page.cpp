// The HTML page of `sca view`: cli/assets/viewer.html (embedded at build time
// by cli/assets/embed.cmake) with three.js and the scene JSON put in place of
// its markers. Nothing is loaded from the network when the page opens.
#include <sca/runner/input_error.hpp>
#include <sca/runner/text_io.hpp>
#include <sca/runner/view.hpp>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

namespace sca::runner {

namespace assets {
extern const char kViewerHtml[];
}

namespace {

/// The template with each marker (exactly once in it) replaced by its text;
/// markers are found in the template only, never inside inserted text.
std::string fill(const std::string& tpl, std::vector<std::pair<std::string, std::string>> subst) {
  std::vector<std::pair<std::size_t, std::size_t>> at;  // (position in tpl, index into subst)
  for (std::size_t k = 0; k < subst.size(); ++k) {
    const auto p = tpl.find(subst[k].first);
    if (p == std::string::npos || tpl.find(subst[k].first, p + 1) != std::string::npos)
      throw std::logic_error("viewer template: marker " + subst[k].first + " must occur once");
    at.push_back({p, k});
  }
  std::sort(at.begin(), at.end());
  std::string out;
  std::size_t from = 0;
  for (const auto& [p, k] : at) {
    out.append(tpl, from, p - from);
    out += subst[k].second;
    from = p + subst[k].first.size();
  }
  out.append(tpl, from, std::string::npos);
  return out;
}

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  return s;
}

std::string htmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

}  // namespace

std::string readThreeJs(const std::string& path) {
  std::string p = path;
  const char* env = std::getenv("SCA_THREE_JS");
  if (p.empty() && env && *env) p = env;
  if (p.empty()) p = kDefaultThreeJs;
  std::string js = readInput(p, collision::InputKind::three_js,
                             p + ": cannot read three.js (install Debian's libjs-three, see scripts/install-deps.sh, "
                                 "or pass --three FILE / set SCA_THREE_JS)");
  if (js.find("THREE") == std::string::npos || js.find("WebGLRenderer") == std::string::npos)
    throw InputError(p + ":1:1: does not look like three.js (no THREE.WebGLRenderer)");
  return js;
}

std::string viewPage(const std::string& scene_json, const std::string& three_js, const std::string& title) {
  // Inside <script> only "</script" ends the element; three.min.js has none,
  // and "</" in JSON strings may be written "<\/".
  if (lower(three_js).find("</script") != std::string::npos)
    throw InputError("three.js: contains '</script' and cannot be inlined");
  std::string json;
  json.reserve(scene_json.size());
  for (std::size_t i = 0; i < scene_json.size(); ++i) {
    json += scene_json[i];
    if (scene_json[i] == '<' && i + 1 < scene_json.size() && scene_json[i + 1] == '/') json += '\\';
  }
  return fill(assets::kViewerHtml,
              {{"@SCA_TITLE@", htmlEscape(title)}, {"/*@SCA_SCENE_JSON@*/", json}, {"/*@SCA_THREE_JS@*/", three_js}});
}

}  // namespace sca::runner
