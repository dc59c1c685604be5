#pragma once
// The batch loop shared by the SIMD translation units: load W pairs into the
// lanes, run capsuleLanes (capsule_lanes.hpp), store the results, and hand
// the lanes it flags to the exact scalar routine. Included only by
// capsule_batch_avx2.cpp and capsule_batch_avx512.cpp, each inside its own
// anonymous namespace's lane type, so no inline function compiled for AVX is
// shared with the rest of the library.
#include <sca/collision/capsule_batch.hpp>
#include <sca/collision/capsule_lanes.hpp>

#include <cstdint>

namespace sca::collision::detail {

/// The scalar exact result of pair k (ia[k], ib[k]) into out at k
/// (capsule_batch.cpp, compiled without AVX).
void capsulePairInto(const double* seg, const double* radius, std::int32_t ia, std::int32_t ib, int k,
                     const CapsuleBatchOut& out) noexcept;

/// L provides, besides LaneOps: kWidth; segments(seg, idx, f) loading the
/// kWidth segments seg + kSegmentStride * idx[j] as the eight fields f[0..7]
/// (a transpose of whole segments: cheaper than eight gathers); gather(base,
/// idx) loading base[idx[j]]; store(ptr, v); bits(mask).
template <class V, class L>
inline void capsuleBatchLoop(const double* seg, const double* radius, const std::int32_t* ia,
                             const std::int32_t* ib, int n, const CapsuleBatchOut& out) noexcept {
  constexpr int W = L::kWidth;
  for (int k = 0; k < n; k += W) {
    V a[8], b[8];
    L::segments(seg, ia + k, a);
    L::segments(seg, ib + k, b);
    const lanes::CapsuleIn<V> in{a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], L::gather(radius, ia + k),
                                 b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7], L::gather(radius, ib + k)};
    lanes::CapsuleOut<V> r;
    const unsigned special = L::bits(lanes::capsuleLanes<V, L>(in, r));
    L::store(out.dist + k, r.dist);
    L::store(out.pax + k, r.pax);
    L::store(out.pay + k, r.pay);
    L::store(out.paz + k, r.paz);
    L::store(out.pbx + k, r.pbx);
    L::store(out.pby + k, r.pby);
    L::store(out.pbz + k, r.pbz);
    L::store(out.nx + k, r.nx);
    L::store(out.ny + k, r.ny);
    L::store(out.nz + k, r.nz);
    for (int j = 0; j < W; ++j)
      if ((special >> j) & 1u && k + j < n) capsulePairInto(seg, radius, ia[k + j], ib[k + j], k + j, out);
  }
}

/// sphereCull's loop; L::spheres(base, idx, f) loads the kWidth bounding
/// spheres base + kSphereStride * idx[j] as the four fields f[0..3].
template <class V, class L>
inline void sphereCullLoop(const double* spheres, const std::int32_t* ia, const std::int32_t* ib, int n,
                           double threshold, std::uint8_t* keep) noexcept {
  constexpr int W = L::kWidth;
  const V th = L::splat(threshold);
  for (int k = 0; k < n; k += W) {
    V a[4], b[4];
    L::spheres(spheres, ia + k, a);
    L::spheres(spheres, ib + k, b);
    const unsigned far = L::bits(lanes::spheresFarApart<V, L>(a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3], th));
    for (int j = 0; j < W; ++j) keep[k + j] = static_cast<std::uint8_t>(((far >> j) & 1u) ^ 1u);
  }
}

}  // namespace sca::collision::detail
