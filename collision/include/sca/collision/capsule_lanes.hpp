#pragma once
// The capsule-capsule distance of segment_distance.hpp written once for any
// lane width: V is a double (one pair) or a SIMD register of doubles (4 or 8
// pairs side by side, collision/src/capsule_batch_*.cpp). Every lane performs
// the same IEEE-754 operations in the same order, without fused multiply-add,
// so a pair's result is bit-identical whichever width computed it: the answer
// of a query does not depend on the machine's vector unit.
//
// This header includes nothing and is the only code the SIMD translation
// units share with the rest of the library (they must not instantiate any
// inline function that other translation units also use: the linker could
// keep the AVX copy for all of them).
//
// The general case only: the lanes it cannot answer exactly are flagged and
// answered by the scalar routine with branches (capsuleDistanceExact):
//   - parallel axes of non-zero length (|d1 x d2|^2 <= 1e-24 |d1|^2 |d2|^2),
//     whose closest points are the middle of an overlap;
//   - touching or crossing axes (axis distance <= 1e-12 m), whose normal
//     cannot be taken from the closest points.
// A zero-length segment (a sphere) is general: its parameter is 0 and the
// other segment's foot point follows from the same formulas.

#if defined(__GNUC__) || defined(__clang__)
#define SCA_LANES_INLINE inline __attribute__((always_inline))
#else
#define SCA_LANES_INLINE inline
#endif

namespace sca::collision::lanes {

/// Squared sine of the angle below which two segments count as parallel: the
/// distance varies by at most sin * length along an overlap, 1e-12 m per metre.
constexpr double kParallelSin2 = 1e-24;
/// Axis distance below which the axes count as touching: the normal cannot be
/// taken from the difference of the closest points [m].
constexpr double kTouchDistance = 1e-12;

/// Per lane: segment A = a0 + s da (s in [0,1]), |da|^2 = aa and its
/// reciprocal (0 for a point), radius ra; the same for B.
template <class V>
struct CapsuleIn {
  V ax, ay, az, dax, day, daz, aa, inv_aa, ra;
  V bx, by, bz, dbx, dby, dbz, bb, inv_bb, rb;
};

/// Per lane: signed distance, closest surface points p_a, p_b and the unit
/// normal n from A to B.
template <class V>
struct CapsuleOut {
  V dist, pax, pay, paz, pbx, pby, pbz, nx, ny, nz;
};

/// Relative slack of the bounding-sphere cull: a pair is skipped only when its
/// squared centre distance clears the threshold by more than rounding, so the
/// cull never drops a pair the exact computation would keep.
constexpr double kCullSlack = 1.0 + 1e-12;

/// LaneOps<V> supplies, for the lane type V: Mask; splat(x); neg(x);
/// min(a, b) = a < b ? a : b and max(a, b) = a > b ? a : b (the operand order
/// of x86 MINPD/MAXPD); sqrt; comparisons lt, le, ge, eq, ne (unordered: true
/// for NaN), gt; select(m, a, b) = m ? a : b; mask and / or / not.
template <class V>
struct LaneOps;

template <class V, class L>
SCA_LANES_INLINE typename L::Mask capsuleLanesFinish(const CapsuleIn<V>& in, V s, V t, V det, CapsuleOut<V>& out) noexcept;

/// Computes `out` for every lane; returns the lanes (mask) that must be
/// recomputed by the exact scalar routine.
template <class V, class L = LaneOps<V>>
SCA_LANES_INLINE typename L::Mask capsuleLanes(const CapsuleIn<V>& in, CapsuleOut<V>& out) noexcept {
  const V zero = L::splat(0.0), one = L::splat(1.0);
  const auto clamp01 = [&](V x) { return L::max(L::min(x, one), zero); };
  const auto dot = [](V x0, V x1, V x2, V y0, V y1, V y2) { return x0 * y0 + x1 * y1 + x2 * y2; };

  // r = a0 - b0; the entries of the 2x2 system of f(s,t) = |P(s) - Q(t)|^2.
  const V rx = in.ax - in.bx, ry = in.ay - in.by, rz = in.az - in.bz;
  const V b = dot(in.dax, in.day, in.daz, in.dbx, in.dby, in.dbz);  // d1.d2
  const V e = dot(in.dbx, in.dby, in.dbz, rx, ry, rz);              // d2.r
  const V f = dot(in.dax, in.day, in.daz, rx, ry, rz);              // d1.r
  // n = d1 x d2, det = |n|^2 = a c - b^2 without cancellation.
  const V nx = in.day * in.dbz - in.daz * in.dby;
  const V ny = in.daz * in.dbx - in.dax * in.dbz;
  const V nz = in.dax * in.dby - in.day * in.dbx;
  const V det = dot(nx, ny, nz, nx, ny, nz);
  // Interior stationary point, cross-product form s = ((b0 - a0) x d2).n / |n|^2
  // (rounding ~ 1/sin of the angle, where Cramer's rule goes like 1/sin^2).
  const V qx = in.dby * rz - in.dbz * ry;  // d2 x r = (b0 - a0) x d2
  const V qy = in.dbz * rx - in.dbx * rz;
  const V qz = in.dbx * ry - in.dby * rx;
  const V s_interior = clamp01(dot(qx, qy, qz, nx, ny, nz) * (one / det));
  // A point A (aa = 0) has s = 0; a point B has t = 0 and s the foot of b0 on A.
  const V s_foot = clamp01(L::neg(f) * in.inv_aa);
  const V s0 = L::select(L::eq(in.aa, zero), zero, L::select(L::eq(in.bb, zero), s_foot, s_interior));
  // t optimal for s: t = (b s + e) / c, clamped; if clamped, s optimal for that
  // t: s = (b t - f) / a, clamped. For the convex f this is the constrained
  // minimiser (segment_distance.hpp argues it).
  const V t_free = (b * s0 + e) * in.inv_bb;
  const V t = clamp01(t_free);
  const V s_t = clamp01((b * t - f) * in.inv_aa);
  const V s = L::select(L::ne(t_free, t), s_t, s0);
  return capsuleLanesFinish<V, L>(in, s, t, det, out);
}

/// The end of capsuleLanes from the parameters s, t of the closest points:
/// points, normal, distance and the flags.
template <class V, class L>
SCA_LANES_INLINE typename L::Mask capsuleLanesFinish(const CapsuleIn<V>& in, V s, V t, V det, CapsuleOut<V>& out) noexcept {
  const V zero = L::splat(0.0), one = L::splat(1.0);
  const auto dot = [](V x0, V x1, V x2, V y0, V y1, V y2) { return x0 * y0 + x1 * y1 + x2 * y2; };
  // Closest points of the axes, and the normal w / |w| from A to B.
  const V cpx = in.ax + s * in.dax, cpy = in.ay + s * in.day, cpz = in.az + s * in.daz;
  const V cqx = in.bx + t * in.dbx, cqy = in.by + t * in.dby, cqz = in.bz + t * in.dbz;
  const V wx = cqx - cpx, wy = cqy - cpy, wz = cqz - cpz;
  const V dist2 = dot(wx, wy, wz, wx, wy, wz);
  const V axis = L::sqrt(dist2);
  // 1/|w| = |w| / |w|^2: the root and the division run side by side.
  const V k = axis * (one / dist2);
  out.nx = wx * k;
  out.ny = wy * k;
  out.nz = wz * k;
  // Surface points p_a = c_a + r_a n, p_b = c_b - r_b n; distance |w| - r_a - r_b.
  out.pax = cpx + in.ra * out.nx;
  out.pay = cpy + in.ra * out.ny;
  out.paz = cpz + in.ra * out.nz;
  out.pbx = cqx - in.rb * out.nx;
  out.pby = cqy - in.rb * out.ny;
  out.pbz = cqz - in.rb * out.nz;
  out.dist = axis - in.ra - in.rb;

  const auto parallel = L::land(L::le(det, L::splat(kParallelSin2) * (in.aa * in.bb)),
                                L::land(L::ne(in.aa, zero), L::ne(in.bb, zero)));
  const auto touching = L::lnot(L::gt(axis, L::splat(kTouchDistance)));  // NaN included
  return L::lor(parallel, touching);
}

/// The cull of a pair by its bounding spheres (centres a, b, radii ra, rb):
/// true when they are at least `threshold` apart, i.e. the lower bound
/// |c_b - c_a| - ra - rb of the distance is >= threshold, squared (no root);
/// reach <= 0 means every distance clears it.
template <class V, class L = LaneOps<V>>
SCA_LANES_INLINE typename L::Mask spheresFarApart(V ax, V ay, V az, V ra, V bx, V by, V bz, V rb, V threshold) noexcept {
  const V dx = bx - ax, dy = by - ay, dz = bz - az;
  const V reach = threshold + ra + rb;
  return L::lor(L::le(reach, L::splat(0.0)), L::ge(dx * dx + dy * dy + dz * dz, reach * reach * L::splat(kCullSlack)));
}

}  // namespace sca::collision::lanes
