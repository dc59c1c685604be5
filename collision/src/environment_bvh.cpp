// The "ssl" environment backend: one bounding-volume hierarchy per obstacle
// group, the same report as "brute" (environment.cpp) with most pairs culled.
//
// - The tree: a binary tree of axis-aligned boxes of the obstacles' axes (the
//   segments, not inflated) with the largest obstacle radius below each node,
//   built top-down in setObstacles by a median split
//   of the primitive centres along the longest axis of their bounding box,
//   down to leaves of at most kLeafSize obstacles. Nodes are flattened into
//   one array in pre-order (a parent before its children), so a refit is one
//   backward sweep. Depth <= ceil(log2(n)) + 1.
// - Moving obstacles: moveObstacle() stores the new end points and marks the
//   obstacle's group; the next query refits each marked group's tree bottom-up
//   (every leaf box recomputed, every inner box the union of its children:
//   O(n) in the group, no allocation). The topology stays that of the build:
//   a group that moves far apart keeps correct but looser boxes. Groups that
//   did not move are not touched, so a static point set of 10,000 spheres costs
//   nothing per step beside 100 moving spheres in their own groups.
// - The query, per robot link and group: a depth-first descent with the link's
//   coarse capsule, nearer child first, pruning every subtree whose box lies
//   farther than the group's current best (initially max(query radius,
//   warning zone): a pair beyond both can neither enter the report nor open
//   the fine pass). Inside the warning zone the link's fine primitives descend
//   the same tree, pruned at the current best (initially the query radius).
// - Lower bound of a subtree: the larger of (the distance between the robot
//   axis's box and the node's axis box) and (the distance from the node box's
//   centre to the robot axis, less the box's half diagonal), less the robot
//   radius, the node's largest obstacle radius and a margin of 1e-9 m that
//   covers rounding. It bounds the signed distance also for penetrating pairs,
//   so no pair that "brute" would pick is ever pruned.
// - Ties: the exact distances come from the same capsuleDistance() as
//   "brute", and an equal distance is taken only from a smaller (fine
//   primitive, obstacle) index, which is the first-found rule of brute's
//   sequential loops. The report is therefore identical to brute's, entry
//   for entry (only primitive_pairs_checked differs: it counts culling).
#include <sca/collision/segment_distance.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

#include "environment_internal.hpp"

namespace sca::collision::detail {
namespace {

constexpr int kLeafSize = 8;
constexpr double kBoundMargin = 1e-9;  // [m] rounding cover of the lower bounds
constexpr int kMaxStack = 128;         // > 2 x the depth of any tree that fits in memory

struct Box {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = Vec3::Constant(-std::numeric_limits<double>::infinity());
  void add(const Box& b) {
    lo = lo.cwiseMin(b.lo);
    hi = hi.cwiseMax(b.hi);
  }
};

inline Box capsuleBox(const Vec3& p0, const Vec3& p1, double r) {
  Box b;
  b.lo = p0.cwiseMin(p1).array() - r;
  b.hi = p0.cwiseMax(p1).array() + r;
  return b;
}

/// Euclidean distance between two boxes (0 when they overlap).
inline double boxBoxDistance(const Box& a, const Box& b) {
  const Vec3 gap = (a.lo - b.hi).cwiseMax(b.lo - a.hi).cwiseMax(0.0);
  return gap.norm();
}

struct Node {
  Box box;              ///< of the obstacles' axes below
  double rmax = 0.0;    ///< largest obstacle radius below
  int left = -1;   ///< first child (node index); -1 for a leaf
  int right = -1;  ///< second child
  int begin = 0;   ///< leaf: range into order_
  int end = 0;
};

/// A robot primitive in world coordinates with its box and axis.
struct RobotPrim {
  Vec3 p0 = Vec3::Zero(), p1 = Vec3::Zero();
  double radius = 0.0;
  Box box;  ///< axis box, not inflated
};

class BvhEnvironment final : public EnvironmentBackend {
 public:
  explicit BvhEnvironment(const CollisionModel& model) : model_(model) {
    coarse_.resize(model.coarse.size());
    fine_.resize(model.fine.size());
    for (std::size_t i = 0; i < model.coarse.size(); ++i) coarse_[i].radius = model.coarse[i].radius;
    for (std::size_t i = 0; i < model.fine.size(); ++i) fine_[i].radius = model.fine[i].radius;
    links_with_geometry_ = linksWithGeometry(model);
  }
  const char* name() const override { return "ssl"; }

  void setObstacles(std::vector<Obstacle> obstacles) override {
    const int group_count = checkObstacles(obstacles);
    obstacles_ = std::move(obstacles);
    groups_ = group_count;
    nodes_.clear();
    root_.assign(static_cast<std::size_t>(group_count), -1);
    node_end_.assign(static_cast<std::size_t>(group_count), 0);
    dirty_.assign(static_cast<std::size_t>(group_count), 0);
    near_.assign(static_cast<std::size_t>(group_count), -1);
    // obstacle indices sorted by group (ascending index within a group)
    order_.resize(obstacles_.size());
    std::iota(order_.begin(), order_.end(), 0);
    std::stable_sort(order_.begin(), order_.end(), [&](int a, int b) {
      return obstacles_[static_cast<std::size_t>(a)].group < obstacles_[static_cast<std::size_t>(b)].group;
    });
    centre_.resize(obstacles_.size());
    for (std::size_t i = 0; i < obstacles_.size(); ++i) centre_[i] = 0.5 * (obstacles_[i].p0_W + obstacles_[i].p1_W);
    nodes_.reserve(2 * obstacles_.size() + 1);
    std::size_t a = 0;
    while (a < order_.size()) {
      const int g = obstacles_[static_cast<std::size_t>(order_[a])].group;
      std::size_t b = a;
      while (b < order_.size() && obstacles_[static_cast<std::size_t>(order_[b])].group == g) ++b;
      root_[static_cast<std::size_t>(g)] = static_cast<int>(nodes_.size());
      build(static_cast<int>(a), static_cast<int>(b));
      node_end_[static_cast<std::size_t>(g)] = static_cast<int>(nodes_.size());
      a = b;
    }
  }

  void moveObstacle(int i, const Vec3& p0_W, const Vec3& p1_W) noexcept override {
    Obstacle& o = obstacles_[static_cast<std::size_t>(i)];
    o.p0_W = p0_W;
    o.p1_W = p1_W;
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
        refit(g);
        dirty_[static_cast<std::size_t>(g)] = 0;
      }
    const double cut = std::max(options.query_radius, options.warning_zone);
    // Groups within the cut of the robot as a whole (the box of every coarse
    // axis, the largest coarse radius): a group beyond it is beyond the cut of
    // every link, so it is skipped before the per-link descents. Ascending
    // group order is kept, and with it brute's order of the entries.
    Box robot_box;
    double robot_radius = 0.0;
    for (const RobotPrim& w : coarse_) {
      robot_box.add(w.box);
      robot_radius = std::max(robot_radius, w.radius);
    }
    int near_count = 0;
    for (int g = 0; g < groups_; ++g) {
      const int root = root_[static_cast<std::size_t>(g)];
      if (root < 0) continue;
      const Node& n = nodes_[static_cast<std::size_t>(root)];
      if (boxBoxDistance(robot_box, n.box) - robot_radius - n.rmax - kBoundMargin > cut) continue;
      near_[static_cast<std::size_t>(near_count++)] = g;
    }
    for (int link = 0; link < model_.numLinks(); ++link) {
      const int c = model_.coarse_of_link[static_cast<std::size_t>(link)];
      if (c < 0) continue;
      const auto [fb, fe] = model_.fine_range_of_link[static_cast<std::size_t>(link)];
      for (int k = 0; k < near_count; ++k) {
        const int g = near_[static_cast<std::size_t>(k)];
        const int root = root_[static_cast<std::size_t>(g)];
        ObstacleDistance best;
        best.distance = cut;
        descend(root, coarse_[static_cast<std::size_t>(c)], link, c, Layer::Coarse, best, report);
        if (best.obstacle < 0) continue;  // nothing within the cut: neither an entry nor the fine pass
        if (best.distance < options.warning_zone && fe > fb) {
          ObstacleDistance fine_best;
          fine_best.distance = options.query_radius;
          for (int f = fb; f < fe; ++f)
            descend(root, fine_[static_cast<std::size_t>(f)], link, f, Layer::Fine, fine_best, report);
          best = fine_best;
          if (best.obstacle < 0) continue;
        }
        if (!(best.distance < options.query_radius)) continue;
        report.entries.push_back(best);
        if (!report.has_min || best.distance < report.min.distance) {
          report.min = best;
          report.has_min = true;
        }
      }
    }
  }
  std::size_t maxReportEntries() const noexcept override {
    return static_cast<std::size_t>(links_with_geometry_) * static_cast<std::size_t>(groups_);
  }

 private:
  static void pose(const std::vector<Primitive>& prims, const std::vector<Pose>& X_WL,
                   std::vector<RobotPrim>& out) noexcept {
    for (std::size_t i = 0; i < prims.size(); ++i) {
      const Primitive& p = prims[i];
      const Pose& X = X_WL[static_cast<std::size_t>(p.link)];
      RobotPrim& w = out[i];
      w.p0 = X * p.p0_L;
      w.p1 = X * p.p1_L;
      w.box = capsuleBox(w.p0, w.p1, 0.0);
    }
  }

  Box obstacleBox(int i) const {
    const Obstacle& o = obstacles_[static_cast<std::size_t>(i)];
    return capsuleBox(o.p0_W, o.p1_W, 0.0);
  }
  double obstacleRadius(int i) const { return obstacles_[static_cast<std::size_t>(i)].radius; }

  /// Builds the subtree over order_[a, b) in pre-order; returns its node index.
  int build(int a, int b) {
    const int id = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    Box box;
    double rmax = 0.0;
    for (int k = a; k < b; ++k) {
      box.add(obstacleBox(order_[static_cast<std::size_t>(k)]));
      rmax = std::max(rmax, obstacleRadius(order_[static_cast<std::size_t>(k)]));
    }
    nodes_[static_cast<std::size_t>(id)].box = box;
    nodes_[static_cast<std::size_t>(id)].rmax = rmax;
    if (b - a <= kLeafSize) {
      nodes_[static_cast<std::size_t>(id)].begin = a;
      nodes_[static_cast<std::size_t>(id)].end = b;
      return id;
    }
    Box cbox;
    for (int k = a; k < b; ++k) {
      const Vec3& c = centre_[static_cast<std::size_t>(order_[static_cast<std::size_t>(k)])];
      cbox.lo = cbox.lo.cwiseMin(c);
      cbox.hi = cbox.hi.cwiseMax(c);
    }
    int axis = 0;
    (cbox.hi - cbox.lo).maxCoeff(&axis);
    const int mid = a + (b - a) / 2;
    // ties of the coordinate broken by the obstacle index: the build is deterministic
    std::nth_element(order_.begin() + a, order_.begin() + mid, order_.begin() + b, [&](int x, int y) {
      const double cx = centre_[static_cast<std::size_t>(x)][axis], cy = centre_[static_cast<std::size_t>(y)][axis];
      return cx < cy || (cx == cy && x < y);
    });
    const int left = build(a, mid);
    const int right = build(mid, b);
    nodes_[static_cast<std::size_t>(id)].left = left;
    nodes_[static_cast<std::size_t>(id)].right = right;
    return id;
  }

  /// Bottom-up refit of group g's tree (children come after their parent).
  void refit(int g) noexcept {
    const int root = root_[static_cast<std::size_t>(g)];
    if (root < 0) return;
    for (int id = node_end_[static_cast<std::size_t>(g)] - 1; id >= root; --id) {
      Node& n = nodes_[static_cast<std::size_t>(id)];
      Box box;
      if (n.left < 0) {
        for (int k = n.begin; k < n.end; ++k) box.add(obstacleBox(order_[static_cast<std::size_t>(k)]));
      } else {
        box = nodes_[static_cast<std::size_t>(n.left)].box;
        box.add(nodes_[static_cast<std::size_t>(n.right)].box);
      }
      n.box = box;  // radii do not change: rmax stays
    }
  }

  /// A lower bound of the signed distance from robot primitive w to any obstacle
  /// below node n (the cheaper one alone once it exceeds `cutoff`).
  static double lowerBound(const RobotPrim& w, const Node& n, double cutoff) noexcept {
    const Box& b = n.box;
    const double d_box = boxBoxDistance(w.box, b);
    const double lb_box = d_box - w.radius - n.rmax - kBoundMargin;
    if (lb_box > cutoff) return lb_box;  // pruned already: the second bound is not needed
    const Vec3 c = 0.5 * (b.lo + b.hi);
    const double half_diag = 0.5 * (b.hi - b.lo).norm();
    const double d_axis = (closestPointOnSegment(c, w.p0, w.p1) - c).norm() - half_diag;
    return std::max(d_box, d_axis) - w.radius - n.rmax - kBoundMargin;
  }

  /// The closest obstacle of the tree at `root` to w into best (taken when
  /// closer, or equally close with a smaller (prim, obstacle) index).
  void descend(int root, const RobotPrim& w, int link, int prim, Layer layer, ObstacleDistance& best,
               EnvironmentReport& report) const noexcept {
    // An array of a trivial type, left uninitialised (of std::pair it would
    // zero all kMaxStack entries on every call, once per link and group).
    struct Pending {
      int id;
      double lb;
    };
    std::array<Pending, kMaxStack> stack;
    int top = 0;
    stack[static_cast<std::size_t>(top++)] = {root, lowerBound(w, nodes_[static_cast<std::size_t>(root)], best.distance)};
    while (top > 0) {
      const Pending p = stack[static_cast<std::size_t>(--top)];
      if (p.lb > best.distance) continue;
      const Node& n = nodes_[static_cast<std::size_t>(p.id)];
      if (n.left < 0) {
        for (int k = n.begin; k < n.end; ++k) {
          const int i = order_[static_cast<std::size_t>(k)];
          const Obstacle& o = obstacles_[static_cast<std::size_t>(i)];
          Vec3 pa, pb, nrm;
          const double d = capsuleDistance(w.p0, w.p1, w.radius, o.p0_W, o.p1_W, o.radius, pa, pb, nrm);
          ++report.primitive_pairs_checked;
          const bool take = d < best.distance ||
                            (d == best.distance && best.obstacle >= 0 &&
                             (prim < best.prim || (prim == best.prim && i < best.obstacle)));
          if (!take) continue;
          best.link = link;
          best.prim = prim;
          best.layer = layer;
          best.group = o.group;
          best.obstacle = i;
          best.p_robot_W = pa;
          best.p_obstacle_W = pb;
          best.normal_W = nrm;
          best.distance = d;
        }
        continue;
      }
      const double lb_l = lowerBound(w, nodes_[static_cast<std::size_t>(n.left)], best.distance);
      const double lb_r = lowerBound(w, nodes_[static_cast<std::size_t>(n.right)], best.distance);
      // the nearer child on top of the stack: visited first, tightening the bound
      if (lb_l <= lb_r) {
        if (lb_r <= best.distance) stack[static_cast<std::size_t>(top++)] = {n.right, lb_r};
        if (lb_l <= best.distance) stack[static_cast<std::size_t>(top++)] = {n.left, lb_l};
      } else {
        if (lb_l <= best.distance) stack[static_cast<std::size_t>(top++)] = {n.left, lb_l};
        if (lb_r <= best.distance) stack[static_cast<std::size_t>(top++)] = {n.right, lb_r};
      }
    }
  }

  CollisionModel model_;  // a copy: the caller need not keep its model alive
  std::vector<RobotPrim> coarse_, fine_;
  std::vector<Obstacle> obstacles_;
  std::vector<Vec3> centre_;  ///< build-time centres (the split keys)
  std::vector<int> order_;    ///< obstacle indices, by group, then in leaf order
  std::vector<Node> nodes_;
  std::vector<int> root_;      ///< group -> root node, -1 for a group without obstacles
  std::vector<int> node_end_;  ///< group -> one past its last node
  std::vector<char> dirty_;    ///< group -> moved since the last query
  std::vector<int> near_;      ///< the groups within the cut of the robot's box, this query
  int groups_ = 0;
  int links_with_geometry_ = 0;
};

}  // namespace

std::unique_ptr<EnvironmentBackend> makeBvhEnvironment(const CollisionModel& model) {
  return std::make_unique<BvhEnvironment>(model);
}

}  // namespace sca::collision::detail
