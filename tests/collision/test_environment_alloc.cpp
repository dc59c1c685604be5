// The "ssl" environment backend allocates nothing in moveObstacle, update and
// query once set up (the first query of a report reserves its entries).
#include <gtest/gtest.h>
#include <sca/collision/environment.hpp>
#include <sca/runner/obstacle_scenes.hpp>

#include <random>
#include <string>

#include "../counting_new.hpp"

namespace {

using namespace sca::collision;

TEST(EnvironmentAllocation, SslMoveUpdateQueryAllocateNothing) {
  const auto robot = sca::control::loadRobot(std::string(SCA_SOURCE_DIR) + "/models/asimo");
  auto env = makeEnvironmentBackend("ssl", robot.collision);
  std::mt19937_64 rng(1);
  auto obs = sca::runner::tableTop(robot, 10000, 0.015, 0);
  const std::size_t first_moving = obs.size();
  const auto moving = sca::runner::randomObstacles(robot, 100, true, 1, 4, 0.2, rng);
  obs.insert(obs.end(), moving.begin(), moving.end());
  env->setObstacles(obs);
  const auto postures = sca::runner::randomPostures(robot, 50, 2);
  EnvironmentReport report;
  env->update(postures[0]);
  env->query({0.2, 0.1}, report);
  long entries = 0;
  const long before = sca_test::g_allocations.load();
  for (int step = 0; step < 50; ++step) {
    for (std::size_t k = 0; k < moving.size(); ++k) {
      const Vec3 d = Vec3::Constant(0.01 * step);
      env->moveObstacle(static_cast<int>(first_moving + k), moving[k].p0_W + d, moving[k].p1_W + d);
    }
    env->update(postures[static_cast<std::size_t>(step)]);
    env->query({0.2, 0.1}, report);
    entries += static_cast<long>(report.entries.size());
  }
  EXPECT_EQ(sca_test::g_allocations.load() - before, 0);
  EXPECT_GT(entries, 50);
}

}  // namespace
