#pragma once
// Closest points between segments and the signed distance of sphere-swept
// lines (paper, section II: "closest points and distances ... between SSLs or
// spheres"). Header-inline: this is the hot path of every distance query.
//
// Segment-segment uses the candidate method rather than the textbook clamped
// method (Ericson 5.1.9): the squared distance f(s,t) = |P(s) - Q(t)|^2 is a
// convex quadratic on [0,1]^2, so its minimum is either the interior
// stationary point or lies on one of the four edges of the square, and each
// edge is a point-to-segment problem (an end point of one segment against the
// whole other one). We evaluate the candidates with real points and keep the
// best, so an ill-conditioned interior solve (near-parallel segments) can only
// cost distance along the flat valley of f, never produce a wrong answer.
#include <sca/collision/primitives.hpp>

#include <cmath>
#include <limits>

namespace sca::collision {

/// Closest points of two segments: c_p = p0 + s (p1 - p0), c_q = q0 + t (q1 - q0).
struct SegmentClosest {
  Vec3 c_p = Vec3::Zero();
  Vec3 c_q = Vec3::Zero();
  double s = 0.0;
  double t = 0.0;
  double dist2 = 0.0;  ///< |c_p - c_q|^2
};

namespace detail {

inline double clamp01(double x) noexcept { return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x); }

/// Parameter of the point on segment a + t d (t in [0,1]) closest to x; dd = d.d.
inline double pointSegmentParam(const Vec3& x, const Vec3& a, const Vec3& d, double dd) noexcept {
  return dd > 0.0 ? clamp01(d.dot(x - a) / dd) : 0.0;
}

/// Squared sine of the angle below which two segments count as parallel: the
/// distance varies by at most sin * length along an overlap, 1e-12 m per metre.
constexpr double kParallelSin2 = 1e-24;
/// Axis distance below which the axes count as touching: the normal cannot be
/// taken from the difference of the closest points [m].
constexpr double kTouchDistance = 1e-12;

}  // namespace detail

/// Closest point on segment [a0, a1] to x.
inline Vec3 closestPointOnSegment(const Vec3& x, const Vec3& a0, const Vec3& a1) noexcept {
  const Vec3 d = a1 - a0;
  return a0 + detail::pointSegmentParam(x, a0, d, d.squaredNorm()) * d;
}

/// Closest points between segments [p0, p1] and [q0, q1]; exact in every
/// degenerate case (zero length, parallel, collinear, crossing, touching).
/// Parallel overlapping segments answer in the middle of the overlap, which is
/// symmetric under swapping the two segments.
inline SegmentClosest closestSegmentSegment(const Vec3& p0, const Vec3& p1, const Vec3& q0,
                                            const Vec3& q1) noexcept {
  using detail::pointSegmentParam;
  const Vec3 d1 = p1 - p0;
  const Vec3 d2 = q1 - q0;
  const Vec3 r = p0 - q0;
  const double a = d1.squaredNorm();
  const double c = d2.squaredNorm();
  SegmentClosest out;

  // Point against point / segment: a single point-to-segment problem.
  if (a == 0.0 || c == 0.0) {
    if (a == 0.0) {
      out.s = 0.0;
      out.t = pointSegmentParam(p0, q0, d2, c);
    } else {
      out.t = 0.0;
      out.s = pointSegmentParam(q0, p0, d1, a);
    }
    out.c_p = p0 + out.s * d1;
    out.c_q = q0 + out.t * d2;
    out.dist2 = (out.c_p - out.c_q).squaredNorm();
    return out;
  }

  const double b = d1.dot(d2);
  const double f = d1.dot(r);
  // det = a c - b^2 = |d1 x d2|^2, computed from the cross product: no cancellation.
  const Vec3 n = d1.cross(d2);
  const double det = n.squaredNorm();
  const double ac = a * c;

  if (det <= detail::kParallelSin2 * ac) {
    // Parallel: project q0, q1 onto P's line; if they overlap P, take the
    // middle of the overlap on P and its foot point on Q.
    const double sq0 = -f / a;
    const double sq1 = (b - f) / a;
    const double lo = std::fmax(0.0, std::fmin(sq0, sq1));
    const double hi = std::fmin(1.0, std::fmax(sq0, sq1));
    if (lo <= hi) {
      out.s = 0.5 * (lo + hi);
      out.c_p = p0 + out.s * d1;
      out.t = pointSegmentParam(out.c_p, q0, d2, c);
      out.c_q = q0 + out.t * d2;
      out.dist2 = (out.c_p - out.c_q).squaredNorm();
      return out;
    }
  }

  // Five candidates, evaluated without branches (the choice is a select):
  // (0) the interior stationary point of f(s,t), the solution of
  //     [a -b; b -c] [s; t] = [-f; -e], in the cross-product form
  //     s = ((q0 - p0) x d2).n / |n|^2, t = ((q0 - p0) x d1).n / |n|^2, n = d1 x d2,
  //     whose rounding error grows like 1/sin(angle) where Cramer's rule
  //     (b e - c f) / det cancels catastrophically and grows like 1/sin^2;
  //     it counts only inside [0,1]^2 and when not parallel;
  // (1-4) the four edges of [0,1]^2, each a point-to-segment problem whose
  //     foot parameter reuses the dot products (e = d2.r, f = d1.r, b = d1.d2).
  using detail::clamp01;
  const double e = d2.dot(r);
  const double inv_a = 1.0 / a, inv_c = 1.0 / c;
  const bool parallel = det <= detail::kParallelSin2 * ac;
  const double inv_det = parallel ? 0.0 : 1.0 / det;
  const double si = (-r).cross(d2).dot(n) * inv_det;
  const double ti = (-r).cross(d1).dot(n) * inv_det;
  const bool inside = !parallel && si >= 0.0 && si <= 1.0 && ti >= 0.0 && ti <= 1.0;
  const double cs[5] = {si, 0.0, 1.0, clamp01(-f * inv_a), clamp01((b - f) * inv_a)};
  const double ct[5] = {ti, clamp01(e * inv_c), clamp01((e + b) * inv_c), 0.0, 1.0};
  double best2 = inside ? (r + si * d1 - ti * d2).squaredNorm() : std::numeric_limits<double>::infinity();
  int best = 0;
  for (int k = 1; k < 5; ++k) {
    const double d2n = (r + cs[k] * d1 - ct[k] * d2).squaredNorm();
    best = d2n < best2 ? k : best;
    best2 = d2n < best2 ? d2n : best2;
  }
  out.s = cs[best];
  out.t = ct[best];
  out.c_p = p0 + out.s * d1;
  out.c_q = q0 + out.t * d2;
  out.dist2 = (out.c_p - out.c_q).squaredNorm();
  return out;
}

/// A unit vector perpendicular to u (u != 0), chosen deterministically.
inline Vec3 anyPerpendicular(const Vec3& u) noexcept {
  const Vec3 a = u.cwiseAbs();
  Vec3 e = Vec3::UnitX();
  if (a.y() <= a.x() && a.y() <= a.z()) e = Vec3::UnitY();
  else if (a.z() <= a.x() && a.z() <= a.y()) e = Vec3::UnitZ();
  return u.cross(e).normalized();
}

/// Signed distance of two sphere-swept lines (a sphere is a zero-length one):
/// distance = |c_b - c_a| - r_a - r_b, where c_a, c_b are the closest points of
/// the axes. n_W is the unit normal from a to b; p_a = c_a + r_a n,
/// p_b = c_b - r_b n are the closest points on the surfaces (for penetration
/// they are the deepest points). Never a zero normal: touching or crossing
/// axes take the cross product of the directions, oriented from a's centre to
/// b's; collinear or point axes take a deterministic perpendicular.
inline double capsuleDistance(const Vec3& a0, const Vec3& a1, double r_a, const Vec3& b0,
                              const Vec3& b1, double r_b, Vec3& p_a, Vec3& p_b,
                              Vec3& n) noexcept {
  const SegmentClosest sc = closestSegmentSegment(a0, a1, b0, b1);
  const double axis = std::sqrt(sc.dist2);
  if (axis > detail::kTouchDistance) {
    n = (sc.c_q - sc.c_p) / axis;
  } else {
    const Vec3 d1 = a1 - a0;
    const Vec3 d2 = b1 - b0;
    const Vec3 cr = d1.cross(d2);
    const double cr2 = cr.squaredNorm();
    if (cr2 > detail::kParallelSin2 * d1.squaredNorm() * d2.squaredNorm() && cr2 > 0.0) {
      n = cr / std::sqrt(cr2);
      const Vec3 w = (b0 + b1) - (a0 + a1);  // 2 x (centre b - centre a)
      if (n.dot(w) < 0.0) n = -n;
    } else if (d1.squaredNorm() > 0.0) {
      n = anyPerpendicular(d1);
    } else if (d2.squaredNorm() > 0.0) {
      n = anyPerpendicular(d2);
    } else {
      n = Vec3::UnitX();
    }
  }
  p_a = sc.c_p + r_a * n;
  p_b = sc.c_q - r_b * n;
  return axis - r_a - r_b;
}

/// Same for posed primitives.
inline double capsuleDistance(const WorldPrimitive& a, const WorldPrimitive& b, Vec3& p_a,
                              Vec3& p_b, Vec3& n) noexcept {
  return capsuleDistance(a.p0_W, a.p1_W, a.radius, b.p0_W, b.p1_W, b.radius, p_a, p_b, n);
}

}  // namespace sca::collision
