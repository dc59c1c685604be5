// Every command's good path through the real binary on real files. Oracles:
// the library recomputes what the binary wrote (FK of the traced q, distances
// of the traced q, totals of the episode rows, a second backend).
#include "cli_test_util.hpp"

#include <sca/collision/backend.hpp>
#include <sca/control/kinematics.hpp>
#include <sca/control/robot.hpp>
#include <sca/runner/text_io.hpp>
#include <sca/runner/trace_csv.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <regex>

namespace sca::testing {
namespace {

const char* const kContractKeys[] = {"controller",        "backend",         "episodes",
                                     "steps",             "wall_s",          "targets_total",
                                     "targets_reached",   "reach_tolerance_m", "red_zone_violations",
                                     "emergency_stops",   "min_distance_m",  "max_final_error_m",
                                     "nan_count",         "joint_limit_violations", "unreachable"};

// Two short episodes: one easy reach, one across the body (avoidance acts).
std::string targetFile() {
  return "robot: " + asimoDir() +
         "\n"
         "controller: nullspace-task-interval\n"
         "backend: ssl\n"
         "dt: 0.005\n"
         "duration: 1.5\n"
         "episodes:\n"
         "  - name: reach\n"
         "    targets:\n"
         "      - {t: 0.0, effector: l_hand, position: [0.3, 0.25, 0.9]}\n"
         "  - name: across\n"
         "    start: {l_shoulder_pitch: -0.5}\n"
         "    targets:\n"
         "      - {t: 0.0, effector: l_hand, position: [0.25, -0.1, 0.75]}\n"
         "      - {t: 0.8, effector: r_hand, position: [0.3, -0.25, 0.9]}\n";
}

int expectedExit(const YAML::Node& s) {
  const long bad = s["red_zone_violations"].as<long>() + s["emergency_stops"].as<long>() + s["nan_count"].as<long>() +
                   s["joint_limit_violations"].as<long>();
  return bad > 0 ? 1 : 0;
}

std::string withoutWallTime(const std::string& json) {
  std::string out;
  for (const auto& l : lines(json))
    if (l.find("\"wall_s\"") == std::string::npos) out += l + "\n";
  return out;
}

TEST(SupportFiles, AsimoModelIsInTheRepository) {
  ASSERT_TRUE(fs::exists(asimoDir() + "/robot.yaml")) << "models/asimo/robot.yaml missing";
}

TEST(Version, PrintsScaAndTheProjectVersion) {
  Scratch s;
  const Result r = s.sca({"--version"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, std::string("sca ") + SCA_VERSION + "\n");
  const auto l = lines(r.out);
  ASSERT_EQ(l.size(), 1u) << r.out;
  EXPECT_TRUE(std::regex_match(l[0], std::regex(R"(sca [0-9]+\.[0-9]+\.[0-9]+)"))) << l[0];
  EXPECT_EQ(r.err, "");
}

TEST(Run, WritesTraceWithEveryColumnAndSummaryWithEveryContractKey) {
  Scratch s;
  writeText(s / "t.yaml", targetFile());
  const Result r = s.sca({"run", (s / "t.yaml").string(), "--episode", "1", "--out", (s / "run").string()});
  ASSERT_TRUE(r.code == 0 || r.code == 1) << r.err;
  const YAML::Node sum = YAML::LoadFile((s / "run/summary.json").string());
  for (const char* k : kContractKeys) EXPECT_TRUE(sum[k].IsDefined()) << k;
  EXPECT_EQ(r.code, expectedExit(sum));
  EXPECT_EQ(sum["episodes"].as<long>(), 1);
  EXPECT_EQ(sum["targets_total"].as<long>(), 2);
  EXPECT_EQ(sum["input"]["episode"].as<long>(), 1);
  EXPECT_EQ(sum["input"]["episode_name"].as<std::string>(), "across");
  for (const auto& e : fs::directory_iterator(s / "run"))
    EXPECT_NE(e.path().filename().string().rfind(".trace.csv.", 0), 0u) << "temporary file left: " << e.path();
  EXPECT_FALSE(fs::exists(s / "run/.sca-incomplete")) << "a finished run leaves no incomplete marker";

  const control::RobotDescription robot = control::loadRobot(asimoDir());
  const runner::TraceTable t = runner::readTrace((s / "run/trace.csv").string());
  std::vector<std::string> expect = {"t"};
  for (const auto& j : robot.kin.q_names) expect.push_back("q_" + j);
  for (const auto& e : robot.effector_names)
    for (const char* suffix : {"_x", "_y", "_z"}) {
      expect.push_back(e + suffix);
      expect.push_back("target_" + e + suffix);
      expect.push_back("interval_lo_" + e + suffix);
      expect.push_back("interval_hi_" + e + suffix);
    }
  for (const char* c : {"min_distance", "link_a", "link_b", "f_x", "f_y", "f_z", "f_norm", "zone", "walking"})
    expect.emplace_back(c);
  for (const auto& c : expect) EXPECT_GE(t.column(c), 0) << "missing column " << c;
  // One row per control step, then the posture after the last step.
  ASSERT_EQ(static_cast<long>(t.rows()), sum["steps"].as<long>() + 1);
  ASSERT_GT(t.rows(), 10u);
  const auto& tcol = t.numbers[static_cast<std::size_t>(t.column("t"))];
  EXPECT_DOUBLE_EQ(tcol.back(), static_cast<double>(sum["steps"].as<long>()) * 0.005);

  // Oracle: FK of the traced q gives the traced effector positions, and the
  // ssl backend at the traced q gives the traced minimum distance and pair.
  control::KinematicData data(robot.kin);
  auto backend = collision::makeBackend("ssl", robot.collision);
  collision::ProximityReport report;
  report.entries.reserve(4096);
  collision::QueryOptions opt;
  opt.query_radius = sum["query_radius_m"].as<double>();
  opt.warning_zone = sum["params"]["warning_zone"].as<double>();
  const int la = t.column("link_a"), lb = t.column("link_b"), md = t.column("min_distance");
  for (std::size_t row = 0; row < t.rows(); row += 37) {
    control::VecX q(robot.kin.nq);
    for (int i = 0; i < robot.kin.nq; ++i) q[i] = t.numbers[t.column("q_" + robot.kin.q_names[i])][row];
    control::forwardKinematics(robot.kin, q, data);
    for (std::size_t e = 0; e < robot.effector_names.size(); ++e) {
      const control::Vec3 p = data.X_WL[robot.effector_links[e]].translation();
      const std::string& n = robot.effector_names[e];
      EXPECT_NEAR(t.numbers[t.column(n + "_x")][row], p.x(), 1e-12) << "row " << row;
      EXPECT_NEAR(t.numbers[t.column(n + "_y")][row], p.y(), 1e-12) << "row " << row;
      EXPECT_NEAR(t.numbers[t.column(n + "_z")][row], p.z(), 1e-12) << "row " << row;
    }
    backend->update(data.X_WL);
    backend->query(opt, report);
    if (!report.has_min) continue;
    // The trace holds the distance at the q the step started from.
    EXPECT_NEAR(t.numbers[md][row], report.min.distance, 1e-9) << "row " << row;
    EXPECT_EQ(t.text[la][row], robot.collision.link_names[report.min.link_a]) << "row " << row;
    EXPECT_EQ(t.text[lb][row], robot.collision.link_names[report.min.link_b]) << "row " << row;
  }
}

TEST(Run, AnUnreachableTargetIsNoInputErrorButAnUnreachableEpisode) {
  Scratch s;
  // 3 m above the ground: beyond the arm from any stance (walking does not lift the base).
  writeText(s / "u.yaml", "robot: " + asimoDir() +
                              "\nduration: 1.0\nepisodes:\n  - targets:\n"
                              "      - {t: 0.0, effector: r_hand, position: [0.3, -0.2, 3.0]}\n");
  const Result r = s.sca({"run", (s / "u.yaml").string(), "--out", (s / "run").string()});
  ASSERT_TRUE(r.code == 0 || r.code == 1) << r.err;
  const YAML::Node sum = YAML::LoadFile((s / "run/summary.json").string());
  EXPECT_EQ(sum["unreachable"].as<long>(), 1);
  EXPECT_EQ(sum["targets_reached"].as<long>(), 0);
  EXPECT_GT(sum["max_final_error_m"].as<double>(), 0.5);
  EXPECT_NE(r.out.find("unreachable"), std::string::npos) << r.out;
}

TEST(Batch, OutputDoesNotDependOnTheThreadCount) {
  Scratch s;
  const std::vector<std::string> base = {"batch", "--robot", asimoDir(), "--random", "6", "--seed", "3",
                                         "--duration", "1.0", "--quiet"};
  auto with = [&](std::vector<std::string> extra) {
    auto a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  const Result r1 = s.sca(with({"--threads", "1", "--out", (s / "t1").string()}));
  const Result r2 = s.sca(with({"--threads", "2", "--out", (s / "t2").string()}));
  ASSERT_TRUE(r1.code == 0 || r1.code == 1) << r1.err;
  EXPECT_EQ(r1.code, r2.code);
  EXPECT_TRUE(r1.out.empty()) << "--quiet printed: " << r1.out;
  const std::string e1 = readText(s / "t1/episodes.csv"), e2 = readText(s / "t2/episodes.csv");
  EXPECT_EQ(lines(e1).size(), 7u);
  EXPECT_EQ(e1, e2);
  EXPECT_EQ(withoutWallTime(readText(s / "t1/summary.json")), withoutWallTime(readText(s / "t2/summary.json")));
}

TEST(Batch, SummaryTotalsAreThoseOfTheEpisodeRows) {
  Scratch s;
  std::string text = targetFile() + "random: {n: 2, seed: 5, duration: 1.0}\n";
  writeText(s / "t.yaml", text);
  const Result r = s.sca({"batch", (s / "t.yaml").string(), "--threads", "2", "--out", (s / "b").string()});
  ASSERT_TRUE(r.code == 0 || r.code == 1) << r.err;
  EXPECT_NE(r.out.find("targets_reached"), std::string::npos) << "no summary table on stdout";
  const YAML::Node sum = YAML::LoadFile((s / "b/summary.json").string());
  for (const char* k : kContractKeys) EXPECT_TRUE(sum[k].IsDefined()) << k;
  EXPECT_EQ(r.code, expectedExit(sum));
  const auto rows = lines(readText(s / "b/episodes.csv"));
  ASSERT_EQ(rows.size(), 5u);  // header + 2 listed + 2 random
  const auto header = runner::splitCsvLine(rows[0]);
  auto col = [&](const std::string& n) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), n) - header.begin());
  };
  long steps = 0, total = 0, reached = 0, red = 0, unreachable = 0;
  double dmin = INFINITY, emax = -INFINITY;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto f = runner::splitCsvLine(rows[i]);
    EXPECT_EQ(std::stol(f[col("index")]), static_cast<long>(i - 1));
    steps += std::stol(f[col("steps")]);
    total += std::stol(f[col("targets_total")]);
    reached += std::stol(f[col("targets_reached")]);
    red += std::stol(f[col("red_zone_entered")]);
    unreachable += f[col("status")] == "unreachable";
    dmin = std::min(dmin, std::stod(f[col("min_distance_m")]));
    emax = std::max(emax, std::stod(f[col("final_error_m")]));
  }
  EXPECT_EQ(runner::splitCsvLine(rows[1])[col("name")], "reach");
  EXPECT_EQ(runner::splitCsvLine(rows[3])[col("name")].rfind("random", 0), 0u);
  EXPECT_EQ(sum["episodes"].as<long>(), 4);
  EXPECT_EQ(sum["steps"].as<long>(), steps);
  EXPECT_EQ(sum["targets_total"].as<long>(), total);
  EXPECT_EQ(sum["targets_reached"].as<long>(), reached);
  EXPECT_EQ(sum["red_zone_violations"].as<long>(), red);
  EXPECT_EQ(sum["unreachable"].as<long>(), unreachable);
  EXPECT_EQ(sum["min_distance_m"].as<double>(), dmin);
  EXPECT_EQ(sum["max_final_error_m"].as<double>(), emax);
}

TEST(Merge, ShardsMergeToTheUnshardedOutput) {
  Scratch s;
  const std::vector<std::string> base = {"batch", "--robot", asimoDir(), "--random", "7", "--seed", "11",
                                         "--duration", "1.0", "--quiet"};
  auto with = [&](std::vector<std::string> extra) {
    auto a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  const Result full = s.sca(with({"--out", (s / "full").string()}));
  ASSERT_TRUE(full.code == 0 || full.code == 1) << full.err;
  for (const char* shard : {"0/3", "1/3", "2/3"}) {
    const Result r = s.sca(with({"--shard", shard, "--out", (s / ("s" + std::string(1, shard[0]))).string()}));
    ASSERT_EQ(r.code == 2, false) << r.err;
  }
  EXPECT_EQ(lines(readText(s / "s1/episodes.csv")).size(), 3u);  // episodes 1, 4 + header
  // Shards given out of order on purpose.
  const Result m = s.sca({"merge", (s / "s2").string(), (s / "s0").string(), (s / "s1").string(), "--out",
                          (s / "merged").string()});
  EXPECT_EQ(m.code, full.code) << m.err;
  EXPECT_EQ(readText(s / "merged/episodes.csv"), readText(s / "full/episodes.csv"));
  EXPECT_EQ(withoutWallTime(readText(s / "merged/summary.json")), withoutWallTime(readText(s / "full/summary.json")));

  // Incomplete or doubled sets of shards are bad input; nothing is written.
  const Result missing = s.sca({"merge", (s / "s0").string(), (s / "s1").string(), "--out", (s / "m2").string()});
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("2/3 is missing"), std::string::npos) << missing.err;
  EXPECT_FALSE(fs::exists(s / "m2"));
  const Result twice = s.sca({"merge", (s / "s0").string(), (s / "s0").string(), (s / "s1").string(),
                              (s / "s2").string(), "--out", (s / "m3").string()});
  EXPECT_EQ(twice.code, 2);
  EXPECT_FALSE(fs::exists(s / "m3"));
  const Result foreign = s.sca({"merge", (s / "s0").string(), (s / "full").string(), "--out", (s / "m4").string()});
  EXPECT_EQ(foreign.code, 2);
  EXPECT_FALSE(fs::exists(s / "m4"));
}

TEST(CompareDistance, JsonHasTheContractKeysAndTheBackendsAgree) {
  Scratch s;
  const Result r = s.sca({"compare-distance", "--robot", asimoDir(), "--samples", "300", "--seed", "4", "--json",
                          (s / "c.json").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("speedup"), std::string::npos) << r.out;
  const YAML::Node j = YAML::LoadFile((s / "c.json").string());
  for (const char* k : {"samples", "max_abs_diff_m", "min_pair_disagreements", "ssl_us_per_query", "fcl_us_per_query",
                        "speedup"})
    EXPECT_TRUE(j[k].IsDefined()) << k;
  EXPECT_EQ(j["samples"].as<long>(), 300);
  EXPECT_LT(j["max_abs_diff_m"].as<double>(), 1e-6);  // FCL is the oracle of the SSL distances
  EXPECT_GT(j["pairs_compared"].as<long>(), 300);
  EXPECT_GT(j["ssl_us_per_query"].as<double>(), 0.0);
  EXPECT_GT(j["fcl_us_per_query"].as<double>(), 0.0);
  EXPECT_NEAR(j["speedup"].as<double>(), j["fcl_us_per_query"].as<double>() / j["ssl_us_per_query"].as<double>(), 1e-9);
}

TEST(CompareDistance, UsesThePosturesOfATrace) {
  Scratch s;
  writeText(s / "t.yaml", targetFile());
  const Result run = s.sca({"run", (s / "t.yaml").string(), "--out", (s / "run").string()});
  ASSERT_TRUE(run.code == 0 || run.code == 1) << run.err;
  const Result r = s.sca({"compare-distance", "--robot", asimoDir(), "--samples", "0", "--trace",
                          (s / "run/trace.csv").string(), "--json", (s / "c.json").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const YAML::Node j = YAML::LoadFile((s / "c.json").string());
  EXPECT_EQ(j["samples"].as<long>(), static_cast<long>(lines(readText(s / "run/trace.csv")).size()) - 1);
  EXPECT_EQ(j["trace_postures"].as<long>(), j["samples"].as<long>());
}

TEST(Plot, WritesBothFiguresFromARunFolder) {
  Scratch s;
  writeText(s / "t.yaml", targetFile());
  const Result run = s.sca({"run", (s / "t.yaml").string(), "--episode", "1", "--out", (s / "run").string()});
  ASSERT_TRUE(run.code == 0 || run.code == 1) << run.err;
  const Result r = s.sca({"plot", (s / "run").string(), "-o", (s / "fig").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;  // no "rerun differs" warning: runs are deterministic
  const std::string a = readText(s / "fig/fig6a_xy.svg"), b = readText(s / "fig/fig6b_time.svg");
  for (const std::string* svg : {&a, &b}) {
    EXPECT_EQ(svg->rfind("<?xml", 0), 0u);
    EXPECT_NE(svg->find("<svg"), std::string::npos);
    EXPECT_NE(svg->find("</svg>"), std::string::npos);
    EXPECT_NE(svg->find("<path d=\"M"), std::string::npos);
  }
  EXPECT_NE(a.find("without avoidance"), std::string::npos);
  EXPECT_NE(a.find("with avoidance"), std::string::npos);
  EXPECT_NE(b.find("yellow zone"), std::string::npos);
  EXPECT_NE(b.find("task interval"), std::string::npos);
  EXPECT_NE(b.find("l_hand"), std::string::npos);
}

// The joint panels name the joint with the largest commanded acceleration,
// found here from trace.csv on its own (backward differences, from rest).
TEST(Plot, JointPanelsShowTheJointWithTheLargestAcceleration) {
  Scratch s;
  writeText(s / "t.yaml", targetFile());
  const control::RobotDescription robot = control::loadRobot(asimoDir());
  for (const char* shaping : {"0", "1"}) {
    const fs::path run = s / ("run" + std::string(shaping)), fig = s / ("fig" + std::string(shaping));
    const Result r0 = s.sca({"run", (s / "t.yaml").string(), "--episode", "1", "--param",
                             std::string("command_shaping=") + shaping, "--out", run.string()});
    ASSERT_TRUE(r0.code == 0 || r0.code == 1) << r0.err;
    const Result r = s.sca({"plot", run.string(), "-o", fig.string()});
    ASSERT_EQ(r.code, 0) << r.err;
    const runner::TraceTable trace = runner::readTrace((run / "trace.csv").string());
    const auto& t = trace.numbers[static_cast<std::size_t>(trace.column("t"))];
    std::string worst;
    double peak = -1.0;
    for (const std::string& n : robot.kin.q_names) {
      const auto& v = trace.numbers[static_cast<std::size_t>(trace.column("qdot_" + n))];
      for (std::size_t k = 0; k < v.size(); ++k) {
        const double a = std::abs(v[k] - (k > 0 ? v[k - 1] : 0.0)) / (k > 0 ? t[k] - t[k - 1] : t[1] - t[0]);
        if (a > peak) {
          peak = a;
          worst = n;
        }
      }
    }
    const std::string c = readText(fig / "joints_time.svg");
    EXPECT_NE(c.find("velocity of " + worst + ","), std::string::npos) << shaping << ": " << worst;
    EXPECT_NE(c.find("acceleration of " + worst + " "), std::string::npos) << shaping;
    EXPECT_NE(c.find("acceleration limit"), std::string::npos);
    EXPECT_NE(c.find("<path d=\"M"), std::string::npos);
    EXPECT_NE(r.out.find("joints_time.svg"), std::string::npos) << r.out;
  }
}

TEST(Model, PrintsTheDofCountOfTheLoadedRobot) {
  Scratch s;
  const Result r = s.sca({"model", asimoDir(), "--svg", (s / "m.svg").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const control::RobotDescription robot = control::loadRobot(asimoDir());
  EXPECT_NE(r.out.find("dof: " + std::to_string(robot.kin.nq) + "\n"), std::string::npos) << r.out;
  for (const auto& j : robot.kin.q_names) EXPECT_NE(r.out.find(j), std::string::npos) << j;
  EXPECT_NE(r.out.find("allowed pairs: " + std::to_string(robot.collision.allowed_pairs.size())), std::string::npos);
  EXPECT_NE(r.out.find("primitives: coarse " + std::to_string(robot.collision.coarse.size()) + ", fine " +
                       std::to_string(robot.collision.fine.size())),
            std::string::npos);
  EXPECT_NE(readText(s / "m.svg").find("<svg"), std::string::npos);
}

TEST(Help, EveryCommandHasHelpAndExitsZero) {
  Scratch s;
  for (const char* c : {"", "run", "batch", "merge", "compare-distance", "plot", "model"}) {
    std::vector<std::string> args;
    if (*c) args.emplace_back(c);
    args.emplace_back("--help");
    const Result r = s.sca(args);
    EXPECT_EQ(r.code, 0) << c << ": " << r.err;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << c << ": " << r.out;
  }
}

TEST(BundledFiles, RandomHundredIsValidAndHasOneHundredEpisodes) {
  Scratch s;
  const std::string file = std::string(SCA_SOURCE_DIR) + "/models/asimo/random-100.yaml";
  ASSERT_TRUE(fs::exists(file));
  // --shard 0/50: two episodes only, to keep the suite fast; sweep size is recorded.
  const Result r = s.sca({"batch", file, "--shard", "0/50", "--quiet", "--out", (s / "b").string()});
  ASSERT_TRUE(r.code == 0 || r.code == 1) << r.err;
  const YAML::Node sum = YAML::LoadFile((s / "b/summary.json").string());
  EXPECT_EQ(sum["sweep_episodes"].as<long>(), 100);
  EXPECT_EQ(sum["episodes"].as<long>(), 2);
  EXPECT_EQ(sum["controller"].as<std::string>(), "nullspace-task-interval");
  EXPECT_EQ(sum["targets_total"].as<long>(), 4);  // both hands
}

}  // namespace
}  // namespace sca::testing

namespace sca::testing {
namespace {

/// The width of ssl's exact pass changes nothing a user sees: the 100-target
/// batch gives the same episodes.csv byte for byte at every SIMD level this
/// processor has (--backend ssl-LEVEL), so the answer does not depend on the
/// machine's vector unit.
TEST(BundledFiles, RandomHundredIsTheSameAtEverySimdLevel) {
  Scratch s;
  const std::string file = std::string(SCA_SOURCE_DIR) + "/models/asimo/random-100.yaml";
  const Result ref = s.sca({"batch", file, "--quiet", "--out", (s / "ssl").string()});
  ASSERT_TRUE(ref.code == 0 || ref.code == 1) << ref.err;
  const std::string want = readText(s / "ssl/episodes.csv");
  ASSERT_GT(std::count(want.begin(), want.end(), '\n'), 100);
  int levels = 0;
  for (collision::SimdLevel level :
       {collision::SimdLevel::Scalar, collision::SimdLevel::Avx2, collision::SimdLevel::Avx512}) {
    const std::string name = std::string("ssl-") + collision::simdLevelName(level);
    if (!collision::simdLevelAvailable(level)) {
      const Result r = s.sca({"batch", file, "--backend", name, "--quiet", "--out", (s / name).string()});
      EXPECT_EQ(r.code, 2) << name << " is not available here: " << r.err;
      EXPECT_NE(r.err.find("not available"), std::string::npos) << r.err;
      continue;
    }
    ++levels;
    const Result r = s.sca({"batch", file, "--backend", name, "--quiet", "--out", (s / name).string()});
    ASSERT_EQ(r.code, ref.code) << name << ": " << r.err;
    EXPECT_TRUE(readText(s / name / "episodes.csv") == want) << name << ": episodes.csv differs from ssl's";
    EXPECT_EQ(YAML::LoadFile((s / name / "summary.json").string())["backend"].as<std::string>(), name);
  }
  EXPECT_GE(levels, 1);  // the scalar level is always there
}

TEST(BundledFiles, PaperScenariosAreValidAndRun) {
  Scratch s;
  for (const char* name : {"fig6", "fig7"}) {
    const std::string file = std::string(SCA_SOURCE_DIR) + "/models/asimo/" + name + ".yaml";
    ASSERT_TRUE(fs::exists(file)) << file;
    const Result r = s.sca({"run", file, "--out", (s / name).string()});
    ASSERT_TRUE(r.code == 0 || r.code == 1) << name << ": " << r.err;
    const YAML::Node sum = YAML::LoadFile((s / name / "summary.json").string());
    EXPECT_EQ(sum["episodes"].as<long>(), 1) << name;
    EXPECT_EQ(sum["input"]["episode_name"].as<std::string>(), name);
  }
}

}  // namespace
}  // namespace sca::testing
