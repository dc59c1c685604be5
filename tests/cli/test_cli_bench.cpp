// sca bench: the JSON contract (distance_query_us and control_step_us per
// backend with median, p99, p999), positive and ordered percentiles, the
// table on stdout and bad input. No timing thresholds: timing goals live in
// the Google Benchmark programs (bench/).
#include <yaml-cpp/yaml.h>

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

}  // namespace
}  // namespace sca::testing
