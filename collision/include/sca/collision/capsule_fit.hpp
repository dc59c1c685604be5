#pragma once
// Fitting sphere-swept lines (capsules) to point sets: the coarse and fine
// layers of section II of the paper, made from a robot's collision meshes
// instead of by hand. Pure geometry: points in, capsules out.
//
// Enclosure holds by construction: whatever the optimiser returns, the final
// radius is the largest distance of any point (and any required capsule's
// surface) to the segment, so every input lies inside.
#include <sca/collision/primitives.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace sca::collision {

/// A capsule without a link: segment [p0, p1] swept by radius (p0 == p1 is a sphere).
struct Capsule {
  Vec3 p0 = Vec3::Zero();
  Vec3 p1 = Vec3::Zero();
  double radius = 0.0;
  double volume() const;  ///< pi r^2 L + 4/3 pi r^3
};

/// Distance of x to the segment [c.p0, c.p1].
double segmentDistance(const Capsule& c, const Vec3& x);
/// True when x lies inside c (distance to the segment <= radius + tol).
bool contains(const Capsule& c, const Vec3& x, double tol = 1e-9);
/// True when capsule b lies inside capsule a: dist(b.p_i, seg a) + r_b <= r_a
/// at both ends of b (the distance to a segment is convex along b's segment).
bool contains(const Capsule& a, const Capsule& b, double tol = 1e-9);
/// Smallest radius r' >= c.radius with contains({c.p0, c.p1, r'}, b).
double radiusToEnclose(const Capsule& c, const Capsule& b);

/// What must be enclosed: points, plus capsules/spheres taken over exactly
/// from URDF primitives (a sphere, a cylinder's enclosing capsule), plus the
/// surface triangles between the points (mesh faces, box faces): every point
/// of each triangle, not only its corners, ends up inside the fine layer.
struct FitInput {
  std::vector<Vec3> points;
  std::vector<Capsule> capsules;
  std::vector<std::array<Vec3, 3>> triangles;  ///< their corners are among `points`
  bool empty() const { return points.empty() && capsules.empty(); }
};

struct FitOptions {
  int max_fine = 4;              ///< K: at most this many fine primitives
  int max_fit_points = 500;      ///< the optimiser sees a subsample of this size
  std::uint64_t seed = 1;        ///< subsample / k-means seeding (deterministic)
};

/// Enclosing capsule of the input, near minimum volume: start from the
/// principal axes, Nelder-Mead over axis direction, axis offset and radius on a
/// subsample, then the exact radius over every point and capsule.
Capsule fitCapsule(const FitInput& in, const FitOptions& options = {});

struct LayerFit {
  Capsule coarse;
  std::vector<Capsule> fine;     ///< together they enclose every input; each inside coarse
};

/// Coarse capsule plus up to K fine ones (k-means clusters of the points, the
/// required capsules as they are). Picks the number of clusters k <= K with the
/// smallest fine union volume (more pieces only when 20 % tighter). A
/// triangle whose corners lie in different fine pieces is covered by pieces
/// of itself (coverTriangle). The coarse radius
/// grows until it encloses every fine primitive (DESIGN.md: a coarse distance
/// never exceeds the fine one).
LayerFit fitLayers(const FitInput& in, const FitOptions& options = {});

/// Makes the union of `pieces` hold every point of triangle (a, b, c): a
/// capsule is convex, so a triangle whose corners lie in one piece lies in it;
/// otherwise the triangle is split at its edge midpoints into four and each
/// part is covered so, down to `depth` splits, where the piece that needs the
/// least growth grows its radius to hold the part. Returns the largest growth.
double coverTriangle(std::vector<Capsule>& pieces, const Vec3& a, const Vec3& b, const Vec3& c, int depth = 8);

/// Monte-Carlo estimate of the volume of a union of capsules (deterministic
/// for a given seed; `samples` points in the bounding box of the union).
double unionVolume(const std::vector<Capsule>& capsules, std::uint64_t seed = 1, int samples = 6000);

/// Volume of the convex hull of `points`, as an upper bound: the polytope of
/// 406 support planes, its volume by fixed-seed Monte Carlo (about +1 % for
/// round shapes, +-1 % noise; see capsule_fit.cpp). 0 for < 4 points or a flat set.
double convexHullVolume(const std::vector<Vec3>& points);

}  // namespace sca::collision
