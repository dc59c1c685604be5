// capsuleBatch: the scalar width, the exact fallback of the SIMD widths, and
// the choice of width at run time.
#include <sca/collision/capsule_batch.hpp>
#include <sca/collision/segment_distance.hpp>

#include <cstddef>

#include "capsule_batch_simd.hpp"

namespace sca::collision {

namespace detail {
#if defined(SCA_HAVE_AVX2_KERNEL)
void capsuleBatchAvx2(const double* seg, const double* radius, const std::int32_t* ia, const std::int32_t* ib,
                      int n, const CapsuleBatchOut& out) noexcept;
void sphereCullAvx2(const double* spheres, const std::int32_t* ia, const std::int32_t* ib, int n, double threshold,
                    std::uint8_t* keep) noexcept;
void posePrimitivesAvx2(const double* poses, const std::int32_t* link, const double* local, int n, double* seg,
                        double* spheres) noexcept;
#endif
#if defined(SCA_HAVE_AVX512_KERNEL)
void capsuleBatchAvx512(const double* seg, const double* radius, const std::int32_t* ia, const std::int32_t* ib,
                        int n, const CapsuleBatchOut& out) noexcept;
void sphereCullAvx512(const double* spheres, const std::int32_t* ia, const std::int32_t* ib, int n, double threshold,
                      std::uint8_t* keep) noexcept;
#endif

namespace {
static_assert(sizeof(Segment) == kSegmentStride * sizeof(double), "Segment must be 8 packed doubles");

const Segment& segmentAt(const double* seg, std::int32_t i) noexcept {
  return *reinterpret_cast<const Segment*>(seg + static_cast<std::ptrdiff_t>(kSegmentStride) * i);
}

void capsuleBatchScalar(const double* seg, const double* radius, const std::int32_t* ia, const std::int32_t* ib,
                        int n, const CapsuleBatchOut& out) noexcept {
  for (int k = 0; k < n; ++k) capsulePairInto(seg, radius, ia[k], ib[k], k, out);
}
void sphereCullScalar(const double* spheres, const std::int32_t* ia, const std::int32_t* ib, int n, double threshold,
                      std::uint8_t* keep) noexcept {
  for (int k = 0; k < n; ++k) {
    const double* a = spheres + static_cast<std::ptrdiff_t>(kSphereStride) * ia[k];
    const double* b = spheres + static_cast<std::ptrdiff_t>(kSphereStride) * ib[k];
    keep[k] = lanes::spheresFarApart<double>(a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3], threshold) ? 0 : 1;
  }
}
void posePrimitivesScalar(const double* poses, const std::int32_t* link, const double* local, int n, double* seg,
                          double* spheres) noexcept {
  for (int i = 0; i < n; ++i) {
    const double* m = poses + 16 * static_cast<std::ptrdiff_t>(link[i]);
    const double* l = local + 6 * static_cast<std::ptrdiff_t>(i);
    double* g = seg + static_cast<std::ptrdiff_t>(kSegmentStride) * i;
    double* c = spheres + static_cast<std::ptrdiff_t>(kSphereStride) * i;
    // Into locals first: the stores may alias the inputs for all the compiler knows.
    const double lx = l[0], ly = l[1], lz = l[2], ux = l[3], uy = l[4], uz = l[5];
    const double px = ((m[0] * lx + m[4] * ly) + m[8] * lz) + m[12];  // p0_W = R p0_L + t
    const double py = ((m[1] * lx + m[5] * ly) + m[9] * lz) + m[13];
    const double pz = ((m[2] * lx + m[6] * ly) + m[10] * lz) + m[14];
    const double dx = (m[0] * ux + m[4] * uy) + m[8] * uz;  // d_W = R d_L
    const double dy = (m[1] * ux + m[5] * uy) + m[9] * uz;
    const double dz = (m[2] * ux + m[6] * uy) + m[10] * uz;
    g[0] = px, g[1] = py, g[2] = pz, g[3] = dx, g[4] = dy, g[5] = dz;
    c[0] = px + 0.5 * dx, c[1] = py + 0.5 * dy, c[2] = pz + 0.5 * dz;
  }
}
}  // namespace

void capsulePairInto(const double* seg, const double* radius, std::int32_t ia, std::int32_t ib, int k,
                     const CapsuleBatchOut& out) noexcept {
  Vec3 pa, pb, n;
  const double d = capsuleDistance(segmentAt(seg, ia), radius[ia], segmentAt(seg, ib), radius[ib], pa, pb, n);
  out.dist[k] = d;
  out.pax[k] = pa.x();
  out.pay[k] = pa.y();
  out.paz[k] = pa.z();
  out.pbx[k] = pb.x();
  out.pby[k] = pb.y();
  out.pbz[k] = pb.z();
  out.nx[k] = n.x();
  out.ny[k] = n.y();
  out.nz[k] = n.z();
}

}  // namespace detail

const char* simdLevelName(SimdLevel level) noexcept {
  switch (level) {
    case SimdLevel::Avx2: return "avx2";
    case SimdLevel::Avx512: return "avx512";
    case SimdLevel::Scalar: break;
  }
  return "scalar";
}

bool simdLevelAvailable(SimdLevel level) noexcept {
  switch (level) {
    case SimdLevel::Scalar: return true;
    case SimdLevel::Avx2:
#if defined(SCA_HAVE_AVX2_KERNEL)
      return __builtin_cpu_supports("avx2");
#else
      return false;
#endif
    case SimdLevel::Avx512:
#if defined(SCA_HAVE_AVX512_KERNEL)
      return __builtin_cpu_supports("avx512f");
#else
      return false;
#endif
  }
  return false;
}

SimdLevel bestSimdLevel() noexcept {
  for (SimdLevel l : {SimdLevel::Avx512, SimdLevel::Avx2})
    if (simdLevelAvailable(l)) return l;
  return SimdLevel::Scalar;
}

void CapsuleBatchBuffer::resize(std::size_t capacity) {
  // Padded to whole kernel steps; ten arrays in one block.
  capacity_ = capsuleBatchPadded(capacity);
  data_.assign(10 * capacity_, 0.0);
  double* p = data_.data();
  double** fields[] = {&out_.dist, &out_.pax, &out_.pay, &out_.paz, &out_.pbx,
                       &out_.pby,  &out_.pbz, &out_.nx,  &out_.ny,  &out_.nz};
  for (double** f : fields) {
    *f = p;
    p += capacity_;
  }
}

void capsuleBatch(SimdLevel level, const double* seg, const double* radius, const std::int32_t* ia,
                  const std::int32_t* ib, int n, const CapsuleBatchOut& out) noexcept {
  switch (level) {
#if defined(SCA_HAVE_AVX512_KERNEL)
    case SimdLevel::Avx512: detail::capsuleBatchAvx512(seg, radius, ia, ib, n, out); return;
#endif
#if defined(SCA_HAVE_AVX2_KERNEL)
    case SimdLevel::Avx2: detail::capsuleBatchAvx2(seg, radius, ia, ib, n, out); return;
#endif
    default: detail::capsuleBatchScalar(seg, radius, ia, ib, n, out); return;
  }
}

void sphereCull(SimdLevel level, const double* spheres, const std::int32_t* ia, const std::int32_t* ib, int n,
                double threshold, std::uint8_t* keep) noexcept {
  switch (level) {
#if defined(SCA_HAVE_AVX512_KERNEL)
    case SimdLevel::Avx512: detail::sphereCullAvx512(spheres, ia, ib, n, threshold, keep); return;
#endif
#if defined(SCA_HAVE_AVX2_KERNEL)
    case SimdLevel::Avx2: detail::sphereCullAvx2(spheres, ia, ib, n, threshold, keep); return;
#endif
    default: detail::sphereCullScalar(spheres, ia, ib, n, threshold, keep); return;
  }
}

void posePrimitives(SimdLevel level, const double* poses, const std::int32_t* link, const double* local, int n,
                    double* seg, double* spheres) noexcept {
#if defined(SCA_HAVE_AVX2_KERNEL)
  if (level != SimdLevel::Scalar) {  // AVX-512 processors have AVX2; 4 lanes are x, y, z here
    detail::posePrimitivesAvx2(poses, link, local, n, seg, spheres);
    return;
  }
#endif
  (void)level;
  detail::posePrimitivesScalar(poses, link, local, n, seg, spheres);
}

}  // namespace sca::collision
