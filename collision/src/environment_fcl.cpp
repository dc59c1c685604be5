// The "fcl" environment backend: FCL's broadphase, for comparison with "ssl".
// One fcl::DynamicAABBTreeCollisionManager per obstacle group; every robot
// primitive is an FCL collision object that queries each group's manager
// with a distance callback, which keeps the group's closest pair (the report
// of environment.hpp) and hands its distance back to FCL as the pruning
// radius. Obstacles and robot spheres are fcl::Capsule, a sphere a zero-length
// one: FCL 0.7's closed-form capsule-capsule routine is exact and signed also
// when penetrating, where fcl::Sphere answers -1 (see fcl_backend.cpp). A
// moved obstacle gets its new transform (and length) at once; the next query
// calls the group manager's update() (FCL's refit and rebalance).
#include <sca/collision/segment_distance.hpp>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>

#include "environment_internal.hpp"

namespace sca::collision::detail {
namespace {

/// An FCL capsule object for the segment [p0, p1] of radius r.
struct FclCapsule {
  int index = -1;  ///< obstacle index, or robot primitive index
  std::shared_ptr<fcl::Capsuled> geom;
  std::unique_ptr<fcl::CollisionObjectd> obj;
  Vec3 a_W = Vec3::Zero(), b_W = Vec3::Zero();

  FclCapsule(int i, double radius) : index(i), geom(std::make_shared<fcl::Capsuled>(radius, 0.0)) {
    obj = std::make_unique<fcl::CollisionObjectd>(geom);
    obj->setUserData(this);
  }
  /// Pose (and length) from the segment; refreshes the world box.
  void place(const Vec3& p0, const Vec3& p1) noexcept {
    a_W = p0;
    b_W = p1;
    const Vec3 d = p1 - p0;
    const double len = d.norm();
    if (geom->lz != len) {
      geom->lz = len;
      geom->computeLocalAABB();
    }
    fcl::Transform3d X = fcl::Transform3d::Identity();
    X.translation() = 0.5 * (p0 + p1);
    // FCL's capsule runs from -lz/2 to +lz/2 on its local z: rotate z onto p0 -> p1.
    if (len > 0.0) X.linear() = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), d / len).toRotationMatrix();
    obj->setTransform(X);
    obj->computeAABB();
  }
};

class FclEnvironment final : public EnvironmentBackend {
 public:
  explicit FclEnvironment(const CollisionModel& model) : model_(model) {
    for (std::size_t i = 0; i < model.coarse.size(); ++i)
      coarse_.push_back(std::make_unique<FclCapsule>(static_cast<int>(i), model.coarse[i].radius));
    for (std::size_t i = 0; i < model.fine.size(); ++i)
      fine_.push_back(std::make_unique<FclCapsule>(static_cast<int>(i), model.fine[i].radius));
    links_with_geometry_ = linksWithGeometry(model);
    request_.enable_nearest_points = true;
    request_.enable_signed_distance = false;  // the closed-form capsule routine; see above
  }
  const char* name() const override { return "fcl"; }

  void setObstacles(std::vector<Obstacle> obstacles) override {
    const int group_count = checkObstacles(obstacles);
    managers_.clear();
    objects_.clear();
    obstacles_ = std::move(obstacles);
    groups_ = group_count;
    dirty_.assign(static_cast<std::size_t>(group_count), 0);
    std::vector<std::vector<fcl::CollisionObjectd*>> members(static_cast<std::size_t>(group_count));
    for (std::size_t i = 0; i < obstacles_.size(); ++i) {
      const Obstacle& o = obstacles_[i];
      objects_.push_back(std::make_unique<FclCapsule>(static_cast<int>(i), o.radius));
      objects_.back()->place(o.p0_W, o.p1_W);
      members[static_cast<std::size_t>(o.group)].push_back(objects_.back()->obj.get());
    }
    for (int g = 0; g < group_count; ++g) {
      managers_.push_back(std::make_unique<fcl::DynamicAABBTreeCollisionManagerd>());
      managers_.back()->registerObjects(members[static_cast<std::size_t>(g)]);
      managers_.back()->setup();
    }
  }

  void moveObstacle(int i, const Vec3& p0_W, const Vec3& p1_W) noexcept override {
    Obstacle& o = obstacles_[static_cast<std::size_t>(i)];
    o.p0_W = p0_W;
    o.p1_W = p1_W;
    objects_[static_cast<std::size_t>(i)]->place(p0_W, p1_W);
    dirty_[static_cast<std::size_t>(o.group)] = 1;
  }
  const std::vector<Obstacle>& obstacles() const noexcept override { return obstacles_; }
  int groups() const noexcept override { return groups_; }

  void update(const std::vector<Pose>& X_WL) noexcept override {
    pose(model_.coarse, X_WL, coarse_);
    pose(model_.fine, X_WL, fine_);
  }

  void query(const EnvironmentQueryOptions& options, EnvironmentReport& report) noexcept override {
    report.clear();
    if (report.entries.capacity() < maxReportEntries()) report.entries.reserve(maxReportEntries());  // once per report
    for (int g = 0; g < groups_; ++g)
      if (dirty_[static_cast<std::size_t>(g)]) {
        managers_[static_cast<std::size_t>(g)]->update();
        dirty_[static_cast<std::size_t>(g)] = 0;
      }
    const double cut = std::max(options.query_radius, options.warning_zone);
    Search s;
    s.self = this;
    s.report = &report;
    for (int link = 0; link < model_.numLinks(); ++link) {
      const int c = model_.coarse_of_link[static_cast<std::size_t>(link)];
      if (c < 0) continue;
      const auto [fb, fe] = model_.fine_range_of_link[static_cast<std::size_t>(link)];
      for (int g = 0; g < groups_; ++g) {
        const auto& manager = *managers_[static_cast<std::size_t>(g)];
        if (manager.empty()) continue;
        s.best = ObstacleDistance{};
        s.best.distance = cut;
        s.link = link;
        s.layer = Layer::Coarse;
        s.robot = coarse_[static_cast<std::size_t>(c)].get();
        manager.distance(s.robot->obj.get(), &s, &FclEnvironment::callback);
        if (s.best.obstacle < 0) continue;
        if (s.best.distance < options.warning_zone && fe > fb) {
          s.best = ObstacleDistance{};
          s.best.distance = options.query_radius;
          s.layer = Layer::Fine;
          for (int f = fb; f < fe; ++f) {
            s.robot = fine_[static_cast<std::size_t>(f)].get();
            manager.distance(s.robot->obj.get(), &s, &FclEnvironment::callback);
          }
          if (s.best.obstacle < 0) continue;
        }
        if (!(s.best.distance < options.query_radius)) continue;
        report.entries.push_back(s.best);
        if (!report.has_min || s.best.distance < report.min.distance) {
          report.min = s.best;
          report.has_min = true;
        }
      }
    }
  }
  std::size_t maxReportEntries() const noexcept override {
    return static_cast<std::size_t>(links_with_geometry_) * static_cast<std::size_t>(groups_);
  }

 private:
  struct Search {
    FclEnvironment* self = nullptr;
    EnvironmentReport* report = nullptr;
    const FclCapsule* robot = nullptr;
    int link = -1;
    Layer layer = Layer::Coarse;
    ObstacleDistance best;
  };

  static void pose(const std::vector<Primitive>& prims, const std::vector<Pose>& X_WL,
                   std::vector<std::unique_ptr<FclCapsule>>& out) noexcept {
    for (std::size_t i = 0; i < prims.size(); ++i) {
      const Pose& X = X_WL[static_cast<std::size_t>(prims[i].link)];
      out[i]->place(X * prims[i].p0_L, X * prims[i].p1_L);
    }
  }

  /// FCL's distance callback: one robot primitive against one obstacle.
  static bool callback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata, double& dist) {
    auto& s = *static_cast<Search*>(cdata);
    const FclCapsule* ob = static_cast<const FclCapsule*>(o1->getUserData());
    if (o1 == s.robot->obj.get()) ob = static_cast<const FclCapsule*>(o2->getUserData());
    const FclCapsule& rb = *s.robot;
    fcl::DistanceResultd result;  // fresh per pair: FCL keeps the minimum across calls
    fcl::distance(rb.obj.get(), ob->obj.get(), s.self->request_, result);
    ++s.report->primitive_pairs_checked;
    const double d = result.min_distance;
    const int i = ob->index;
    const bool take = d < s.best.distance ||
                      (d == s.best.distance && s.best.obstacle >= 0 &&
                       (rb.index < s.best.prim || (rb.index == s.best.prim && i < s.best.obstacle)));
    if (take) {
      ObstacleDistance& b = s.best;
      b.link = s.link;
      b.prim = rb.index;
      b.layer = s.layer;
      b.group = s.self->obstacles_[static_cast<std::size_t>(i)].group;
      b.obstacle = i;
      b.distance = d;
      b.p_robot_W = result.nearest_points[0];
      b.p_obstacle_W = result.nearest_points[1];
      // FCL sets p_a = c_a + r_a v, p_b = c_b - r_b v, so p_b - p_a = d v.
      Vec3 v = Vec3::Zero();
      if (std::abs(d) > 1e-9) {
        v = (b.p_obstacle_W - b.p_robot_W) / d;
      } else if (rb.geom->radius > 0.0) {  // touching: from a surface point and its axis foot
        v = b.p_robot_W - closestPointOnSegment(b.p_robot_W, rb.a_W, rb.b_W);
      } else if (ob->geom->radius > 0.0) {
        v = closestPointOnSegment(b.p_obstacle_W, ob->a_W, ob->b_W) - b.p_obstacle_W;
      }
      const double nv = v.norm();
      b.normal_W = nv > 0.0 ? Vec3(v / nv) : anyPerpendicular(rb.b_W != rb.a_W ? Vec3(rb.b_W - rb.a_W) : Vec3::UnitZ());
    }
    // FCL visits a subtree only when its box distance (>= 0) is below dist:
    // never below 1 nm, so that overlapping boxes are still searched for a
    // deeper penetration once the best distance is negative.
    dist = std::max(s.best.distance, 1e-9);
    return false;
  }

  CollisionModel model_;
  std::vector<std::unique_ptr<FclCapsule>> coarse_, fine_, objects_;
  std::vector<std::unique_ptr<fcl::DynamicAABBTreeCollisionManagerd>> managers_;
  std::vector<Obstacle> obstacles_;
  std::vector<char> dirty_;
  fcl::DistanceRequestd request_;
  int groups_ = 0;
  int links_with_geometry_ = 0;
};

}  // namespace

std::unique_ptr<EnvironmentBackend> makeFclEnvironment(const CollisionModel& model) {
  return std::make_unique<FclEnvironment>(model);
}

}  // namespace sca::collision::detail
