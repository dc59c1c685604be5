// Re-checks the facts about Debian's FCL 0.7.0 the fcl backend relies on, and
// measures FCL's capsule routine against the ssl one on the random pairs of
// the segment test (inflated to capsules).
#include <gtest/gtest.h>
#include <sca/collision/segment_distance.hpp>

#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <array>
#include <cstdio>
#include <memory>

#include "random_segments.hpp"

namespace sca::collision {
namespace {

/// An FCL capsule along p0 -> p1 (FCL's capsules are centred on local z).
/// Written independently of the backend: an angle-axis rotation of z onto d.
fcl::CollisionObjectd capsuleObject(const Vec3& p0, const Vec3& p1, double r) {
  const Vec3 d = p1 - p0;
  const double len = d.norm();
  fcl::Transform3d X = fcl::Transform3d::Identity();
  X.translation() = 0.5 * (p0 + p1);
  if (len > 0) {
    const Vec3 u = d / len;
    const Vec3 axis = Vec3::UnitZ().cross(u);
    const double angle = std::atan2(axis.norm(), u.z());
    if (axis.norm() > 1e-300) X.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
    else if (u.z() < 0) X.linear() = Eigen::AngleAxisd(M_PI, Vec3::UnitX()).toRotationMatrix();
  }
  return fcl::CollisionObjectd(std::make_shared<fcl::Capsuled>(r, len), X);
}

fcl::DistanceResultd fclDistance(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b, bool signed_ = false) {
  fcl::DistanceRequestd req;
  req.enable_nearest_points = true;
  req.enable_signed_distance = signed_;
  fcl::DistanceResultd res;
  fcl::distance(&a, &b, req, res);
  return res;
}

TEST(FclFacts, NearestPointsAreInWorldCoordinates) {
  const Vec3 a0(1, 2, 3), a1(1.5, 2, 3), b0(1.2, 2.5, 2), b1(1.2, 2.5, 4);
  const auto res = fclDistance(capsuleObject(a0, a1, 0.1), capsuleObject(b0, b1, 0.1));
  EXPECT_NEAR(res.min_distance, 0.3, 1e-12);
  EXPECT_NEAR((res.nearest_points[0] - Vec3(1.2, 2.1, 3)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((res.nearest_points[1] - Vec3(1.2, 2.4, 3)).norm(), 0.0, 1e-12);
}

TEST(FclFacts, CapsuleCapsulePenetrationIsSignedAndExact) {
  const auto res = fclDistance(capsuleObject(Vec3(0, 0, 0), Vec3(1, 0, 0), 0.2),
                               capsuleObject(Vec3(0.5, 0.1, -1), Vec3(0.5, 0.1, 1), 0.2));
  EXPECT_NEAR(res.min_distance, 0.1 - 0.4, 1e-12);
}

TEST(FclFacts, ZeroLengthCapsuleIsAnExactSphereEvenWhenPenetrating) {
  const auto res = fclDistance(capsuleObject(Vec3(0, 0, 0), Vec3(0, 0, 0), 0.3),
                               capsuleObject(Vec3(0.4, 0, 0), Vec3(0.4, 0, 0), 0.2));
  EXPECT_NEAR(res.min_distance, -0.1, 1e-12);
  EXPECT_NEAR((res.nearest_points[0] - Vec3(0.3, 0, 0)).norm(), 0.0, 1e-12);
}

TEST(FclFacts, SpherePenetrationReturnsMinusOneWhichIsWhySpheresAreZeroLengthCapsules) {
  fcl::CollisionObjectd a(std::make_shared<fcl::Sphered>(0.3), fcl::Transform3d::Identity());
  fcl::Transform3d X = fcl::Transform3d::Identity();
  X.translation() = Vec3(0.4, 0, 0);
  fcl::CollisionObjectd b(std::make_shared<fcl::Sphered>(0.2), X);
  EXPECT_EQ(fclDistance(a, b).min_distance, -1.0);  // not the depth -0.1
  const auto c = capsuleObject(Vec3(0.4, -1, 0), Vec3(0.4, 1, 0), 0.2);
  EXPECT_EQ(fclDistance(a, c).min_distance, -1.0);
}

TEST(FclVsSsl, CapsulePairsAgreeToFclsTolerance) {
  test::SegmentPairGenerator gen(4242);
  using test::SegCase;
  std::array<double, static_cast<int>(SegCase::Count)> max_d{}, max_p{};
  constexpr int kPerCase = 15000;
  for (int c = 0; c < static_cast<int>(SegCase::Count); ++c) {
    for (int i = 0; i < kPerCase; ++i) {
      const test::SegPair sp = gen.make(static_cast<SegCase>(c));
      const double ra = gen.uni(0, 0.1), rb = gen.uni(0, 0.1);
      Vec3 pa, pb, n;
      const double d = capsuleDistance(sp.p0, sp.p1, ra, sp.q0, sp.q1, rb, pa, pb, n);
      const auto res = fclDistance(capsuleObject(sp.p0, sp.p1, ra), capsuleObject(sp.q0, sp.q1, rb));
      const double dd = std::abs(res.min_distance - d);
      max_d[c] = std::max(max_d[c], dd);
      // FCL's clamped method loses accuracy for near-parallel axes only (measured 6e-8 m)
      ASSERT_LT(dd, c == static_cast<int>(SegCase::NearParallel) ? 1e-6 : 1e-12) << segCaseName(static_cast<SegCase>(c)) << " " << i;
      if (d > 1e-6 && c != static_cast<int>(SegCase::NearParallel) && c != static_cast<int>(SegCase::Parallel) &&
          c != static_cast<int>(SegCase::Collinear)) {  // unique closest points
        const double dp = std::max((res.nearest_points[0] - pa).norm(), (res.nearest_points[1] - pb).norm());
        max_p[c] = std::max(max_p[c], dp);
        ASSERT_LT(dp, 1e-6);
      }
    }
  }
  for (int c = 0; c < static_cast<int>(SegCase::Count); ++c) {
    std::printf("[ fcl vs ssl ] %-13s max |d_fcl - d_ssl| = %.3g m, max point difference %.3g m\n",
                segCaseName(static_cast<SegCase>(c)), max_d[c], max_p[c]);
  }
}

}  // namespace
}  // namespace sca::collision
