#pragma once
// Geometric primitives of the paper's section II: sphere-swept lines (capsules)
// and spheres. A sphere is a capsule whose segment has zero length.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>

namespace sca::collision {

using Vec3 = Eigen::Vector3d;
using Pose = Eigen::Isometry3d;  // X_WL: link frame L expressed in world W

enum class Layer : std::uint8_t { Coarse = 0, Fine = 1 };

inline const char* layerName(Layer l) { return l == Layer::Coarse ? "coarse" : "fine"; }

/// A capsule (sphere-swept line) fixed to one link. p0_L == p1_L is a sphere.
struct Primitive {
  int link = -1;            ///< link id (index into CollisionModel::link_names)
  Layer layer = Layer::Coarse;
  Vec3 p0_L = Vec3::Zero(); ///< segment start, link frame
  Vec3 p1_L = Vec3::Zero(); ///< segment end, link frame
  double radius = 0.0;      ///< sweep radius [m], >= 0
  std::string name;         ///< optional label from the sidecar

  bool isSphere() const { return p0_L == p1_L; }
};

/// The primitive posed in world coordinates; refreshed once per step.
struct WorldPrimitive {
  Vec3 p0_W = Vec3::Zero();
  Vec3 p1_W = Vec3::Zero();
  double radius = 0.0;
};

}  // namespace sca::collision
