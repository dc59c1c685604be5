// libFuzzer harness: the distance kernel's SIMD widths against the one-pair
// capsuleDistance (collision/include/sca/collision/capsule_batch.hpp). The
// input bytes become capsule pairs with finite coordinates (millimetres to
// 100 m) and one shape byte per pair that makes them general, zero-length,
// parallel, collinear, touching at an end or crossing. The contract: every
// available width gives the bits of capsuleDistance (memcmp), the distance is
// at least -(r_a + r_b), and the normal is a unit vector.
#include <sca/collision/capsule_batch.hpp>
#include <sca/collision/segment_distance.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

using sca::collision::Segment;
using sca::collision::Vec3;

struct Reader {
  const std::uint8_t* p;
  std::size_t n;
  std::uint8_t byte() {
    if (n == 0) return 0;
    --n;
    return *p++;
  }
  /// A finite double in [-scale, scale], 16 bits of resolution.
  double coord(double scale) {
    const unsigned v = static_cast<unsigned>(byte()) << 8 | byte();
    return scale * (static_cast<double>(v) / 32767.5 - 1.0);
  }
  Vec3 vec(double scale) {
    const double x = coord(scale), y = coord(scale);
    return {x, y, coord(scale)};
  }
};

[[noreturn]] void fail(const char* what, int k) {
  std::fprintf(stderr, "fuzz_capsule_batch: pair %d: %s\n", k, what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sca::collision;
  Reader in{data, size};
  std::vector<Segment> segs;
  std::vector<double> radius;
  std::vector<std::int32_t> ia, ib;
  while (in.n >= 4 && ia.size() < 64) {
    const std::uint8_t shape = in.byte();
    const double scale = std::pow(10.0, static_cast<double>(in.byte() % 6) - 3.0);  // 1 mm .. 100 m
    const Vec3 p0 = in.vec(scale), p1 = in.vec(scale);
    Vec3 q0 = in.vec(scale), q1 = in.vec(scale);
    const double s = in.coord(1.5), t = in.coord(1.5);
    Vec3 a0 = p0, a1 = p1;
    switch (shape % 8) {
      case 1: a1 = a0; break;                                  // A a sphere
      case 2: q1 = q0; break;                                  // B a sphere
      case 3: a1 = a0, q1 = q0; break;                         // two spheres
      case 4: q1 = q0 + s * (p1 - p0); break;                  // parallel
      case 5: q0 = p0 + s * (p1 - p0), q1 = p0 + t * (p1 - p0); break;  // collinear
      case 6: q0 = (shape & 8) ? p0 : p1; break;               // touching at an end
      case 7: {                                                // crossing axes
        const Vec3 x = p0 + 0.5 * (s + 1.5) / 1.5 * (p1 - p0);
        q0 = x - (q1 - q0), q1 = x + 0.5 * (q1 - q0);
        break;
      }
      default: break;
    }
    ia.push_back(static_cast<std::int32_t>(segs.size()));
    segs.push_back(makeSegment(a0, a1));
    radius.push_back(std::abs(in.coord(scale)));
    ib.push_back(static_cast<std::int32_t>(segs.size()));
    segs.push_back(makeSegment(q0, q1));
    radius.push_back(std::abs(in.coord(scale)));
  }
  const int n = static_cast<int>(ia.size());
  if (n == 0) return 0;
  while (ia.size() % kCapsuleBatchPad != 0) ia.push_back(0), ib.push_back(0);

  std::vector<double> want(10 * static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const auto a = static_cast<std::size_t>(ia[static_cast<std::size_t>(k)]);
    const auto b = static_cast<std::size_t>(ib[static_cast<std::size_t>(k)]);
    Vec3 pa, pb, nrm;
    const double d = capsuleDistance(segs[a], radius[a], segs[b], radius[b], pa, pb, nrm);
    if (!(d >= -(radius[a] + radius[b]) - 1e-9 * (1.0 + radius[a] + radius[b]))) fail("distance below -(r_a + r_b)", k);
    if (!(std::abs(nrm.norm() - 1.0) < 1e-9)) fail("normal not a unit vector", k);
    const double w[] = {d, pa.x(), pa.y(), pa.z(), pb.x(), pb.y(), pb.z(), nrm.x(), nrm.y(), nrm.z()};
    std::memcpy(&want[10 * static_cast<std::size_t>(k)], w, sizeof w);
  }
  for (SimdLevel level : {SimdLevel::Scalar, SimdLevel::Avx2, SimdLevel::Avx512}) {
    if (!simdLevelAvailable(level)) continue;
    CapsuleBatchBuffer buf(static_cast<std::size_t>(n));
    const CapsuleBatchOut& o = buf.out();
    capsuleBatch(level, reinterpret_cast<const double*>(segs.data()), radius.data(), ia.data(), ib.data(), n, o);
    for (int k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(k);
      const double got[] = {o.dist[i], o.pax[i], o.pay[i], o.paz[i], o.pbx[i], o.pby[i], o.pbz[i], o.nx[i], o.ny[i], o.nz[i]};
      if (std::memcmp(got, &want[10 * i], sizeof got) != 0) fail(simdLevelName(level), k);
    }
  }
  return 0;
}
