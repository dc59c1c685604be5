#include "ssl_backend.hpp"

#include <sca/collision/segment_distance.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "backends_internal.hpp"

namespace sca::collision::detail {

SslBackend::SslBackend(const CollisionModel& model)
    : model_(model),
      coarse_W_(model.coarse.size()),
      fine_W_(model.fine.size()),
      max_entries_(maxReportEntries(model)) {
  auto init = [](const std::vector<Primitive>& prims, std::vector<Posed>& out) {
    for (std::size_t i = 0; i < prims.size(); ++i) {
      out[i].w.p0_W = prims[i].p0_L;
      out[i].w.p1_W = prims[i].p1_L;
      out[i].w.radius = prims[i].radius;
      out[i].centre_W = 0.5 * (prims[i].p0_L + prims[i].p1_L);
      out[i].bound = 0.5 * (prims[i].p1_L - prims[i].p0_L).norm() + prims[i].radius;
    }
  };
  init(model.coarse, coarse_W_);
  init(model.fine, fine_W_);
}

void SslBackend::pose(const std::vector<Primitive>& prims, const std::vector<Pose>& X_WL,
                      std::vector<Posed>& out) const noexcept {
  for (std::size_t i = 0; i < prims.size(); ++i) {
    const Pose& X = X_WL[static_cast<std::size_t>(prims[i].link)];
    Posed& p = out[i];
    p.w.p0_W = X * prims[i].p0_L;
    p.w.p1_W = X * prims[i].p1_L;
    p.centre_W = 0.5 * (p.w.p0_W + p.w.p1_W);
  }
}

void SslBackend::update(const std::vector<Pose>& X_WL) noexcept {
  pose(model_.coarse, X_WL, coarse_W_);
  pose(model_.fine, X_WL, fine_W_);
}

namespace {

/// Lower bound of the distance of two primitives from their bounding spheres.
inline double boundDistance(const Vec3& c_a, double r_a, const Vec3& c_b, double r_b) noexcept {
  return (c_b - c_a).norm() - r_a - r_b;
}

}  // namespace

void SslBackend::query(const QueryOptions& options, ProximityReport& report) noexcept {
  report.clear();
  report.entries.reserve(max_entries_);  // allocates on the first query only
  const double query_radius = options.query_radius;
  const double warning_zone = options.warning_zone;
  // Exact distances are needed below the query radius (report), below the
  // warning zone (fine pass decision) and for the running minimum.
  const double cut = std::max(query_radius, warning_zone);
  double best = std::numeric_limits<double>::infinity();
  PairDistance pd;

  for (const auto& [la, lb] : model_.allowed_pairs) {
    const int ia = model_.coarse_of_link[static_cast<std::size_t>(la)];
    const int ib = model_.coarse_of_link[static_cast<std::size_t>(lb)];
    const Posed& A = coarse_W_[static_cast<std::size_t>(ia)];
    const Posed& B = coarse_W_[static_cast<std::size_t>(ib)];
    // Cheap cull: if even the bounding spheres are farther apart than every
    // threshold we care about, this pair cannot matter. (Relies on a coarse
    // primitive enclosing its fine ones, as the paper's two layers do.)
    const double lower = boundDistance(A.centre_W, A.bound, B.centre_W, B.bound);
    if (lower >= cut && lower >= best) continue;

    ++report.coarse_pairs_checked;
    pd.link_a = la;
    pd.link_b = lb;
    pd.prim_a = ia;
    pd.prim_b = ib;
    pd.layer = Layer::Coarse;
    pd.distance = capsuleDistance(A.w, B.w, pd.p_a_W, pd.p_b_W, pd.normal_W);
    const double coarse = pd.distance;
    if (coarse < query_radius) report.entries.push_back(pd);

    if (coarse < warning_zone) {
      // Fine pass (paper, section II: "the fine model is only used when a pair
      // of coarse model primitives is close enough ... (warning zone)").
      const auto [fa0, fa1] = model_.fine_range_of_link[static_cast<std::size_t>(la)];
      const auto [fb0, fb1] = model_.fine_range_of_link[static_cast<std::size_t>(lb)];
      double fine_best = std::numeric_limits<double>::infinity();
      PairDistance fine_min;
      PairDistance f;
      f.link_a = la;
      f.link_b = lb;
      f.layer = Layer::Fine;
      for (int i = fa0; i < fa1; ++i) {
        const Posed& FA = fine_W_[static_cast<std::size_t>(i)];
        for (int j = fb0; j < fb1; ++j) {
          const Posed& FB = fine_W_[static_cast<std::size_t>(j)];
          const double fl = boundDistance(FA.centre_W, FA.bound, FB.centre_W, FB.bound);
          if (fl >= query_radius && fl >= fine_best) continue;
          ++report.fine_pairs_checked;
          f.prim_a = i;
          f.prim_b = j;
          f.distance = capsuleDistance(FA.w, FB.w, f.p_a_W, f.p_b_W, f.normal_W);
          if (f.distance < query_radius) report.entries.push_back(f);
          if (f.distance < fine_best) {
            fine_best = f.distance;
            fine_min = f;
          }
        }
      }
      pd = fine_min;  // the finest layer computed for this link pair
    }
    if (pd.distance < best) {
      best = pd.distance;
      report.min = pd;
      report.has_min = true;
    }
  }
}

std::unique_ptr<DistanceBackend> makeSslBackend(const CollisionModel& model) {
  return std::make_unique<SslBackend>(model);
}

}  // namespace sca::collision::detail
