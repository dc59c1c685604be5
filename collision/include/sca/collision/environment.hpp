#pragma once
// The world around the robot: obstacles (spheres and capsules, static or
// moving, and point sets of many spheres standing for what a vision system
// sees) and the robot-against-environment closest points. The paper's outlook
// ("external objects as detected by the vision system as obstacles") built
// with the same primitives as the robot itself (section II).
//
// Obstacles are grouped: one group is one object a user names (a ball, a
// forearm, a table, a point set of 10,000 spheres). The report holds, per
// robot link and obstacle group, the closest pair only (finest robot layer
// inside the warning zone), so that a point set counts as one object for the
// controller and the report size is bounded by links x groups.
#include <sca/collision/model.hpp>
#include <sca/collision/primitives.hpp>

#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace sca::collision {

/// One obstacle primitive in world coordinates: a capsule, or a sphere when
/// p0_W == p1_W.
struct Obstacle {
  Vec3 p0_W = Vec3::Zero();
  Vec3 p1_W = Vec3::Zero();
  double radius = 0.0;  ///< >= 0 [m]
  int group = 0;        ///< the object it belongs to, 0 .. groups-1
};

/// Closest points between one robot primitive and one obstacle primitive.
struct ObstacleDistance {
  int link = -1;          ///< robot link id
  int prim = -1;          ///< robot primitive (index into the layer's array of the CollisionModel)
  Layer layer = Layer::Coarse;
  int group = -1;         ///< obstacle group
  int obstacle = -1;      ///< obstacle primitive (index into EnvironmentBackend::obstacles())
  Vec3 p_robot_W = Vec3::Zero();     ///< closest point on the robot's surface
  Vec3 p_obstacle_W = Vec3::Zero();  ///< closest point on the obstacle's surface
  Vec3 normal_W = Vec3::UnitX();     ///< unit vector from the robot to the obstacle
  double distance = std::numeric_limits<double>::infinity();  ///< signed: < 0 is penetration
};

struct EnvironmentReport {
  /// Per (robot link, obstacle group) closer than the query radius: the
  /// closest pair, from the fine layer when the link's coarse primitive is
  /// inside the warning zone of the group, else from the coarse layer.
  /// Ordered by link, then group. Capacity reserved once; never reallocates.
  std::vector<ObstacleDistance> entries;
  ObstacleDistance min;   ///< the smallest distance over all (link, group), finest layer
  bool has_min = false;
  long long primitive_pairs_checked = 0;  ///< exact distances computed (for the culling figures)

  void clear() {
    entries.clear();
    min = ObstacleDistance{};
    has_min = false;
    primitive_pairs_checked = 0;
  }
};

struct EnvironmentQueryOptions {
  double query_radius = 0.2;  ///< report (link, group) closer than this [m]
  double warning_zone = 0.1;  ///< coarse distance below which the fine layer is used [m]
};

/// The robot's primitives (a CollisionModel) against a set of obstacles.
class EnvironmentBackend {
 public:
  virtual ~EnvironmentBackend() = default;
  virtual const char* name() const = 0;
  /// Replace every obstacle (allocates; builds the culling structure).
  /// groups = 1 + the largest group index. Throws std::invalid_argument for a
  /// negative group or radius or a non-finite coordinate.
  virtual void setObstacles(std::vector<Obstacle> obstacles) = 0;
  /// Move obstacle i (no allocation). The culling structure is brought up to
  /// date by the next query.
  virtual void moveObstacle(int i, const Vec3& p0_W, const Vec3& p1_W) noexcept = 0;
  virtual const std::vector<Obstacle>& obstacles() const noexcept = 0;
  virtual int groups() const noexcept = 0;
  /// Pose the robot's primitives from the link poses X_WL (indexed by link id).
  virtual void update(const std::vector<Pose>& X_WL) noexcept = 0;
  virtual void query(const EnvironmentQueryOptions& options, EnvironmentReport& report) noexcept = 0;
  /// Upper bound of report entries (links with geometry x groups).
  virtual std::size_t maxReportEntries() const noexcept = 0;
};

/// "ssl" (a bounding-volume hierarchy per obstacle group, refitted when
/// obstacles move; the same report as "brute"), "fcl" (FCL's dynamic AABB tree
/// broadphase, for comparison) and "brute" (every robot primitive against every
/// obstacle: the oracle).
/// Throws std::invalid_argument for other names.
std::unique_ptr<EnvironmentBackend> makeEnvironmentBackend(const std::string& name, const CollisionModel& model);
std::vector<std::string> environmentBackendNames();

}  // namespace sca::collision
