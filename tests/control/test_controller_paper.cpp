// The paper's results on the ASIMO model: Fig. 6 (a move crossing the yellow
// zone), Figs. 5/7 (a target inside the body, walking) and the random test of
// section V against every baseline.
#include "controller_fixtures.hpp"

#include <sca/control/kinematics.hpp>

#include <algorithm>
#include <cstdio>

using namespace sca;
using sca::test::asimo;

namespace {
// Fig. 6: the left hand moves from the rest posture up across the front of
// the body to a target in front of the right shoulder. The straight path
// brings the arm into the yellow zone of the torso (`none` on it reaches
// the red zone); start and target are outside the yellow zone. Found by a
// grid search over targets in front of the body; lower targets across the
// belly make the forearm stall on the pelvis, which triggers walking (the
// paper's Fig. 6 does not walk).
const control::Vec3 kFig6Target(0.38, -0.25, 1.20);
// Fig. 7: a left-hand target inside the torso.
const control::Vec3 kFig7Target(0.0, 0.1, 1.0);
}  // namespace

TEST(Fig6, NullspaceTaskIntervalCrossesTheYellowZoneAndReachesTheTarget) {
  const auto& robot = asimo();
  runner::EpisodeRunner run(robot, test::config("nullspace-task-interval"));
  test::Recorder rec;
  const auto res = run.run(test::oneTarget("fig6", 0, kFig6Target, 6.0), &rec);
  const double yz = control::ControllerParams{}.yellow_zone, rz = control::ControllerParams{}.red_zone;
  EXPECT_GE(res.min_distance, rz);
  EXPECT_FALSE(res.red_zone_entered);
  EXPECT_EQ(res.status, "reached");
  EXPECT_LT(res.final_error, 1e-3);
  EXPECT_FALSE(res.walked);  // as in the paper's Fig. 6
  // Start outside the yellow zone, crossing inside it, virtual force and
  // interval non-zero only around the crossing.
  ASSERT_GT(rec.d.size(), 10u);
  EXPECT_GT(rec.d.front(), yz);
  EXPECT_LT(*std::min_element(rec.d.begin(), rec.d.end()), yz);
  const double fmax = *std::max_element(rec.f.begin(), rec.f.end());
  const double hmax = *std::max_element(rec.hw.begin(), rec.hw.end());
  EXPECT_GT(fmax, 0.0);
  EXPECT_GT(hmax, 0.0);
  EXPECT_EQ(rec.f.front(), 0.0);
  EXPECT_EQ(rec.hw.front(), 0.0);
  EXPECT_LT(rec.f.back(), 0.01 * fmax);
  EXPECT_LT(rec.hw.back(), 1e-3);
  std::printf("fig6 nullspace-task-interval: min distance %.4f m, final error %.2e m, peak |f| %.3f, peak interval %.3f m\n",
              res.min_distance, res.final_error, fmax, hmax);
}

TEST(Fig6, NoneOnTheSameMoveEntersTheRedZone) {
  runner::EpisodeRunner run(asimo(), test::config("none"));
  const auto res = run.run(test::oneTarget("fig6", 0, kFig6Target, 6.0));
  EXPECT_LT(res.min_distance, control::ControllerParams{}.red_zone);
  EXPECT_TRUE(res.red_zone_entered);
  std::printf("fig6 none: min distance %.4f m\n", res.min_distance);
}

TEST(Fig7, TargetInsideTheBodyHoldsOutsideRedAndWalks) {
  runner::EpisodeRunner run(asimo(), test::config("nullspace-task-interval"));
  const auto res = run.run(test::oneTarget("fig7", 0, kFig7Target, 10.0));
  EXPECT_FALSE(res.red_zone_entered);
  EXPECT_GE(res.min_distance, control::ControllerParams{}.red_zone);
  EXPECT_TRUE(res.walked);
  EXPECT_FALSE(res.emergency_stop);
  // Outcome on this model: walking moves the body away, the error ends bounded
  // (a few mm), below the walking threshold; the exact target is not reached.
  EXPECT_LT(res.final_error, control::ControllerParams{}.walking_threshold);
  std::printf("fig7: status %s, final error %.4f m, min distance %.4f m, walked %d\n", res.status.c_str(),
              res.final_error, res.min_distance, res.walked ? 1 : 0);
}

// The bundled Fig. 7 file: the left-hand target inside the torso makes the
// robot walk, and a right-hand target 0.3 m in front and to the right comes
// at 4 s. Both end on their targets. The left arm's posture search fails
// before the walk; once the walk ends, the right arm's reach pulls the left
// hand 2.8 cm off, short of the walking threshold, and only a search from
// the new stance brings it back (search_after_walk).
TEST(Fig7, BothHandsEndOnTheirTargetsAfterTheWalk) {
  const auto& robot = asimo();
  runner::Episode ep = test::oneTarget("fig7", 0, kFig7Target, 10.0);
  ep.targets.push_back({4.0, 1, control::Vec3(0.3, -0.3, 0.8)});
  for (const bool after_walk : {true, false}) {
    runner::RunConfig c = test::config("nullspace-task-interval");
    c.params.search_after_walk = after_walk ? 1.0 : 0.0;
    runner::EpisodeRunner run(robot, c);
    const auto res = run.run(ep);
    std::printf("fig7, search_after_walk %d: %d of 2 reached, final error %.4f m, walked %d\n", after_walk ? 1 : 0,
                res.targets_reached, res.final_error, res.walked ? 1 : 0);
    EXPECT_TRUE(res.walked);
    EXPECT_FALSE(res.red_zone_entered);
    if (after_walk) {
      EXPECT_EQ(res.targets_reached, 2);
      EXPECT_LT(res.final_error, 1e-3);
    } else {
      EXPECT_GT(res.final_error, 0.01);  // the oracle of the case: without the switch the hand stays off
    }
  }
}

// A found posture that would be no move is not accepted (search_min_move):
// ASIMO, 10,000 targets of seed 2007, episode random-1411. The right hand
// ends its first move 3 mm off and stalls 1.7 mm off; a near seed of the
// second search finds a posture 0.007 rad from where the arm is, within
// the move's own end tolerance, so the move would end at once and the try
// be spent. With the bound the search runs on, and both hands end on their
// targets; without it the hand stays 1.4 mm off.
TEST(PostureSearchMove, APostureThatWouldBeNoMoveIsNotAccepted) {
  const auto& robot = asimo();
  const auto episodes = runner::randomEpisodes(robot, 1412, 2007, control::ControllerParams{}.yellow_zone, 6.0);
  for (const double min_move : {control::ControllerParams{}.search_min_move, 0.0}) {
    runner::RunConfig c = test::config("nullspace-task-interval");
    c.params.search_min_move = min_move;
    // As when the case was found: on the unshaped stream, with the fixed
    // damping of the search's step (with search_polish the later search
    // finds another posture and both runs reach).
    c.params.command_shaping = 0.0;
    c.params.search_polish = 0.0;
    runner::EpisodeRunner run(robot, c);
    const auto res = run.run(episodes.back());
    std::printf("random-1411 (seed 2007), search_min_move %.3f: %d of 2 reached, final error %.4f m\n", min_move,
                res.targets_reached, res.final_error);
    EXPECT_FALSE(res.red_zone_entered);
    if (min_move > 0.0) {
      EXPECT_EQ(res.targets_reached, 2);
      EXPECT_LT(res.final_error, 1e-3);
    } else {
      EXPECT_EQ(res.targets_reached, 1);
      EXPECT_GT(res.final_error, 1e-3);
    }
  }
}

TEST(RandomTargets, HundredBothArmsAllControllers) {
  const auto& robot = asimo();
  const auto episodes = runner::randomEpisodes(robot, 100, 42, control::ControllerParams{}.yellow_zone, 6.0);
  ASSERT_EQ(episodes.size(), 100u);
  std::printf("%-26s %11s %10s %14s %13s %12s %6s %6s\n", "controller", "red entries", "reach rate",
              "mean t reach", "min distance", "peak jerk", "NaN", "limits");
  for (const auto& name : control::controllerNames()) {
    runner::EpisodeRunner run(robot, test::config(name));
    int red = 0, reached = 0, targets = 0;
    long nan = 0, lim = 0;
    double ttr = 0.0, mind = 1e9, jerk = 0.0;
    int with_reach = 0;
    for (const auto& ep : episodes) {
      const auto r = run.run(ep);
      red += r.red_zone_entered ? 1 : 0;
      reached += r.targets_reached;
      targets += r.targets_total;
      nan += r.nan_count;
      lim += r.joint_limit_violations;
      mind = std::min(mind, r.min_distance);
      jerk = std::max(jerk, r.peak_jerk);
      if (r.targets_reached > 0) {
        ttr += r.mean_time_to_reach;
        ++with_reach;
      }
    }
    const double rate = static_cast<double>(reached) / targets;
    std::printf("%-26s %11d %9.1f%% %12.3f s %11.4f m %12.0f %6ld %6ld\n", name.c_str(), red, 100.0 * rate,
                with_reach ? ttr / with_reach : 0.0, mind, jerk, nan, lim);
    EXPECT_EQ(nan, 0) << name;
    EXPECT_EQ(lim, 0) << name;
    if (name == "nullspace-task-interval") {
      EXPECT_EQ(red, 0);
      EXPECT_GE(mind, control::ControllerParams{}.red_zone);
      // The paper reports every target reached, and so does this set, with
      // the reconfiguration of stalled arms (whole-body posture search,
      // docs/method.md).
      EXPECT_EQ(reached, targets);
    }
    if (name == "none") {
      EXPECT_GT(red, 0) << "the avoidance should matter on some targets";
    }
  }
}
