// Capsule fitting on synthetic point sets. Oracles: brute-force point-to-
// segment distances (enclosure), known volumes of the generating shapes.
#include <sca/collision/capsule_fit.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace sca::collision;

namespace {

std::vector<Vec3> cylinderSurface(double r, double L, int n, std::uint64_t seed, const Eigen::Isometry3d& X) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec3> p;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * u(rng);
    p.push_back(X * Vec3(r * std::cos(a), r * std::sin(a), (u(rng) - 0.5) * L));
  }
  for (int i = 0; i < 64; ++i) {  // rims, so the ends are really there
    const double a = 2 * M_PI * i / 64;
    for (double z : {-0.5 * L, 0.5 * L}) p.push_back(X * Vec3(r * std::cos(a), r * std::sin(a), z));
  }
  return p;
}

Eigen::Isometry3d somePose() {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  X.translation() = Vec3(0.3, -0.2, 0.5);
  return X;
}

void expectEncloses(const Capsule& c, const FitInput& in) {
  for (const Vec3& p : in.points) ASSERT_TRUE(contains(c, p, 1e-12)) << segmentDistance(c, p) - c.radius;
  for (const Capsule& b : in.capsules) ASSERT_TRUE(contains(c, b, 1e-12));
}

}  // namespace

TEST(CapsuleFit, CylinderPointsGiveTheCylindersCapsule) {
  const double r = 0.05, L = 0.3;
  FitInput in;
  in.points = cylinderSurface(r, L, 5000, 1, somePose());
  const Capsule c = fitCapsule(in);
  expectEncloses(c, in);
  const double ideal = Capsule{Vec3::Zero(), Vec3::UnitZ() * L, r}.volume();
  EXPECT_LT(c.volume(), 1.03 * ideal);  // the capsule on the axis is optimal for a long cylinder
  EXPECT_GT(c.volume(), 0.9 * ideal);   // and we cannot beat it by much (points on the rims)
  // Axis found: parallel to the cylinder's z axis.
  const Vec3 axis = (c.p1 - c.p0).normalized();
  EXPECT_GT(std::abs(axis.dot(somePose().linear().col(2))), 0.999);
}

TEST(CapsuleFit, SpherePointsGiveASphere) {
  std::mt19937_64 rng(2);
  std::normal_distribution<double> g;
  FitInput in;
  for (int i = 0; i < 3000; ++i) in.points.push_back(Vec3(1, 2, 3) + 0.1 * Vec3(g(rng), g(rng), g(rng)).normalized());
  const Capsule c = fitCapsule(in);
  expectEncloses(c, in);
  EXPECT_LT(c.volume(), 1.05 * 4.0 / 3.0 * M_PI * 1e-3);
  EXPECT_LT((c.p1 - c.p0).norm(), 0.02);
}

TEST(CapsuleFit, PrimitivesMapExactly) {
  FitInput sphere;
  sphere.capsules.push_back({Vec3(1, 0, 0), Vec3(1, 0, 0), 0.2});
  const Capsule s = fitCapsule(sphere);
  EXPECT_EQ(s.p0, Vec3(1, 0, 0));
  EXPECT_EQ(s.radius, 0.2);
  const LayerFit layers = fitLayers(sphere);
  ASSERT_EQ(layers.fine.size(), 1u);
  EXPECT_EQ(layers.fine[0].radius, 0.2);
}

TEST(CapsuleFit, BoxCornersAreEnclosedAndVolumeIsReasonable) {
  FitInput in;
  const Eigen::Isometry3d X = somePose();
  for (int i = 0; i < 8; ++i)
    in.points.push_back(X * Vec3((i & 1) ? 0.2 : -0.2, (i & 2) ? 0.05 : -0.05, (i & 4) ? 0.03 : -0.03));
  const Capsule c = fitCapsule(in);
  expectEncloses(c, in);
  // Any enclosing capsule holds the box's circumsphere-in-cross-section:
  // a capsule along x with radius |(0.05, 0.03)| is feasible: we must do no worse.
  const double feasible = Capsule{Vec3(-0.2, 0, 0), Vec3(0.2, 0, 0), std::hypot(0.05, 0.03)}.volume();
  EXPECT_LE(c.volume(), 1.001 * feasible);
}

TEST(CapsuleFit, FineLayerEnclosesPointsAndCoarseEnclosesFine) {
  // An L shape: two bars at right angles. The fine layer should split it.
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0, 1);
  FitInput in;
  for (int i = 0; i < 4000; ++i) in.points.push_back(Vec3(0.4 * u(rng), 0.04 * u(rng), 0.04 * u(rng)));
  for (int i = 0; i < 4000; ++i) in.points.push_back(Vec3(0.04 * u(rng), 0.4 * u(rng), 0.04 * u(rng)));
  in.capsules.push_back({Vec3(0.4, 0, 0), Vec3(0.4, 0, 0), 0.03});  // a sphere at the end
  FitOptions o;
  o.max_fine = 4;
  const LayerFit f = fitLayers(in, o);
  expectEncloses(f.coarse, in);
  ASSERT_GE(f.fine.size(), 2u);
  ASSERT_LE(f.fine.size(), 4u);
  for (const Capsule& fine : f.fine) EXPECT_TRUE(contains(f.coarse, fine, 1e-12));
  for (const Vec3& p : in.points) {
    bool inside = false;
    for (const Capsule& fine : f.fine) inside = inside || contains(fine, p, 1e-12);
    ASSERT_TRUE(inside);
  }
  double sum = 0;
  for (const Capsule& fine : f.fine) sum += fine.volume();
  EXPECT_LT(sum, 0.6 * f.coarse.volume());  // two bars are much tighter than one capsule round the L
}

TEST(CapsuleFit, CapsuleInCapsuleTest) {
  const Capsule a{Vec3(0, 0, 0), Vec3(1, 0, 0), 0.5};
  EXPECT_TRUE(contains(a, Capsule{Vec3(0.2, 0.1, 0), Vec3(0.8, -0.1, 0), 0.3}));
  EXPECT_FALSE(contains(a, Capsule{Vec3(-0.2, 0, 0), Vec3(0.8, 0, 0), 0.31}));  // pokes out beyond p0
  const Capsule b{Vec3(-0.2, 0, 0), Vec3(0.8, 0, 0), 0.31};
  const double r = radiusToEnclose(a, b);
  EXPECT_NEAR(r, 0.51, 1e-12);
}

TEST(ConvexHullVolume, KnownShapes) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vec3> cube;
  for (int i = 0; i < 8; ++i) cube.push_back(Vec3((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1));
  for (int i = 0; i < 1000; ++i) cube.push_back(Vec3(u(rng), u(rng), u(rng)));
  EXPECT_NEAR(convexHullVolume(cube), 8.0, 8.0 * 0.01);
  std::vector<Vec3> sphere;
  for (int i = 0; i < 5000; ++i) sphere.push_back(Vec3(u(rng), u(rng), u(rng)).normalized());
  const double vs = convexHullVolume(sphere);
  EXPECT_GT(vs, 0.98 * 4.0 / 3.0 * M_PI);  // an upper bound of the hull, noise 1 %
  EXPECT_LT(vs, 1.03 * 4.0 / 3.0 * M_PI);
  EXPECT_EQ(convexHullVolume({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0)}), 0.0);  // flat
}

// A triangle whose corners lie in two different capsules is covered
// everywhere, not only at its corners: two pieces end-to-end with a 2 cm gap
// between their segments leave a waist, and a long triangle whose corners
// lie in them passes through it 1.7 mm outside both until coverTriangle grows
// the pieces (as a fitted mesh triangle spanning two fine pieces does).
TEST(CoverTriangle, ATriangleAcrossTwoPiecesIsCoveredEverywhere) {
  std::vector<Capsule> pieces{{Vec3(0, 0, 0), Vec3(0.2, 0, 0), 0.02}, {Vec3(0.22, 0, 0), Vec3(0.4, 0, 0), 0.02}};
  const Vec3 a(0, 0.019, 0), b(0.4, 0.019, 0), c(0.4, -0.019, 0);
  auto worst = [&] {
    double w = -1;
    for (int i = 0; i <= 40; ++i)
      for (int j = 0; i + j <= 40; ++j) {
        const Vec3 p = a + (b - a) * (i / 40.0) + (c - a) * (j / 40.0);
        double d = 1e9;
        for (const Capsule& f : pieces) d = std::min(d, segmentDistance(f, p) - f.radius);
        w = std::max(w, d);
      }
    return w;
  };
  ASSERT_GT(worst(), 1e-3);  // the corners are inside, the waist is not
  const double grew = coverTriangle(pieces, a, b, c);
  EXPECT_GT(grew, 0.0);
  EXPECT_LE(worst(), 1e-12);
  // Splitting keeps the growth to the waist's depth: no piece grows to hold
  // the whole 0.4 m triangle (that would take a radius of about 0.2 m).
  for (const Capsule& f : pieces) EXPECT_LT(f.radius, 0.025);
  // A triangle inside one piece changes nothing.
  const auto before = pieces;
  EXPECT_EQ(coverTriangle(pieces, Vec3(0, 0, 0), Vec3(0.1, 0, 0), Vec3(0.05, 0.01, 0)), 0.0);
  for (std::size_t i = 0; i < pieces.size(); ++i) EXPECT_EQ(pieces[i].radius, before[i].radius);
}
