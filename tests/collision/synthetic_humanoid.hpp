#pragma once
// A small synthetic humanoid-like collision model (17 links, 2 of them without
// geometry, capsules and spheres, coarse enclosing fine) and random link poses,
// for tests and benchmarks that must not depend on control/ or models/.
#include <sca/collision/model.hpp>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace sca::collision::test {

struct SyntheticRobot {
  CollisionModel model;
  std::vector<int> parent;
  std::vector<Vec3> origin;  ///< joint position in the parent link frame (standing pose)
};

inline Primitive makePrim(int link, Layer layer, Vec3 p0, Vec3 p1, double r, std::string name = {}) {
  Primitive p;
  p.link = link;
  p.layer = layer;
  p.p0_L = p0;
  p.p1_L = p1;
  p.radius = r;
  p.name = std::move(name);
  return p;
}

/// Adds a link whose coarse capsule p0 -> p1 (radius R) encloses `n_fine` fine
/// primitives: capsules/spheres whose axes lie within `off` of the coarse axis
/// and whose radius r satisfies off + r <= R (so the fine one is inside).
inline void addLink(SyntheticRobot& rb, const std::string& name, int parent, Vec3 p0, Vec3 p1, double R,
                    int n_fine, Vec3 origin = Vec3::Zero()) {
  const int id = rb.model.numLinks();
  rb.model.link_names.push_back(name);
  rb.parent.push_back(parent);
  rb.origin.push_back(origin);
  if (R <= 0) return;  // a link without geometry
  rb.model.coarse.push_back(makePrim(id, Layer::Coarse, p0, p1, R));
  const Vec3 side = (p1 - p0).norm() > 0 ? (p1 - p0).unitOrthogonal() : Vec3::UnitX();
  for (int k = 0; k < n_fine; ++k) {
    const double s0 = double(k) / n_fine, s1 = double(k + 1) / n_fine;
    const double off = (k % 2 == 0 ? 0.3 : -0.3) * R;
    const Vec3 a = p0 + s0 * (p1 - p0) + off * side, b = p0 + s1 * (p1 - p0) + off * side;
    if (k == n_fine - 1 && n_fine > 1) {
      rb.model.fine.push_back(makePrim(id, Layer::Fine, b, b, 0.6 * R, name + "_ball"));
    } else {
      rb.model.fine.push_back(makePrim(id, Layer::Fine, a, b, 0.65 * R, name + "_f" + std::to_string(k)));
    }
  }
}

inline SyntheticRobot syntheticHumanoid() {
  SyntheticRobot rb;
  const Vec3 z = Vec3::UnitZ();
  addLink(rb, "pelvis", -1, Vec3(0, -0.06, 0), Vec3(0, 0.06, 0), 0.11, 2, Vec3(0, 0, 0.9));
  addLink(rb, "torso", 0, Vec3(0, 0, 0.1), Vec3(0, 0, 0.35), 0.16, 4, Vec3(0, 0, 0.05));
  addLink(rb, "head", 1, 0.1 * z, 0.1 * z, 0.11, 0, Vec3(0, 0, 0.55));
  for (int side = 0; side < 2; ++side) {
    const std::string s = side == 0 ? "l_" : "r_";
    const double y = side == 0 ? 1.0 : -1.0;
    const int torso = 1;
    const int ua = rb.model.numLinks();
    addLink(rb, s + "upper_arm", torso, Vec3(0, 0, -0.03), Vec3(0, 0, -0.25), 0.05, 2, Vec3(0, 0.24 * y, 0.4));
    addLink(rb, s + "forearm", ua, Vec3(0, 0, 0), Vec3(0, 0, -0.22), 0.045, 2, Vec3(0, 0, -0.28));
    addLink(rb, s + "hand", ua + 1, Vec3(0, 0, 0.03), Vec3(0, 0, -0.07), 0.04, 3, Vec3(0, 0, -0.29));
    const int hip = rb.model.numLinks();
    addLink(rb, s + "hip_yaw", 0, Vec3::Zero(), Vec3::Zero(), 0.0, 0, Vec3(0, 0.1 * y, -0.08));  // no geometry
    addLink(rb, s + "thigh", hip, Vec3(0, 0, -0.03), Vec3(0, 0, -0.33), 0.075, 2);
    addLink(rb, s + "shin", hip + 1, Vec3(0, 0, -0.03), Vec3(0, 0, -0.33), 0.065, 2, Vec3(0, 0, -0.37));
    addLink(rb, s + "foot", hip + 2, Vec3(-0.04, 0, -0.05), Vec3(0.13, 0, -0.05), 0.045, 0, Vec3(0, 0, -0.37));
  }
  return rb;
}

/// N links with one capsule each (fine = coarse), no tree: for the scaling
/// benchmark. Placed by randomLinkPoses in a box whose volume grows with N so
/// the density stays that of a humanoid (~17 capsules in 0.5 x 0.4 x 1.2 m).
inline SyntheticRobot scatteredCapsules(int n, unsigned seed) {
  SyntheticRobot rb;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> len(0.05, 0.3), rad(0.03, 0.1);
  for (int i = 0; i < n; ++i) {
    const double L = len(rng);
    addLink(rb, "c" + std::to_string(i), -1, Vec3(0, 0, -0.5 * L), Vec3(0, 0, 0.5 * L), rad(rng), 0);
  }
  return rb;
}

/// Random link poses: uniform rotations, positions uniform in a humanoid-sized
/// box scaled so that `n_links` primitives keep a humanoid's density.
inline std::vector<Pose> randomLinkPoses(int n_links, std::mt19937& rng, int density_links = 17) {
  const double k = std::cbrt(std::max(1.0, double(n_links) / density_links));
  std::uniform_real_distribution<double> ux(-0.25 * k, 0.25 * k), uy(-0.2 * k, 0.2 * k), uz(0.0, 1.2 * k);
  std::normal_distribution<double> g(0, 1);
  std::vector<Pose> X(static_cast<std::size_t>(n_links), Pose::Identity());
  for (auto& x : X) {
    Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
    q.normalize();
    x.linear() = q.toRotationMatrix();
    x.translation() = Vec3(ux(rng), uy(rng), uz(rng));
  }
  return X;
}

/// Link poses of a plausible posture: forward kinematics down the tree, each
/// joint at its standing-pose origin rotated by a random angle (up to
/// max_angle) about a random axis. Arms swing widely, so pairs come close.
inline std::vector<Pose> humanoidPoses(const SyntheticRobot& rb, std::mt19937& rng, double max_angle = 1.2) {
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> ang(-max_angle, max_angle);
  std::vector<Pose> X(rb.parent.size(), Pose::Identity());
  for (std::size_t i = 0; i < rb.parent.size(); ++i) {  // parents come first
    Pose joint = Pose::Identity();
    joint.translation() = rb.origin[i];
    const Vec3 axis = Vec3(g(rng), g(rng), g(rng)).normalized();
    joint.linear() = Eigen::AngleAxisd(rb.parent[i] < 0 ? 0.0 : ang(rng), axis).toRotationMatrix();
    X[i] = rb.parent[i] < 0 ? joint : X[static_cast<std::size_t>(rb.parent[i])] * joint;
  }
  return X;
}

}  // namespace sca::collision::test
