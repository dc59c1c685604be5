#pragma once
// Shared by the environment backends (environment.hpp): input checks and the
// factories that makeEnvironmentBackend() dispatches to.
#include <sca/collision/environment.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

namespace sca::collision::detail {

inline bool finite3(const Vec3& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

/// Checks every obstacle (the exceptions of setObstacles) and returns the
/// group count (1 + the largest group index, 0 without obstacles).
inline int checkObstacles(const std::vector<Obstacle>& obstacles) {
  int groups = 0;
  for (const Obstacle& o : obstacles) {
    if (o.group < 0) throw std::invalid_argument("obstacle group must be >= 0");
    if (!(o.radius >= 0.0) || !std::isfinite(o.radius)) throw std::invalid_argument("obstacle radius must be finite and >= 0");
    if (!finite3(o.p0_W) || !finite3(o.p1_W)) throw std::invalid_argument("obstacle coordinates must be finite");
    groups = std::max(groups, o.group + 1);
  }
  return groups;
}

/// Links that have geometry (a coarse primitive).
inline int linksWithGeometry(const CollisionModel& model) {
  int n = 0;
  for (int c : model.coarse_of_link) n += c >= 0;
  return n;
}

std::unique_ptr<EnvironmentBackend> makeBvhEnvironment(const CollisionModel& model);
std::unique_ptr<EnvironmentBackend> makeFclEnvironment(const CollisionModel& model);

}  // namespace sca::collision::detail
