// Segment-segment and capsule distances of the ssl backend (segment_distance.hpp)
// against independent oracles (segment_oracle.hpp), plus the degenerate cases by name.
#include <gtest/gtest.h>
#include <sca/collision/capsule_batch.hpp>
#include <sca/collision/segment_distance.hpp>

#include <array>
#include <cstdio>
#include <cstring>
#include <vector>

#include "random_segments.hpp"
#include "segment_oracle.hpp"

namespace sca::collision {
namespace {

using test::SegCase;

double distToSegment(const Vec3& x, const Vec3& a, const Vec3& b) {
  return (x - closestPointOnSegment(x, a, b)).norm();
}

TEST(SegmentSegment, MatchesActiveSetOracleOn140kRandomPairs) {
  test::SegmentPairGenerator gen(12345);
  constexpr int kPerCase = 20000;
  std::array<double, static_cast<int>(SegCase::Count)> max_err{}, max_sym{}, max_on{};
  for (int c = 0; c < static_cast<int>(SegCase::Count); ++c) {
    const auto kind = static_cast<SegCase>(c);
    for (int i = 0; i < kPerCase; ++i) {
      const test::SegPair sp = gen.make(kind);
      const SegmentClosest r = closestSegmentSegment(sp.p0, sp.p1, sp.q0, sp.q1);
      const double d = std::sqrt(r.dist2);
      const auto oracle = test::activeSetOracle(sp.p0, sp.p1, sp.q0, sp.q1);
      const double err = std::abs(d - static_cast<double>(oracle.dist));
      max_err[c] = std::max(max_err[c], err);
      ASSERT_LT(err, 1e-9) << segCaseName(kind) << " pair " << i;
      // reported points: consistent with the distance, on both segments
      ASSERT_NEAR((r.c_p - r.c_q).norm(), d, 1e-15 + 1e-15 * d);
      const double on = std::max(distToSegment(r.c_p, sp.p0, sp.p1), distToSegment(r.c_q, sp.q0, sp.q1));
      max_on[c] = std::max(max_on[c], on);
      ASSERT_LT(on, 1e-12);
      // symmetry under swapping the pair
      const SegmentClosest w = closestSegmentSegment(sp.q0, sp.q1, sp.p0, sp.p1);
      ASSERT_NEAR(std::sqrt(w.dist2), d, 1e-12);
      if (kind != SegCase::NearParallel) {  // near-parallel minimisers are not unique
        const double sym = std::max((w.c_p - r.c_q).norm(), (w.c_q - r.c_p).norm());
        max_sym[c] = std::max(max_sym[c], sym);
        // a unique minimiser up to the conditioning of the 2x2 system
        ASSERT_LT(sym, 1e-7) << segCaseName(kind) << " pair " << i;
      }
    }
  }
  for (int c = 0; c < static_cast<int>(SegCase::Count); ++c) {
    std::printf("[ ssl vs oracle ] %-13s max |d - d_oracle| = %.3g m, max off-segment %.3g m, max swap asymmetry %.3g m\n",
                segCaseName(static_cast<SegCase>(c)), max_err[c], max_on[c], max_sym[c]);
  }
}

TEST(SegmentSegment, NeverWorseThanGoldenSectionOracle) {
  test::SegmentPairGenerator gen(777);
  double worst = -1;
  for (int c = 0; c < static_cast<int>(SegCase::Count); ++c) {
    for (int i = 0; i < 2000; ++i) {
      const test::SegPair sp = gen.make(static_cast<SegCase>(c));
      const double d = std::sqrt(closestSegmentSegment(sp.p0, sp.p1, sp.q0, sp.q1).dist2);
      const double g = test::goldenOracle(sp.p0, sp.p1, sp.q0, sp.q1);
      // the golden oracle evaluates feasible points: an upper bound on the minimum
      ASSERT_LE(d, g + 1e-12);
      worst = std::max(worst, d - g);
    }
  }
  std::printf("[ ssl vs golden ] max (d_ssl - d_golden) = %.3g m\n", worst);
}

TEST(SegmentSegment, BothZeroLength) {
  const SegmentClosest r = closestSegmentSegment(Vec3(1, 2, 3), Vec3(1, 2, 3), Vec3(1, 2, 4), Vec3(1, 2, 4));
  EXPECT_DOUBLE_EQ(std::sqrt(r.dist2), 1.0);
  EXPECT_EQ(r.c_p, Vec3(1, 2, 3));
  EXPECT_EQ(r.c_q, Vec3(1, 2, 4));
}

TEST(SegmentSegment, PointAgainstSegmentInterior) {
  const SegmentClosest r = closestSegmentSegment(Vec3(0.5, 1, 0), Vec3(0.5, 1, 0), Vec3(0, 0, 0), Vec3(1, 0, 0));
  EXPECT_DOUBLE_EQ(std::sqrt(r.dist2), 1.0);
  EXPECT_DOUBLE_EQ(r.t, 0.5);
  EXPECT_TRUE(r.c_q.isApprox(Vec3(0.5, 0, 0)));
}

TEST(SegmentSegment, ParallelOverlappingAnswersMiddleOfOverlap) {
  // P on [0,2] x, Q on [1,3] x lifted by 1 in z: overlap [1,2], middle 1.5
  const SegmentClosest r = closestSegmentSegment(Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(1, 0, 1), Vec3(3, 0, 1));
  EXPECT_NEAR(std::sqrt(r.dist2), 1.0, 1e-15);
  EXPECT_NEAR((r.c_p - Vec3(1.5, 0, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((r.c_q - Vec3(1.5, 0, 1)).norm(), 0.0, 1e-15);
  // swapped, and with Q reversed: the same points
  const SegmentClosest w = closestSegmentSegment(Vec3(3, 0, 1), Vec3(1, 0, 1), Vec3(0, 0, 0), Vec3(2, 0, 0));
  EXPECT_NEAR((w.c_p - r.c_q).norm(), 0.0, 1e-15);
  EXPECT_NEAR((w.c_q - r.c_p).norm(), 0.0, 1e-15);
}

TEST(SegmentSegment, ParallelContainedAnswersMiddleOfShorter) {
  const SegmentClosest r = closestSegmentSegment(Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(1, 2, 0), Vec3(2, 2, 0));
  EXPECT_NEAR((r.c_p - Vec3(1.5, 0, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(std::sqrt(r.dist2), 2.0, 1e-15);
}

TEST(SegmentSegment, ParallelDisjointUsesEndPoints) {
  const SegmentClosest r = closestSegmentSegment(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 1, 0), Vec3(3, 1, 0));
  EXPECT_NEAR(std::sqrt(r.dist2), std::sqrt(2.0), 1e-15);
  EXPECT_EQ(r.c_p, Vec3(1, 0, 0));
  EXPECT_EQ(r.c_q, Vec3(2, 1, 0));
}

TEST(SegmentSegment, CollinearOverlappingHasZeroDistanceInTheMiddle) {
  const SegmentClosest r = closestSegmentSegment(Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(0, 0, 0.5), Vec3(0, 0, 2));
  EXPECT_EQ(r.dist2, 0.0);
  EXPECT_NEAR(r.c_p.z(), 0.75, 1e-15);
}

TEST(SegmentSegment, CrossingAxes) {
  const SegmentClosest r = closestSegmentSegment(Vec3(-1, 0, 0), Vec3(1, 0, 0), Vec3(0, -1, 0), Vec3(0, 1, 0));
  EXPECT_EQ(r.dist2, 0.0);
  EXPECT_NEAR(r.c_p.norm(), 0.0, 1e-15);
}

TEST(SegmentSegment, CoincidentEndPoints) {
  const SegmentClosest r = closestSegmentSegment(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 1));
  EXPECT_EQ(r.dist2, 0.0);
  EXPECT_EQ(r.c_p, Vec3(1, 0, 0));
}

TEST(SegmentSegment, NearParallelStaysExact) {
  // the case where the clamped method loses ~1e-7 m: a long, nearly parallel pair
  for (double angle : {1e-4, 1e-6, 1e-8, 1e-10, 1e-12, 1e-14}) {
    const Vec3 p0(0, 0, 0), p1(1, 0, 0);
    const Vec3 q0(0.3, 0.01, 0.0), q1 = q0 + 2.0 * Vec3(std::cos(angle), std::sin(angle), 0);
    const double d = std::sqrt(closestSegmentSegment(p0, p1, q0, q1).dist2);
    const double o = static_cast<double>(test::activeSetOracle(p0, p1, q0, q1).dist);
    // below sin = 1e-12 the pair counts as parallel and answers in the middle
    // of the overlap, which is off by at most sin * length
    EXPECT_NEAR(d, o, std::max(1e-15, 2.0 * angle)) << "angle " << angle;
  }
}

TEST(CapsuleDistance, SeparatedSignedDistanceAndSurfacePoints) {
  Vec3 pa, pb, n;
  const double d = capsuleDistance(Vec3(0, 0, 0), Vec3(1, 0, 0), 0.1, Vec3(0.5, 1, -1), Vec3(0.5, 1, 1), 0.2, pa, pb, n);
  EXPECT_NEAR(d, 0.7, 1e-15);
  EXPECT_TRUE(n.isApprox(Vec3(0, 1, 0)));
  EXPECT_TRUE(pa.isApprox(Vec3(0.5, 0.1, 0)));
  EXPECT_TRUE(pb.isApprox(Vec3(0.5, 0.8, 0)));
  EXPECT_NEAR((pb - pa).norm(), d, 1e-15);
}

TEST(CapsuleDistance, PenetrationIsNegativeDepth) {
  Vec3 pa, pb, n;
  const double d = capsuleDistance(Vec3(0, 0, 0), Vec3(0, 0, 0), 0.3, Vec3(0.4, 0, 0), Vec3(0.4, 0, 0), 0.2, pa, pb, n);
  EXPECT_NEAR(d, -0.1, 1e-15);
  EXPECT_TRUE(n.isApprox(Vec3(1, 0, 0)));
  EXPECT_TRUE(pa.isApprox(Vec3(0.3, 0, 0)));  // deepest points
  EXPECT_TRUE(pb.isApprox(Vec3(0.2, 0, 0)));
}

TEST(CapsuleDistance, CrossingAxesTakeTheCrossProductNormal) {
  Vec3 pa, pb, n;
  const double d = capsuleDistance(Vec3(-1, 0, 0), Vec3(1, 0, 0), 0.1, Vec3(0, -1, 0), Vec3(0, 1, 0), 0.1, pa, pb, n);
  EXPECT_NEAR(d, -0.2, 1e-15);
  EXPECT_NEAR(std::abs(n.z()), 1.0, 1e-15);
  // swapping the pair flips the normal
  Vec3 qa, qb, m;
  capsuleDistance(Vec3(0, -1, 0), Vec3(0, 1, 0), 0.1, Vec3(-1, 0, 0), Vec3(1, 0, 0), 0.1, qa, qb, m);
  EXPECT_NEAR(std::abs(m.z()), 1.0, 1e-15);
  // oriented from a's centre to b's when the centres differ
  capsuleDistance(Vec3(-1, 0, -0.5), Vec3(1, 0, 0.5), 0.1, Vec3(0, -1, 0.2), Vec3(0, 1, -0.2), 0.1, qa, qb, m);
  EXPECT_NEAR(m.norm(), 1.0, 1e-15);
}

TEST(CapsuleDistance, CoincidentSpheresAndCollinearAxesGiveAUnitNormal) {
  Vec3 pa, pb, n;
  double d = capsuleDistance(Vec3(1, 1, 1), Vec3(1, 1, 1), 0.1, Vec3(1, 1, 1), Vec3(1, 1, 1), 0.2, pa, pb, n);
  EXPECT_NEAR(d, -0.3, 1e-15);
  EXPECT_NEAR(n.norm(), 1.0, 1e-15);
  d = capsuleDistance(Vec3(0, 0, 0), Vec3(0, 0, 1), 0.1, Vec3(0, 0, 0.5), Vec3(0, 0, 2), 0.1, pa, pb, n);
  EXPECT_NEAR(d, -0.2, 1e-15);
  EXPECT_NEAR(n.norm(), 1.0, 1e-15);
  EXPECT_NEAR(n.z(), 0.0, 1e-15);  // perpendicular to the common axis
  d = capsuleDistance(Vec3(0, 0, 0), Vec3(0, 0, 0), 0.1, Vec3(0, 0, -1), Vec3(0, 0, 1), 0.1, pa, pb, n);
  EXPECT_NEAR(n.norm(), 1.0, 1e-15);
  EXPECT_NEAR(n.z(), 0.0, 1e-15);
}

TEST(CapsuleDistance, NormalIsUnitAndPointsFromAToBOnRandomPairs) {
  test::SegmentPairGenerator gen(99);
  for (int c = 0; c < static_cast<int>(SegCase::Count); ++c) {
    for (int i = 0; i < 3000; ++i) {
      const test::SegPair sp = gen.make(static_cast<SegCase>(c));
      const double ra = gen.uni(0, 0.1), rb = gen.uni(0, 0.1);
      Vec3 pa, pb, n;
      const double d = capsuleDistance(sp.p0, sp.p1, ra, sp.q0, sp.q1, rb, pa, pb, n);
      ASSERT_NEAR(n.norm(), 1.0, 1e-12);
      const double axis = static_cast<double>(test::activeSetOracle(sp.p0, sp.p1, sp.q0, sp.q1).dist);
      ASSERT_NEAR(d, axis - ra - rb, 1e-9);
      ASSERT_NEAR((pb - pa).dot(n), d, 1e-9);  // p_b - p_a = d n
      ASSERT_NEAR((pb - pa - d * n).norm(), 0.0, 1e-9);
    }
  }
}

TEST(CapsuleDistance, Deterministic) {
  test::SegmentPairGenerator gen(5);
  for (int i = 0; i < 1000; ++i) {
    const test::SegPair sp = gen.make(static_cast<SegCase>(i % static_cast<int>(SegCase::Count)));
    Vec3 a1, b1, n1, a2, b2, n2;
    const double d1 = capsuleDistance(sp.p0, sp.p1, 0.05, sp.q0, sp.q1, 0.07, a1, b1, n1);
    const double d2 = capsuleDistance(sp.p0, sp.p1, 0.05, sp.q0, sp.q1, 0.07, a2, b2, n2);
    ASSERT_EQ(d1, d2);
    ASSERT_EQ(a1, a2);
    ASSERT_EQ(n1, n2);
  }
}

/// Every SIMD width of capsuleBatch against capsuleDistance, bit for bit, on
/// all the generator's cases mixed in one batch (so the flagged parallel and
/// touching lanes sit among general ones), with a count that leaves a partial
/// last step, and primitives used by several pairs.
TEST(CapsuleBatch, EveryWidthIsBitIdenticalToCapsuleDistance) {
  test::SegmentPairGenerator gen(2026);
  std::vector<Segment> segs;
  std::vector<double> radius;
  std::vector<std::int32_t> ia, ib;
  constexpr int kN = 4003;
  for (int i = 0; i < kN; ++i) {
    const test::SegPair sp = gen.make(static_cast<SegCase>(i % static_cast<int>(SegCase::Count)));
    const bool reuse = i % 10 == 9;  // pair the last primitive with a new one
    if (!reuse) {
      segs.push_back(makeSegment(sp.p0, sp.p1));
      radius.push_back(gen.uni(0, 0.1));
    }
    ia.push_back(static_cast<std::int32_t>(segs.size()) - 1);
    segs.push_back(makeSegment(sp.q0, sp.q1));
    radius.push_back(gen.uni(0, 0.1));
    ib.push_back(static_cast<std::int32_t>(segs.size()) - 1);
  }
  while (ia.size() % kCapsuleBatchPad != 0) ia.push_back(0), ib.push_back(0);  // valid padding
  const auto* seg = reinterpret_cast<const double*>(segs.data());
  int levels = 0;
  for (SimdLevel level : {SimdLevel::Scalar, SimdLevel::Avx2, SimdLevel::Avx512}) {
    if (!simdLevelAvailable(level)) {
      std::printf("[ CapsuleBatch ] %s: not available here, not run\n", simdLevelName(level));
      continue;
    }
    ++levels;
    CapsuleBatchBuffer buf(kN);
    const CapsuleBatchOut& o = buf.out();
    capsuleBatch(level, seg, radius.data(), ia.data(), ib.data(), kN, o);
    for (int k = 0; k < kN; ++k) {
      const auto a = static_cast<std::size_t>(ia[static_cast<std::size_t>(k)]);
      const auto b = static_cast<std::size_t>(ib[static_cast<std::size_t>(k)]);
      Vec3 pa, pb, n;
      const double d = capsuleDistance(segs[a], radius[a], segs[b], radius[b], pa, pb, n);
      const auto i = static_cast<std::size_t>(k);
      // memcmp-equal doubles: the same bits, signed zeros included
      const double got[] = {o.dist[i], o.pax[i], o.pay[i], o.paz[i], o.pbx[i], o.pby[i], o.pbz[i], o.nx[i], o.ny[i], o.nz[i]};
      const double want[] = {d, pa.x(), pa.y(), pa.z(), pb.x(), pb.y(), pb.z(), n.x(), n.y(), n.z()};
      ASSERT_EQ(std::memcmp(got, want, sizeof got), 0)
          << simdLevelName(level) << " pair " << k << " ("
          << test::segCaseName(static_cast<SegCase>(k % static_cast<int>(SegCase::Count))) << "): distance " << got[0]
          << " vs " << want[0];
    }
  }
  EXPECT_GE(levels, 1);
  std::printf("[ CapsuleBatch ] best level here: %s\n", simdLevelName(bestSimdLevel()));
}

/// The bounding-sphere cull: the same flags at every SIMD width, and never a
/// pair dropped whose exact distance is below the threshold.
TEST(CapsuleBatch, SphereCullIsConservativeAndTheSameAtEveryWidth) {
  test::SegmentPairGenerator gen(31);
  std::vector<Segment> segs;
  std::vector<double> radius, spheres;
  std::vector<std::int32_t> ia, ib;
  constexpr int kN = 2001;
  for (int i = 0; i < 2 * kN; ++i) {
    const Vec3 c = gen.vec(0.2), d = gen.vec(0.2);
    segs.push_back(makeSegment(c - 0.5 * d, c + 0.5 * d));
    radius.push_back(gen.uni(0, 0.08));
    spheres.insert(spheres.end(), {c.x(), c.y(), c.z(), 0.5 * d.norm() + radius.back()});
  }
  for (int k = 0; k < kN; ++k) ia.push_back(2 * k), ib.push_back(2 * k + 1);
  while (ia.size() % kCapsuleBatchPad != 0) ia.push_back(0), ib.push_back(0);
  int culled = 0, kept = 0;
  for (double threshold : {-0.05, 0.0, 0.05, 0.2}) {
    std::vector<std::uint8_t> ref(ia.size());
    sphereCull(SimdLevel::Scalar, spheres.data(), ia.data(), ib.data(), kN, threshold, ref.data());
    for (int k = 0; k < kN; ++k) {
      const auto a = static_cast<std::size_t>(ia[static_cast<std::size_t>(k)]);
      const auto b = static_cast<std::size_t>(ib[static_cast<std::size_t>(k)]);
      Vec3 pa, pb, n;
      const double d = capsuleDistance(segs[a], radius[a], segs[b], radius[b], pa, pb, n);
      if (!ref[static_cast<std::size_t>(k)]) {
        ++culled;
        ASSERT_GE(d, threshold) << "pair " << k << " culled at " << threshold;
      } else {
        ++kept;
      }
    }
    for (SimdLevel level : {SimdLevel::Avx2, SimdLevel::Avx512}) {
      if (!simdLevelAvailable(level)) continue;
      std::vector<std::uint8_t> got(ia.size());
      sphereCull(level, spheres.data(), ia.data(), ib.data(), kN, threshold, got.data());
      for (int k = 0; k < kN; ++k)
        ASSERT_EQ(got[static_cast<std::size_t>(k)], ref[static_cast<std::size_t>(k)]) << simdLevelName(level) << " " << k;
    }
  }
  EXPECT_GT(culled, 1000);
  EXPECT_GT(kept, 1000);
}

/// The lane kernel flags exactly the cases it cannot answer, and answers the
/// rest as the branchy exact routine does (to rounding: it groups the sums
/// differently), spheres included.
TEST(CapsuleBatch, LaneKernelAgreesWithTheExactRoutineWhereItAnswers) {
  test::SegmentPairGenerator gen(77);
  int flagged = 0, answered = 0;
  for (int c = 0; c < static_cast<int>(SegCase::Count); ++c) {
    for (int i = 0; i < 3000; ++i) {
      const test::SegPair sp = gen.make(static_cast<SegCase>(c));
      const Segment A = makeSegment(sp.p0, sp.p1), B = makeSegment(sp.q0, sp.q1);
      const double ra = gen.uni(0, 0.1), rb = gen.uni(0, 0.1);
      const lanes::CapsuleIn<double> in{A.p0.x(), A.p0.y(), A.p0.z(), A.d.x(), A.d.y(), A.d.z(), A.dd, A.inv_dd, ra,
                                        B.p0.x(), B.p0.y(), B.p0.z(), B.d.x(), B.d.y(), B.d.z(), B.dd, B.inv_dd, rb};
      lanes::CapsuleOut<double> out;
      const bool flag = lanes::capsuleLanes(in, out);
      const bool parallel = A.dd > 0 && B.dd > 0 && A.d.cross(B.d).squaredNorm() <= 1e-24 * A.dd * B.dd;
      Vec3 pa, pb, n;
      const double d = capsuleDistanceExact(A, ra, B, rb, pa, pb, n);
      ASSERT_TRUE(flag || !parallel) << test::segCaseName(static_cast<SegCase>(c)) << " " << i;
      if (flag) {
        ++flagged;
        continue;
      }
      ++answered;
      const double tol = 1e-12 * (1.0 + (sp.p1 - sp.q0).norm() + (sp.p0 - sp.q1).norm());
      ASSERT_NEAR(out.dist, d, tol) << test::segCaseName(static_cast<SegCase>(c)) << " " << i;
      ASSERT_GT(d + ra + rb, 1e-12);  // not touching
      ASSERT_NEAR((Vec3(out.nx, out.ny, out.nz) - n).norm(), 0.0, 1e-6) << test::segCaseName(static_cast<SegCase>(c));
    }
  }
  // 7 cases x 3000: parallel, collinear, crossing and touching axes are
  // flagged (12,000); general, near-parallel and zero-length are answered.
  EXPECT_GT(flagged, 11000);
  EXPECT_GT(answered, 8000);
}

}  // namespace
}  // namespace sca::collision
