#pragma once
// Oracle for PostureSearch::reach: forward kinematics of random postures of
// the search's body joints (mimic followers follow through FK), each within
// its limits (continuous joints over one turn). The effector never lies
// farther than the bound from the origin of reachJoint, and a target just
// beyond the bound fails the search at once, while one a sampled posture
// reaches does not.
#include <sca/control/controller.hpp>
#include <sca/control/kinematics.hpp>
#include <sca/control/posture_search.hpp>
#include <sca/control/robot.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace sca::test {

/// Returns the largest sampled distance over the bound (the bound's tightness).
inline double expectReachBoundHolds(const control::RobotDescription& robot, int e, int samples, unsigned seed) {
  using namespace sca::control;
  PostureSearch search(robot);
  const double bound = search.reach(e);
  const int j = search.reachJoint(e);
  EXPECT_GE(j, 0);
  EXPECT_TRUE(std::isfinite(bound));
  if (j < 0 || !std::isfinite(bound)) return 0.0;
  const Joint& J = robot.kin.joints[static_cast<std::size_t>(j)];
  const auto link = static_cast<std::size_t>(robot.effector_links[static_cast<std::size_t>(e)]);
  KinematicData data(robot.kin);
  std::mt19937_64 rng(seed);
  double farthest = 0.0;
  int outside = 0;
  VecX q_far = robot.q_rest;
  for (int n = 0; n < samples; ++n) {
    VecX q = robot.q_rest;
    for (int i : search.bodyJoints()) {
      const double lo = std::max(robot.kin.q_lower[i], -3.2), hi = std::min(robot.kin.q_upper[i], 3.2);
      q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
    }
    forwardKinematics(robot.kin, q, data);
    const Vec3 o = data.X_WL[static_cast<std::size_t>(J.parent_link)] * J.X_PJ.translation();
    const double d = (data.X_WL[link].translation() - o).norm();
    if (d > bound + 1e-9) ++outside;
    if (d > farthest) {
      farthest = d;
      q_far = q;
    }
  }
  EXPECT_EQ(outside, 0) << "of " << samples << " samples; farthest " << farthest << " m, bound " << bound << " m";
  // A target the farthest sample reaches is not refused; one 1 cm beyond the
  // bound, in the direction of that sample, fails at once (and keeps running
  // with the check switched off).
  forwardKinematics(robot.kin, q_far, data);
  const Vec3 o = data.X_WL[static_cast<std::size_t>(J.parent_link)] * J.X_PJ.translation();
  const Vec3 x_far = data.X_WL[link].translation();
  search.start(e, robot.q_rest, x_far);
  EXPECT_EQ(search.state(), PostureSearch::State::Running);
  // The root origin at rest: the search judges from the posture it starts in.
  forwardKinematics(robot.kin, robot.q_rest, data);
  const Vec3 o_rest = data.X_WL[static_cast<std::size_t>(J.parent_link)] * J.X_PJ.translation();
  EXPECT_LT((o_rest - o).norm(), 1e-12) << "the bound's origin moved with the body joints";
  const Vec3 beyond = o_rest + (x_far - o).normalized() * (bound + 0.01);
  search.start(e, robot.q_rest, beyond);
  EXPECT_EQ(search.state(), PostureSearch::State::Failed);
  ControllerParams off;
  off.search_reach_check = 0.0;
  PostureSearch unchecked(robot, off);
  unchecked.start(e, robot.q_rest, beyond);
  EXPECT_EQ(unchecked.state(), PostureSearch::State::Running);
  return farthest / bound;
}

}  // namespace sca::test
