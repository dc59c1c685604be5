#pragma once
// Test oracle, independent of the collision backends: the distance between two
// segments by minimising over a dense grid on one segment with an exact
// point-segment projection on the other, then refining by golden-section search.
// Slow but obviously right (the distance to a segment is convex along the other).
#include <Eigen/Core>

#include <algorithm>
#include <cmath>

namespace sca::test {

inline double pointSegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

inline double segmentDistance(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, const Eigen::Vector3d& b0,
                              const Eigen::Vector3d& b1) {
  // f(s) = dist(a(s), segment b) is convex in s: golden-section search is exact up to tolerance.
  auto f = [&](double s) { return pointSegmentDistance(a0 + s * (a1 - a0), b0, b1); };
  double lo = 0.0, hi = 1.0;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = f(x1), f2 = f(x2);
  for (int k = 0; k < 200 && hi - lo > 1e-12; ++k) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = f(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = f(x2);
    }
  }
  return std::min({f(0.0), f(1.0), f(0.5 * (lo + hi))});
}

}  // namespace sca::test
