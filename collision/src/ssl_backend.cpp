#include "ssl_backend.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "backends_internal.hpp"

namespace sca::collision::detail {

namespace {
/// Relative slack of the bounding-sphere cull: a pair is skipped only when its
/// squared centre distance clears the threshold by more than rounding, so the
/// cull never drops a pair the exact computation would keep.
constexpr double kCullSlack = 1.0 + 1e-12;
}  // namespace

void SslBackend::LayerData::init(const std::vector<Primitive>& prims) {
  const std::size_t n = prims.size();
  link.resize(n);
  p0_L.resize(n);
  d_L.resize(n);
  dd.resize(n);
  inv_dd.resize(n);
  radius.resize(n);
  bound.resize(n);
  seg_W.resize(n);
  cx_W.resize(n);
  cy_W.resize(n);
  cz_W.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Primitive& p = prims[i];
    link[i] = p.link;
    p0_L[i] = p.p0_L;
    // A sphere (p0 == p1) has d exactly zero, in every frame.
    d_L[i] = p.isSphere() ? Vec3::Zero() : Vec3(p.p1_L - p.p0_L);
    // |R d|^2 = |d|^2 for a rotation R: the squared length and its reciprocal
    // are constants of the primitive, so posing costs no division.
    dd[i] = d_L[i].squaredNorm();
    inv_dd[i] = dd[i] > 0.0 ? 1.0 / dd[i] : 0.0;
    radius[i] = p.radius;
    bound[i] = 0.5 * std::sqrt(dd[i]) + p.radius;
    const Vec3 c = p.p0_L + 0.5 * d_L[i];
    seg_W[i] = Segment{p.p0_L, d_L[i], dd[i], inv_dd[i]};
    cx_W[i] = c.x();
    cy_W[i] = c.y();
    cz_W[i] = c.z();
  }
}

void SslBackend::LayerData::pose(const std::vector<Pose>& X_WL) noexcept {
  const std::size_t n = link.size();
  for (std::size_t i = 0; i < n; ++i) {
    // p0_W = R p0_L + t, d_W = R d_L, on the column-major 4x4 matrix of the
    // pose, written out per component without Eigen's packet shuffles:
    // update() 175 -> 140 ns on ASIMO. The sums are grouped as this build's
    // Eigen groups X.linear() * v (rows x, y left to right, row z as
    // x + (y + z)), so the reports came out bit-identical to the previous
    // code over 4000 ASIMO queries; the oracle tests bound them either way.
    const double* m = X_WL[static_cast<std::size_t>(link[i])].matrix().data();
    const Vec3& p = p0_L[i];
    const Vec3& d = d_L[i];
    Segment& s = seg_W[i];
    const double px = ((m[0] * p.x() + m[4] * p.y()) + m[8] * p.z()) + m[12];
    const double py = ((m[1] * p.x() + m[5] * p.y()) + m[9] * p.z()) + m[13];
    const double pz = (m[2] * p.x() + (m[6] * p.y() + m[10] * p.z())) + m[14];
    const double dx = (m[0] * d.x() + m[4] * d.y()) + m[8] * d.z();
    const double dy = (m[1] * d.x() + m[5] * d.y()) + m[9] * d.z();
    const double dz = m[2] * d.x() + (m[6] * d.y() + m[10] * d.z());
    s.p0 = Vec3(px, py, pz);
    s.d = Vec3(dx, dy, dz);
    cx_W[i] = px + 0.5 * dx;  // bounding-sphere centre p0 + d / 2
    cy_W[i] = py + 0.5 * dy;
    cz_W[i] = pz + 0.5 * dz;
  }
}

inline bool SslBackend::LayerData::farApart(int i, int j, double threshold) const noexcept {
  const auto a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j);
  const double dx = cx_W[b] - cx_W[a], dy = cy_W[b] - cy_W[a], dz = cz_W[b] - cz_W[a];
  const double reach = threshold + bound[a] + bound[b];
  // lower bound of the distance = |c_b - c_a| - bound_a - bound_b >= threshold,
  // squared (no square root); reach <= 0 means every distance clears it.
  return reach <= 0.0 || dx * dx + dy * dy + dz * dz >= reach * reach * kCullSlack;
}

SslBackend::SslBackend(const CollisionModel& model)
    : fine_range_of_link_(model.fine_range_of_link), max_entries_(maxReportEntries(model)) {
  coarse_.init(model.coarse);
  fine_.init(model.fine);
  pairs_.reserve(model.allowed_pairs.size());
  for (const auto& [la, lb] : model.allowed_pairs)
    pairs_.push_back({la, lb, model.coarse_of_link[static_cast<std::size_t>(la)],
                      model.coarse_of_link[static_cast<std::size_t>(lb)]});
}

void SslBackend::update(const std::vector<Pose>& X_WL) noexcept {
  coarse_.pose(X_WL);
  fine_.pose(X_WL);
}

void SslBackend::query(const QueryOptions& options, ProximityReport& report) noexcept {
  report.clear();
  report.entries.reserve(max_entries_);  // allocates on the first query only
  const double query_radius = options.query_radius;
  const double warning_zone = options.warning_zone;
  // Exact distances are needed below the query radius (report), below the
  // warning zone (fine pass decision) and for the running minimum.
  const double cut = std::max(query_radius, warning_zone);
  double best = std::numeric_limits<double>::infinity();
  PairDistance pd, f;
  f.layer = Layer::Fine;

  for (const CoarsePair& P : pairs_) {
    // Cheap cull: if even the bounding spheres are farther apart than every
    // threshold we care about, this pair cannot matter. (Relies on a coarse
    // primitive enclosing its fine ones, as the paper's two layers do.)
    if (coarse_.farApart(P.prim_a, P.prim_b, std::max(cut, best))) continue;

    ++report.coarse_pairs_checked;
    const auto ia = static_cast<std::size_t>(P.prim_a), ib = static_cast<std::size_t>(P.prim_b);
    pd.link_a = P.link_a;
    pd.link_b = P.link_b;
    pd.prim_a = P.prim_a;
    pd.prim_b = P.prim_b;
    pd.layer = Layer::Coarse;
    pd.distance = capsuleDistance(coarse_.seg_W[ia], coarse_.radius[ia], coarse_.seg_W[ib], coarse_.radius[ib],
                                  pd.p_a_W, pd.p_b_W, pd.normal_W);
    const double coarse = pd.distance;
    if (coarse < query_radius) report.entries.push_back(pd);

    if (coarse < warning_zone) {
      // Fine pass (paper, section II: "the fine model is only used when a pair
      // of coarse model primitives is close enough ... (warning zone)").
      const auto [fa0, fa1] = fine_range_of_link_[static_cast<std::size_t>(P.link_a)];
      const auto [fb0, fb1] = fine_range_of_link_[static_cast<std::size_t>(P.link_b)];
      double fine_best = std::numeric_limits<double>::infinity();
      f.link_a = P.link_a;
      f.link_b = P.link_b;
      for (int i = fa0; i < fa1; ++i) {
        const auto fi = static_cast<std::size_t>(i);
        for (int j = fb0; j < fb1; ++j) {
          if (fine_.farApart(i, j, std::max(query_radius, fine_best))) continue;
          ++report.fine_pairs_checked;
          const auto fj = static_cast<std::size_t>(j);
          f.prim_a = i;
          f.prim_b = j;
          f.distance = capsuleDistance(fine_.seg_W[fi], fine_.radius[fi], fine_.seg_W[fj], fine_.radius[fj], f.p_a_W,
                                       f.p_b_W, f.normal_W);
          if (f.distance < query_radius) report.entries.push_back(f);
          if (f.distance < fine_best) {
            fine_best = f.distance;
            pd = f;  // the finest layer computed for this link pair (no fine primitives: coarse stands)
          }
        }
      }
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
