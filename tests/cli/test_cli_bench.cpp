// sca bench: the JSON contract (distance_query_us and control_step_us per
// backend with median, p99, p999), positive and ordered percentiles, the
// table on stdout and bad input. No timing thresholds: timing goals live in
// the Google Benchmark programs (bench/).
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>
#include <vector>

#include "cli_test_util.hpp"

namespace sca::testing {
namespace {

void expectOrderedStats(const YAML::Node& n, const std::string& what) {
  ASSERT_TRUE(n.IsMap()) << what;
  for (const char* k : {"median", "p99", "p999"}) ASSERT_TRUE(n[k].IsDefined()) << what << "." << k;
  const double median = n["median"].as<double>(), p99 = n["p99"].as<double>(), p999 = n["p999"].as<double>();
  EXPECT_GT(median, 0.0) << what;
  EXPECT_LE(median, p99) << what;
  EXPECT_LE(p99, p999) << what;
}

TEST(Bench, JsonHasPercentilesPerBackendAndController) {
  Scratch s;
  const Result r = s.sca({"bench", "--robot", asimoDir(), "--samples", "200", "--json", (s / "b.json").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("distance query / ssl"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("control step / nullspace-task-interval / fcl"), std::string::npos) << r.out;
  const YAML::Node j = YAML::LoadFile((s / "b.json").string());
  EXPECT_EQ(j["samples"].as<long>(), 200);
  EXPECT_EQ(j["dof"].as<long>(), 21);
  for (const char* b : {"ssl", "fcl"}) {
    expectOrderedStats(j["distance_query_us"][b], std::string("distance_query_us.") + b);
    expectOrderedStats(j["control_step_us"][b], std::string("control_step_us.") + b);
    const YAML::Node per = j["control_step_us"][b]["controllers"];
    ASSERT_TRUE(per.IsMap());
    EXPECT_EQ(per.size(), 5u);
    for (const auto& kv : per) expectOrderedStats(kv.second, std::string(b) + "." + kv.first.as<std::string>());
  }
}

TEST(Bench, ParamSetsTheTimedControlSteps) {
  Scratch s;
  const Result r = s.sca({"bench", "--robot", asimoDir(), "--samples", "50", "--param", "command_shaping=1", "--json",
                          (s / "b.json").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const YAML::Node j = YAML::LoadFile((s / "b.json").string());
  ASSERT_TRUE(j["params"].IsMap());
  EXPECT_EQ(j["params"].size(), 1u);
  EXPECT_EQ(j["params"]["command_shaping"].as<double>(), 1.0);
  expectOrderedStats(j["control_step_us"]["ssl"], "control_step_us.ssl");
  for (const char* bad : {"bogus=1", "command_shaping=2", "red_zone"}) {
    const Result b = s.sca({"bench", "--robot", asimoDir(), "--param", bad, "--json", (s / "c.json").string()});
    EXPECT_EQ(b.code, 2) << bad;
    EXPECT_EQ(lines(b.err).size(), 1u) << b.err;
    EXPECT_NE(b.err.find("--param"), std::string::npos) << b.err;
    EXPECT_FALSE(fs::exists(s / "c.json")) << bad;
  }
}

TEST(Bench, BadInputIsExitCode2WithOneLine) {
  Scratch s;
  const Result r = s.sca({"bench", "--robot", asimoDir(), "--samples", "0"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--samples"), std::string::npos) << r.err;
  const Result m = s.sca({"bench", "--robot", (s / "missing").string()});
  EXPECT_EQ(m.code, 2);
  EXPECT_EQ(lines(m.err).size(), 1u) << m.err;
  EXPECT_FALSE(fs::exists(s / "b.json"));
}

TEST(Bench, ObstaclesJsonHasEveryBackendTheScalingAndTheMovingRow) {
  Scratch s;
  const Result r = s.sca({"bench", "--robot", asimoDir(), "--obstacles", "1000", "--moving", "10", "--samples", "4",
                          "--json", (s / "o.json").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("environment query / 1000"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("moving / 10 + 1000 static"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("exponent"), std::string::npos) << r.out;
  const YAML::Node j = YAML::LoadFile((s / "o.json").string());
  EXPECT_EQ(j["samples"].as<long>(), 4);
  const YAML::Node o = j["obstacles"];
  EXPECT_EQ(o["count"].as<long>(), 1000);
  EXPECT_DOUBLE_EQ(o["radius"].as<double>(), 0.015);
  for (const char* b : {"ssl", "fcl", "brute"}) {
    expectOrderedStats(o["query_us"][b], std::string("query_us.") + b);
    EXPECT_EQ(o["calls"][b].as<long>(), 4) << b;  // --samples, far below the row's time budget
  }
  EXPECT_NEAR(o["ratio_fcl_ssl"].as<double>(), o["query_us"]["fcl"]["median"].as<double>() / o["query_us"]["ssl"]["median"].as<double>(), 1e-9);
  const YAML::Node sc = o["scaling"];
  ASSERT_TRUE(sc.IsSequence());
  ASSERT_EQ(sc.size(), 7u);
  long prev = 0;
  for (const auto& row : sc) {
    EXPECT_GT(row["count"].as<long>(), prev);
    prev = row["count"].as<long>();
    EXPECT_GT(row["ssl"].as<double>(), 0.0);
    EXPECT_GT(row["fcl"].as<double>(), 0.0);
  }
  EXPECT_EQ(prev, 100000);
  for (const char* b : {"ssl", "fcl"}) {
    EXPECT_TRUE(std::isfinite(o["exponent"][b].as<double>())) << b;
    expectOrderedStats(o["moving_us"][b], std::string("moving_us.") + b);
  }
  EXPECT_EQ(o["moving_us"]["moving"].as<long>(), 10);
}

TEST(Bench, ObstacleOptionsBadInputIsExitCode2WithOneLine) {
  Scratch s;
  const std::vector<std::vector<std::string>> bad = {
      {"--obstacles", "-1"},
      {"--obstacles", "100", "--obstacle-radius", "2"},
      {"--obstacles", "100", "--moving", "-3"},
      {"--moving", "5"},
  };
  const char* const named[] = {"--obstacles", "--obstacle-radius", "--moving", "--moving"};
  for (std::size_t k = 0; k < bad.size(); ++k) {
    std::vector<std::string> args = {"bench", "--robot", asimoDir(), "--json", (s / "o.json").string()};
    args.insert(args.end(), bad[k].begin(), bad[k].end());
    const Result r = s.sca(args);
    EXPECT_EQ(r.code, 2) << named[k];
    EXPECT_EQ(lines(r.err).size(), 1u) << r.err;
    EXPECT_NE(r.err.find(named[k]), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(s / "o.json"));
  }
}

}  // namespace
}  // namespace sca::testing
