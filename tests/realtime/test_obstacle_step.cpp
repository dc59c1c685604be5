// The control step among 100 moving obstacles allocates nothing once warmed
// up and is deterministic; the obstacles really come close (the avoidance,
// its guard rows and the obstacle zones run). A counting global operator new
// is the oracle for the allocation claim.
#include <sca/control/robot.hpp>
#include <sca/loop/loop.hpp>
#include <sca/runner/episode.hpp>
#include <sca/runner/obstacle_file.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "../counting_new.hpp"

namespace {

using sca::control::Vec3;

const sca::control::RobotDescription& asimo() {
  static const auto robot = sca::control::loadRobot(std::string(SCA_SOURCE_DIR) + "/models/asimo");
  return robot;
}

struct StepRun {
  std::vector<double> q;
  long allocations = 0;
  double min_obstacle = 1e9;
  int yellow_steps = 0;
};

StepRun runWorld(int steps, int warmup, int obstacles) {
  const auto& robot = asimo();
  sca::loop::LoopConfig config;
  config.params.command_shaping = 1.0;  // the braking rows too
  sca::loop::Loop loop(robot, config);
  sca::runner::RandomObstacleSpec spec;
  spec.enabled = true;
  spec.n_per_episode = obstacles;
  spec.kind = "mixed";
  spec.speed_min = 0.3;
  spec.speed_max = 0.5;
  loop.setObstacles(sca::runner::randomObstacles(robot, spec, 3, 4.0));
  loop.reset(robot.q_rest);
  for (int e = 0; e < static_cast<int>(robot.effector_links.size()); ++e)
    loop.setTarget(e, Vec3(0.4, (e == 0 ? 1.0 : -1.0) * 0.15, 1.0));
  StepRun r;
  sca_test::g_counting = false;
  for (int k = 0; k < steps; ++k) {
    if (k == warmup) {
      sca_test::g_allocations = 0;
      sca_test::g_counting = true;
    }
    loop.step();
    const auto& env = loop.environmentReport();
    if (env.has_min) {
      r.min_obstacle = std::min(r.min_obstacle, env.min.distance);
      if (env.min.distance < config.params.obstacle_yellow_zone) ++r.yellow_steps;
    }
  }
  sca_test::g_counting = false;
  r.allocations = sca_test::g_allocations.exchange(0);
  r.q.assign(loop.q().data(), loop.q().data() + loop.q().size());
  return r;
}

TEST(ObstacleStep, AllocatesNothingAfterWarmUpWithHundredMovingObstacles) {
  const StepRun r = runWorld(800, 20, 100);
  EXPECT_EQ(r.allocations, 0);
  EXPECT_GT(r.yellow_steps, 0) << "no obstacle came into the yellow zone: the avoidance never ran";
  EXPECT_GT(r.min_obstacle, 0.0) << "an obstacle reached the robot";
}

TEST(ObstacleStep, IsBitIdenticalForTheSameInput) {
  const StepRun a = runWorld(400, 400, 100);
  const StepRun b = runWorld(400, 400, 100);
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.min_obstacle, b.min_obstacle);
}

}  // namespace

namespace {

struct Escape {
  double along = 0.0;  ///< the hand's largest displacement along the object's path [m]
  double aside = 0.0;  ///< its largest displacement across it [m]
  double min_obstacle = 1e9;
};

// The left hand holds a target; a ball of 5 cm comes at it along -x at
// 0.3 m/s, 3 cm off its axis, and stops 4 cm in front of the target.
Escape giveWay(double escape) {
  const auto& robot = asimo();
  sca::loop::LoopConfig config;
  config.params.obstacle_escape = escape;
  sca::loop::Loop loop(robot, config);
  sca::loop::WorldObstacle ball;
  ball.name = "ball";
  sca::collision::Obstacle s;
  s.p0_W = s.p1_W = Vec3(0.85, 0.18, 0.95);
  s.radius = 0.05;
  ball.prims.push_back(s);
  ball.waypoints = {{1.5, Vec3::Zero()}, {3.0, Vec3(-0.45, 0.0, 0.0)}};
  loop.setObstacles({ball});
  loop.reset(robot.q_rest);
  const Vec3 target(0.35, 0.15, 0.95);
  loop.setTarget(0, target);
  loop.setTarget(1, Vec3(0.35, -0.15, 0.95));
  Escape r;
  for (int k = 0; k < 1000; ++k) {
    loop.step();
    const Vec3 x = loop.effectorPosition(0);
    if (loop.time() > 1.5 && loop.time() <= 3.0) {  // while the ball moves
      r.along = std::max(r.along, target.x() - x.x());
      r.aside = std::max(r.aside, std::abs(x.y() - target.y()));
    }
    if (loop.environmentReport().has_min) r.min_obstacle = std::min(r.min_obstacle, loop.environmentReport().min.distance);
  }
  return r;
}

}  // namespace

// obstacle_escape: pushed along n alone the hand flees ahead of the ball in
// its direction of travel; with the ball's path taken out of the push it
// steps aside and retreats less along the path. Both keep the distance.
TEST(ObstacleEscape, TheHandStepsAsideInsteadOfFleeingAheadOfTheObject) {
  const Escape paper = giveWay(0.0), aside = giveWay(0.9);
  std::printf("[ escape ] along the path %.4f -> %.4f m, across %.4f -> %.4f m, min distance %.4f / %.4f m\n",
              paper.along, aside.along, paper.aside, aside.aside, paper.min_obstacle, aside.min_obstacle);
  EXPECT_GT(paper.along, 0.02) << "the ball must really drive the hand back";
  EXPECT_LT(aside.along, 0.8 * paper.along);
  EXPECT_GT(aside.aside, paper.aside + 0.005);
  const double red = sca::control::ControllerParams{}.obstacle_red_zone;
  EXPECT_GT(paper.min_obstacle, red);
  EXPECT_GT(aside.min_obstacle, red);
}
