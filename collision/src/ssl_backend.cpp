#include "ssl_backend.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "backends_internal.hpp"

namespace sca::collision::detail {

namespace {
bool sphereFarApart(const double* a, const double* b, double threshold) noexcept {
  return lanes::spheresFarApart<double>(a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3], threshold);
}
}  // namespace

void SslBackend::LayerData::init(const std::vector<Primitive>& prims) {
  const std::size_t n = prims.size();
  link.resize(n);
  local_L.resize(6 * n);
  radius.resize(n);
  seg_W.resize(n);
  sphere_W.resize(kSphereStride * n);
  for (std::size_t i = 0; i < n; ++i) {
    const Primitive& p = prims[i];
    link[i] = p.link;
    // A sphere (p0 == p1) has d exactly zero, in every frame.
    const Vec3 d = p.isSphere() ? Vec3::Zero() : Vec3(p.p1_L - p.p0_L);
    for (int r = 0; r < 3; ++r) {
      local_L[6 * i + static_cast<std::size_t>(r)] = p.p0_L[r];
      local_L[6 * i + 3 + static_cast<std::size_t>(r)] = d[r];
    }
    // |R d|^2 = |d|^2 for a rotation R: the squared length and its reciprocal
    // are constants of the primitive, so posing costs no division.
    // They are set here once; update() leaves them in place.
    const double dd = d.squaredNorm();
    seg_W[i] = Segment{p.p0_L, d, dd, dd > 0.0 ? 1.0 / dd : 0.0};
    radius[i] = p.radius;
    const Vec3 c = p.p0_L + 0.5 * d;
    sphere_W[kSphereStride * i + 0] = c.x();
    sphere_W[kSphereStride * i + 1] = c.y();
    sphere_W[kSphereStride * i + 2] = c.z();
    sphere_W[kSphereStride * i + 3] = 0.5 * std::sqrt(dd) + p.radius;  // bounding-sphere radius |d| / 2 + r
  }
}

void SslBackend::LayerData::pose(const std::vector<Pose>& X_WL, SimdLevel simd) noexcept {
  // p0_W = R p0_L + t, d_W = R d_L and the bounding-sphere centres, on the
  // column-major 4x4 matrices of the poses (capsule_batch.hpp).
  static_assert(sizeof(Pose) == 16 * sizeof(double), "Pose must be a packed 4x4 matrix");
  posePrimitives(simd, X_WL.front().matrix().data(), link.data(), local_L.data(), static_cast<int>(link.size()),
                 reinterpret_cast<double*>(seg_W.data()), sphere_W.data());
}

inline bool SslBackend::LayerData::farApart(int i, int j, double threshold) const noexcept {
  return sphereFarApart(sphere_W.data() + kSphereStride * static_cast<std::size_t>(i),
                        sphere_W.data() + kSphereStride * static_cast<std::size_t>(j), threshold);
}

SslBackend::SslBackend(const CollisionModel& model, SimdLevel simd)
    : fine_range_of_link_(model.fine_range_of_link), max_entries_(maxReportEntries(model)), simd_(simd) {
  coarse_.init(model.coarse);
  fine_.init(model.fine);
  pairs_.reserve(model.allowed_pairs.size());
  for (const auto& [la, lb] : model.allowed_pairs)
    pairs_.push_back({la, lb, model.coarse_of_link[static_cast<std::size_t>(la)],
                      model.coarse_of_link[static_cast<std::size_t>(lb)]});
  const std::size_t n_coarse = pairs_.size();
  const std::size_t n_fine = max_entries_ - n_coarse;  // every fine pair of every allowed pair
  coarse_a_.assign(capsuleBatchPadded(n_coarse), 0);
  coarse_b_.assign(capsuleBatchPadded(n_coarse), 0);
  coarse_pair_.assign(n_coarse, 0);
  coarse_keep_.assign(capsuleBatchPadded(n_coarse), 0);
  pair_a_.assign(capsuleBatchPadded(n_coarse), 0);
  pair_b_.assign(capsuleBatchPadded(n_coarse), 0);
  for (std::size_t k = 0; k < n_coarse; ++k) {
    pair_a_[k] = pairs_[k].prim_a;
    pair_b_[k] = pairs_[k].prim_b;
  }
  fine_parent_.assign(n_fine, 0);
  entry_.assign(n_coarse + n_fine, 0);
  has_fine_.assign(n_coarse, 0);
  for (std::size_t k = 0; k < n_coarse; ++k) {
    const auto& ra = fine_range_of_link_[static_cast<std::size_t>(pairs_[k].link_a)];
    const auto& rb = fine_range_of_link_[static_cast<std::size_t>(pairs_[k].link_b)];
    has_fine_[k] = ra.first < ra.second && rb.first < rb.second ? 1 : 0;
  }
  fine_a_.assign(capsuleBatchPadded(n_fine), 0);
  fine_b_.assign(capsuleBatchPadded(n_fine), 0);
  fine_begin_.assign(n_coarse + 1, 0);
  coarse_out_.resize(n_coarse);
  fine_out_.resize(n_fine);
}

void SslBackend::update(const std::vector<Pose>& X_WL) noexcept {
  if (X_WL.empty()) return;
  coarse_.pose(X_WL, simd_);
  fine_.pose(X_WL, simd_);
}

namespace {
/// Result k of a batch as a PairDistance.
PairDistance fromBatch(const CapsuleBatchOut& o, int k, int link_a, int link_b, int prim_a, int prim_b,
                       Layer layer) noexcept {
  const auto i = static_cast<std::size_t>(k);
  return {link_a, link_b, prim_a, prim_b, layer, Vec3(o.pax[i], o.pay[i], o.paz[i]), Vec3(o.pbx[i], o.pby[i], o.pbz[i]),
          Vec3(o.nx[i], o.ny[i], o.nz[i]), o.dist[i]};
}

/// The same, constructed in place at the end of the entries (no zero fill
/// first, no copy through the stack).
SCA_HOT_INLINE void appendFromBatch(std::vector<PairDistance>& entries, const CapsuleBatchOut& o, int k, int link_a, int link_b,
                     int prim_a, int prim_b, Layer layer) noexcept {
  const auto i = static_cast<std::size_t>(k);
  entries.emplace_back(link_a, link_b, prim_a, prim_b, layer, Vec3(o.pax[i], o.pay[i], o.paz[i]),
                       Vec3(o.pbx[i], o.pby[i], o.pbz[i]), Vec3(o.nx[i], o.ny[i], o.nz[i]), o.dist[i]);
}

/// Entries past n up to the kernel's width get a valid index (0).
void padIndices(std::vector<std::int32_t>& a, std::vector<std::int32_t>& b, int n) noexcept {
  for (auto k = static_cast<std::size_t>(n); k < a.size() && k % kCapsuleBatchPad != 0; ++k) a[k] = b[k] = 0;
}
}  // namespace

void SslBackend::fineSequential(const CoarsePair& P, double query_radius, PairDistance& pd, ProximityReport& report,
                                bool entries) noexcept {
  const auto [fa0, fa1] = fine_range_of_link_[static_cast<std::size_t>(P.link_a)];
  const auto [fb0, fb1] = fine_range_of_link_[static_cast<std::size_t>(P.link_b)];
  double fine_best = std::numeric_limits<double>::infinity();
  PairDistance f;
  f.layer = Layer::Fine;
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
      if (entries && f.distance < query_radius) report.entries.push_back(f);
      if (f.distance < fine_best) {
        fine_best = f.distance;
        pd = f;  // the finest layer computed for this link pair (no fine primitives: coarse stands)
      }
    }
  }
}

void SslBackend::pairSequential(const CoarsePair& P, double warning_zone, double query_radius, PairDistance& pd,
                                ProximityReport& report, bool entries) noexcept {
  ++report.coarse_pairs_checked;
  const auto ia = static_cast<std::size_t>(P.prim_a), ib = static_cast<std::size_t>(P.prim_b);
  pd.link_a = P.link_a;
  pd.link_b = P.link_b;
  pd.prim_a = P.prim_a;
  pd.prim_b = P.prim_b;
  pd.layer = Layer::Coarse;
  pd.distance = capsuleDistance(coarse_.seg_W[ia], coarse_.radius[ia], coarse_.seg_W[ib], coarse_.radius[ib],
                                pd.p_a_W, pd.p_b_W, pd.normal_W);
  if (entries && pd.distance < query_radius) report.entries.push_back(pd);
  // Fine pass (paper, section II: "the fine model is only used when a pair of
  // coarse model primitives is close enough ... (warning zone)").
  if (pd.distance < warning_zone) fineSequential(P, query_radius, pd, report, entries);
}

// The report is defined by querySequential(): one loop over the allowed pairs
// in order. A coarse pair is computed unless its bounding spheres are at
// least max(cut, best) apart (cut = max(query radius, warning zone), best =
// the running minimum); its coarse entry is reported below the query radius;
// inside the warning zone its fine pairs are computed the same way with
// max(query radius, running fine minimum), each reported below the query
// radius, and the smallest fine distance stands for the link pair; the
// minimum is the first smallest over the pairs. It runs at the scalar width,
// where one pair after another costs nothing extra.
//
// With SIMD, query() gives the same report, entry for entry and bit for bit
// (the tests compare the two), from passes without the dependency of each
// pair on the previous one:
//  - Every pair within the cut of its cull survives the first pass and is
//    computed in one batch. The pairs culled at the cut are at least the cut
//    away, so they can matter only for the minimum, and only when nothing
//    came closer than the cut: then the last pass walks them in order with
//    the running minimum, ties going to the earlier pair, as the loop does.
//  - Likewise in the fine layer with the query radius: every fine pair below
//    it is in the fine batch; a link pair whose fine pairs all lie beyond it
//    (its entries are then none) takes its fine minimum from the sequential
//    fine loop.
// The counters count the distances computed, which differ from the loop's.
void SslBackend::querySequential(const QueryOptions& options, ProximityReport& report) noexcept {
  // Exact distances are needed below the query radius (report), below the
  // warning zone (fine pass decision) and for the running minimum.
  const double cut = std::max(options.query_radius, options.warning_zone);
  double best = std::numeric_limits<double>::infinity();
  PairDistance pd;
  for (const CoarsePair& P : pairs_) {
    // Cheap cull: if even the bounding spheres are farther apart than every
    // threshold we care about, this pair cannot matter. (Relies on a coarse
    // primitive enclosing its fine ones, as the paper's two layers do.)
    if (coarse_.farApart(P.prim_a, P.prim_b, std::max(cut, best))) continue;
    pairSequential(P, options.warning_zone, options.query_radius, pd, report, true);
    if (pd.distance < best) {
      best = pd.distance;
      report.min = pd;
      report.has_min = true;
    }
  }
}

void SslBackend::query(const QueryOptions& options, ProximityReport& report) noexcept {
  report.clear();
  report.entries.reserve(max_entries_);  // allocates on the first query only
  if (simd_ == SimdLevel::Scalar) {
    querySequential(options, report);
    return;
  }
  const double query_radius = options.query_radius;
  const double warning_zone = options.warning_zone;
  // Exact distances are needed below the query radius (report), below the
  // warning zone (fine pass decision) and for the running minimum.
  const double cut = std::max(query_radius, warning_zone);
  // The tests below decide which pairs survive in no pattern a branch
  // predictor could learn (measured: mispredictions cost ASIMO's query more
  // than its distances), so the lists are built without branches: every
  // candidate is written at the end of its list and kept by advancing the count.

  // Pass 1: the coarse pairs whose bounding spheres come within the cut
  // (relies on a coarse primitive enclosing its fine ones, as the paper's two
  // layers do). The tests first, each pair on its own (sphereCull, in SIMD
  // lanes), then the compaction.
  const std::size_t n_pairs = pairs_.size();
  sphereCull(simd_, coarse_.sphere_W.data(), pair_a_.data(), pair_b_.data(), static_cast<int>(n_pairs), cut,
             coarse_keep_.data());
  int nc = 0;
  for (std::size_t k = 0; k < n_pairs; ++k) {
    const auto m = static_cast<std::size_t>(nc);
    coarse_a_[m] = pair_a_[k];
    coarse_b_[m] = pair_b_[k];
    coarse_pair_[m] = static_cast<std::int32_t>(k);
    nc += coarse_keep_[k];
  }
  padIndices(coarse_a_, coarse_b_, nc);
  const CapsuleBatchOut& co = coarse_out_.out();
  if (nc > 0) capsuleBatch(simd_, coarse_.segments(), coarse_.radius.data(), coarse_a_.data(), coarse_b_.data(), nc, co);
  report.coarse_pairs_checked = nc;

  // Pass 2: the fine pairs, within the query radius, of the coarse pairs
  // inside the warning zone (paper, section II: "the fine model is only used
  // when a pair of coarse model primitives is close enough ... (warning zone)").
  // (Inline, without a branch as pass 1: measured faster here than listing
  // the candidates for a batched cull, of which there are few.)
  int nf = 0;
  for (int m = 0; m < nc; ++m) {
    const auto mu = static_cast<std::size_t>(m);
    fine_begin_[mu] = nf;
    if (co.dist[mu] < warning_zone) {
      const CoarsePair& P = pairs_[static_cast<std::size_t>(coarse_pair_[mu])];
      const auto [fa0, fa1] = fine_range_of_link_[static_cast<std::size_t>(P.link_a)];
      const auto [fb0, fb1] = fine_range_of_link_[static_cast<std::size_t>(P.link_b)];
      for (int i = fa0; i < fa1; ++i)
        for (int j = fb0; j < fb1; ++j) {
          const auto u = static_cast<std::size_t>(nf);
          fine_a_[u] = i;
          fine_b_[u] = j;
          fine_parent_[u] = m;
          nf += fine_.farApart(i, j, query_radius) ? 0 : 1;
        }
    }
  }
  fine_begin_[static_cast<std::size_t>(nc)] = nf;
  padIndices(fine_a_, fine_b_, nf);
  const CapsuleBatchOut& fo = fine_out_.out();
  if (nf > 0) capsuleBatch(simd_, fine_.segments(), fine_.radius.data(), fine_a_.data(), fine_b_.data(), nf, fo);
  report.fine_pairs_checked = nf;

  // Pass 3: in pair order, the entries below the query radius (as a list of
  // batch results, coarse m or fine kFine | u) and the minimum. A link pair's
  // distance is its smallest fine distance when it was inside the warning
  // zone and has fine primitives, else its coarse distance.
  constexpr std::int32_t kFine = std::int32_t{1} << 30;
  int ne = 0;
  double best = std::numeric_limits<double>::infinity();
  int best_m = -1, best_u = -1;  // where the minimum is (best_u < 0: coarse)
  bool best_sequential = false;  // ... or in pd_, from the sequential fine loop
  for (int m = 0; m < nc; ++m) {
    const auto mu = static_cast<std::size_t>(m);
    const double coarse = co.dist[mu];
    entry_[static_cast<std::size_t>(ne)] = m;
    ne += coarse < query_radius ? 1 : 0;
    double fine_best = std::numeric_limits<double>::infinity();
    int fine_at = -1;
    for (int u = fine_begin_[mu]; u < fine_begin_[mu + 1]; ++u) {
      const double d = fo.dist[static_cast<std::size_t>(u)];
      entry_[static_cast<std::size_t>(ne)] = kFine | u;
      ne += d < query_radius ? 1 : 0;
      const bool smaller = d < fine_best;  // first smallest, as the loop's strict <
      fine_best = smaller ? d : fine_best;
      fine_at = smaller ? u : fine_at;
    }
    const std::size_t k = static_cast<std::size_t>(coarse_pair_[mu]);
    const bool use_fine = coarse < warning_zone && has_fine_[k];
    bool sequential = false;
    if (use_fine && !(fine_best < query_radius)) {
      // Every fine pair beyond the query radius (so none is an entry): the
      // minimum of the sequential fine loop. Rare: the fine primitives lie
      // inside the coarse one, which is within the warning zone.
      fineSequential(pairs_[k], query_radius, pd_, report, false);
      fine_best = pd_.distance;
      sequential = true;
    }
    const double link_distance = use_fine ? fine_best : coarse;
    if (link_distance < best) {
      best = link_distance;
      best_m = m;
      best_u = use_fine ? fine_at : -1;
      best_sequential = sequential;
      if (sequential) report.min = pd_;
    }
  }
  // The entries, in order, constructed in place (no copy through the stack).
  const CapsuleBatchOut* const out_of[2] = {&co, &fo};
  const std::int32_t* const prim_a_of[2] = {coarse_a_.data(), fine_a_.data()};
  const std::int32_t* const prim_b_of[2] = {coarse_b_.data(), fine_b_.data()};
  for (int e = 0; e < ne; ++e) {
    const std::int32_t code = entry_[static_cast<std::size_t>(e)];
    const int fine = code >= kFine ? 1 : 0;
    const int idx = code & (kFine - 1);
    const auto iu = static_cast<std::size_t>(idx);
    const int m = fine ? fine_parent_[iu] : idx;
    const CoarsePair& P = pairs_[static_cast<std::size_t>(coarse_pair_[static_cast<std::size_t>(m)])];
    appendFromBatch(report.entries, *out_of[fine], idx, P.link_a, P.link_b, prim_a_of[fine][iu], prim_b_of[fine][iu],
                    static_cast<Layer>(fine));
  }
  if (best_m >= 0) report.has_min = true;
  if (best_m >= 0 && !best_sequential) {  // (from the sequential fine loop, report.min already holds it)
    const CoarsePair& P = pairs_[static_cast<std::size_t>(coarse_pair_[static_cast<std::size_t>(best_m)])];
    const auto uu = static_cast<std::size_t>(best_u);
    report.min = best_u >= 0 ? fromBatch(fo, best_u, P.link_a, P.link_b, fine_a_[uu], fine_b_[uu], Layer::Fine)
                             : fromBatch(co, best_m, P.link_a, P.link_b, P.prim_a, P.prim_b, Layer::Coarse);
  }

  // Pass 4, only when nothing came within the cut: the minimum over the pairs
  // pass 1 culled, in order with the running minimum, ties to the earlier pair.
  if (!(best < cut)) {
    std::size_t best_pair = best_m >= 0 ? static_cast<std::size_t>(coarse_pair_[static_cast<std::size_t>(best_m)]) : 0;
    for (std::size_t k = 0; k < n_pairs; ++k) {
      if (coarse_keep_[k]) continue;
      const CoarsePair& P = pairs_[k];
      if (coarse_.farApart(P.prim_a, P.prim_b, best)) continue;
      pairSequential(P, warning_zone, query_radius, pd_, report, false);
      if (pd_.distance < best || (pd_.distance == best && report.has_min && k < best_pair)) {
        best = pd_.distance;
        best_pair = k;
        report.min = pd_;
        report.has_min = true;
      }
    }
  }
}

std::unique_ptr<DistanceBackend> makeSslBackend(const CollisionModel& model, SimdLevel simd) {
  return std::make_unique<SslBackend>(model, simd);
}

}  // namespace sca::collision::detail
