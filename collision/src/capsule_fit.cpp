// Capsule fitting (see capsule_fit.hpp). The minimum-volume enclosing capsule
// has no closed form; we search it locally:
//   1. axis candidates from principal component analysis (all three axes),
//   2. for a fixed line (direction d through point o) and radius r, the
//      shortest enclosing segment is exact: a point at axial coordinate t_i and
//      distance rho_i from the line needs t0 <= t_i + h_i and t1 >= t_i - h_i
//      with h_i = sqrt(r^2 - rho_i^2), so t0 = min(t_i + h_i), t1 = max(t_i - h_i),
//   3. Nelder-Mead over (direction tilt 2, line offset 2, radius 1) on a
//      subsample that keeps the extreme points of many directions,
//   4. the final radius is the largest distance of ALL points (and required
//      capsules) to the segment: enclosure by construction.
#include <sca/collision/capsule_fit.hpp>
#include <sca/collision/segment_distance.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>

namespace sca::collision {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kMorePieces = 0.8;  // a fit with more fine pieces must have at most this share of the union volume
}

double Capsule::volume() const {
  const double L = (p1 - p0).norm();
  return kPi * radius * radius * L + 4.0 / 3.0 * kPi * radius * radius * radius;
}

double segmentDistance(const Capsule& c, const Vec3& x) { return (x - closestPointOnSegment(x, c.p0, c.p1)).norm(); }

bool contains(const Capsule& c, const Vec3& x, double tol) { return segmentDistance(c, x) <= c.radius + tol; }

double radiusToEnclose(const Capsule& c, const Capsule& b) {
  return std::max({c.radius, segmentDistance(c, b.p0) + b.radius, segmentDistance(c, b.p1) + b.radius});
}

bool contains(const Capsule& a, const Capsule& b, double tol) { return radiusToEnclose(a, b) <= a.radius + tol; }

namespace {

/// A few points on the surface of each required capsule for the optimiser
/// (the exact enclosure of the capsule is restored afterwards).
void sampleCapsule(const Capsule& c, std::vector<Vec3>& out) {
  static const std::array<Vec3, 14> dirs = [] {
    std::array<Vec3, 14> d{};
    int k = 0;
    for (int a = 0; a < 3; ++a)
      for (int s : {-1, 1}) {
        Vec3 v = Vec3::Zero();
        v[a] = s;
        d[static_cast<std::size_t>(k++)] = v;
      }
    for (int sx : {-1, 1})
      for (int sy : {-1, 1})
        for (int sz : {-1, 1}) d[static_cast<std::size_t>(k++)] = Vec3(sx, sy, sz).normalized();
    return d;
  }();
  for (const Vec3& d : dirs) {
    out.push_back(c.p0 + c.radius * d);
    if (c.p1 != c.p0) out.push_back(c.p1 + c.radius * d);
  }
}

/// The optimiser's point set: extreme points along 98 directions (they carry
/// the enclosure) plus a random subsample (it carries the shape).
std::vector<Vec3> fitSample(const FitInput& in, int max_points, std::uint64_t seed) {
  std::vector<Vec3> all = in.points;
  for (const Capsule& c : in.capsules) sampleCapsule(c, all);
  if (static_cast<int>(all.size()) <= max_points) return all;
  std::vector<Vec3> out;
  std::vector<char> taken(all.size(), 0);
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j)
      for (int k = -2; k <= 2; ++k) {
        if (std::max({std::abs(i), std::abs(j), std::abs(k)}) != 2) continue;  // 98 directions on a cube shell
        const Vec3 d = Vec3(i, j, k).normalized();
        std::size_t best = 0;
        double best_v = -std::numeric_limits<double>::infinity();
        for (std::size_t n = 0; n < all.size(); ++n) {
          const double v = d.dot(all[n]);
          if (v > best_v) best_v = v, best = n;
        }
        if (!taken[best]) taken[best] = 1, out.push_back(all[best]);
      }
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, all.size() - 1);
  while (static_cast<int>(out.size()) < max_points) {
    const std::size_t n = pick(rng);
    if (!taken[n]) taken[n] = 1, out.push_back(all[n]);
  }
  return out;
}

struct Line {
  Vec3 o, d;  // point, unit direction
};

/// Shortest enclosing segment on a line for radius >= r (step 2 above).
Capsule capsuleOnLine(const std::vector<Vec3>& pts, const Line& line, double r) {
  double rho_max2 = 0.0;
  for (const Vec3& p : pts) {
    const Vec3 w = p - line.o;
    const double t = w.dot(line.d);
    rho_max2 = std::max(rho_max2, w.squaredNorm() - t * t);
  }
  const double R = std::max(r, std::sqrt(rho_max2));
  double t0 = std::numeric_limits<double>::infinity(), t1 = -t0;
  for (const Vec3& p : pts) {
    const Vec3 w = p - line.o;
    const double t = w.dot(line.d);
    const double h = std::sqrt(std::max(0.0, R * R - (w.squaredNorm() - t * t)));
    t0 = std::min(t0, t + h);
    t1 = std::max(t1, t - h);
  }
  Capsule c;
  c.radius = R;
  if (t0 >= t1) {  // a sphere fits: any centre in [t1, t0]
    c.p0 = c.p1 = line.o + 0.5 * (t0 + t1) * line.d;
  } else {
    c.p0 = line.o + t0 * line.d;
    c.p1 = line.o + t1 * line.d;
  }
  return c;
}

/// Plain Nelder-Mead (reflection 1, expansion 2, contraction 0.5, shrink 0.5).
template <int N, class F>
Eigen::Matrix<double, N, 1> nelderMead(F&& f, Eigen::Matrix<double, N, 1> x0, const Eigen::Matrix<double, N, 1>& step,
                                       int max_iter) {
  using V = Eigen::Matrix<double, N, 1>;
  std::array<V, N + 1> x;
  std::array<double, N + 1> fx;
  x[0] = x0;
  for (int i = 0; i < N; ++i) {
    x[static_cast<std::size_t>(i + 1)] = x0;
    x[static_cast<std::size_t>(i + 1)][i] += step[i];
  }
  for (std::size_t i = 0; i <= N; ++i) fx[i] = f(x[i]);
  for (int it = 0; it < max_iter; ++it) {
    std::array<std::size_t, N + 1> idx;
    for (std::size_t i = 0; i <= N; ++i) idx[i] = i;
    std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return fx[a] < fx[b]; });
    const std::size_t best = idx[0], worst = idx[N], second = idx[N - 1];
    if (fx[worst] - fx[best] <= 1e-10 * std::max(1e-12, std::abs(fx[best]))) break;
    V centroid = V::Zero();
    for (std::size_t i = 0; i < N; ++i) centroid += x[idx[i]];
    centroid /= N;
    const V xr = centroid + (centroid - x[worst]);
    const double fr = f(xr);
    if (fr < fx[best]) {
      const V xe = centroid + 2.0 * (centroid - x[worst]);
      const double fe = f(xe);
      if (fe < fr) x[worst] = xe, fx[worst] = fe;
      else x[worst] = xr, fx[worst] = fr;
    } else if (fr < fx[second]) {
      x[worst] = xr, fx[worst] = fr;
    } else {
      const V xc = centroid + 0.5 * (x[worst] - centroid);
      const double fc = f(xc);
      if (fc < fx[worst]) {
        x[worst] = xc, fx[worst] = fc;
      } else {
        for (std::size_t i = 0; i <= N; ++i) {
          if (i == best) continue;
          x[i] = x[best] + 0.5 * (x[i] - x[best]);
          fx[i] = f(x[i]);
        }
      }
    }
  }
  std::size_t best = 0;
  for (std::size_t i = 1; i <= N; ++i)
    if (fx[i] < fx[best]) best = i;
  return x[best];
}

/// Exact radius over every input (step 4).
void encloseAll(Capsule& c, const FitInput& in) {
  double r2 = 0.0;
  for (const Vec3& p : in.points) r2 = std::max(r2, (p - closestPointOnSegment(p, c.p0, c.p1)).squaredNorm());
  c.radius = std::sqrt(r2);
  for (const Capsule& b : in.capsules) c.radius = radiusToEnclose(c, b);
}

}  // namespace

Capsule fitCapsule(const FitInput& in, const FitOptions& options) {
  Capsule best;
  if (in.empty()) return best;
  if (in.points.empty() && in.capsules.size() == 1) return in.capsules[0];  // a URDF primitive maps exactly
  const std::vector<Vec3> pts = fitSample(in, std::max(16, options.max_fit_points), options.seed);
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Vec3& p : pts) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Matrix3d E = eig.eigenvectors();  // columns, ascending eigenvalues
  double extent = 0.0;
  for (const Vec3& p : pts) extent = std::max(extent, (p - mean).norm());
  if (extent <= 0.0) {  // all points coincide
    best.p0 = best.p1 = mean;
    encloseAll(best, in);
    return best;
  }

  double best_volume = std::numeric_limits<double>::infinity();
  for (int axis = 2; axis >= 0; --axis) {  // the principal axis first
    const Vec3 e = E.col(axis), u = E.col((axis + 1) % 3), v = E.col((axis + 2) % 3);
    using V5 = Eigen::Matrix<double, 5, 1>;
    auto shape = [&](const V5& x) {
      Line line{mean + x[2] * u + x[3] * v, (e + x[0] * u + x[1] * v).normalized()};
      return capsuleOnLine(pts, line, std::abs(x[4]));
    };
    auto volume = [&](const V5& x) { return shape(x).volume(); };
    const double r0 = capsuleOnLine(pts, Line{mean, e}, 0.0).radius;
    for (double scale : {1.0}) {
      V5 x0;
      x0 << 0, 0, 0, 0, r0 * scale;
      V5 step;
      step << 0.25, 0.25, 0.1 * extent, 0.1 * extent, 0.2 * r0 + 1e-3 * extent;
      V5 x = nelderMead<5>(volume, x0, step, 300);
      x = nelderMead<5>(volume, x, 0.2 * step, 150);  // restart: Nelder-Mead stalls on kinks
      Capsule c = shape(x);
      encloseAll(c, in);
      const double vol = c.volume();
      if (vol < best_volume) best_volume = vol, best = c;
    }
  }
  return best;
}

double unionVolume(const std::vector<Capsule>& caps, std::uint64_t seed, int samples) {
  if (caps.empty()) return 0.0;
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Capsule& c : caps) {
    const Vec3 r = Vec3::Constant(c.radius);
    lo = lo.cwiseMin(c.p0.cwiseMin(c.p1) - r);
    hi = hi.cwiseMax(c.p0.cwiseMax(c.p1) + r);
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = std::max(1, samples);
  int inside = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3 x(lo.x() + u(rng) * (hi.x() - lo.x()), lo.y() + u(rng) * (hi.y() - lo.y()),
                 lo.z() + u(rng) * (hi.z() - lo.z()));
    for (const Capsule& c : caps)
      if (contains(c, x, 0.0)) {
        ++inside;
        break;
      }
  }
  return (hi - lo).prod() * inside / n;
}

namespace {

/// k clusters of the input (points by nearest centre after Lloyd iterations
/// seeded along the coarse axis; capsules by their midpoint).
std::vector<FitInput> cluster(const FitInput& in, const Capsule& coarse, int k, const FitOptions& options) {
  Vec3 d = coarse.p1 - coarse.p0;
  const double L = d.norm();
  std::vector<Vec3> centres;
  std::vector<Vec3> sample = fitSample(in, std::max(16, options.max_fit_points), options.seed + 17);
  if (L > 0) {
    d /= L;
    double tmin = std::numeric_limits<double>::infinity(), tmax = -tmin;
    for (const Vec3& p : sample) tmin = std::min(tmin, d.dot(p - coarse.p0)), tmax = std::max(tmax, d.dot(p - coarse.p0));
    for (int i = 0; i < k; ++i) centres.push_back(coarse.p0 + (tmin + (i + 0.5) * (tmax - tmin) / k) * d);
  } else {
    for (int i = 0; i < k; ++i) centres.push_back(sample[static_cast<std::size_t>(i) * sample.size() / static_cast<std::size_t>(k)]);
  }
  auto nearest = [&](const Vec3& p) {
    std::size_t b = 0;
    for (std::size_t c = 1; c < centres.size(); ++c)
      if ((p - centres[c]).squaredNorm() < (p - centres[b]).squaredNorm()) b = c;
    return b;
  };
  for (int it = 0; it < 15; ++it) {
    std::vector<Vec3> sum(centres.size(), Vec3::Zero());
    std::vector<int> count(centres.size(), 0);
    for (const Vec3& p : sample) {
      const std::size_t c = nearest(p);
      sum[c] += p;
      ++count[c];
    }
    for (std::size_t c = 0; c < centres.size(); ++c)
      if (count[c] > 0) centres[c] = sum[c] / count[c];
  }
  std::vector<FitInput> parts(centres.size());
  for (const Vec3& p : in.points) parts[nearest(p)].points.push_back(p);
  for (const Capsule& c : in.capsules) parts[nearest(0.5 * (c.p0 + c.p1))].capsules.push_back(c);
  parts.erase(std::remove_if(parts.begin(), parts.end(), [](const FitInput& f) { return f.empty(); }), parts.end());
  return parts;
}

}  // namespace

double coverTriangle(std::vector<Capsule>& pieces, const Vec3& a, const Vec3& b, const Vec3& c, int depth) {
  if (pieces.empty()) return 0.0;
  // Containment with a tolerance of 0: a corner on the surface of a piece counts.
  for (const Capsule& f : pieces)
    if (contains(f, a, 0.0) && contains(f, b, 0.0) && contains(f, c, 0.0)) return 0.0;
  if (depth > 0) {
    const Vec3 ab = 0.5 * (a + b), bc = 0.5 * (b + c), ca = 0.5 * (c + a);
    return std::max({coverTriangle(pieces, a, ab, ca, depth - 1), coverTriangle(pieces, ab, b, bc, depth - 1),
                     coverTriangle(pieces, ca, bc, c, depth - 1), coverTriangle(pieces, ab, bc, ca, depth - 1)});
  }
  std::size_t best = 0;
  double best_r = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const double r = std::max({segmentDistance(pieces[i], a), segmentDistance(pieces[i], b), segmentDistance(pieces[i], c)});
    if (r - pieces[i].radius < best_r - pieces[best].radius || i == 0) best = i, best_r = r;
  }
  const double grow = std::max(0.0, best_r - pieces[best].radius);
  pieces[best].radius = std::max(pieces[best].radius, best_r);
  return grow;
}

LayerFit fitLayers(const FitInput& in, const FitOptions& options) {
  LayerFit out;
  out.coarse = fitCapsule(in, options);
  const int K = std::max(1, options.max_fine);
  if (in.points.empty() && static_cast<int>(in.capsules.size()) <= K) {
    out.fine = in.capsules;  // URDF primitives map exactly
  } else {
    // Objective: the fine layer's union volume. The fine layer is the
    // geometry the avoidance acts on (its closest points, its zones), the
    // coarse one only tells which pairs to refine, so the fine layer is not
    // traded for a smaller coarse capsule (which grows afterwards to enclose
    // the pieces). More pieces only when kMorePieces tighter: each piece
    // more is a seam where the closest point jumps between primitives.
    // Measured against the objective with the coarse volume, once grown,
    // added to the cost (and 5 %), 1,000 targets, seed 1: PR2's shoulder
    // (a 0.35 m housing) stayed one capsule of 0.21 m radius, 2.1 times its
    // hull, and held the elbow off arm-down postures: PR2 1,898 -> 1,964 of
    // 2,000 reached; Baxter 1,970 -> 1,963, dexmate_vega 1,849 -> 1,848,
    // H1, iCub and G1 unchanged (with 5 %: PR2 1,970, dexmate_vega 1,841,
    // its smooth arm links cut into 2-4 pieces).
    auto cost = [&](const std::vector<Capsule>& fine) { return unionVolume(fine, options.seed); };
    std::vector<Capsule> best{out.coarse};
    double best_cost = cost(best);
    for (int k = 2; k <= K; ++k) {
      std::vector<Capsule> fine;
      for (const FitInput& part : cluster(in, out.coarse, k, options)) fine.push_back(fitCapsule(part, options));
      const double c = cost(fine);
      if (c < kMorePieces * best_cost) best_cost = c, best = fine;
    }
    out.fine = best;
  }
  for (const auto& t : in.triangles) coverTriangle(out.fine, t[0], t[1], t[2]);
  // The coarse capsule must enclose the fine ones: refit it to the points
  // plus the fine capsules (exact enclosure of each) and keep the smaller of
  // that and the first coarse capsule grown to enclose them.
  Capsule grown = out.coarse;
  for (const Capsule& f : out.fine) grown.radius = radiusToEnclose(grown, f);
  FitInput with_fine = in;
  with_fine.capsules.insert(with_fine.capsules.end(), out.fine.begin(), out.fine.end());
  Capsule refit = fitCapsule(with_fine, options);
  for (const Capsule& f : out.fine) refit.radius = radiusToEnclose(refit, f);  // no-op unless rounding
  out.coarse = refit.volume() < grown.volume() ? refit : grown;
  return out;
}

// ---- convex hull volume: outer polytope of support planes, Monte-Carlo volume ----
//
// V(hull) <= V({x : d_k . x <= max_i d_k . p_i, k = 1..D}) for any directions
// d_k; with D = 400 near-uniform directions (Fibonacci sphere) the polytope
// exceeds the hull by about 1 % for round shapes. Its volume is estimated with
// a fixed-seed Monte-Carlo count in the bounding box (+-1 % at 40000 samples).
// Chosen over an exact incremental hull because CAD meshes (thousands of
// near-coplanar sliver triangles) break a floating-point hull, while this
// bound cannot fail; the capsule/hull ratios it gives are slightly low.
double convexHullVolume(const std::vector<Vec3>& pts) {
  if (pts.size() < 4) return 0.0;
  Vec3 lo = pts[0], hi = pts[0];
  for (const Vec3& p : pts) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Vec3 ext = hi - lo;
  if (ext.minCoeff() <= 1e-12 * std::max(1e-300, ext.maxCoeff())) return 0.0;  // flat
  const int D = 400;
  std::vector<Vec3> dirs;
  std::vector<double> h;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < D; ++k) {
    const double z = 1.0 - (k + 0.5) * 2.0 / D, r = std::sqrt(1.0 - z * z);
    dirs.emplace_back(r * std::cos(golden * k), r * std::sin(golden * k), z);
  }
  for (int a = 0; a < 3; ++a) dirs.push_back(Vec3::Unit(a)), dirs.push_back(-Vec3::Unit(a));
  h.assign(dirs.size(), -std::numeric_limits<double>::infinity());
  for (const Vec3& p : pts)
    for (std::size_t k = 0; k < dirs.size(); ++k) h[k] = std::max(h[k], dirs[k].dot(p));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = 40000;
  int inside = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3 x(lo.x() + u(rng) * ext.x(), lo.y() + u(rng) * ext.y(), lo.z() + u(rng) * ext.z());
    bool in = true;
    for (std::size_t k = 0; k < dirs.size() && in; ++k) in = dirs[k].dot(x) <= h[k];
    inside += in;
  }
  return ext.prod() * inside / n;
}

}  // namespace sca::collision
