#pragma once
// Shared helpers of the libFuzzer harnesses: the bundled ASIMO model as the
// fixed context, and a per-process scratch file for readers that take a path.
#include <sca/control/robot.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace sca::fuzz {

inline std::string asimoDir() { return std::string(SCA_SOURCE_DIR) + "/models/asimo"; }

/// Loaded once per process: the fuzzed file is read against this model.
inline const control::RobotDescription& asimo() {
  static const control::RobotDescription robot = control::loadRobot(asimoDir());
  return robot;
}

/// A private scratch folder (one per process, so parallel fuzzing jobs do not clash).
inline const std::string& scratchDir() {
  static const std::string dir = [] {
    std::string d = "/tmp/sca-fuzz-" + std::to_string(::getpid());
    ::mkdir(d.c_str(), 0700);
    static const struct Cleanup {
      std::string d;
      ~Cleanup() {
        std::error_code ec;
        std::filesystem::remove_all(d, ec);
      }
    } cleanup{d};
    return d;
  }();
  return dir;
}

/// Writes the input to `<scratch>/<name>` and returns its path.
inline std::string writeScratch(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const std::string path = scratchDir() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

/// Every accepted error message is one line (the project's bad-input rule).
/// A multi-line or empty message is a bug: abort so the fuzzer records it.
inline void checkMessage(const char* what) {
  const std::string m(what);
  if (m.empty() || m.find('\n') != std::string::npos) {
    std::fprintf(stderr, "fuzz: message not one line: [%s]\n", what);
    __builtin_trap();
  }
}

}  // namespace sca::fuzz
