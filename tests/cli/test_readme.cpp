// The README against what it documents: the embedding example it quotes is
// the file the install test builds and runs, and the figures it quotes are
// what the commands it names print (summary.json of the bundled runs).
#include "cli_test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <regex>
#include <sstream>

using namespace sca::testing;

namespace {

std::string readme() { return readText(fs::path(SCA_SOURCE_DIR) / "README.md"); }

double summaryNumber(const fs::path& dir, const std::string& key) {
  const std::string json = readText(dir / "summary.json");
  std::smatch m;
  if (!std::regex_search(json, m, std::regex("\"" + key + "\": *([-0-9.eE+]+)"))) return std::nan("");
  return std::stod(m[1]);
}

// Every number the README writes after `text` (e.g. "`min_distance_m` 0.01955").
std::vector<std::string> quoted(const std::string& text, const std::string& pattern) {
  std::vector<std::string> out;
  const std::regex re(pattern);
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it)
    out.push_back((*it)[1]);
  return out;
}

// The printed value rounded as the README writes it (the same number of decimals).
bool sameAsPrinted(const std::string& written, double value) {
  const auto dot = written.find('.');
  const int decimals = dot == std::string::npos ? 0 : static_cast<int>(written.size() - dot - 1);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return written == buf;
}

}  // namespace

TEST(Readme, QuotesTheEmbeddingExampleTheInstallTestRuns) {
  const std::string file = readText(fs::path(SCA_SOURCE_DIR) / "tests/install/consumer/embed_loop.cpp");
  ASSERT_FALSE(file.empty());
  EXPECT_NE(readme().find("```cpp\n" + file + "```"), std::string::npos)
      << "README.md must quote tests/install/consumer/embed_loop.cpp verbatim";
}

TEST(Readme, FigSixMinimumIsWhatTheRunPrints) {
  Scratch s;
  const auto r = s.sca({"run", std::string(SCA_SOURCE_DIR) + "/models/asimo/fig6.yaml", "--out", (s / "f").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const double d = summaryNumber(s / "f", "min_distance_m");
  const auto written = quoted(readme(), "`min_distance_m`(?: is)? `?([0-9.]+)`?");
  ASSERT_FALSE(written.empty()) << "the README quotes the Fig. 6 min_distance_m";
  for (const auto& w : written) EXPECT_TRUE(sameAsPrinted(w, d)) << "README says " << w << ", the run prints " << d;
}

TEST(Readme, RandomHundredFiguresAreWhatTheBatchPrints) {
  Scratch s;
  const auto r = s.sca({"batch", std::string(SCA_SOURCE_DIR) + "/models/asimo/random-100.yaml", "--quiet", "--out",
                        (s / "b").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string text = readme();
  const auto dmin = quoted(text, "no red-zone entry \\(`min_distance_m`\\s+([0-9.]+) m\\)");
  ASSERT_EQ(dmin.size(), 1u);
  EXPECT_TRUE(sameAsPrinted(dmin[0], summaryNumber(s / "b", "min_distance_m"))) << dmin[0];
  const auto reached = quoted(text, "reaches\\s+([0-9]+) of 200 targets");
  ASSERT_EQ(reached.size(), 1u);
  EXPECT_EQ(std::stod(reached[0]), summaryNumber(s / "b", "targets_reached"));
}

#include <sca/control/controller.hpp>

// Catches a change of any default: every ControllerParams field's default
// is the value the documentation gives (the README's `params` table for the
// paper's parameters, docs/method.md's table for the additions); a field
// documented nowhere fails too.
TEST(Readme, EveryParameterDefaultIsTheDocumentedOne) {
  const std::string docs = readme() + readText(fs::path(SCA_SOURCE_DIR) / "docs/method.md");
  const sca::control::ControllerParams d;
  for (const auto& f : sca::control::controllerParamFields()) {
    const std::regex row("\\n\\| `" + std::string(f.name) + "`(?: \\*)? \\| ([-0-9.e]+)");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(docs, m, row)) << f.name << " is not documented with its default";
    EXPECT_EQ(std::stod(m[1]), d.*f.member) << f.name << ": documented " << m[1] << ", the code's default "
                                            << d.*f.member;
  }
}

// The README's table of the bundled set with one addition taken out: each
// row's switches, run as the README says (`sca batch
// models/asimo/random-100.yaml --param ...`), print the row's red-zone
// episodes, targets reached, minimum distance and peak jerk.
TEST(Readme, AblationTableIsWhatTheBatchesPrint) {
  const std::string text = readme();
  const std::regex row(R"(\n\| ([^|\n]+) \| (—|`[^|\n]+`) \| (\d+) \| (\d+) \| (-?[0-9.]+) mm \| ([0-9,]+) \|)");
  Scratch s;
  int checked = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), row); it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    const std::string name = m[1], sw = m[2];
    SCOPED_TRACE(name);
    const fs::path out = s / ("r" + std::to_string(checked));
    std::vector<std::string> args{"batch", std::string(SCA_SOURCE_DIR) + "/models/asimo/random-100.yaml", "--quiet",
                                  "--out", out.string()};
    if (name.find("--preset paper") != std::string::npos) {
      args.insert(args.end(), {"--preset", "paper"});
    } else if (sw != "—") {
      std::istringstream params(sw.substr(1, sw.size() - 2));
      for (std::string p; params >> p;) args.insert(args.end(), {"--param", p});
    }
    const auto r = s.sca(args);
    ASSERT_TRUE(r.code == 0 || r.code == 1) << r.err;
    int red = 0;
    for (const auto& e : csvRows(out / "episodes.csv")) red += e.at("red_zone_entered") == "1" ? 1 : 0;
    EXPECT_EQ(std::stoi(m[3]), red) << "red-zone episodes";
    EXPECT_EQ(std::stod(m[4]), summaryNumber(out, "targets_reached")) << "reached";
    EXPECT_TRUE(sameAsPrinted(m[5], 1000.0 * summaryNumber(out, "min_distance_m"))) << "min distance " << m[5];
    std::string jerk = m[6];
    jerk.erase(std::remove(jerk.begin(), jerk.end(), ','), jerk.end());
    EXPECT_EQ(std::stod(jerk), std::round(summaryNumber(out, "peak_jerk_rad_s3"))) << "peak jerk";
    ++checked;
  }
  EXPECT_EQ(checked, 8) << "the README's table of the additions";
}
