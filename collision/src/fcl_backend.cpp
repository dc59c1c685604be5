// The "fcl" backend: FCL capsules in FCL's dynamic AABB tree broadphase (or an
// all-pairs loop with an AABB prefilter), FCL's narrowphase for every pair.
//
// Facts about Debian's FCL 0.7.0 this relies on (re-checked in
// tests/collision/test_fcl_facts.cpp):
// - DistanceResult::nearest_points come back in world coordinates;
// - with enable_signed_distance = false, capsule-capsule goes to FCL's
//   closed-form capsuleCapsuleDistance(), which is exact and signed also when
//   the capsules penetrate, and which handles zero-length capsules;
// - fcl::Sphere against a sphere or a capsule returns -1 and no points when
//   penetrating. We therefore model a sphere as a zero-length fcl::Capsule:
//   every pair then goes through the exact capsule-capsule routine.
// - enable_signed_distance = true sends capsules through GJK/EPA (slow, can be
//   centimetres off, asserts): never used.
#include <sca/collision/segment_distance.hpp>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <tuple>

#include "backends_internal.hpp"

namespace sca::collision::detail {
namespace {

class FclBackend final : public DistanceBackend {
 public:
  FclBackend(const CollisionModel& model, FclMode mode);
  const char* name() const override { return mode_ == FclMode::Broadphase ? "fcl-broadphase" : "fcl-allpairs"; }
  void update(const std::vector<Pose>& X_WL) noexcept override;
  void query(const QueryOptions& options, ProximityReport& report) noexcept override;

 private:
  struct Obj {
    int link = -1;
    int prim = -1;
    double radius = 0.0;
    double half_length = 0.0;
    Pose X_LC = Pose::Identity();  ///< FCL's capsule frame C (centred, along z) in the link frame
    Vec3 a_W = Vec3::Zero(), b_W = Vec3::Zero();  ///< axis end points in world (for the touching normal)
    std::unique_ptr<fcl::CollisionObjectd> obj;
  };
  static void build(const std::vector<Primitive>& prims, std::vector<Obj>& out);
  static bool broadphaseCallback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata, double& dist);
  void narrow(const Obj& a, const Obj& b, PairDistance& out) const noexcept;
  void visitCoarse(const Obj& a, const Obj& b) noexcept;
  double pruning() const noexcept { return std::max(cut_, best_); }

  CollisionModel model_;
  FclMode mode_;
  std::vector<Obj> coarse_, fine_;
  std::vector<char> allowed_;  ///< n x n mask of allowed link pairs (the pair filter)
  fcl::DynamicAABBTreeCollisionManagerd manager_;
  fcl::DistanceRequestd request_;
  std::size_t max_entries_ = 0;
  // per-query state, read by the broadphase callback
  ProximityReport* report_ = nullptr;
  double query_radius_ = 0.0, warning_zone_ = 0.0, cut_ = 0.0;
  double best_ = 0.0;
};

void FclBackend::build(const std::vector<Primitive>& prims, std::vector<Obj>& out) {
  out.resize(prims.size());
  for (std::size_t i = 0; i < prims.size(); ++i) {
    const Primitive& p = prims[i];
    Obj& o = out[i];
    o.link = p.link;
    o.prim = static_cast<int>(i);
    o.radius = p.radius;
    const Vec3 d = p.p1_L - p.p0_L;
    const double len = d.norm();
    o.half_length = 0.5 * len;
    o.X_LC = Pose::Identity();
    o.X_LC.translation() = 0.5 * (p.p0_L + p.p1_L);
    // FCL's capsule runs from -lz/2 to +lz/2 on its local z: rotate z onto p0 -> p1.
    if (len > 0.0) o.X_LC.linear() = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), d / len).toRotationMatrix();
    // A sphere is a zero-length capsule (see the note at the top of the file).
    auto geom = std::make_shared<fcl::Capsuled>(p.radius, len);
    o.obj = std::make_unique<fcl::CollisionObjectd>(geom, o.X_LC);
    o.obj->setUserData(&o);
  }
}

FclBackend::FclBackend(const CollisionModel& model, FclMode mode) : model_(model), mode_(mode) {
  build(model_.coarse, coarse_);
  build(model_.fine, fine_);
  const auto n = static_cast<std::size_t>(model_.numLinks());
  allowed_.assign(n * n, 0);
  for (const auto& [a, b] : model_.allowed_pairs) {
    allowed_[static_cast<std::size_t>(a) * n + static_cast<std::size_t>(b)] = 1;
    allowed_[static_cast<std::size_t>(b) * n + static_cast<std::size_t>(a)] = 1;
  }
  std::vector<fcl::CollisionObjectd*> objs;
  for (Obj& o : coarse_) objs.push_back(o.obj.get());
  manager_.registerObjects(objs);
  manager_.setup();
  request_.enable_nearest_points = true;
  request_.enable_signed_distance = false;  // closed-form capsule routine; see above
  max_entries_ = maxReportEntries(model_);
}

void FclBackend::update(const std::vector<Pose>& X_WL) noexcept {
  auto pose = [&](std::vector<Obj>& objs) {
    for (Obj& o : objs) {
      const Pose X_WC = X_WL[static_cast<std::size_t>(o.link)] * o.X_LC;
      o.obj->setTransform(X_WC);
      o.obj->computeAABB();  // after setTransform, before manager.update()
      const Vec3 half = o.half_length * X_WC.linear().col(2);
      o.a_W = X_WC.translation() - half;
      o.b_W = X_WC.translation() + half;
    }
  };
  pose(coarse_);
  pose(fine_);
  manager_.update();
}

void FclBackend::narrow(const Obj& a, const Obj& b, PairDistance& out) const noexcept {
  fcl::DistanceResultd result;  // fresh per pair: FCL keeps the minimum across calls
  fcl::distance(a.obj.get(), b.obj.get(), request_, result);
  out.distance = result.min_distance;
  out.p_a_W = result.nearest_points[0];
  out.p_b_W = result.nearest_points[1];
  // FCL sets p_a = c_a + r_a v, p_b = c_b - r_b v, so p_b - p_a = d v.
  if (std::abs(out.distance) > 1e-9) {
    out.normal_W = (out.p_b_W - out.p_a_W) / out.distance;
  } else {
    // Touching surfaces: recover v from a surface point and its axis foot point.
    Vec3 v = Vec3::Zero();
    if (a.radius > 0.0) v = out.p_a_W - closestPointOnSegment(out.p_a_W, a.a_W, a.b_W);
    else if (b.radius > 0.0) v = closestPointOnSegment(out.p_b_W, b.a_W, b.b_W) - out.p_b_W;
    const double nv = v.norm();
    out.normal_W = nv > 0.0 ? Vec3(v / nv) : anyPerpendicular(a.b_W != a.a_W ? Vec3(a.b_W - a.a_W) : Vec3::UnitZ());
  }
  const double nn = out.normal_W.norm();
  if (nn > 0.0) out.normal_W /= nn;
}

void FclBackend::visitCoarse(const Obj& A, const Obj& B) noexcept {
  ProximityReport& report = *report_;
  ++report.coarse_pairs_checked;
  PairDistance pd;
  pd.link_a = A.link;
  pd.link_b = B.link;
  pd.prim_a = A.prim;
  pd.prim_b = B.prim;
  pd.layer = Layer::Coarse;
  narrow(A, B, pd);
  if (pd.distance < query_radius_) report.entries.push_back(pd);
  if (pd.distance < warning_zone_) {
    const auto [fa0, fa1] = model_.fine_range_of_link[static_cast<std::size_t>(A.link)];
    const auto [fb0, fb1] = model_.fine_range_of_link[static_cast<std::size_t>(B.link)];
    double fine_best = std::numeric_limits<double>::infinity();
    PairDistance fine_min, f;
    f.link_a = A.link;
    f.link_b = B.link;
    f.layer = Layer::Fine;
    for (int i = fa0; i < fa1; ++i) {
      const Obj& FA = fine_[static_cast<std::size_t>(i)];
      for (int j = fb0; j < fb1; ++j) {
        const Obj& FB = fine_[static_cast<std::size_t>(j)];
        const double box = FA.obj->getAABB().distance(FB.obj->getAABB());
        if (box >= query_radius_ && box >= fine_best) continue;
        ++report.fine_pairs_checked;
        f.prim_a = i;
        f.prim_b = j;
        narrow(FA, FB, f);
        if (f.distance < query_radius_) report.entries.push_back(f);
        if (f.distance < fine_best) {
          fine_best = f.distance;
          fine_min = f;
        }
      }
    }
    pd = fine_min;
  }
  if (pd.distance < best_) {
    best_ = pd.distance;
    report.min = pd;
    report.has_min = true;
  }
}

bool FclBackend::broadphaseCallback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* cdata,
                                    double& dist) {
  auto* self = static_cast<FclBackend*>(cdata);
  const Obj* a = static_cast<const Obj*>(o1->getUserData());
  const Obj* b = static_cast<const Obj*>(o2->getUserData());
  if (a->link > b->link) std::swap(a, b);
  const auto n = static_cast<std::size_t>(self->model_.numLinks());
  if (self->allowed_[static_cast<std::size_t>(a->link) * n + static_cast<std::size_t>(b->link)]) {
    self->visitCoarse(*a, *b);
  }
  // Pruning radius for the tree: a pair farther than this cannot enter the
  // report, the fine pass or the minimum.
  dist = self->pruning();
  return false;  // never stop early: we want every pair inside the radius
}

void FclBackend::query(const QueryOptions& options, ProximityReport& report) noexcept {
  report.clear();
  report.entries.reserve(max_entries_);
  report_ = &report;
  query_radius_ = options.query_radius;
  warning_zone_ = options.warning_zone;
  cut_ = std::max(query_radius_, warning_zone_);
  best_ = std::numeric_limits<double>::infinity();
  if (mode_ == FclMode::Broadphase) {
    manager_.distance(this, &FclBackend::broadphaseCallback);
    // The tree's traversal order depends on its history of updates; sort into
    // the allowed-pair order (coarse first, then fine) so the report is
    // deterministic and ordered like the ssl one. In-place: no allocation.
    std::sort(report.entries.begin(), report.entries.end(), [](const PairDistance& x, const PairDistance& y) {
      return std::make_tuple(x.link_a, x.link_b, x.layer, x.prim_a, x.prim_b) <
             std::make_tuple(y.link_a, y.link_b, y.layer, y.prim_a, y.prim_b);
    });
  } else {
    for (const auto& [la, lb] : model_.allowed_pairs) {
      const Obj& A = coarse_[static_cast<std::size_t>(model_.coarse_of_link[static_cast<std::size_t>(la)])];
      const Obj& B = coarse_[static_cast<std::size_t>(model_.coarse_of_link[static_cast<std::size_t>(lb)])];
      if (A.obj->getAABB().distance(B.obj->getAABB()) >= pruning()) continue;  // box prefilter
      visitCoarse(A, B);
    }
  }
  report_ = nullptr;
}

}  // namespace

std::unique_ptr<DistanceBackend> makeFclBackend(const CollisionModel& model, FclMode mode) {
  return std::make_unique<FclBackend>(model, mode);
}

}  // namespace sca::collision::detail
