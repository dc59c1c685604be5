// The full control step (forward kinematics, distance query, Jacobians at the
// closest points, controller) allocates nothing once warmed up, for every
// controller and both backends, and is deterministic. A counting global
// operator new is the oracle for the allocation claim.
#include <sca/collision/backend.hpp>
#include <sca/control/controller.hpp>
#include <sca/control/kinematics.hpp>
#include <sca/control/nullspace_task_interval.hpp>
#include <sca/control/robot.hpp>
#include <sca/loop/loop.hpp>

#include <gtest/gtest.h>

#include "../counting_new.hpp"

namespace {

using sca::control::Vec3;
using sca::control::VecX;

sca::loop::LoopConfig config(const std::string& controller, const std::string& backend) {
  sca::loop::LoopConfig c;
  c.controller = controller;
  c.backend = backend;
  return c;
}

const sca::control::RobotDescription& asimo() {
  static const auto robot = sca::control::loadRobot(std::string(SCA_SOURCE_DIR) + "/models/asimo");
  return robot;
}

/// A closed loop of `steps` control steps towards targets that pass close to
/// the body, so the yellow zone, the fine layer and the task interval are all
/// exercised. Returns the final q; counts allocations from step `warmup` on.
struct LoopResult {
  std::vector<double> q;  // not a VecX: GCC 12 sees a false use-after-free in its destructor here
  long allocations = 0;
  double min_distance = 1e9;
};

LoopResult runLoop(const std::string& controller_name, const std::string& backend_name, int steps, int warmup) {
  const auto& robot = asimo();
  sca::loop::Loop loop(robot, config(controller_name, backend_name));
  // Targets in front of the belly, crossing over to the other side: the
  // straight path of each hand passes near the torso and the other arm.
  for (int e = 0; e < static_cast<int>(robot.effector_links.size()); ++e)
    loop.setTarget(e, Vec3(0.18, (e == 0 ? -1.0 : 1.0) * 0.05, 0.75));
  LoopResult result;
  sca_test::g_counting = false;
  for (int k = 0; k < steps; ++k) {
    if (k == warmup) {
      sca_test::g_allocations = 0;
      sca_test::g_counting = true;
    }
    loop.step();
    const auto& report = loop.report();
    if (report.has_min && report.min.distance < result.min_distance) result.min_distance = report.min.distance;
  }
  sca_test::g_counting = false;
  result.allocations = sca_test::g_allocations.exchange(0);
  result.q.assign(loop.q().data(), loop.q().data() + loop.q().size());
  return result;
}

class ControlStep : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {};

TEST_P(ControlStep, AllocatesNothingAfterWarmUp) {
  const auto& [controller, backend] = GetParam();
  const LoopResult r = runLoop(controller, backend, 600, 20);
  EXPECT_EQ(r.allocations, 0) << controller << "/" << backend;
  // The loop really went near the body, so the avoidance paths ran.
  EXPECT_LT(r.min_distance, 0.1) << "the test motion never entered the warning zone";
}

TEST_P(ControlStep, IsBitIdenticalForTheSameInput) {
  const auto& [controller, backend] = GetParam();
  const LoopResult a = runLoop(controller, backend, 300, 300);
  const LoopResult b = runLoop(controller, backend, 300, 300);
  ASSERT_EQ(a.q.size(), b.q.size());
  EXPECT_EQ(0, std::memcmp(a.q.data(), b.q.data(), sizeof(double) * a.q.size()));
}

INSTANTIATE_TEST_SUITE_P(
    AllControllersBothBackends, ControlStep,
    ::testing::Combine(::testing::ValuesIn(sca::control::controllerNames()), ::testing::Values("ssl", "fcl")),
    [](const auto& info) {
      std::string n = std::get<0>(info.param) + "_" + std::get<1>(info.param);
      for (auto& c : n)
        if (c == '-') c = '_';
      return n;
    });

}  // namespace

// The reconfiguration of a stalled arm (posture search, then the move) runs
// inside the control step as well: it must not allocate either. Both hands
// overhead: the arms stall at their shoulder limits and are reconfigured.

TEST(ControlStepReconfiguration, AllocatesNothingWhileSearchingAndMoving) {
  const auto& robot = asimo();
  sca::loop::Loop loop(robot, config("nullspace-task-interval", "ssl"));
  loop.setTarget(0, Vec3(-0.036769185455615375, 0.4604425292466346, 1.468179631721568));
  loop.setTarget(1, Vec3(-0.12531791794372804, -0.3039320891917772, 1.4557325934878538));
  sca_test::g_counting = false;
  for (int k = 0; k < 1200; ++k) {
    if (k == 20) {
      sca_test::g_allocations = 0;
      sca_test::g_counting = true;
    }
    loop.step();
  }
  sca_test::g_counting = false;
  EXPECT_EQ(sca_test::g_allocations.exchange(0), 0);
  const auto& c = dynamic_cast<const sca::control::NullspaceTaskIntervalController&>(loop.controller());
  EXPECT_GE(c.reconfigurations(), 1) << "the loop never reconfigured an arm";
}
