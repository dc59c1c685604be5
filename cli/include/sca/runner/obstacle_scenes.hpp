#pragma once
// Obstacle scenes around a robot for `sca bench --obstacles`, bench/ and the
// environment tests: a table top of many small spheres under the hands (a
// point set as a vision system sees it), random spheres and capsules near the
// body, and random postures (in the limits, or near rest).
#include <sca/collision/environment.hpp>
#include <sca/control/kinematics.hpp>
#include <sca/control/robot.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace sca::runner {

inline double uniformIn(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
}

/// A random configuration within the joint limits; walking DOFs at rest.
inline control::VecX randomInLimitPosture(const control::RobotDescription& robot, std::mt19937_64& rng) {
  control::VecX q = robot.q_rest;
  for (int i = 0; i < robot.kin.nq; ++i) {
    if (std::find(robot.walking_q.begin(), robot.walking_q.end(), i) != robot.walking_q.end()) continue;
    const double lo = std::isfinite(robot.kin.q_lower[i]) ? robot.kin.q_lower[i] : -M_PI;
    const double hi = std::isfinite(robot.kin.q_upper[i]) ? robot.kin.q_upper[i] : M_PI;
    q[i] = uniformIn(rng, lo, hi);
  }
  return q;
}

/// Link poses of `n` random postures.
inline std::vector<std::vector<collision::Pose>> randomPostures(const control::RobotDescription& robot, int n,
                                                               std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  control::KinematicData data(robot.kin);
  std::vector<std::vector<collision::Pose>> out;
  for (int k = 0; k < n; ++k) {
    control::forwardKinematics(robot.kin, randomInLimitPosture(robot, rng), data);
    out.push_back(data.X_WL);
  }
  return out;
}

/// Link poses of `n` postures near rest: every joint (walking DOFs aside)
/// uniformly within +-spread [rad or m] of q_rest, clamped to its limits.
inline std::vector<std::vector<collision::Pose>> nearRestPostures(const control::RobotDescription& robot, int n,
                                                                  double spread, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  control::KinematicData data(robot.kin);
  std::vector<std::vector<collision::Pose>> out;
  for (int k = 0; k < n; ++k) {
    control::VecX q = robot.q_rest;
    for (int i = 0; i < robot.kin.nq; ++i) {
      if (std::find(robot.walking_q.begin(), robot.walking_q.end(), i) != robot.walking_q.end()) continue;
      q[i] = std::clamp(q[i] + uniformIn(rng, -spread, spread), robot.kin.q_lower[i], robot.kin.q_upper[i]);
    }
    control::forwardKinematics(robot.kin, q, data);
    out.push_back(data.X_WL);
  }
  return out;
}

/// The effectors' origins at rest (the hands).
inline std::vector<collision::Vec3> restEffectors(const control::RobotDescription& robot) {
  control::KinematicData data(robot.kin);
  control::forwardKinematics(robot.kin, robot.q_rest, data);
  std::vector<collision::Vec3> out;
  for (int l : robot.effector_links) out.push_back(data.X_WL[static_cast<std::size_t>(l)].translation());
  return out;
}

/// A table top of n spheres of radius r on a square grid (the last row may be short), 4 cm below
/// the lowest rest hand, from 10 cm behind to 50 cm in front of the hands
/// (+x) and 30 cm beyond them sideways: the hands at rest are inside its
/// warning zone.
inline std::vector<collision::Obstacle> tableTop(const control::RobotDescription& robot, int n, double r,
                                                 int group = 0) {
  const auto hands = restEffectors(robot);
  collision::Vec3 lo = hands.front(), hi = hands.front();
  for (const auto& h : hands) lo = lo.cwiseMin(h), hi = hi.cwiseMax(h);
  const double x0 = lo.x() - 0.10, x1 = hi.x() + 0.50, y0 = lo.y() - 0.30, y1 = hi.y() + 0.30, z = lo.z() - 0.04;
  const int side = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n)))));
  std::vector<collision::Obstacle> out;
  for (int i = 0; i < side && static_cast<int>(out.size()) < n; ++i)
    for (int j = 0; j < side && static_cast<int>(out.size()) < n; ++j) {
      collision::Obstacle o;
      o.p0_W = o.p1_W = collision::Vec3(x0 + (x1 - x0) * i / std::max(1, side - 1),
                                        y0 + (y1 - y0) * j / std::max(1, side - 1), z);
      o.radius = r;
      o.group = group;
      out.push_back(o);
    }
  return out;
}

/// n random spheres (capsules when `capsules`) within `margin` of the robot's
/// rest box, in groups [group0, group0 + groups).
inline std::vector<collision::Obstacle> randomObstacles(const control::RobotDescription& robot, int n, bool capsules,
                                                        int group0, int groups, double margin, std::mt19937_64& rng) {
  control::KinematicData data(robot.kin);
  control::forwardKinematics(robot.kin, robot.q_rest, data);
  collision::Vec3 lo = collision::Vec3::Constant(1e9), hi = collision::Vec3::Constant(-1e9);
  for (const auto& p : robot.collision.coarse) {
    const auto& X = data.X_WL[static_cast<std::size_t>(p.link)];
    for (const auto& e : {X * p.p0_L, X * p.p1_L}) lo = lo.cwiseMin(e), hi = hi.cwiseMax(e);
  }
  lo.array() -= margin;
  hi.array() += margin;
  std::vector<collision::Obstacle> out;
  for (int k = 0; k < n; ++k) {
    collision::Obstacle o;
    o.p0_W = collision::Vec3(uniformIn(rng, lo.x(), hi.x()), uniformIn(rng, lo.y(), hi.y()), uniformIn(rng, lo.z(), hi.z()));
    o.p1_W = o.p0_W;
    if (capsules)
      o.p1_W += collision::Vec3(uniformIn(rng, -0.2, 0.2), uniformIn(rng, -0.2, 0.2), uniformIn(rng, -0.2, 0.2));
    o.radius = uniformIn(rng, 0.0, 0.06);
    o.group = group0 + static_cast<int>(rng() % static_cast<std::uint64_t>(groups));
    out.push_back(o);
  }
  return out;
}

}  // namespace sca::runner
