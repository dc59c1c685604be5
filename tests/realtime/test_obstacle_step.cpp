// The control step among 100 moving obstacles allocates nothing once warmed
// up and is deterministic; the obstacles really come close (the avoidance,
// its guard rows and the obstacle zones run). A counting global operator new
// is the oracle for the allocation claim.
#include <sca/control/robot.hpp>
#include <sca/loop/loop.hpp>
#include <sca/runner/episode.hpp>
#include <sca/runner/obstacle_file.hpp>

#include <gtest/gtest.h>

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
