#pragma once
// UTF-8 validation for the text readers: YAML and XML are Unicode formats, and
// names read from them end up in JSON, CSV and SVG outputs, so a stray byte of
// another encoding is an input error ("file:line:col: ..."), not a silent
// pass-through.
#include <cstddef>
#include <string>

namespace sca::collision {

/// Byte offset of the first byte that does not start or continue a valid UTF-8
/// sequence (overlong forms, surrogates and code points above U+10FFFF count as
/// invalid); std::string::npos when the whole text is valid.
std::size_t invalidUtf8Offset(const std::string& text);

/// "line:col" (1-based, col counted in bytes) of `offset` in `text`.
std::string lineColumnOf(const std::string& text, std::size_t offset);
/// 1-based line of `offset` in `text`.
int lineOf(const std::string& text, std::size_t offset);

/// `text` with control characters (line breaks, tabs, NUL, ...) written as
/// \xNN, so a name quoted in an error message keeps the message on one line.
std::string printable(const std::string& text);

/// "invalid UTF-8 byte 0xff" for the byte at `offset`.
std::string invalidUtf8Problem(const std::string& text, std::size_t offset);

}  // namespace sca::collision
