#pragma once
// Runs the real sca binary in a scratch folder and reads what it wrote.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace sca::testing {

namespace fs = std::filesystem;

struct Result {
  int code = -1;
  std::string out, err;
};

inline std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void writeText(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

inline std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'')
      q += "'\\''";
    else
      q += c;
  }
  return q + "'";
}

/// A fresh folder per test, removed at the end.
class Scratch {
 public:
  Scratch() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::random_device rd;
    dir_ = fs::temp_directory_path() /
           ("sca-cli-" + std::string(info->test_suite_name()) + "-" + info->name() + "-" + std::to_string(rd()));
    fs::create_directories(dir_);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  const fs::path& dir() const { return dir_; }
  fs::path operator/(const std::string& name) const { return dir_ / name; }

  /// Runs `sca args...` with stdout/stderr captured.
  Result sca(const std::vector<std::string>& args) const {
    std::string cmd = shellQuote(SCA_BINARY);
    for (const auto& a : args) cmd += " " + shellQuote(a);
    const fs::path o = dir_ / ".stdout", e = dir_ / ".stderr";
    cmd += " > " + shellQuote(o.string()) + " 2> " + shellQuote(e.string()) + " < /dev/null";
    const int status = std::system(cmd.c_str());
    Result r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = readText(o);
    r.err = readText(e);
    fs::remove(o);
    fs::remove(e);
    return r;
  }

 private:
  fs::path dir_;
};

inline std::string asimoDir() { return std::string(SCA_SOURCE_DIR) + "/models/asimo"; }

inline std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  std::string l;
  while (std::getline(in, l)) v.push_back(l);
  return v;
}

// The rows of a CSV file the binary wrote (episodes.csv), each by column name.
inline std::vector<std::map<std::string, std::string>> csvRows(const fs::path& csv) {
  const auto ls = lines(readText(csv));
  std::vector<std::map<std::string, std::string>> out;
  if (ls.empty()) return out;
  std::vector<std::string> head;
  std::stringstream h(ls[0]);
  for (std::string c; std::getline(h, c, ',');) head.push_back(c);
  for (std::size_t i = 1; i < ls.size(); ++i) {
    std::stringstream r(ls[i]);
    std::map<std::string, std::string> m;
    std::size_t k = 0;
    for (std::string c; std::getline(r, c, ',') && k < head.size(); ++k) m[head[k]] = c;
    out.push_back(m);
  }
  return out;
}

}  // namespace sca::testing
