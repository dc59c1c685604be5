#pragma once
// Closest points between segments and the signed distance of sphere-swept
// lines (paper, section II: "closest points and distances ... between SSLs or
// spheres"). Header-inline: this is the hot path of every distance query.
//
// Segment-segment: the squared distance f(s,t) = |P(s) - Q(t)|^2 is a convex
// quadratic on [0,1]^2. We take s from the interior stationary point in the
// cross-product form (rounding error ~ 1/sin(angle), where Cramer's rule
// cancels like 1/sin^2), clamp it, take the t optimal for that s (the foot
// point on Q), clamp it, and if t was clamped take the s optimal for that t.
// For a convex f this sequence is the exact constrained minimiser (the
// minimum over s in [0,1] with t free is the clamped stationary s; if its
// optimal t lies outside [0,1], convexity of min_s f(s,t) in t puts the
// minimum on the nearer edge t in {0,1}). Every step after the first is a
// foot-point computation with real points, so an ill-conditioned interior s
// (near-parallel axes) only moves along the flat valley of f: the distance
// stays exact to rounding. Parallel and zero-length segments take the middle
// of the overlap (symmetric under swapping the segments).
//
// Hot path layout: a Segment carries its direction, squared length and the
// reciprocal of the squared length, so a pair costs one division (1/|n|^2),
// and the clamps are selects, not branches.
#include <sca/collision/capsule_lanes.hpp>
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

/// A segment p0 + s d, s in [0,1], with dd = d.d and inv_dd = 1/dd (0 for a point).
struct Segment {
  Vec3 p0 = Vec3::Zero();
  Vec3 d = Vec3::Zero();
  double dd = 0.0;
  double inv_dd = 0.0;
};

inline Segment makeSegment(const Vec3& p0, const Vec3& p1) noexcept {
  Segment g;
  g.p0 = p0;
  g.d = p1 - p0;
  g.dd = g.d.squaredNorm();
  g.inv_dd = g.dd > 0.0 ? 1.0 / g.dd : 0.0;
  return g;
}

/// The pair routines are inlined into the query loops even where GCC's size
/// heuristics would call them (measured: ~20% fewer instructions per pair).
#if defined(__GNUC__) || defined(__clang__)
#define SCA_HOT_INLINE inline __attribute__((always_inline))
#define SCA_COLD_INLINE inline __attribute__((noinline))
#else
#define SCA_HOT_INLINE inline
#define SCA_COLD_INLINE inline
#endif

namespace detail {

inline double clamp01(double x) noexcept { return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x); }

/// Parameter of the point on segment a + t d (t in [0,1]) closest to x; dd = d.d.
inline double pointSegmentParam(const Vec3& x, const Vec3& a, const Vec3& d, double dd) noexcept {
  return dd > 0.0 ? clamp01(d.dot(x - a) / dd) : 0.0;
}

using lanes::kParallelSin2;
using lanes::kTouchDistance;

}  // namespace detail

namespace lanes {
/// One lane: plain doubles, with the operand order of the SIMD lanes.
template <>
struct LaneOps<double> {
  using Mask = bool;
  static double splat(double x) noexcept { return x; }
  static double neg(double x) noexcept { return -x; }
  static double min(double a, double b) noexcept { return a < b ? a : b; }
  static double max(double a, double b) noexcept { return a > b ? a : b; }
  static double sqrt(double x) noexcept { return std::sqrt(x); }
  static bool lt(double a, double b) noexcept { return a < b; }
  static bool le(double a, double b) noexcept { return a <= b; }
  static bool ge(double a, double b) noexcept { return a >= b; }
  static bool eq(double a, double b) noexcept { return a == b; }
  static bool ne(double a, double b) noexcept { return a != b; }
  static bool gt(double a, double b) noexcept { return a > b; }
  static double select(bool m, double a, double b) noexcept { return m ? a : b; }
  static bool land(bool a, bool b) noexcept { return a && b; }
  static bool lor(bool a, bool b) noexcept { return a || b; }
  static bool lnot(bool a) noexcept { return !a; }
};
}  // namespace lanes

/// Closest point on segment [a0, a1] to x.
inline Vec3 closestPointOnSegment(const Vec3& x, const Vec3& a0, const Vec3& a1) noexcept {
  const Vec3 d = a1 - a0;
  return a0 + detail::pointSegmentParam(x, a0, d, d.squaredNorm()) * d;
}

/// Closest points between segments P and Q (precomputed form); exact in every
/// degenerate case (zero length, parallel, collinear, crossing, touching).
/// Parallel overlapping segments answer in the middle of the overlap, which is
/// symmetric under swapping the two segments.
SCA_HOT_INLINE SegmentClosest closestSegmentSegment(const Segment& P, const Segment& Q) noexcept {
  using detail::clamp01;
  const Vec3& d1 = P.d;
  const Vec3& d2 = Q.d;
  const Vec3 r = P.p0 - Q.p0;
  const double a = P.dd, c = Q.dd;
  SegmentClosest out;

  // Point against point / segment: a single point-to-segment problem.
  if (a == 0.0 || c == 0.0) {
    if (a == 0.0) {
      out.s = 0.0;
      out.t = clamp01(d2.dot(r) * Q.inv_dd);  // foot of p0 on Q (inv_dd == 0 for a point)
    } else {
      out.t = 0.0;
      out.s = clamp01(-d1.dot(r) * P.inv_dd);  // foot of q0 on P
    }
    out.c_p = P.p0 + out.s * d1;
    out.c_q = Q.p0 + out.t * d2;
    out.dist2 = (out.c_p - out.c_q).squaredNorm();
    return out;
  }

  const double b = d1.dot(d2);
  const double e = d2.dot(r);
  const double f = d1.dot(r);
  // det = a c - b^2 = |d1 x d2|^2, from the cross product: no cancellation.
  const Vec3 n = d1.cross(d2);
  const double det = n.squaredNorm();
  double s;
  if (det <= detail::kParallelSin2 * (a * c)) {
    // Parallel: project q0, q1 onto P's line; if they overlap P, take the middle of the
    // overlap on P and its foot point on Q.
    const double sq0 = -f * P.inv_dd;
    const double sq1 = (b - f) * P.inv_dd;
    const double lo = std::fmax(0.0, std::fmin(sq0, sq1));
    const double hi = std::fmin(1.0, std::fmax(sq0, sq1));
    if (lo <= hi) {
      out.s = 0.5 * (lo + hi);
      out.c_p = P.p0 + out.s * d1;
      out.t = clamp01(d2.dot(out.c_p - Q.p0) * Q.inv_dd);
      out.c_q = Q.p0 + out.t * d2;
      out.dist2 = (out.c_p - out.c_q).squaredNorm();
      return out;
    }
    // Disjoint: every s is optimal for a free t; the end of P nearest to Q.
    s = clamp01(sq0);
  } else {
    // Interior stationary point of f(s,t): the solution of
    // [a -b; b -c] [s; t] = [-f; -e] in the cross-product form
    // s = ((q0 - p0) x d2).n / |n|^2 (the only division of the pair). The
    // reciprocal of det is formed first: its division then runs while the
    // numerator is still being computed, instead of after it.
    const double inv_det = 1.0 / det;
    s = clamp01((-r).cross(d2).dot(n) * inv_det);
  }
  // t optimal for s: d/dt f = 0 -> t = (b s + e) / c, clamped; if clamped,
  // s optimal for that t: d/ds f = 0 -> s = (b t - f) / a, clamped (selects).
  const double t_free = (b * s + e) * Q.inv_dd;
  const double t = clamp01(t_free);
  const double s_t = clamp01((b * t - f) * P.inv_dd);
  out.s = t_free != t ? s_t : s;
  out.t = t;
  out.c_p = P.p0 + out.s * d1;
  out.c_q = Q.p0 + out.t * d2;
  out.dist2 = (out.c_p - out.c_q).squaredNorm();
  return out;
}

/// Closest points between segments [p0, p1] and [q0, q1].
inline SegmentClosest closestSegmentSegment(const Vec3& p0, const Vec3& p1, const Vec3& q0,
                                            const Vec3& q1) noexcept {
  return closestSegmentSegment(makeSegment(p0, p1), makeSegment(q0, q1));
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
/// This form has a branch for every case; capsuleDistance() below is the fast
/// form and calls it only for the parallel and touching cases.
SCA_COLD_INLINE double capsuleDistanceExact(const Segment& A, double r_a, const Segment& B, double r_b, Vec3& p_a, Vec3& p_b,
                              Vec3& n) noexcept {
  const SegmentClosest sc = closestSegmentSegment(A, B);
  // 1/axis = axis / dist2: the square root and the division both start from
  // dist2 and run side by side, instead of the division waiting for the root.
  const double axis = std::sqrt(sc.dist2);
  const double inv_dist2 = sc.dist2 > 0.0 ? 1.0 / sc.dist2 : 0.0;
  if (axis > detail::kTouchDistance) {
    n = (sc.c_q - sc.c_p) * (axis * inv_dist2);
  } else {
    const Vec3& d1 = A.d;
    const Vec3& d2 = B.d;
    const Vec3 cr = d1.cross(d2);
    const double cr2 = cr.squaredNorm();
    if (cr2 > detail::kParallelSin2 * A.dd * B.dd && cr2 > 0.0) {
      n = cr / std::sqrt(cr2);
      const Vec3 w = (2.0 * B.p0 + d2) - (2.0 * A.p0 + d1);  // 2 x (centre b - centre a)
      if (n.dot(w) < 0.0) n = -n;
    } else if (A.dd > 0.0) {
      n = anyPerpendicular(d1);
    } else if (B.dd > 0.0) {
      n = anyPerpendicular(d2);
    } else {
      n = Vec3::UnitX();
    }
  }
  p_a = sc.c_p + r_a * n;
  p_b = sc.c_q - r_b * n;
  return axis - r_a - r_b;
}

namespace lanes {
/// capsuleLanes for one pair, with a branch for a sphere where the lanes
/// compute the general formulas and select: the same bits. With A a point
/// (aa = 0) the lanes' b = d1.d2 and f = d1.r are signed zeros, so s = +0 and
/// t = clamp01((b s + e) / c) = clamp01(e / c) (b s + e differs from e at
/// most in the sign of a zero, which the clamp turns into +0). With B a point
/// (A not), t = +0 and s = clamp01(-f / a). A point is never flagged parallel
/// (that needs two non-zero lengths), so det does not matter.
SCA_HOT_INLINE bool capsuleOneLane(const CapsuleIn<double>& in, CapsuleOut<double>& out) noexcept {
  using L = LaneOps<double>;
  if (in.aa != 0.0 && in.bb != 0.0) return capsuleLanes<double, L>(in, out);
  const auto clamp01 = [](double x) { return L::max(L::min(x, 1.0), 0.0); };
  const double rx = in.ax - in.bx, ry = in.ay - in.by, rz = in.az - in.bz;
  double s = 0.0, t = 0.0;
  if (in.aa == 0.0) {
    t = clamp01((in.dbx * rx + in.dby * ry + in.dbz * rz) * in.inv_bb);  // e / c
  } else {
    s = clamp01(L::neg(in.dax * rx + in.day * ry + in.daz * rz) * in.inv_aa);  // -f / a
  }
  return capsuleLanesFinish<double, L>(in, s, t, 0.0, out);
}
}  // namespace lanes

/// The same result: the lane kernel (capsule_lanes.hpp) with one lane, and the
/// branches of capsuleDistanceExact only for the parallel and touching cases it
/// flags. Bit-identical to capsuleBatch() at every SIMD width.
SCA_HOT_INLINE double capsuleDistance(const Segment& A, double r_a, const Segment& B, double r_b, Vec3& p_a, Vec3& p_b,
                                      Vec3& n) noexcept {
  const lanes::CapsuleIn<double> in{A.p0.x(), A.p0.y(), A.p0.z(), A.d.x(), A.d.y(), A.d.z(), A.dd, A.inv_dd, r_a,
                                    B.p0.x(), B.p0.y(), B.p0.z(), B.d.x(), B.d.y(), B.d.z(), B.dd, B.inv_dd, r_b};
  lanes::CapsuleOut<double> out;
  if (lanes::capsuleOneLane(in, out)) return capsuleDistanceExact(A, r_a, B, r_b, p_a, p_b, n);
  p_a = Vec3(out.pax, out.pay, out.paz);
  p_b = Vec3(out.pbx, out.pby, out.pbz);
  n = Vec3(out.nx, out.ny, out.nz);
  return out.dist;
}

inline double capsuleDistance(const Vec3& a0, const Vec3& a1, double r_a, const Vec3& b0,
                              const Vec3& b1, double r_b, Vec3& p_a, Vec3& p_b,
                              Vec3& n) noexcept {
  return capsuleDistance(makeSegment(a0, a1), r_a, makeSegment(b0, b1), r_b, p_a, p_b, n);
}

/// Same for posed primitives.
inline double capsuleDistance(const WorldPrimitive& a, const WorldPrimitive& b, Vec3& p_a,
                              Vec3& p_b, Vec3& n) noexcept {
  return capsuleDistance(a.p0_W, a.p1_W, a.radius, b.p0_W, b.p1_W, b.radius, p_a, p_b, n);
}

}  // namespace sca::collision
