// capsuleBatch, 8 lanes of AVX-512F. Compiled with -mavx512f and -ffp-contract=off
// (collision/CMakeLists.txt); called only where the processor has AVX-512F.
#if defined(__AVX512F__)
#include <immintrin.h>

#include <cstddef>

#include "capsule_batch_simd.hpp"

namespace sca::collision::detail {
namespace {

struct V8 {
  __m512d v;
};
inline V8 operator+(V8 a, V8 b) noexcept { return {_mm512_add_pd(a.v, b.v)}; }
inline V8 operator-(V8 a, V8 b) noexcept { return {_mm512_sub_pd(a.v, b.v)}; }
inline V8 operator*(V8 a, V8 b) noexcept { return {_mm512_mul_pd(a.v, b.v)}; }
inline V8 operator/(V8 a, V8 b) noexcept { return {_mm512_div_pd(a.v, b.v)}; }

struct Ops8 {
  using Mask = __mmask8;
  static constexpr int kWidth = 8;
  static V8 splat(double x) noexcept { return {_mm512_set1_pd(x)}; }
  static V8 neg(V8 x) noexcept {
    return {_mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(x.v), _mm512_set1_epi64(INT64_MIN)))};
  }
  static V8 min(V8 a, V8 b) noexcept { return {_mm512_min_pd(a.v, b.v)}; }  // a < b ? a : b
  static V8 max(V8 a, V8 b) noexcept { return {_mm512_max_pd(a.v, b.v)}; }  // a > b ? a : b
  static V8 sqrt(V8 x) noexcept { return {_mm512_sqrt_pd(x.v)}; }
  static Mask lt(V8 a, V8 b) noexcept { return _mm512_cmp_pd_mask(a.v, b.v, _CMP_LT_OQ); }
  static Mask le(V8 a, V8 b) noexcept { return _mm512_cmp_pd_mask(a.v, b.v, _CMP_LE_OQ); }
  static Mask ge(V8 a, V8 b) noexcept { return _mm512_cmp_pd_mask(a.v, b.v, _CMP_GE_OQ); }
  static Mask eq(V8 a, V8 b) noexcept { return _mm512_cmp_pd_mask(a.v, b.v, _CMP_EQ_OQ); }
  static Mask ne(V8 a, V8 b) noexcept { return _mm512_cmp_pd_mask(a.v, b.v, _CMP_NEQ_UQ); }
  static Mask gt(V8 a, V8 b) noexcept { return _mm512_cmp_pd_mask(a.v, b.v, _CMP_GT_OQ); }
  static V8 select(Mask m, V8 a, V8 b) noexcept { return {_mm512_mask_blend_pd(m, b.v, a.v)}; }
  static Mask land(Mask a, Mask b) noexcept { return static_cast<Mask>(a & b); }
  static Mask lor(Mask a, Mask b) noexcept { return static_cast<Mask>(a | b); }
  static Mask lnot(Mask a) noexcept { return static_cast<Mask>(~a); }
  static unsigned bits(Mask m) noexcept { return m; }

  /// Eight segments as the rows of an 8x8 matrix, transposed in three rounds
  /// of shuffles (pairs of doubles, then 128-bit quarters twice).
  static void segments(const double* seg, const std::int32_t* idx, V8 f[8]) noexcept {
    __m512d r[8];
    for (int j = 0; j < 8; ++j) r[j] = _mm512_loadu_pd(seg + static_cast<std::ptrdiff_t>(kSegmentStride) * idx[j]);
    __m512d t[8];
    for (int j = 0; j < 4; ++j) {
      t[2 * j] = _mm512_unpacklo_pd(r[2 * j], r[2 * j + 1]);      // fields 0 2 4 6 of rows 2j, 2j+1
      t[2 * j + 1] = _mm512_unpackhi_pd(r[2 * j], r[2 * j + 1]);  // fields 1 3 5 7
    }
    for (int h = 0; h < 2; ++h) {  // h = 0: even fields, h = 1: odd fields
      const __m512d u0 = _mm512_shuffle_f64x2(t[h], t[2 + h], _MM_SHUFFLE(2, 0, 2, 0));  // fields h, h+4 of rows 0-3
      const __m512d u1 = _mm512_shuffle_f64x2(t[h], t[2 + h], _MM_SHUFFLE(3, 1, 3, 1));  // fields h+2, h+6
      const __m512d u2 = _mm512_shuffle_f64x2(t[4 + h], t[6 + h], _MM_SHUFFLE(2, 0, 2, 0));  // rows 4-7
      const __m512d u3 = _mm512_shuffle_f64x2(t[4 + h], t[6 + h], _MM_SHUFFLE(3, 1, 3, 1));
      f[h].v = _mm512_shuffle_f64x2(u0, u2, _MM_SHUFFLE(2, 0, 2, 0));
      f[h + 4].v = _mm512_shuffle_f64x2(u0, u2, _MM_SHUFFLE(3, 1, 3, 1));
      f[h + 2].v = _mm512_shuffle_f64x2(u1, u3, _MM_SHUFFLE(2, 0, 2, 0));
      f[h + 6].v = _mm512_shuffle_f64x2(u1, u3, _MM_SHUFFLE(3, 1, 3, 1));
    }
  }
  /// Eight bounding spheres (4 doubles each) as four fields: rows paired into
  /// 512-bit registers in the order 0|2, 1|3, 4|6, 5|7, which makes the two
  /// shuffle rounds come out in lane order.
  static void spheres(const double* base, const std::int32_t* idx, V8 f[4]) noexcept {
    const auto row = [&](int j) {
      return _mm256_loadu_pd(base + static_cast<std::ptrdiff_t>(kSphereStride) * idx[j]);
    };
    const __m512d z0 = _mm512_insertf64x4(_mm512_castpd256_pd512(row(0)), row(2), 1);
    const __m512d z1 = _mm512_insertf64x4(_mm512_castpd256_pd512(row(1)), row(3), 1);
    const __m512d z2 = _mm512_insertf64x4(_mm512_castpd256_pd512(row(4)), row(6), 1);
    const __m512d z3 = _mm512_insertf64x4(_mm512_castpd256_pd512(row(5)), row(7), 1);
    const __m512d t0 = _mm512_unpacklo_pd(z0, z1);  // x0 x1 z0 z1 | x2 x3 z2 z3
    const __m512d t1 = _mm512_unpackhi_pd(z0, z1);  // y0 y1 r0 r1 | y2 y3 r2 r3
    const __m512d t2 = _mm512_unpacklo_pd(z2, z3);
    const __m512d t3 = _mm512_unpackhi_pd(z2, z3);
    f[0].v = _mm512_shuffle_f64x2(t0, t2, _MM_SHUFFLE(2, 0, 2, 0));
    f[2].v = _mm512_shuffle_f64x2(t0, t2, _MM_SHUFFLE(3, 1, 3, 1));
    f[1].v = _mm512_shuffle_f64x2(t1, t3, _MM_SHUFFLE(2, 0, 2, 0));
    f[3].v = _mm512_shuffle_f64x2(t1, t3, _MM_SHUFFLE(3, 1, 3, 1));
  }
  static V8 gather(const double* base, const std::int32_t* idx) noexcept {
    return {_mm512_i32gather_pd(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(idx)), base, 8)};
  }
  static void store(double* p, V8 x) noexcept { _mm512_storeu_pd(p, x.v); }
};

}  // namespace

void capsuleBatchAvx512(const double* seg, const double* radius, const std::int32_t* ia, const std::int32_t* ib,
                        int n, const CapsuleBatchOut& out) noexcept {
  capsuleBatchLoop<V8, Ops8>(seg, radius, ia, ib, n, out);
}

void sphereCullAvx512(const double* spheres, const std::int32_t* ia, const std::int32_t* ib, int n, double threshold,
                      std::uint8_t* keep) noexcept {
  sphereCullLoop<V8, Ops8>(spheres, ia, ib, n, threshold, keep);
}

}  // namespace sca::collision::detail
#endif
