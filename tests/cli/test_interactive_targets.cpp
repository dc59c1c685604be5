// Interactive targets: targets that move along a path (a hand following a
// moving object) and random target streams that change while the robot is
// moving (`random: {retarget_every: [min, max]}`, `--retarget-every`).
// Oracles: a linear scan of the path for its interpolation, the paper's set
// for the stream's first targets, the trace of the real runner for what the
// controller was given, and the real binary for the error messages.
#include "cli_test_util.hpp"

#include <sca/control/kinematics.hpp>
#include <sca/runner/episode.hpp>
#include <sca/runner/target_file.hpp>

#include <gtest/gtest.h>

#include <stdexcept>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using sca::runner::Episode;
using sca::runner::EpisodeRunner;
using sca::runner::PathPoint;
using sca::runner::TimedTarget;
using sca::runner::Vec3;
using sca::testing::Scratch;

const std::string kModels = std::string(SCA_SOURCE_DIR) + "/models";

/// The path's position by a linear scan (the oracle of positionAt).
Vec3 scanPath(const TimedTarget& tt, double t_episode) {
  double s = t_episode - tt.t;
  const double length = tt.path.back().t;
  if (s <= 0.0) return tt.path.front().x_W;
  if (tt.repeat) s -= length * std::floor(s / length);
  for (std::size_t k = 1; k < tt.path.size(); ++k)
    if (s < tt.path[k].t) {
      const double u = (s - tt.path[k - 1].t) / (tt.path[k].t - tt.path[k - 1].t);
      return (1.0 - u) * tt.path[k - 1].x_W + u * tt.path[k].x_W;
    }
  return tt.path.back().x_W;
}

TimedTarget squarePath(const Vec3& x0, double t0, bool repeat) {
  TimedTarget tt;
  tt.t = t0;
  tt.repeat = repeat;
  const Vec3 a(0.1, 0.0, 0.0), b(0.1, 0.0, 0.1), c(0.0, 0.0, 0.1);
  tt.path = {{0.0, x0}, {1.0, x0 + a}, {2.0, x0 + b}, {3.0, x0 + c}, {4.0, x0}};
  tt.x_W = x0;
  return tt;
}

TEST(InteractiveTargets, PathPositionIsThePiecewiseLinearPath) {
  const Vec3 x0(0.3, 0.2, 1.0);
  for (bool repeat : {false, true}) {
    const TimedTarget tt = squarePath(x0, 0.5, repeat);
    for (double t = 0.0; t < 12.0; t += 0.0137) {
      const Vec3 got = tt.positionAt(t), want = scanPath(tt, t);
      ASSERT_LT((got - want).norm(), 1e-12) << "t = " << t << " repeat " << repeat;
    }
    // Before its start and at the points themselves.
    EXPECT_EQ(tt.positionAt(0.0), x0);
    EXPECT_LT((tt.positionAt(0.5 + 2.0) - (x0 + Vec3(0.1, 0.0, 0.1))).norm(), 1e-15);
  }
  // Without repeat it holds the last point; with repeat it is back on the path.
  const TimedTarget hold = squarePath(x0, 0.0, false);
  EXPECT_EQ(hold.positionAt(100.0), x0);
  const TimedTarget cyc = squarePath(x0, 0.0, true);
  EXPECT_LT((cyc.positionAt(4.5) - (x0 + Vec3(0.05, 0.0, 0.0))).norm(), 1e-12);
  // A standing target is its position.
  TimedTarget still;
  still.x_W = x0;
  EXPECT_EQ(still.positionAt(3.0), x0);
}

/// Records the controller's targets and the effector positions of every step.
struct Recorder : sca::runner::TraceSink {
  std::vector<double> t;
  std::vector<Vec3> target, hand;
  std::vector<char> active;
  int effector = 0;
  void onStep(const sca::runner::StepView& v) override {
    t.push_back(v.t);
    target.push_back((*v.targets)[static_cast<std::size_t>(effector)].x_W);
    active.push_back((*v.targets)[static_cast<std::size_t>(effector)].active ? 1 : 0);
    hand.push_back((*v.x_effector)[static_cast<std::size_t>(effector)]);
  }
};

const sca::control::RobotDescription& asimo() {
  static const auto robot = sca::control::loadRobot(kModels + "/asimo");
  return robot;
}

Vec3 restPosition(int effector) {
  const auto& r = asimo();
  sca::control::KinematicData data(r.kin);
  sca::control::forwardKinematics(r.kin, r.q_rest, data);
  return data.X_WL[static_cast<std::size_t>(r.effector_links[static_cast<std::size_t>(effector)])].translation();
}

TEST(InteractiveTargets, TheHandFollowsAMovingTarget) {
  const int e = 0;
  Episode ep;
  ep.name = "follow";
  ep.duration = 6.0;
  const Vec3 x0 = restPosition(e) + Vec3(0.05, 0.0, 0.05);
  ep.targets.push_back(squarePath(x0, 0.0, false));
  sca::runner::RunConfig cfg;
  EpisodeRunner runner(asimo(), cfg);
  Recorder rec;
  rec.effector = e;
  const auto res = runner.run(ep, &rec);
  ASSERT_GT(rec.t.size(), 100u);
  double worst_lag = 0.0;
  for (std::size_t k = 0; k < rec.t.size(); ++k) {
    // What the controller was given is the path at the step's time.
    ASSERT_TRUE(rec.active[k]);
    ASSERT_LT((rec.target[k] - scanPath(ep.targets[0], rec.t[k])).norm(), 1e-12) << "t = " << rec.t[k];
    if (rec.t[k] > 0.5 && rec.t[k] < 4.0) worst_lag = std::max(worst_lag, (rec.hand[k] - rec.target[k]).norm());
  }
  // It follows (0.1 m/s along the square): the lag of the task filters only.
  EXPECT_LT(worst_lag, 0.03);
  std::printf("worst lag %.2f mm\n", worst_lag * 1e3);
  EXPECT_EQ(res.status, "reached");
  EXPECT_LT(res.final_error, cfg.reach_tolerance);
  EXPECT_EQ(res.min_distance > cfg.params.red_zone, true);
}

TEST(InteractiveTargets, ARepeatingPathRunsToTheEndOfTheEpisode) {
  // The path waits at the hand's rest position for 1 s of every lap: the
  // robot is still and on target then, which would end an episode whose
  // targets stand still.
  Episode ep;
  ep.name = "loop";
  ep.duration = 3.0;
  const Vec3 x0 = restPosition(0);
  TimedTarget tt;
  tt.repeat = true;
  tt.path = {{0.0, x0}, {1.0, x0}, {1.2, x0 + Vec3(0.05, 0.0, 0.0)}, {1.4, x0}};
  tt.x_W = x0;
  ep.targets.push_back(tt);
  sca::runner::RunConfig cfg;
  EpisodeRunner runner(asimo(), cfg);
  const auto res = runner.run(ep);
  EXPECT_EQ(res.steps, std::lround(ep.duration / cfg.dt));
  // The same path without repeat holds its last point: the episode ends early.
  ep.targets[0].repeat = false;
  EXPECT_LT(runner.run(ep).steps, std::lround(ep.duration / cfg.dt));
}

TEST(InteractiveTargets, RetargetStreamStartsWithThePapersSetAndChangesInTheInterval) {
  const std::string text =
      "robot: asimo\nduration: 6.0\nrandom: {n: 12, seed: 5, retarget_every: [0.5, 2.0]}\n";
  const auto tf = sca::runner::parseTargetFile(text, "s.yaml", kModels);
  const auto again = sca::runner::parseTargetFile(text, "s.yaml", kModels);
  const auto paper = sca::runner::parseTargetFile("robot: asimo\nduration: 6.0\nrandom: {n: 12, seed: 5}\n",
                                                  "p.yaml", kModels);
  ASSERT_EQ(tf.episodes.size(), 12u);
  const std::size_t ne = asimo().effector_links.size();
  std::size_t changes = 0;
  for (std::size_t i = 0; i < tf.episodes.size(); ++i) {
    const auto& tg = tf.episodes[i].targets;
    ASSERT_EQ(tg.size() % ne, 0u);
    ASSERT_GE(tg.size(), ne);
    // The same seed draws the paper's first posture first.
    if (i == 0) {
      for (std::size_t e = 0; e < ne; ++e) EXPECT_EQ(tg[e].x_W, paper.episodes[0].targets[e].x_W);
    }
    double t_prev = 0.0;
    for (std::size_t g = 0; g < tg.size() / ne; ++g) {
      const double t = tg[g * ne].t;
      for (std::size_t e = 0; e < ne; ++e) {
        EXPECT_EQ(tg[g * ne + e].t, t);
        EXPECT_EQ(tg[g * ne + e].effector, static_cast<int>(e));
      }
      if (g == 0) {
        EXPECT_EQ(t, 0.0);
      } else {
        EXPECT_GE(t - t_prev, 0.5 - 1e-12);
        EXPECT_LE(t - t_prev, 2.0 + 1e-12);
        EXPECT_NE(tg[g * ne].x_W, tg[(g - 1) * ne].x_W);
        ++changes;
      }
      EXPECT_LT(t, 6.0);
      t_prev = t;
    }
    // The stream fills the episode: the next change would come after its end.
    EXPECT_GT(t_prev + 2.0, 6.0 - 1e-12);
    // Deterministic for the seed.
    ASSERT_EQ(again.episodes[i].targets.size(), tg.size());
    for (std::size_t k = 0; k < tg.size(); ++k) EXPECT_EQ(again.episodes[i].targets[k].x_W, tg[k].x_W);
  }
  EXPECT_GE(changes, 12u * 2u);
  EXPECT_EQ(tf.random.retarget_min, 0.5);
  EXPECT_EQ(tf.random.retarget_max, 2.0);
}

// retarget_until ends the stream early: no change at or after it, the last
// targets held to the end, and the same draws as the open-ended stream up
// to it (the same seed).
TEST(InteractiveTargets, RetargetUntilStopsTheStreamAndHoldsTheLastTargets) {
  const std::string open = "robot: asimo\nduration: 8.0\nrandom: {n: 10, seed: 9, retarget_every: [0.5, 1.5]}\n";
  const std::string until =
      "robot: asimo\nduration: 8.0\nrandom: {n: 10, seed: 9, retarget_every: [0.5, 1.5], retarget_until: 4.0}\n";
  const auto a = sca::runner::parseTargetFile(open, "a.yaml", kModels);
  const auto b = sca::runner::parseTargetFile(until, "b.yaml", kModels);
  ASSERT_EQ(a.episodes.size(), 10u);
  ASSERT_EQ(b.episodes.size(), 10u);
  EXPECT_EQ(b.random.retarget_until, 4.0);
  const std::size_t ne = asimo().effector_links.size();
  std::size_t later = 0;
  for (std::size_t i = 0; i < b.episodes.size(); ++i) {
    const auto& tb = b.episodes[i].targets;
    ASSERT_GE(tb.size(), ne);
    EXPECT_LT(tb.back().t, 4.0) << "episode " << i;
    for (const auto& t : a.episodes[i].targets) later += t.t >= 4.0 ? 1 : 0;
    // The first episode is drawn from the same sequence until the stream stops.
    if (i == 0) {
      ASSERT_LE(tb.size(), a.episodes[0].targets.size());
      for (std::size_t k = 0; k < tb.size(); ++k) {
        EXPECT_EQ(tb[k].t, a.episodes[0].targets[k].t);
        EXPECT_EQ(tb[k].x_W, a.episodes[0].targets[k].x_W);
      }
    }
  }
  EXPECT_GT(later, 0u) << "the open stream changes after 4 s, so the bound is what stops it";
}

TEST(InteractiveTargets, BatchRetargetEveryRecordsTheStreamAndRunsIt) {
  Scratch s;
  const auto r = s.sca({"batch", "--robot", sca::testing::asimoDir(), "--random", "4", "--seed", "3", "--duration",
                        "3", "--retarget-every", "0.5,1", "--out", (s / "out").string(), "--threads", "1"});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string summary = sca::testing::readText(s / "out" / "summary.json");
  EXPECT_NE(summary.find("\"retarget_min_s\": 0.5"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"retarget_max_s\": 1"), std::string::npos);
  // Every episode has more targets than effectors: the stream ran.
  const auto rows = sca::testing::lines(sca::testing::readText(s / "out" / "episodes.csv"));
  ASSERT_EQ(rows.size(), 5u);
  const auto header = rows[0];
  std::size_t col = 0, pos = 0;
  for (std::size_t i = 0; i < header.size() && header.compare(i, 13, "targets_total") != 0; ++i)
    if (header[i] == ',') ++col;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    pos = 0;
    for (std::size_t c = 0; c < col; ++c) pos = rows[i].find(',', pos) + 1;
    EXPECT_GT(std::stol(rows[i].substr(pos)), 2) << rows[i];
  }
}

/// A number of summary.json by key (the first occurrence).
double summaryNumber(const std::string& json, const std::string& key) {
  const std::size_t at = json.find("\"" + key + "\":");
  if (at == std::string::npos) throw std::runtime_error("no key " + key);
  return std::stod(json.substr(at + key.size() + 3));
}

TEST(InteractiveTargets, BundledFollowScenarioGivesWayWhereNoneCollides) {
  Scratch s;
  const std::string file = sca::testing::asimoDir() + "/follow.yaml";
  const auto ours = s.sca({"run", file, "--out", (s / "ours").string()});
  ASSERT_EQ(ours.code, 0) << ours.err;
  const auto none = s.sca({"run", file, "--controller", "none", "--out", (s / "none").string()});
  ASSERT_EQ(none.code, 1) << none.err;  // exit 1: a red-zone entry
  const std::string a = sca::testing::readText(s / "ours" / "summary.json");
  const std::string b = sca::testing::readText(s / "none" / "summary.json");
  const double red = sca::control::ControllerParams{}.red_zone;
  EXPECT_GT(summaryNumber(a, "min_distance_m"), red);
  EXPECT_EQ(summaryNumber(a, "red_zone_violations"), 0.0);
  EXPECT_EQ(summaryNumber(a, "targets_reached"), 1.0);
  // The straight follow collides: the path is a real test of the avoidance.
  EXPECT_LT(summaryNumber(b, "min_distance_m"), red);
}

TEST(InteractiveTargets, BundledStreamKeepsEveryEpisodeOutOfTheRedZone) {
  Scratch s;
  const std::string file = sca::testing::asimoDir() + "/interactive-100.yaml";
  const auto ours = s.sca({"batch", file, "--out", (s / "ours").string()});
  ASSERT_EQ(ours.code, 0) << ours.err;
  const auto none = s.sca({"batch", file, "--controller", "none", "--out", (s / "none").string()});
  ASSERT_EQ(none.code, 1) << none.err;  // exit 1: red-zone entries
  const std::string a = sca::testing::readText(s / "ours" / "summary.json");
  const std::string b = sca::testing::readText(s / "none" / "summary.json");
  EXPECT_EQ(summaryNumber(a, "red_zone_violations"), 0.0);
  EXPECT_EQ(summaryNumber(a, "emergency_stops"), 0.0);
  EXPECT_EQ(summaryNumber(a, "nan_count"), 0.0);
  EXPECT_EQ(summaryNumber(a, "joint_limit_violations"), 0.0);
  EXPECT_GT(summaryNumber(a, "min_distance_m"), sca::control::ControllerParams{}.red_zone);
  // The stream collides without avoidance, and the avoidance costs little
  // of what plain tracking reaches in the same windows.
  EXPECT_GT(summaryNumber(b, "red_zone_violations"), 10.0);
  EXPECT_GE(summaryNumber(a, "targets_reached"), 0.85 * summaryNumber(b, "targets_reached"));
  EXPECT_GT(summaryNumber(a, "targets_total"), 10.0 * 100);
}

struct BadRow {
  const char* name;
  const char* yaml;       ///< target file text (robot resolved against the models folder)
  const char* at;         ///< text whose line:col the message must give
  const char* problem;
};

const BadRow kBad[] = {
    {"path_and_position",
     "robot: asimo\nepisodes:\n  - targets:\n      - {t: 0, effector: l_hand, position: [0.3, 0.2, 1], path: [{t: 0, "
     "position: [0.3, 0.2, 1]}, {t: 1, position: [0.3, 0.2, 1.1]}]}\n",
     "path:", "give either 'position' or 'path', not both"},
    {"path_one_point", "robot: asimo\nepisodes:\n  - targets:\n      - {t: 0, effector: l_hand, path: [{t: 0, position: [0.3, 0.2, 1]}]}\n",
     "[{t: 0", "needs at least 2 points"},
    {"path_late_start",
     "robot: asimo\nepisodes:\n  - targets:\n      - {t: 0, effector: l_hand, path: [{t: 0.5, position: [0.3, 0.2, 1]}, {t: "
     "1, position: [0.3, 0.2, 1.1]}]}\n",
     "0.5", "a path starts at t = 0"},
    {"path_time_back",
     "robot: asimo\nepisodes:\n  - targets:\n      - {t: 0, effector: l_hand, path: [{t: 0, position: [0.3, 0.2, 1]}, {t: "
     "1, position: [0.3, 0.2, 1.1]}, {t: 1, position: [0.3, 0.2, 1.2]}]}\n",
     "t: 1, position: [0.3, 0.2, 1.2]", "path times must increase"},
    {"path_nan",
     "robot: asimo\nepisodes:\n  - targets:\n      - {t: 0, effector: l_hand, path: [{t: 0, position: [0.3, 0.2, 1]}, {t: "
     "1, position: [.nan, 0.2, 1.1]}]}\n",
     ".nan", "must be a finite number"},
    {"path_absurd",
     "robot: asimo\nepisodes:\n  - targets:\n      - {t: 0, effector: l_hand, path: [{t: 0, position: [0.3, 0.2, 1]}, {t: "
     "1, position: [300, 0.2, 1.1]}]}\n",
     "300", "m is absurd"},
    {"path_not_list", "robot: asimo\nepisodes:\n  - targets:\n      - {t: 0, effector: l_hand, path: 3}\n", "3}",
     "expected a list of {t, position}"},
    {"path_unknown_key",
     "robot: asimo\nepisodes:\n  - targets:\n      - {t: 0, effector: l_hand, path: [{t: 0, pos: [0.3, 0.2, 1]}, {t: 1, "
     "position: [0.3, 0.2, 1.1]}]}\n",
     "pos:", "unknown key 'pos'"},
    {"repeat_without_path",
     "robot: asimo\nepisodes:\n  - targets:\n      - {t: 0, effector: l_hand, position: [0.3, 0.2, 1], repeat: true}\n",
     "repeat:", "only with 'path'"},
    {"repeat_not_bool",
     "robot: asimo\nepisodes:\n  - targets:\n      - {t: 0, effector: l_hand, path: [{t: 0, position: [0.3, 0.2, 1]}, {t: "
     "1, position: [0.3, 0.2, 1.1]}], repeat: yes please}\n",
     "yes please", "expected true or false"},
    {"retarget_reversed", "robot: asimo\nrandom: {n: 2, retarget_every: [2, 1]}\n", "1]", "max is below min"},
    {"retarget_zero", "robot: asimo\nrandom: {n: 2, retarget_every: [0, 1]}\n", "0, 1]", "must be > 0"},
    {"retarget_below_dt", "robot: asimo\ndt: 0.01\nrandom: {n: 2, retarget_every: 0.001}\n", "0.001",
     "at least dt"},
    {"retarget_three", "robot: asimo\nrandom: {n: 2, retarget_every: [1, 2, 3]}\n", "[1, 2, 3]",
     "expected [min, max]"},
    {"retarget_until_alone", "robot: asimo\nrandom: {n: 2, retarget_until: 3}\n", "3}",
     "only with random.retarget_every"},
    {"retarget_until_after_end", "robot: asimo\nduration: 6\nrandom: {n: 2, retarget_every: 1, retarget_until: 7}\n",
     "7}", "after the end of the episode"},
    {"retarget_until_zero", "robot: asimo\nrandom: {n: 2, retarget_every: 1, retarget_until: 0}\n", "0}",
     "must be > 0"},
    {"retarget_too_many", "robot: asimo\nduration: 3600\nrandom: {n: 10000000, retarget_every: 0.1}\n", "0.1",
     "targets in all is too many"},
};

void PrintTo(const BadRow& row, std::ostream* os) { *os << row.name; }

class InteractiveTargetErrors : public ::testing::TestWithParam<BadRow> {};

TEST_P(InteractiveTargetErrors, OneLineNamingTheLineExitTwoNothingWritten) {
  const BadRow& row = GetParam();
  Scratch s;
  std::string yaml = row.yaml;
  yaml.replace(yaml.find("robot: asimo"), 12, "robot: " + sca::testing::asimoDir());
  const auto file = s / "t.yaml";
  sca::testing::writeText(file, yaml);
  const auto r = s.sca({"batch", file.string(), "--out", (s / "out").string()});
  EXPECT_EQ(r.code, 2) << r.err;
  const auto l = sca::testing::lines(r.err);
  ASSERT_EQ(l.size(), 1u) << r.err;
  EXPECT_NE(r.err.find(row.problem), std::string::npos) << r.err;
  // The line and column of the offending text.
  const std::size_t off = yaml.find(row.at);
  ASSERT_NE(off, std::string::npos) << row.at;
  const long line = 1 + std::count(yaml.begin(), yaml.begin() + static_cast<long>(off), '\n');
  EXPECT_NE(r.err.find(file.string() + ":" + std::to_string(line) + ":"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(s / "out"));
  EXPECT_EQ(sca::testing::readText(file), yaml);
}

INSTANTIATE_TEST_SUITE_P(Rows, InteractiveTargetErrors, ::testing::ValuesIn(kBad),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(InteractiveTargets, BadRetargetEveryArgumentIsRefused) {
  Scratch s;
  for (const char* bad : {"abc", "1,0.5", "0", "-1,2", "nan", "1,inf", "5000"}) {
    const auto r = s.sca({"batch", "--robot", sca::testing::asimoDir(), "--random", "2", "--retarget-every", bad,
                          "--out", (s / "out").string()});
    EXPECT_EQ(r.code, 2) << bad << ": " << r.err;
    EXPECT_EQ(sca::testing::lines(r.err).size(), 1u) << r.err;
    EXPECT_NE(r.err.find("--retarget-every"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(s / "out"));
  }
  const auto with_file = s.sca({"batch", kModels + "/asimo/random-100.yaml",
                                "--retarget-every", "1,2", "--out", (s / "out").string()});
  EXPECT_EQ(with_file.code, 2);
  EXPECT_NE(with_file.err.find("only with --robot"), std::string::npos) << with_file.err;
}

}  // namespace
