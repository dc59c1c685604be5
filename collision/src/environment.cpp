// The environment backends (environment.hpp). "brute" checks every robot
// primitive against every obstacle primitive: the definition of the report,
// and the oracle the culled backends are tested against.
#include <sca/collision/environment.hpp>
#include <sca/collision/segment_distance.hpp>

#include "environment_internal.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace sca::collision {

namespace {

bool finite3(const Vec3& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

class BruteEnvironment final : public EnvironmentBackend {
 public:
  explicit BruteEnvironment(const CollisionModel& model) : model_(model) {
    coarse_W_.resize(model.coarse.size());
    fine_W_.resize(model.fine.size());
    for (std::size_t i = 0; i < model.coarse.size(); ++i) coarse_W_[i].radius = model.coarse[i].radius;
    for (std::size_t i = 0; i < model.fine.size(); ++i) fine_W_[i].radius = model.fine[i].radius;
    for (int l = 0; l < model.numLinks(); ++l)
      if (model.coarse_of_link[static_cast<std::size_t>(l)] >= 0) ++links_with_geometry_;
  }
  const char* name() const override { return "brute"; }

  void setObstacles(std::vector<Obstacle> obstacles) override {
    int group_count = 0;
    for (const Obstacle& o : obstacles) {
      if (o.group < 0) throw std::invalid_argument("obstacle group must be >= 0");
      if (!(o.radius >= 0.0) || !std::isfinite(o.radius)) throw std::invalid_argument("obstacle radius must be finite and >= 0");
      if (!finite3(o.p0_W) || !finite3(o.p1_W)) throw std::invalid_argument("obstacle coordinates must be finite");
      group_count = std::max(group_count, o.group + 1);
    }
    obstacles_ = std::move(obstacles);
    groups_ = group_count;
    of_group_.assign(static_cast<std::size_t>(group_count), {});
    for (std::size_t i = 0; i < obstacles_.size(); ++i)
      of_group_[static_cast<std::size_t>(obstacles_[i].group)].push_back(static_cast<int>(i));
  }
  void moveObstacle(int i, const Vec3& p0_W, const Vec3& p1_W) noexcept override {
    Obstacle& o = obstacles_[static_cast<std::size_t>(i)];
    o.p0_W = p0_W;
    o.p1_W = p1_W;
  }
  const std::vector<Obstacle>& obstacles() const noexcept override { return obstacles_; }
  int groups() const noexcept override { return groups_; }

  void update(const std::vector<Pose>& X_WL) noexcept override {
    for (std::size_t i = 0; i < model_.coarse.size(); ++i) {
      const Primitive& p = model_.coarse[i];
      const Pose& X = X_WL[static_cast<std::size_t>(p.link)];
      coarse_W_[i].p0_W = X * p.p0_L;
      coarse_W_[i].p1_W = X * p.p1_L;
    }
    for (std::size_t i = 0; i < model_.fine.size(); ++i) {
      const Primitive& p = model_.fine[i];
      const Pose& X = X_WL[static_cast<std::size_t>(p.link)];
      fine_W_[i].p0_W = X * p.p0_L;
      fine_W_[i].p1_W = X * p.p1_L;
    }
  }

  void query(const EnvironmentQueryOptions& options, EnvironmentReport& report) noexcept override {
    report.clear();
    for (int link = 0; link < model_.numLinks(); ++link) {
      const int c = model_.coarse_of_link[static_cast<std::size_t>(link)];
      if (c < 0) continue;
      const auto [fb, fe] = model_.fine_range_of_link[static_cast<std::size_t>(link)];
      for (int g = 0; g < groups_; ++g) {
        const auto& members = of_group_[static_cast<std::size_t>(g)];
        ObstacleDistance best;
        closestOf(coarse_W_[static_cast<std::size_t>(c)], link, c, Layer::Coarse, members, best, report);
        if (best.distance < options.warning_zone && fe > fb) {
          ObstacleDistance fine_best;
          for (int f = fb; f < fe; ++f)
            closestOf(fine_W_[static_cast<std::size_t>(f)], link, f, Layer::Fine, members, fine_best, report);
          best = fine_best;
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
  /// The closest of `members` to robot primitive w into best (kept when closer).
  void closestOf(const WorldPrimitive& w, int link, int prim, Layer layer, const std::vector<int>& members,
                 ObstacleDistance& best, EnvironmentReport& report) const noexcept {
    for (int i : members) {
      const Obstacle& o = obstacles_[static_cast<std::size_t>(i)];
      Vec3 pa, pb, n;
      const double d = capsuleDistance(w.p0_W, w.p1_W, w.radius, o.p0_W, o.p1_W, o.radius, pa, pb, n);
      ++report.primitive_pairs_checked;
      if (d < best.distance) {
        best.link = link;
        best.prim = prim;
        best.layer = layer;
        best.group = o.group;
        best.obstacle = i;
        best.p_robot_W = pa;
        best.p_obstacle_W = pb;
        best.normal_W = n;
        best.distance = d;
      }
    }
  }

  CollisionModel model_;  // a copy: the caller need not keep its model alive
  std::vector<WorldPrimitive> coarse_W_, fine_W_;
  std::vector<Obstacle> obstacles_;
  std::vector<std::vector<int>> of_group_;
  int groups_ = 0;
  int links_with_geometry_ = 0;
};

}  // namespace

std::vector<std::string> environmentBackendNames() { return {"ssl", "fcl", "brute"}; }

std::unique_ptr<EnvironmentBackend> makeEnvironmentBackend(const std::string& name, const CollisionModel& model) {
  if (name == "ssl") return detail::makeBvhEnvironment(model);
  if (name == "fcl") return detail::makeFclEnvironment(model);
  if (name == "brute") return std::make_unique<BruteEnvironment>(model);
  throw std::invalid_argument("unknown environment backend '" + name + "' (ssl, fcl, brute)");
}

}  // namespace sca::collision
