#pragma once
// Independent oracles for segment-segment closest points, written separately
// from sca/collision/segment_distance.hpp:
//  - activeSetOracle: enumerates the KKT active sets of min |P(s)-Q(t)|^2 on
//    [0,1]^2 (both free, one fixed at 0 or 1 with the other free, the four
//    corners) in long double, keeps the best feasible candidate;
//  - goldenOracle: golden-section search over s of g(s) = min_t f(s,t) (g is
//    convex; the inner minimum is a clamped projection), in double.
#include <Eigen/Core>

#include <algorithm>
#include <cmath>

namespace sca::collision::test {

using V3 = Eigen::Vector3d;
using L3 = Eigen::Matrix<long double, 3, 1>;

struct OracleResult {
  long double dist = 0;
  long double s = 0, t = 0;
};

inline OracleResult activeSetOracle(const V3& p0d, const V3& p1d, const V3& q0d, const V3& q1d) {
  const L3 p0 = p0d.cast<long double>(), q0 = q0d.cast<long double>();
  const L3 u = (p1d.cast<long double>() - p0), v = (q1d.cast<long double>() - q0);
  const L3 w = p0 - q0;
  const long double uu = u.dot(u), vv = v.dot(v), uv = u.dot(v), uw = u.dot(w), vw = v.dot(w);
  OracleResult best;
  best.dist = INFINITY;
  auto eval = [&](long double s, long double t) {
    if (!(s >= 0 && s <= 1 && t >= 0 && t <= 1)) return;
    const L3 d = w + s * u - t * v;
    const long double dist = std::sqrt(d.dot(d));
    if (dist < best.dist) best = {dist, s, t};
  };
  // corners
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) eval(i, j);
  // s fixed, t free: d/dt |w + s u - t v|^2 = 0 -> t = (vw + s uv) / vv
  if (vv > 0)
    for (int i = 0; i < 2; ++i) eval(i, (vw + i * uv) / vv);
  // t fixed, s free: s = (t uv - uw) / uu
  if (uu > 0)
    for (int j = 0; j < 2; ++j) eval((j * uv - uw) / uu, j);
  // both free: [uu -uv; uv -vv] [s t] = [-uw; -vw]
  const long double det = uu * vv - uv * uv;
  if (det > 0) {
    const long double s = (uv * vw - vv * uw) / det;
    const long double t = (uu * vw - uv * uw) / det;
    eval(s, t);
  }
  return best;
}

inline double goldenOracle(const V3& p0, const V3& p1, const V3& q0, const V3& q1) {
  const V3 u = p1 - p0, v = q1 - q0;
  const double vv = v.squaredNorm();
  auto g = [&](double s) {
    const V3 x = p0 + s * u;
    double t = vv > 0 ? std::clamp(v.dot(x - q0) / vv, 0.0, 1.0) : 0.0;
    return (x - q0 - t * v).norm();
  };
  // dense sampling, then golden section around the best sample
  const int n = 64;
  int bi = 0;
  double bv = g(0);
  for (int i = 1; i <= n; ++i) {
    const double val = g(double(i) / n);
    if (val < bv) bv = val, bi = i;
  }
  double lo = std::max(0.0, double(bi - 1) / n), hi = std::min(1.0, double(bi + 1) / n);
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - r * (hi - lo), x2 = lo + r * (hi - lo);
  double f1 = g(x1), f2 = g(x2);
  for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
    if (f1 < f2) {
      hi = x2, x2 = x1, f2 = f1, x1 = hi - r * (hi - lo), f1 = g(x1);
    } else {
      lo = x1, x1 = x2, f1 = f2, x2 = lo + r * (hi - lo), f2 = g(x2);
    }
  }
  return std::min({bv, f1, f2, g(lo), g(hi)});
}

}  // namespace sca::collision::test
