// The full control step (forward kinematics, distance query, Jacobians at the
// closest points, controller) allocates nothing once warmed up, for every
// controller and both backends, and is deterministic. A counting global
// operator new is the oracle for the allocation claim.
#include <sca/collision/backend.hpp>
#include <sca/control/controller.hpp>
#include <sca/control/kinematics.hpp>
#include <sca/control/nullspace_task_interval.hpp>
#include <sca/control/robot.hpp>
#include <sca/runner/posture_check.hpp>

#include <gtest/gtest.h>

#include "../counting_new.hpp"

namespace {

using sca::control::Vec3;
using sca::control::VecX;

const sca::control::RobotDescription& asimo() {
  static const auto robot = sca::control::loadRobot(std::string(SCA_SOURCE_DIR) + "/models/asimo");
  return robot;
}

/// A closed loop of `steps` control steps towards targets that pass close to
/// the body, so the yellow zone, the fine layer and the task interval are all
/// exercised. Returns the final q; counts allocations from step `warmup` on.
struct LoopResult {
  VecX q;
  long allocations = 0;
  double min_distance = 1e9;
};

LoopResult runLoop(const std::string& controller_name, const std::string& backend_name, int steps, int warmup) {
  const auto& robot = asimo();
  sca::control::ControllerParams params;
  auto controller = sca::control::makeController(controller_name, robot, params);
  auto backend = sca::collision::makeBackend(backend_name, robot.collision);
  sca::control::KinematicData data(robot.kin);
  sca::collision::ProximityReport report;
  report.entries.reserve(4096);
  sca::collision::QueryOptions options;
  options.warning_zone = params.warning_zone;

  VecX q = robot.q_rest;
  VecX qdot = VecX::Zero(robot.kin.nq);
  sca::control::Diagnostics diag;
  std::vector<sca::control::Target> targets(robot.effector_links.size());
  // Targets in front of the belly, crossing over to the other side: the
  // straight path of each hand passes near the torso and the other arm.
  for (size_t e = 0; e < targets.size(); ++e) {
    targets[e].active = true;
    const double side = (e == 0) ? -1.0 : 1.0;
    targets[e].x_W = Vec3(0.18, side * 0.05, 0.75);
  }
  sca::control::StepInput in;
  in.model = &robot.kin;
  in.data = &data;
  in.q = &q;
  in.targets = &targets;
  in.report = &report;
  in.dt = 0.005;
  controller->reset(q);

  LoopResult result;
  sca_test::g_counting = false;
  for (int k = 0; k < steps; ++k) {
    if (k == warmup) {
      sca_test::g_allocations = 0;
      sca_test::g_counting = true;
    }
    sca::control::forwardKinematics(robot.kin, q, data);
    backend->update(data.X_WL);
    backend->query(options, report);
    controller->step(in, qdot, diag);
    q += qdot * in.dt;
    if (report.has_min && report.min.distance < result.min_distance) result.min_distance = report.min.distance;
  }
  sca_test::g_counting = false;
  result.allocations = sca_test::g_allocations.exchange(0);
  result.q = q;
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
  EXPECT_EQ(0, std::memcmp(a.q.data(), b.q.data(), sizeof(double) * static_cast<size_t>(a.q.size())));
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
  sca::control::ControllerParams params;
  sca::control::NullspaceTaskIntervalController controller(robot, params);
  sca::runner::BackendPostureCheck check("ssl", robot.collision);
  auto backend = sca::collision::makeBackend("ssl", robot.collision);
  sca::control::KinematicData data(robot.kin);
  sca::collision::ProximityReport report;
  report.entries.reserve(4096);
  std::vector<sca::control::Target> targets(2);
  targets[0] = {true, Vec3(-0.036769185455615375, 0.4604425292466346, 1.468179631721568)};
  targets[1] = {true, Vec3(-0.12531791794372804, -0.3039320891917772, 1.4557325934878538)};
  VecX q = robot.q_rest, qdot = VecX::Zero(robot.kin.nq);
  sca::control::Diagnostics diag;
  sca::control::StepInput in;
  in.model = &robot.kin;
  in.data = &data;
  in.q = &q;
  in.targets = &targets;
  in.report = &report;
  in.posture_check = &check;
  controller.reset(q);
  sca_test::g_counting = false;
  for (int k = 0; k < 1200; ++k) {
    if (k == 20) {
      sca_test::g_allocations = 0;
      sca_test::g_counting = true;
    }
    sca::control::forwardKinematics(robot.kin, q, data);
    backend->update(data.X_WL);
    backend->query({0.2, params.warning_zone}, report);
    controller.step(in, qdot, diag);
    q += qdot * in.dt;
  }
  sca_test::g_counting = false;
  EXPECT_EQ(sca_test::g_allocations.exchange(0), 0);
  EXPECT_GE(controller.reconfigurations(), 1) << "the loop never reconfigured an arm";
}
