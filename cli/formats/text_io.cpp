#include <sca/collision/utf8.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/text_io.hpp>

#include <yaml-cpp/exceptions.h>

#include <cerrno>
#include <new>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace sca::runner {

namespace fs = std::filesystem;

std::string oneLine(const std::string& message) {
  std::string out;
  out.reserve(message.size());
  for (char c : message) {
    if (c == '\n' || c == '\r') {
      if (!out.empty() && out.back() != ' ') out += ' ';
    } else {
      out += c;
    }
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

std::string errorText(const std::exception& e) {
  if (dynamic_cast<const std::bad_alloc*>(&e) != nullptr || dynamic_cast<const std::length_error*>(&e) != nullptr)
    return "out of memory (the input asks for more than this machine has)";
  if (const auto* y = dynamic_cast<const YAML::Exception*>(&e)) {
    const std::string where = y->mark.is_null() ? std::string() : "line " + std::to_string(y->mark.line + 1) + ": ";
    return oneLine("YAML: " + where + y->msg);
  }
  if (dynamic_cast<const std::logic_error*>(&e) != nullptr && dynamic_cast<const std::invalid_argument*>(&e) == nullptr)
    return "internal error (" + oneLine(e.what()) + ")";
  return oneLine(e.what());
}

void appendNumber(std::string& out, double v) {
  if (std::isnan(v)) {
    out += "nan";
    return;
  }
  if (std::isinf(v)) {
    out += v > 0 ? "inf" : "-inf";
    return;
  }
  char buf[40];
  // std::to_chars without a format gives the shortest round-trip text.
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void appendNumber(std::string& out, long v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

std::string numberText(double v) {
  std::string s;
  appendNumber(s, v);
  return s;
}

void appendCsvField(std::string& out, const std::string& field) {
  if (field.find_first_of(",\"\n\r") == std::string::npos) {
    out += field;
    return;
  }
  out += '"';
  for (char c : field) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
}

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          fields.back() += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else if (c != '\r') {
      fields.back() += c;
    }
  }
  return fields;
}

bool parseDouble(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

bool parseLong(const std::string& s, long& v) {
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

std::string readInput(const std::string& path, collision::InputKind kind, const std::string& cannot_open) {
  std::string text;
  const collision::InputCheck c = collision::readInputFile(path, kind, text);
  if (c.status == collision::InputStatus::refused) throw InputError(c.problem);
  if (c.status != collision::InputStatus::ok) throw InputError(cannot_open);
  return text;
}

void checkInput(const std::string& path, collision::InputKind kind, const std::string& cannot_open) {
  const collision::InputCheck c = collision::checkInputFile(path, kind);
  if (c.status == collision::InputStatus::refused) throw InputError(c.problem);
  if (c.status != collision::InputStatus::ok) throw InputError(cannot_open);
}

void writeFileAtomic(const std::string& path, const std::string& text) {
  collision::writeOutputFile(path, text);
}

void checkOutputDir(const std::string& dir, const std::string& option) {
  if (dir.empty()) throw InputError(option + ": an output folder is required");
  std::error_code ec;
  const auto st = fs::status(dir, ec);
  if (fs::exists(st) && !fs::is_directory(st))
    throw InputError(option + ": '" + dir + "' exists and is not a folder");
  // The nearest existing ancestor must be a folder, or creation fails later.
  fs::path p = fs::absolute(fs::path(dir)).parent_path();
  while (!p.empty() && !fs::exists(p, ec)) p = p.parent_path();
  if (!p.empty() && !fs::is_directory(p, ec))
    throw InputError(option + ": '" + p.string() + "' is not a folder");
}

void createOutputDir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw WriteError(collision::printable(dir) + ": write failed: " + ec.message());
}

}  // namespace sca::runner
