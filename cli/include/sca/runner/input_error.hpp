#pragma once
// The one error type the CLI maps to exit code 2 ("bad input"). what() is one
// line: "file:line:col: problem" for target files, "--option: problem" for flags.
#include <stdexcept>
#include <string>

namespace sca::runner {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Collapses a (possibly multi-line) message of a lower layer into one line.
std::string oneLine(const std::string& message);

/// One line for an exception caught at a command's boundary: our own errors
/// as they are; a library's in our words (std::bad_alloc: "out of memory",
/// yaml-cpp's "yaml-cpp: error at line ..." without that prefix, any other
/// standard exception as "internal error (...)").
std::string errorText(const std::exception& e);

}  // namespace sca::runner
