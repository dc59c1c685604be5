#pragma once
// Many capsule pairs at once: the distance query's exact pass over the pairs
// that survive its culls. One pair is a chain of dependent operations (cross
// products, a division, a square root): about 100 cycles of latency for some
// 190 instructions. Side by side in SIMD lanes (4 with AVX2, 8 with AVX-512)
// the lanes hide each other's latency. The width is chosen at run time from
// what the processor offers; every width gives the bit-identical result of
// capsuleDistance() (capsule_lanes.hpp says why), which the tests check.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sca::collision {

/// SIMD width of the batch kernel. Scalar is one pair at a time.
enum class SimdLevel : std::uint8_t { Scalar = 0, Avx2 = 1, Avx512 = 2 };

const char* simdLevelName(SimdLevel level) noexcept;
/// True when this build has the kernel and this processor runs it.
bool simdLevelAvailable(SimdLevel level) noexcept;
/// The widest available level.
SimdLevel bestSimdLevel() noexcept;

/// Lanes per kernel step; index and output arrays must have room for n
/// rounded up to a multiple of kCapsuleBatchPad.
constexpr int kCapsuleBatchPad = 8;
/// n rounded up to a multiple of kCapsuleBatchPad.
constexpr std::size_t capsuleBatchPadded(std::size_t n) noexcept {
  const auto pad = static_cast<std::size_t>(kCapsuleBatchPad);
  return (n + pad - 1) / pad * pad;
}

/// Results, structure of arrays, one entry per pair: signed distance, closest
/// surface points p_a and p_b, unit normal from a to b. Each array has room for
/// the padded count.
struct CapsuleBatchOut {
  double* dist;
  double *pax, *pay, *paz;
  double *pbx, *pby, *pbz;
  double *nx, *ny, *nz;
};

/// Owning storage for CapsuleBatchOut.
class CapsuleBatchBuffer {
 public:
  explicit CapsuleBatchBuffer(std::size_t capacity = 0) { resize(capacity); }
  void resize(std::size_t capacity);
  std::size_t capacity() const noexcept { return capacity_; }
  const CapsuleBatchOut& out() const noexcept { return out_; }

 private:
  std::vector<double> data_;
  std::size_t capacity_ = 0;
  CapsuleBatchOut out_{};
};

/// Posed segments as the backend keeps them: 8 doubles per primitive,
/// p0 (x, y, z), d = p1 - p0 (x, y, z), |d|^2, 1/|d|^2 (0 for a sphere).
constexpr int kSegmentStride = 8;

/// For k < n: the capsule distance of primitive ia[k] against ib[k], where
/// primitive i is the segment at seg + kSegmentStride * i with radius
/// radius[i]. ia and ib are read up to n rounded up to kCapsuleBatchPad; the
/// entries past n must be valid primitive indices (their results are written
/// to the padding of `out` and mean nothing).
void capsuleBatch(SimdLevel level, const double* seg, const double* radius, const std::int32_t* ia,
                  const std::int32_t* ib, int n, const CapsuleBatchOut& out) noexcept;

/// Bounding spheres as the backend keeps them: 4 doubles per primitive,
/// centre x, y, z and radius.
constexpr int kSphereStride = 4;

/// For k < n: keep[k] = 1 unless the bounding spheres of primitives ia[k] and
/// ib[k] (at spheres + kSphereStride * i) are at least `threshold` apart
/// (capsule_lanes.hpp, spheresFarApart), else 0. ia, ib and keep as in
/// capsuleBatch: room for n rounded up to kCapsuleBatchPad, valid indices
/// in the padding.
void sphereCull(SimdLevel level, const double* spheres, const std::int32_t* ia, const std::int32_t* ib, int n,
                double threshold, std::uint8_t* keep) noexcept;

/// Poses n primitives: for primitive i on link link[i], whose pose is the
/// column-major 4x4 matrix at poses + 16 * link[i], and whose segment in the
/// link frame is local + 6 * i (p0 x, y, z, then d x, y, z):
///   p0_W = R p0_L + t, d_W = R d_L into seg + kSegmentStride * i (its
///   |d|^2 and 1/|d|^2, constants of the primitive, are left as they are),
///   the bounding-sphere centre p0_W + d_W / 2 into spheres + kSphereStride * i
///   (its radius left as it is).
/// Every row is summed as ((r0 x + r1 y) + r2 z) + t at every width.
void posePrimitives(SimdLevel level, const double* poses, const std::int32_t* link, const double* local, int n,
                    double* seg, double* spheres) noexcept;

}  // namespace sca::collision
