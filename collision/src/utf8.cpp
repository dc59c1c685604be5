#include <sca/collision/utf8.hpp>

#include <algorithm>
#include <cstdio>

namespace sca::collision {

std::size_t invalidUtf8Offset(const std::string& text) {
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  std::size_t i = 0;
  while (i < n) {
    const unsigned char c = s[i];
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t len = 0;
    unsigned long cp = 0;
    if (c >= 0xC2 && c <= 0xDF) {
      len = 2;
      cp = c & 0x1Fu;
    } else if (c >= 0xE0 && c <= 0xEF) {
      len = 3;
      cp = c & 0x0Fu;
    } else if (c >= 0xF0 && c <= 0xF4) {
      len = 4;
      cp = c & 0x07u;
    } else {
      return i;  // continuation byte without a lead, C0/C1 overlong lead, or > U+10FFFF lead
    }
    if (i + len > n) return i;
    for (std::size_t k = 1; k < len; ++k) {
      if ((s[i + k] & 0xC0u) != 0x80u) return i;
      cp = (cp << 6) | (s[i + k] & 0x3Fu);
    }
    if ((len == 3 && cp < 0x800) || (len == 4 && (cp < 0x10000 || cp > 0x10FFFF)) || (cp >= 0xD800 && cp <= 0xDFFF))
      return i;
    i += len;
  }
  return std::string::npos;
}

std::string printable(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned>(c));
      out += buf;
    } else {
      out += ch;
    }
  }
  return out;
}

int lineOf(const std::string& text, std::size_t offset) {
  offset = std::min(offset, text.size());
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(offset), '\n'));
}

std::string lineColumnOf(const std::string& text, std::size_t offset) {
  offset = std::min(offset, text.size());
  const std::size_t nl = offset == 0 ? std::string::npos : text.rfind('\n', offset - 1);
  const std::size_t col = nl == std::string::npos ? offset + 1 : offset - nl;
  return std::to_string(lineOf(text, offset)) + ":" + std::to_string(col);
}

std::string invalidUtf8Problem(const std::string& text, std::size_t offset) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "invalid UTF-8 byte 0x%02x (the file must be UTF-8)",
                static_cast<unsigned>(static_cast<unsigned char>(text[offset])));
  return buf;
}

}  // namespace sca::collision
