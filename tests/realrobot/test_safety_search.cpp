// The search for safety failures, through the real binary: several seeds of
// the paper's random test on ASIMO and on each public robot of
// ../shared/robots that `sca fit --pairs` supports (a small variant of
// scripts/soak.sh), and the exact unitree_h1 case in which an elbow once
// closed on three head-camera primitives at once and reached 2.98 mm.
//
// Asserted for every episode: no red-zone entry, no emergency stop, and the
// approach guard's own promise, a minimum distance no lower than its stop
// distance (2 x red zone = 6 mm) less kGuardSlack. A red-zone entry is
// printed as one line that reproduces it (robot, seed, episode, time, pair).
// Skips with a message when a robot folder is absent.
#include "../cli/cli_test_util.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <limits>
#include <regex>
#include <sstream>

using sca::testing::Scratch;
namespace fs = std::filesystem;

namespace {

// The guard bounds d' >= -(d - d_stop) / tau per step on the linearised
// distance; curvature over one 5 ms step takes it below d_stop by far less
// than this (measured: 1e-8 m over 80,000 episodes).
constexpr double kGuardStop = 0.006;
constexpr double kGuardSlack = 2e-4;

struct Robot {
  const char* name;
  const char* urdf;          // inside ../shared/robots/<name>; empty: the bundled ASIMO
  const char* package_root;  // inside the folder
};

double number(const std::string& json, const std::string& key) {
  const std::regex re("\"" + key + "\": *([-0-9.eE+]+)");
  std::smatch m;
  if (!std::regex_search(json, m, re)) return std::nan("");
  return std::stod(m[1]);
}

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  return out;
}

// Fits a public robot as a new user would (`sca fit --pairs`) and returns the
// model folder; the bundled ASIMO is used as it is.
std::string prepare(const Scratch& s, const Robot& r) {
  if (std::string(r.urdf).empty()) return std::string(SCA_SOURCE_DIR) + "/models/asimo";
  const fs::path folder = fs::path(SCA_SHARED_DIR) / "robots" / r.name;
  const std::string model = (s / "model").string();
  fs::create_directories(model);
  const auto res = s.sca({"fit", (folder / r.urdf).string(), "--package-path", (folder / r.package_root).string(),
                          "-o", model + "/m.collision.yaml", "--pairs"});
  EXPECT_EQ(res.code, 0) << res.err;
  return model;
}

// Reruns episode `index` of the seeded set with a trace and returns where it
// first entered the red zone, as "t=... pair=A-B d=...".
std::string locateRed(const Scratch& s, const std::string& model, int n, int seed, int index,
                      const std::vector<std::string>& extra = {}) {
  const std::string tag = extra.empty() ? "" : "-x" + std::to_string(extra.size());
  const fs::path dir = s / ("red-" + std::to_string(seed) + "-" + std::to_string(index) + tag);
  fs::create_directories(dir);
  sca::testing::writeText(dir / "e.yaml", "robot: " + fs::absolute(model).string() +
                                              "\ncontroller: nullspace-task-interval\nrandom: {n: " +
                                              std::to_string(n) + ", seed: " + std::to_string(seed) +
                                              ", clearance: 0.05}\n");
  std::vector<std::string> args{"run", (dir / "e.yaml").string(), "--episode", std::to_string(index), "--out",
                                (dir / "run").string()};
  args.insert(args.end(), extra.begin(), extra.end());
  s.sca(args);
  std::istringstream trace(sca::testing::readText(dir / "run" / "trace.csv"));
  std::string line;
  if (!std::getline(trace, line)) return "(no trace)";
  const std::vector<std::string> head = splitCsv(line);
  auto col = [&](const std::string& name) {
    for (size_t i = 0; i < head.size(); ++i)
      if (head[i] == name) return i;
    return head.size();
  };
  const size_t t = col("t"), a = col("link_a"), b = col("link_b"), d = col("min_distance"), z = col("zone");
  while (std::getline(trace, line)) {
    const std::vector<std::string> row = splitCsv(line);
    if (z < row.size() && row[z] == "red")
      return "t=" + row[t] + " pair=" + row[a] + "-" + row[b] + " d=" + row[d];
  }
  return "(no red row in the trace)";
}

// The closest distance over a trace.csv written by the binary, and its rows
// (the distance is +inf and rows 0 when the file has no min_distance column).
struct TraceMin {
  double d = std::numeric_limits<double>::infinity();
  long rows = 0;
};
TraceMin traceMinDistance(const fs::path& trace_csv) {
  std::istringstream trace(sca::testing::readText(trace_csv));
  std::string line;
  TraceMin out;
  if (!std::getline(trace, line)) return out;
  const std::vector<std::string> head = splitCsv(line);
  size_t d = head.size();
  for (size_t i = 0; i < head.size(); ++i)
    if (head[i] == "min_distance") d = i;
  if (d == head.size()) return out;
  while (std::getline(trace, line)) {
    out.d = std::min(out.d, std::stod(splitCsv(line)[d]));
    ++out.rows;
  }
  return out;
}

// One seeded batch (extra: further arguments, such as a parameter); every
// red-zone episode is reported as a reproducing line.
void searchSeed(const Scratch& s, const std::string& name, const std::string& model, int n, int seed,
                const std::vector<std::string>& extra = {}) {
  const fs::path out = s / ("b" + std::to_string(seed) + (extra.empty() ? "" : "-x"));
  std::vector<std::string> args{"batch", "--robot", model, "--random", std::to_string(n), "--seed", std::to_string(seed),
                                "--quiet", "--out", out.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  const auto res = s.sca(args);
  ASSERT_TRUE(res.code == 0 || res.code == 1) << res.err;  // 1: safety failures, reported below
  const std::string json = sca::testing::readText(out / "summary.json");
  std::printf("[%s%s] seed %d, %d episodes: red-zone episodes %g, emergency stops %g, min distance %g m, reached %g/%g\n",
              name.c_str(), extra.empty() ? "" : " shaped", seed, n, number(json, "red_zone_violations"), number(json, "emergency_stops"),
              number(json, "min_distance_m"), number(json, "targets_reached"), number(json, "targets_total"));
  std::istringstream rows(sca::testing::readText(out / "episodes.csv"));
  std::string line;
  std::getline(rows, line);
  const std::vector<std::string> head = splitCsv(line);
  size_t red_col = head.size();
  for (size_t i = 0; i < head.size(); ++i)
    if (head[i] == "red_zone_entered") red_col = i;
  ASSERT_LT(red_col, head.size());
  while (std::getline(rows, line)) {
    const std::vector<std::string> row = splitCsv(line);
    if (row.size() > red_col && row[red_col] == "1")
      ADD_FAILURE() << "RED robot=" << name << " seed=" << seed << " episode=" << row[1] << " "
                    << locateRed(s, model, n, seed, std::stoi(row[0]), extra)
                    << "  (sca batch --robot MODEL --random " << n << " --seed " << seed
                    << (extra.empty() ? "" : " " + extra.back()) << ")";
  }
  EXPECT_EQ(number(json, "red_zone_violations"), 0);
  EXPECT_EQ(number(json, "emergency_stops"), 0);
  EXPECT_EQ(number(json, "nan_count"), 0);
  EXPECT_EQ(number(json, "joint_limit_violations"), 0);
  EXPECT_GE(number(json, "min_distance_m"), kGuardStop - kGuardSlack) << "the approach guard's stop distance";
}

class SafetySearch : public ::testing::TestWithParam<Robot> {};

}  // namespace

TEST_P(SafetySearch, SeveralSeedsWithoutRedZoneAndAboveTheGuardStop) {
  const Robot& r = GetParam();
  if (!std::string(r.urdf).empty()) {
    const fs::path urdf = fs::path(SCA_SHARED_DIR) / "robots" / r.name / r.urdf;
    if (!fs::exists(urdf)) GTEST_SKIP() << "robot not available: " << urdf << " is absent (../shared/robots)";
  }
  Scratch s;
  const std::string model = prepare(s, r);
  for (int seed : {1, 5555, 31337}) searchSeed(s, r.name, model, 300, seed);
  // The jerk-limited stream: a joint cannot stop within a step, so the guard
  // must keep room to brake, also for pairs still beyond the warning zone
  // (unitree_g1, seed 31337, random-34: a wrist closes on the torso from
  // there at 0.8 m/s, and braking rows on the fine pairs alone come too late).
  // The first 40 episodes of seed 31337 (a shaped step costs several
  // unshaped ones: more guard rows, a larger query radius).
  searchSeed(s, r.name, model, 40, 31337, {"--param", "command_shaping=1"});
}

INSTANTIATE_TEST_SUITE_P(
    Robots, SafetySearch,
    ::testing::Values(Robot{"asimo", "", ""}, Robot{"unitree_h1", "h1_description/urdf/h1.urdf", "."},
                      Robot{"icub", "example-robot-data/robots/icub_description/robots/icub.urdf",
                            "example-robot-data/robots"},
                      Robot{"unitree_g1", "g1_description/g1_29dof_rev_1_0.urdf", "."}),
    [](const auto& info) { return std::string(info.param.name); });

// The reproduction, exactly as a user ran it: 200 targets, seed 5555. Episode
// random-59 once ended in an emergency stop at 2.98 mm (right_elbow_link
// against d435_rgb_module_link at t = 4.61 s).
TEST(SafetySearchRegression, UnitreeH1Seed5555EpisodeFiftyNine) {
  const fs::path folder = fs::path(SCA_SHARED_DIR) / "robots" / "unitree_h1";
  if (!fs::exists(folder / "h1_description/urdf/h1.urdf"))
    GTEST_SKIP() << "robot not available: " << folder << " is absent (../shared/robots)";
  Scratch s;
  const std::string model = prepare(s, Robot{"unitree_h1", "h1_description/urdf/h1.urdf", "."});
  searchSeed(s, "unitree_h1", model, 200, 5555);
  // The episode itself, traced: its closest distance stays above the guard's
  // stop. With the random seeds of the posture search only, as it ran when
  // the stop happened, with the tasks first in its step
  // (search_clearance_first=0): a near seed, or a seed that restores the
  // pair first, finds another posture, and the episode ends before 4.61 s.
  // On the unshaped stream (command_shaping=0), as then.
  const std::vector<std::string> as_then{"--param", "search_near_seeds=0", "--param", "search_clearance_first=0",
                                         "--param", "command_shaping=0"};
  const std::string where = locateRed(s, model, 200, 5555, 59, as_then);
  EXPECT_EQ(where, "(no red row in the trace)");
  const TraceMin m = traceMinDistance(s / ("red-5555-59-x" + std::to_string(as_then.size())) / "run" / "trace.csv");
  EXPECT_GT(m.rows, 900);  // the episode ran past t = 4.61 s
  EXPECT_GE(m.d, kGuardStop - kGuardSlack);
}

// The jerk-limited stream on a robot whose reconfiguration moves turn ten
// joints at once: dexmate_vega, 500 targets, seed 31337, episode random-205.
// A move carries a hand at over 2 m/s, which needs half a metre of braking
// at the acceleration limits; with braking_reach the request is scaled so
// that every link can stop within the query radius, and without it the
// episode enters the red zone (-72 mm; the second run shows the check can
// fail).
TEST(SafetySearchRegression, DexmateVegaShapedEpisodeStopsWithinTheQueryRadius) {
  const fs::path folder = fs::path(SCA_SHARED_DIR) / "robots" / "dexmate_vega";
  const char* urdf = "dexmate-urdf/robots/humanoid/vega_1/vega.urdf";
  if (!fs::exists(folder / urdf)) GTEST_SKIP() << "robot not available: " << folder << " is absent (../shared/robots)";
  Scratch s;
  const std::string model = prepare(s, Robot{"dexmate_vega", urdf, "dexmate-urdf"});
  // The moves end 0.03 rad from their posture (move_done): with the default
  // 0.01 rad this episode's move runs on and does not need the braking. The
  // posture search uses its random seeds only, with the tasks first in its
  // step (search_clearance_first=0), as when the case was found: a near seed
  // finds a short move, which needs no braking either, and with the pair
  // restored first the search finds another posture, whose move needs none.
  // The pull is the linear one (move_brake_gain=0), each joint at its own
  // speed (move_sync=0): on the stage's braking curve, or along the straight
  // path, this move stays out of the red zone without the braking reach too.
  const std::vector<std::string> as_then{"--param", "command_shaping=1",    "--param", "move_done=0.03",
                                         "--param", "search_near_seeds=0",  "--param", "search_clearance_first=0",
                                         "--param", "move_brake_gain=0",    "--param", "move_sync=0"};
  EXPECT_EQ(locateRed(s, model, 500, 31337, 205, as_then), "(no red row in the trace)");
  std::vector<std::string> without = as_then;
  without.insert(without.end(), {"--param", "braking_reach=0"});
  EXPECT_NE(locateRed(s, model, 500, 31337, 205, without), "(no red row in the trace)");
}

// The jerk-limited stream on a robot with long arms: Baxter, whose fit sizes
// the hand's speed cap to its arm (1 m/s), seed 7, episode random-17. The
// right gripper's fingers close on the torso at 0.93 m/s; had their pair's
// damper row come on only at the warning zone, it would ask a stop faster
// than the jerk-limited command can give, the guard's rows could not all
// hold, and an elbow braking 8 mm from the head would end at 4.9 mm. With
// guard_far_damper the coarse pair slows the fingers before the warning
// zone; the second run shows the check can fail. Oracle: each trace.
TEST(SafetySearchRegression, BaxterShapedFingersSlowDownBeforeTheWarningZone) {
  const fs::path folder = fs::path(SCA_SHARED_DIR) / "robots" / "baxter";
  const char* urdf = "example-robot-data/robots/baxter_description/urdf/baxter.urdf";
  if (!fs::exists(folder / urdf)) GTEST_SKIP() << "robot not available: " << folder << " is absent (../shared/robots)";
  Scratch s;
  const std::string model = prepare(s, Robot{"baxter", urdf, "example-robot-data"});
  const auto traceMin = [&](const std::vector<std::string>& extra) {
    EXPECT_EQ(locateRed(s, model, 18, 7, 17, extra), "(no red row in the trace)");
    const TraceMin m =
        traceMinDistance(s / ("red-7-17-x" + std::to_string(extra.size())) / "run" / "trace.csv");
    EXPECT_GT(m.rows, 0);
    return m.d;
  };
  const double with = traceMin({"--param", "command_shaping=1"});
  const double without = traceMin({"--param", "command_shaping=1", "--param", "guard_far_damper=0"});
  std::printf("[baxter shaped] seed 7, random-17: closest %.2f mm, %.2f mm without the far damper rows\n", 1e3 * with,
              1e3 * without);
  EXPECT_GE(with, kGuardStop - kGuardSlack);
  EXPECT_LT(without, kGuardStop - kGuardSlack);
}
