#pragma once
// Obstacles of an episode as the loop moves them: one object (a ball, a
// forearm, a table, a point set) is a list of primitives (spheres or capsules)
// that move together by a translation: static, at a constant velocity, or
// piecewise linear through timed waypoints (held after the last one).
// docs/method.md, "Obstacles".
#include <sca/collision/environment.hpp>
#include <sca/control/kinematics.hpp>

#include <string>
#include <vector>

namespace sca::loop {

struct ObstacleWaypoint {
  double t = 0.0;                                 ///< [s] from the start of the episode
  control::Vec3 offset = control::Vec3::Zero();   ///< translation from the pose at t = 0 [m]
};

struct WorldObstacle {
  std::string name;
  /// The primitives at t = 0 in world coordinates (their `group` is set by the loop).
  std::vector<collision::Obstacle> prims;
  bool point_set = false;                          ///< read from a point file (one sphere a point)
  control::Vec3 velocity = control::Vec3::Zero();  ///< constant velocity [m/s] (no waypoints)
  /// Piecewise-linear motion, sorted by t; before the first waypoint the
  /// offset is the first one's, after the last it holds. Empty: `velocity`.
  std::vector<ObstacleWaypoint> waypoints;

  /// Translation from the pose at t = 0, and its rate, at time t.
  void motionAt(double t, control::Vec3& offset, control::Vec3& rate) const noexcept {
    if (waypoints.empty()) {
      offset = velocity * t;
      rate = velocity;
      return;
    }
    if (t <= waypoints.front().t || waypoints.size() == 1) {
      offset = waypoints.front().offset;
      rate.setZero();
      return;
    }
    for (std::size_t k = 1; k < waypoints.size(); ++k) {
      const ObstacleWaypoint& a = waypoints[k - 1];
      const ObstacleWaypoint& b = waypoints[k];
      if (t < b.t) {
        const double span = b.t - a.t;
        rate = span > 0.0 ? control::Vec3((b.offset - a.offset) / span) : control::Vec3::Zero();
        offset = a.offset + rate * (t - a.t);
        return;
      }
    }
    offset = waypoints.back().offset;
    rate.setZero();
  }
};

}  // namespace sca::loop
