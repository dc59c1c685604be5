// Obstacles through the real binary: bad obstacle input (exit 2, one line
// file:line:col, nothing written), point files (XYZ, PLY ascii and binary
// give the same world), honest accounting (an object inside the body, one
// faster than the robot can retreat), and the floors of the bundled
// scenarios and the generated set (docs/results.md, "Obstacles").
#include "cli_test_util.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstring>
#include <map>

namespace sca::testing {
namespace {

struct BadObstacle {
  const char* name;
  const char* text;     ///< ROBOT: the ASIMO folder; POINTS: a folder with good and bad point files
  const char* needle;   ///< the token the error must point at
  const char* problem;  ///< substring of the message
};

#define EP "robot: ROBOT\nepisodes:\n  - targets:\n      - {t: 0.0, effector: l_hand, position: [0.3, 0.2, 0.9]}\n"

const BadObstacle kBad[] = {
    {"negative_radius", EP "obstacles:\n  - sphere: {centre: [0.4, 0, 1], radius: -0.1}\n", "-0.1", "must be > 0"},
    {"unknown_shape", EP "obstacles:\n  - cube: {centre: [0.4, 0, 1]}\n", "cube", "unknown key 'cube'"},
    {"two_shapes",
     EP "obstacles:\n  - sphere: {centre: [0.4, 0, 1], radius: 0.1}\n    capsule: {p0: [0, 0, 0], p1: [0, 0, 1], radius: 0.1}\n",
     "sphere", "exactly one of"},
    {"centre_too_short", EP "obstacles:\n  - sphere: {centre: [0.4, 0], radius: 0.1}\n", "[0.4, 0]", "expected [x, y, z]"},
    {"nan_velocity", EP "obstacles:\n  - sphere: {centre: [0.4, 0, 1], radius: 0.1}\n    velocity: [0, .nan, 0]\n", ".nan",
     "finite"},
    {"velocity_and_waypoints",
     EP "obstacles:\n  - sphere: {centre: [0.4, 0, 1], radius: 0.1}\n    velocity: [0, 1, 0]\n    waypoints: [{t: 0, offset: [0, 0, 0]}]\n",
     "[{t: 0", "not both"},
    {"waypoints_out_of_order",
     EP "obstacles:\n  - sphere: {centre: [0.4, 0, 1], radius: 0.1}\n    waypoints: [{t: 2, offset: [0, 0, 0]}, {t: 1, offset: [0, 1, 0]}]\n",
     "1, offset", "out of order"},
    {"waypoint_without_place",
     EP "obstacles:\n  - sphere: {centre: [0.4, 0, 1], radius: 0.1}\n    waypoints: [{t: 0}]\n", "{t: 0}",
     "needs 'offset' or 'position'"},
    {"missing_radius", EP "obstacles:\n  - capsule: {p0: [0, 0, 0], p1: [0, 0, 1]}\n", "{p0", "missing key 'radius'"},
    {"obstacles_not_a_list", EP "obstacles: {sphere: {centre: [0.4, 0, 1], radius: 0.1}}\n", "{sphere", "expected a list"},
    {"episode_obstacle_bad",
     "robot: ROBOT\nepisodes:\n  - obstacles:\n      - sphere: {centre: [0.4, 0, 1], radius: zero}\n", "zero",
     "episodes[0].obstacles[0].sphere.radius: expected a number"},
    {"points_missing_file", EP "obstacles:\n  - points: {file: nowhere.xyz, radius: 0.01}\n", "nowhere.xyz", "is not a file"},
    {"points_unknown_format", EP "obstacles:\n  - points: {file: POINTS/good.xyz, format: obj, radius: 0.01}\n", "obj",
     "unknown format 'obj'"},
    {"points_bad_xyz", EP "obstacles:\n  - points: {file: POINTS/bad.xyz, radius: 0.01}\n", "", "bad.xyz:3:1: expected x y z"},
    {"points_truncated_ply", EP "obstacles:\n  - points: {file: POINTS/truncated.ply, radius: 0.01}\n", "",
     "truncated.ply:7:1: binary PLY data ends early"},
    {"points_ply_no_z", EP "obstacles:\n  - points: {file: POINTS/noz.ply, radius: 0.01}\n", "",
     "noz.ply:6:1: PLY vertex needs a float or double property 'z'"},
    {"random_obstacles_kind", EP "random_obstacles: {n_per_episode: 3, kind: cube}\n", "cube", "unknown kind 'cube'"},
    {"random_obstacles_speed", EP "random_obstacles: {speed: [0.5, 0.1]}\n", "[0.5, 0.1]", "max is below min"},
    {"obstacle_zone_order", EP "params: {obstacle_red_zone: 0.09}\n", "{obstacle_red_zone",
     "obstacle_red_zone must be smaller than obstacle_yellow_zone"},
    {"unknown_environment_backend", EP "environment_backend: magic\n", "magic", "unknown backend 'magic'"},
};
#undef EP

std::pair<int, int> lineCol(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  if (at == std::string::npos) return {-1, -1};
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
  const auto nl = text.rfind('\n', at == 0 ? 0 : at - 1);
  const int col = static_cast<int>(at == 0 || nl == std::string::npos ? at + 1 : at - nl);
  return {line, col};
}

void replaceAll(std::string& s, const std::string& from, const std::string& to) {
  for (auto p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size())) s.replace(p, from.size(), to);
}

void writePointFiles(const fs::path& dir) {
  writeText(dir / "good.xyz", "0.5 0 1\n");
  writeText(dir / "bad.xyz", "# two points\n0.5 0 1\n0.5 0.1\n");
  writeText(dir / "truncated.ply",
            "ply\nformat binary_little_endian 1.0\nelement vertex 10\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
            "0123456789");
  writeText(dir / "noz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n");
}

class BadObstacleInput : public ::testing::TestWithParam<BadObstacle> {};

TEST_P(BadObstacleInput, ExitsTwoWithFileLineColAndWritesNothing) {
  const BadObstacle& c = GetParam();
  Scratch s;
  writePointFiles(s.dir());
  std::string text = c.text;
  replaceAll(text, "ROBOT", asimoDir());
  replaceAll(text, "POINTS", s.dir().string());
  const std::string file = (s / (std::string(c.name) + ".yaml")).string();
  writeText(file, text);
  for (const char* cmd : {"run", "batch"}) {
    SCOPED_TRACE(cmd);
    const std::string out = (s / "out").string();
    const Result r = s.sca({cmd, file, "--out", out});
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(c.problem), std::string::npos) << "message: " << r.err;
    if (*c.needle) {
      const auto [line, col] = lineCol(text, c.needle);
      ASSERT_GT(line, 0) << "needle not in the test text";
      const std::string where = file + ":" + std::to_string(line) + ":" + std::to_string(col) + ": ";
      EXPECT_EQ(r.err.rfind(where, 0), 0u) << "expected to start with " << where << "\ngot " << r.err;
    }
    EXPECT_FALSE(fs::exists(out)) << "output folder created for bad input";
  }
}

INSTANTIATE_TEST_SUITE_P(Table, BadObstacleInput, ::testing::ValuesIn(kBad),
                         [](const ::testing::TestParamInfo<BadObstacle>& i) { return std::string(i.param.name); });

TEST(ObstacleFile, BadObstacleFileOnTheCommandLine) {
  Scratch s;
  writeText(s / "obst.yaml", "obstacles:\n  - sphere: {centre: [0.4, 0, 1], radius: -2}\n");
  const Result r = s.sca({"batch", (fs::path(asimoDir()) / "fig6.yaml").string(), "--obstacles",
                          (s / "obst.yaml").string(), "--out", (s / "out").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.rfind((s / "obst.yaml").string() + ":2:43: ", 0), 0u) << r.err;
  EXPECT_FALSE(fs::exists(s / "out"));
}

// The same 27 points as XYZ, ASCII PLY (with an extra property and a face
// element after the vertices) and binary PLY (double coordinates): the same
// episode, byte for byte.
TEST(ObstacleFile, XyzAndPlyGiveTheSameWorld) {
  Scratch s;
  std::string xyz, ascii_rows;
  std::string binary;
  std::vector<double> pts;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) {
        const double x = 0.30 + 0.02 * i, y = 0.05 + 0.02 * j, z = 0.90 + 0.02 * k;
        char line[96];
        std::snprintf(line, sizeof line, "%.17g %.17g %.17g\n", x, y, z);
        xyz += line;
        std::snprintf(line, sizeof line, "%.17g %.17g 7 %.17g\n", x, y, z);
        ascii_rows += line;
        for (double v : {x, y, z}) {
          char b[8];
          std::memcpy(b, &v, 8);
          binary.append(b, 8);
        }
      }
  writeText(s / "box.xyz", "# 27 points\n" + xyz);
  writeText(s / "box-ascii.ply",
            "ply\nformat ascii 1.0\ncomment test\nelement vertex 27\nproperty double x\nproperty double y\nproperty uchar "
            "w\nproperty double z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n" +
                ascii_rows + "3 0 1 2\n");
  writeText(s / "box-bin.ply",
            "ply\nformat binary_little_endian 1.0\nelement vertex 27\nproperty double x\nproperty double y\nproperty double "
            "z\nend_header\n" + binary);
  std::vector<std::string> csvs;
  for (const char* f : {"box.xyz", "box-ascii.ply", "box-bin.ply"}) {
    writeText(s / "o.yaml", std::string("obstacles:\n  - points: {file: ") + f + ", radius: 0.015}\n");
    const std::string out = (s / (std::string("out-") + f)).string();
    const Result r = s.sca({"batch", (fs::path(asimoDir()) / "fig6.yaml").string(), "--obstacles", (s / "o.yaml").string(),
                            "--quiet", "--out", out});
    ASSERT_TRUE(r.code == 0 || r.code == 1) << r.err;
    csvs.push_back(readText(fs::path(out) / "episodes.csv"));
  }
  EXPECT_EQ(csvs[0], csvs[1]);
  EXPECT_EQ(csvs[0], csvs[2]);
  // The points are in the left hand's way (Fig. 6 crosses in front of the
  // body): the world was really there.
  const auto r = csvRows(fs::path(s.dir()) / "out-box.xyz" / "episodes.csv");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_LT(std::stod(r[0].at("obstacle_min_distance_m")), 0.15);
}

// An object placed inside the body at t = 0, and a ball thrown at the chest
// at 6 m/s, are unavoidable; a ball at 0.3 m/s crossing in front is not.
TEST(ObstacleAccounting, UnavoidableIsCountedApart) {
  Scratch s;
  const std::string text = "robot: " + asimoDir() +
                           "\nduration: 3\nepisodes:\n"
                           "  - name: inside\n    obstacles: [{sphere: {centre: [0.0, 0.0, 1.0], radius: 0.05}}]\n"
                           "  - name: thrown\n    obstacles:\n      - sphere: {centre: [2.0, 0.0, 1.0], radius: 0.05}\n"
                           "        waypoints: [{t: 0.5, offset: [0, 0, 0]}, {t: 0.8, offset: [-1.8, 0, 0]}]\n"
                           "  - name: slow\n    obstacles:\n      - sphere: {centre: [0.45, 0.8, 0.95], radius: 0.05}\n"
                           "        waypoints: [{t: 0.0, offset: [0, 0, 0]}, {t: 2.0, offset: [0, -1.6, 0]}]\n";
  writeText(s / "u.yaml", text);
  const Result r = s.sca({"batch", (s / "u.yaml").string(), "--quiet", "--out", (s / "out").string()});
  ASSERT_TRUE(r.code == 0 || r.code == 1) << r.err;
  const auto rs = csvRows(s / "out" / "episodes.csv");
  ASSERT_EQ(rs.size(), 3u);
  EXPECT_EQ(rs[0].at("obstacle_unavoidable"), "1");
  EXPECT_EQ(rs[0].at("obstacle_avoidable_red"), "0");
  EXPECT_EQ(rs[0].at("obstacle_stop"), "1");
  EXPECT_EQ(rs[0].at("emergency_stop"), "0") << "an obstacle's stop is counted apart from the self red zone";
  EXPECT_EQ(rs[1].at("obstacle_unavoidable"), "1");
  EXPECT_EQ(rs[1].at("obstacle_avoidable_red"), "0");
  EXPECT_EQ(rs[2].at("obstacle_unavoidable"), "0");
  const YAML::Node sum = YAML::LoadFile((s / "out" / "summary.json").string());
  EXPECT_EQ(sum["obstacles"]["unavoidable"].as<long>(), 2);
  EXPECT_EQ(sum["obstacles"]["unavoidable_episodes"].as<long>(), 2);
  EXPECT_EQ(sum["red_zone_violations"].as<long>(), 0) << "obstacle entries are not self red-zone entries";
}

// `sca plot` draws the closest robot-obstacle distance beside the self
// distance when the episode has obstacles, and not otherwise.
TEST(ObstaclePlot, DistancePanelShowsTheObstacle) {
  Scratch s;
  const std::string file = (fs::path(asimoDir()) / "obstacles.yaml").string();
  for (const char* k : {"0", "4"}) {
    const std::string run = (s / (std::string("run") + k)).string(), fig = (s / (std::string("fig") + k)).string();
    ASSERT_EQ(s.sca({"run", file, "--episode", k, "--out", run}).code, 0);
    const Result p = s.sca({"plot", run, "-o", fig});
    ASSERT_EQ(p.code, 0) << p.err;
    const std::string svg = readText(fs::path(fig) / "fig6b_time.svg");
    const bool drawn = svg.find("closest robot - obstacle") != std::string::npos;
    EXPECT_EQ(drawn, std::string(k) == "0") << "episode " << k << " (4 has no obstacles)";
  }
}

// Floors of the bundled scenarios (models/asimo/obstacles.yaml).
TEST(ObstacleFloors, BundledScenarios) {
  Scratch s;
  const std::string file = (fs::path(asimoDir()) / "obstacles.yaml").string();
  const Result r = s.sca({"batch", file, "--quiet", "--out", (s / "ours").string()});
  ASSERT_TRUE(r.code == 0 || r.code == 1) << r.err;
  const auto ours = csvRows(s / "ours" / "episodes.csv");
  ASSERT_EQ(ours.size(), 5u);
  for (const auto& e : ours) {
    SCOPED_TRACE(e.at("name"));
    EXPECT_EQ(e.at("red_zone_entered"), "0");
    EXPECT_EQ(e.at("obstacle_red_zone_steps"), "0");
    EXPECT_EQ(e.at("obstacle_unavoidable"), "0");
    EXPECT_GT(std::stod(e.at("obstacle_min_distance_m")), 0.01);
    // Every scenario ends with every hand on its final target (the
    // moving target's intermediate positions are tracked, not held).
    EXPECT_LT(std::stod(e.at("final_error_m")), 1e-3);
    if (e.at("name") != "moving-target") {
      EXPECT_EQ(e.at("targets_reached"), e.at("targets_total"));
    }
  }
  // The objects came close: into the obstacle yellow zone (0.08 m) in the
  // ball, forearm, table and box scenarios.
  for (int i : {0, 1, 2, 3}) EXPECT_LT(std::stod(ours[static_cast<std::size_t>(i)].at("obstacle_min_distance_m")), 0.08);
  // Without avoidance the ball and the forearm hit the hands, and the hands
  // cut through the table's near edge and the box's top edge.
  const Result n = s.sca({"batch", file, "--controller", "none", "--quiet", "--out", (s / "none").string()});
  ASSERT_TRUE(n.code == 0 || n.code == 1) << n.err;
  const auto none = csvRows(s / "none" / "episodes.csv");
  ASSERT_EQ(none.size(), 5u);
  for (int i : {0, 1, 2, 3}) {
    SCOPED_TRACE(none[static_cast<std::size_t>(i)].at("name"));
    EXPECT_LT(std::stod(none[static_cast<std::size_t>(i)].at("obstacle_min_distance_m")), 0.0);
    EXPECT_GT(std::stol(none[static_cast<std::size_t>(i)].at("obstacle_red_zone_steps")), 0);
  }
}

// Floors of the generated set (models/asimo/obstacles-100.yaml), on every
// third episode (34 of 100; the whole set: docs/results.md, "Obstacles").
TEST(ObstacleFloors, GeneratedSetShard) {
  Scratch s;
  const Result r = s.sca({"batch", (fs::path(asimoDir()) / "obstacles-100.yaml").string(), "--shard", "0/3", "--quiet",
                          "--out", (s / "out").string()});
  ASSERT_TRUE(r.code == 0 || r.code == 1) << r.err;
  const YAML::Node sum = YAML::LoadFile((s / "out" / "summary.json").string());
  EXPECT_EQ(sum["episodes"].as<long>(), 34);
  EXPECT_EQ(sum["red_zone_violations"].as<long>(), 0);
  EXPECT_EQ(sum["emergency_stops"].as<long>(), 0);
  EXPECT_EQ(sum["obstacles"]["avoidable_red_zone_entries"].as<long>(), 0);
  const double total = sum["obstacles"]["targets_total_avoidable"].as<double>();
  ASSERT_GT(total, 0.0);
  EXPECT_GE(sum["obstacles"]["targets_reached_avoidable"].as<double>() / total, 0.95);
  // The objects really crossed the workspace: they came inside the yellow zone.
  EXPECT_LT(sum["obstacles"]["min_distance_m"].as<double>(), 0.08);
}

// Floors of the generated set with a target stream
// (models/asimo/obstacles-interactive-100.yaml, all 100 episodes), read from
// the binary's episodes.csv: no self or avoidable obstacle red-zone entry,
// at least 95 % of the episodes without unavoidable objects end with every
// hand on its last target, and few objects are written off as unavoidable.
TEST(ObstacleFloors, GeneratedSetWithTargetStream) {
  Scratch s;
  const std::string file = (fs::path(asimoDir()) / "obstacles-interactive-100.yaml").string();
  const Result r = s.sca({"batch", file, "--quiet", "--out", (s / "ours").string()});
  ASSERT_TRUE(r.code == 0 || r.code == 1) << r.err;
  const auto ours = csvRows(s / "ours" / "episodes.csv");
  ASSERT_EQ(ours.size(), 100u);
  int avoidable = 0, reached = 0, streams = 0;
  double min_obstacle = 1.0;
  for (const auto& e : ours) {
    SCOPED_TRACE(e.at("name"));
    EXPECT_EQ(e.at("red_zone_entered"), "0");
    EXPECT_EQ(e.at("emergency_stop"), "0");
    if (std::stol(e.at("targets_total")) > 4) ++streams;  // two hands, more than two targets each
    min_obstacle = std::min(min_obstacle, std::stod(e.at("obstacle_min_distance_m")));
    if (e.at("obstacle_unavoidable") != "0") continue;
    ++avoidable;
    EXPECT_EQ(e.at("obstacle_red_zone_steps"), "0");
    if (std::stod(e.at("final_error_m")) < 1e-3) ++reached;
  }
  EXPECT_EQ(streams, 100);        // every episode re-targets
  EXPECT_GE(avoidable, 95);       // at most 5 episodes with an object faster than the robot
  EXPECT_GE(reached, (95 * avoidable + 99) / 100);
  EXPECT_LT(min_obstacle, 0.08);  // the objects came inside the obstacle yellow zone
  // Without avoidance the objects hit the arms.
  const Result n = s.sca({"batch", file, "--controller", "none", "--quiet", "--out", (s / "none").string()});
  ASSERT_TRUE(n.code == 0 || n.code == 1) << n.err;
  int hit = 0;
  for (const auto& e : csvRows(s / "none" / "episodes.csv")) hit += e.at("obstacle_red_zone_steps") != "0";
  EXPECT_GE(hit, 10);
}

}  // namespace
}  // namespace sca::testing
