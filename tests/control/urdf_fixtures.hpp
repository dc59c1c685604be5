#pragma once
// Small URDFs written by the tests, and a helper that writes text to a file.
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace sca::test {

/// A fresh path under the gtest temp folder (per test, so parallel ctest runs do not collide).
inline std::string tempPath(const std::string& leaf) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "_" + info->name() + "_" + leaf;
  for (char& c : name)
    if (c == '/') c = '_';
  return ::testing::TempDir() + "sca_" + name;
}

inline std::string writeFile(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

inline std::string joint(const std::string& name, const std::string& type, const std::string& parent,
                         const std::string& child, const std::string& extra = "") {
  return "  <joint name=\"" + name + "\" type=\"" + type + "\">\n    <parent link=\"" + parent +
         "\"/>\n    <child link=\"" + child + "\"/>\n" + extra + "  </joint>\n";
}

inline std::string limit(double lo, double hi, double vel) {
  return "    <limit lower=\"" + std::to_string(lo) + "\" upper=\"" + std::to_string(hi) +
         "\" effort=\"1\" velocity=\"" + std::to_string(vel) + "\"/>\n";
}

inline std::string robot(const std::string& body) {
  return "<?xml version=\"1.0\"?>\n<robot name=\"test\">\n" + body + "</robot>\n";
}

}  // namespace sca::test
