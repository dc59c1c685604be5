// capsuleBatch, 4 lanes of AVX2. Compiled with -mavx2 and -ffp-contract=off
// (collision/CMakeLists.txt); called only where the processor has AVX2.
#if defined(__AVX2__)
#include <immintrin.h>

#include <cstddef>

#include "capsule_batch_simd.hpp"

namespace sca::collision::detail {
namespace {

struct V4 {
  __m256d v;
};
inline V4 operator+(V4 a, V4 b) noexcept { return {_mm256_add_pd(a.v, b.v)}; }
inline V4 operator-(V4 a, V4 b) noexcept { return {_mm256_sub_pd(a.v, b.v)}; }
inline V4 operator*(V4 a, V4 b) noexcept { return {_mm256_mul_pd(a.v, b.v)}; }
inline V4 operator/(V4 a, V4 b) noexcept { return {_mm256_div_pd(a.v, b.v)}; }

struct Ops4 {
  using Mask = __m256d;  // all ones in a lane: true
  static constexpr int kWidth = 4;
  static V4 splat(double x) noexcept { return {_mm256_set1_pd(x)}; }
  static V4 neg(V4 x) noexcept { return {_mm256_xor_pd(x.v, _mm256_set1_pd(-0.0))}; }
  static V4 min(V4 a, V4 b) noexcept { return {_mm256_min_pd(a.v, b.v)}; }  // a < b ? a : b
  static V4 max(V4 a, V4 b) noexcept { return {_mm256_max_pd(a.v, b.v)}; }  // a > b ? a : b
  static V4 sqrt(V4 x) noexcept { return {_mm256_sqrt_pd(x.v)}; }
  static Mask lt(V4 a, V4 b) noexcept { return _mm256_cmp_pd(a.v, b.v, _CMP_LT_OQ); }
  static Mask le(V4 a, V4 b) noexcept { return _mm256_cmp_pd(a.v, b.v, _CMP_LE_OQ); }
  static Mask ge(V4 a, V4 b) noexcept { return _mm256_cmp_pd(a.v, b.v, _CMP_GE_OQ); }
  static Mask eq(V4 a, V4 b) noexcept { return _mm256_cmp_pd(a.v, b.v, _CMP_EQ_OQ); }
  static Mask ne(V4 a, V4 b) noexcept { return _mm256_cmp_pd(a.v, b.v, _CMP_NEQ_UQ); }
  static Mask gt(V4 a, V4 b) noexcept { return _mm256_cmp_pd(a.v, b.v, _CMP_GT_OQ); }
  static V4 select(Mask m, V4 a, V4 b) noexcept { return {_mm256_blendv_pd(b.v, a.v, m)}; }
  static Mask land(Mask a, Mask b) noexcept { return _mm256_and_pd(a, b); }
  static Mask lor(Mask a, Mask b) noexcept { return _mm256_or_pd(a, b); }
  static Mask lnot(Mask a) noexcept { return _mm256_xor_pd(a, _mm256_castsi256_pd(_mm256_set1_epi64x(-1))); }
  static unsigned bits(Mask m) noexcept { return static_cast<unsigned>(_mm256_movemask_pd(m)); }

  /// Four segments as the rows of a 4x8 matrix, transposed as two 4x4 blocks
  /// (fields 0-3 and 4-7): pairs of doubles, then 128-bit halves.
  static void segments(const double* seg, const std::int32_t* idx, V4 f[8]) noexcept {
    for (int h = 0; h < 2; ++h) {
      __m256d r[4];
      for (int j = 0; j < 4; ++j)
        r[j] = _mm256_loadu_pd(seg + static_cast<std::ptrdiff_t>(kSegmentStride) * idx[j] + 4 * h);
      const __m256d t0 = _mm256_unpacklo_pd(r[0], r[1]);  // fields 0 2 of rows 0 1
      const __m256d t1 = _mm256_unpackhi_pd(r[0], r[1]);  // fields 1 3
      const __m256d t2 = _mm256_unpacklo_pd(r[2], r[3]);
      const __m256d t3 = _mm256_unpackhi_pd(r[2], r[3]);
      f[4 * h + 0].v = _mm256_permute2f128_pd(t0, t2, 0x20);
      f[4 * h + 1].v = _mm256_permute2f128_pd(t1, t3, 0x20);
      f[4 * h + 2].v = _mm256_permute2f128_pd(t0, t2, 0x31);
      f[4 * h + 3].v = _mm256_permute2f128_pd(t1, t3, 0x31);
    }
  }
  /// Four bounding spheres (4 doubles each) as four fields: a 4x4 transpose.
  static void spheres(const double* base, const std::int32_t* idx, V4 f[4]) noexcept {
    __m256d r[4];
    for (int j = 0; j < 4; ++j) r[j] = _mm256_loadu_pd(base + static_cast<std::ptrdiff_t>(kSphereStride) * idx[j]);
    const __m256d t0 = _mm256_unpacklo_pd(r[0], r[1]);
    const __m256d t1 = _mm256_unpackhi_pd(r[0], r[1]);
    const __m256d t2 = _mm256_unpacklo_pd(r[2], r[3]);
    const __m256d t3 = _mm256_unpackhi_pd(r[2], r[3]);
    f[0].v = _mm256_permute2f128_pd(t0, t2, 0x20);
    f[1].v = _mm256_permute2f128_pd(t1, t3, 0x20);
    f[2].v = _mm256_permute2f128_pd(t0, t2, 0x31);
    f[3].v = _mm256_permute2f128_pd(t1, t3, 0x31);
  }
  static V4 gather(const double* base, const std::int32_t* idx) noexcept {
    return {_mm256_i32gather_pd(base, _mm_loadu_si128(reinterpret_cast<const __m128i*>(idx)), 8)};
  }
  static void store(double* p, V4 x) noexcept { _mm256_storeu_pd(p, x.v); }
};

}  // namespace

void capsuleBatchAvx2(const double* seg, const double* radius, const std::int32_t* ia, const std::int32_t* ib,
                      int n, const CapsuleBatchOut& out) noexcept {
  capsuleBatchLoop<V4, Ops4>(seg, radius, ia, ib, n, out);
}

void sphereCullAvx2(const double* spheres, const std::int32_t* ia, const std::int32_t* ib, int n, double threshold,
                    std::uint8_t* keep) noexcept {
  sphereCullLoop<V4, Ops4>(spheres, ia, ib, n, threshold, keep);
}

void posePrimitivesAvx2(const double* poses, const std::int32_t* link, const double* local, int n, double* seg,
                        double* spheres) noexcept {
  // One primitive per step, the lanes x, y, z (and a fourth that the stores
  // overwrite): the columns of R and t are contiguous in the matrix.
  const __m256d half = _mm256_set1_pd(0.5);
  for (int i = 0; i < n; ++i) {
    const double* m = poses + 16 * static_cast<std::ptrdiff_t>(link[i]);
    const double* l = local + 6 * static_cast<std::ptrdiff_t>(i);
    double* g = seg + static_cast<std::ptrdiff_t>(kSegmentStride) * i;
    double* c = spheres + static_cast<std::ptrdiff_t>(kSphereStride) * i;
    const __m256d c0 = _mm256_loadu_pd(m), c1 = _mm256_loadu_pd(m + 4), c2 = _mm256_loadu_pd(m + 8);
    const __m256d t = _mm256_loadu_pd(m + 12);
    const __m256d p = _mm256_add_pd(
        _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(c0, _mm256_set1_pd(l[0])), _mm256_mul_pd(c1, _mm256_set1_pd(l[1]))),
                      _mm256_mul_pd(c2, _mm256_set1_pd(l[2]))),
        t);
    const __m256d d = _mm256_add_pd(
        _mm256_add_pd(_mm256_mul_pd(c0, _mm256_set1_pd(l[3])), _mm256_mul_pd(c1, _mm256_set1_pd(l[4]))),
        _mm256_mul_pd(c2, _mm256_set1_pd(l[5])));
    const __m256d centre = _mm256_add_pd(p, _mm256_mul_pd(half, d));
    // [p0 x y z, junk] at 0..3, then [d x y z, |d|^2] at 3..6 over the junk;
    // [centre x y z, radius] at the sphere.
    const __m256d dd = _mm256_set1_pd(g[6]), bound = _mm256_set1_pd(c[3]);
    _mm256_storeu_pd(g, p);
    _mm256_storeu_pd(g + 3, _mm256_blend_pd(d, dd, 0x8));
    _mm256_storeu_pd(c, _mm256_blend_pd(centre, bound, 0x8));
  }
}

}  // namespace sca::collision::detail
#endif
