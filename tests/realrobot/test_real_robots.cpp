// The public robots of ../shared/robots: fit, enclosure of every collision
// vertex, mesh placement against the kinematics, the written model loads.
// Skips with a message when a robot folder is absent.
#include <sca/collision/sidecar.hpp>
#include <sca/control/kinematics.hpp>
#include <sca/control/robot.hpp>
#include <sca/control/urdf_options.hpp>
#include <sca/modeling/arm_chains.hpp>
#include <sca/modeling/collision_pairs.hpp>
#include <sca/modeling/fit_model.hpp>
#include <sca/modeling/urdf_geometry.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <map>

using namespace sca::control;
using namespace sca::modeling;
namespace fs = std::filesystem;

namespace {

struct RobotCase {
  const char* folder;
  const char* urdf;  // inside the folder
  double joint_tolerance;  // [m] joint origin to its links' fine geometry
};

class RealRobot : public ::testing::TestWithParam<RobotCase> {};

double distanceToPrimitives(const std::vector<sca::collision::Capsule>& caps, const Vec3& p) {
  double d = 1e9;
  for (const auto& c : caps) d = std::min(d, sca::collision::segmentDistance(c, p) - c.radius);
  return d;
}

}  // namespace

TEST_P(RealRobot, FitEnclosesEveryVertexLinesUpAndLoads) {
  const fs::path folder = fs::path(SCA_SHARED_DIR) / "robots" / GetParam().folder;
  const fs::path urdf = folder / GetParam().urdf;
  if (!fs::exists(urdf)) GTEST_SKIP() << "robot not available: " << urdf << " is absent (../shared/robots)";

  UrdfOptions uo;
  uo.floating_root_as_fixed = true;
  const KinematicModel kin = loadUrdf(urdf.string(), uo);
  const UrdfGeometry geometry = readUrdfGeometry(urdf.string(), kin);
  FitUrdfOptions fo;
  const ModelFit fit = fitGeometry(geometry, fo);
  ASSERT_EQ(fit.links.size(), geometry.links.size());

  // Every collision vertex (all of them, not the optimiser's subsample) inside
  // the coarse capsule and inside at least one fine primitive; coarse holds fine.
  std::size_t vertices = 0;
  for (std::size_t l = 0; l < fit.links.size(); ++l) {
    const auto& in = geometry.links[l].enclose_L;
    const auto& lf = fit.links[l].layers;
    for (const Vec3& p : in.points) {
      ASSERT_TRUE(sca::collision::contains(lf.coarse, p, 1e-12)) << fit.links[l].link;
      ASSERT_LE(distanceToPrimitives(lf.fine, p), 1e-12) << fit.links[l].link;
    }
    for (const auto& c : in.capsules) {
      ASSERT_TRUE(sca::collision::contains(lf.coarse, c, 1e-12)) << fit.links[l].link;
      bool in_fine = false;
      for (const auto& f : lf.fine) in_fine = in_fine || sca::collision::contains(f, c, 1e-12);
      ASSERT_TRUE(in_fine) << fit.links[l].link;
    }
    for (const auto& f : lf.fine) ASSERT_TRUE(sca::collision::contains(lf.coarse, f, 1e-12)) << fit.links[l].link;
    vertices += in.points.size();
  }

  // Meshes line up with the kinematics: each movable joint whose parent or
  // child carries geometry has its origin within 3 cm of that fine geometry
  // (6 cm for H1: its vendor-placed primitives leave a 5 cm gap at the knee;
  // it has no meshes, so this only guards the origin/axis reading there).
  std::map<std::string, const LinkFit*> by_name;
  for (const LinkFit& lf : fit.links) by_name[lf.link] = &lf;
  int checked = 0, near = 0;
  std::string far;
  for (const Joint& j : kin.joints) {
    if (j.q_index < 0) continue;
    const auto parent = by_name.find(kin.link_names[static_cast<std::size_t>(j.parent_link)]);
    const auto child = by_name.find(kin.link_names[static_cast<std::size_t>(j.child_link)]);
    if (parent == by_name.end() && child == by_name.end()) continue;
    double d = 1e9;
    if (parent != by_name.end()) d = std::min(d, distanceToPrimitives(parent->second->layers.fine, j.X_PJ.translation()));
    if (child != by_name.end()) d = std::min(d, distanceToPrimitives(child->second->layers.fine, Vec3::Zero()));
    ++checked;
    if (d < GetParam().joint_tolerance) ++near;
    else far += " " + j.name + "(" + std::to_string(d) + ")";
  }
  EXPECT_GT(checked, 10);
  EXPECT_EQ(near, checked) << "joints farther than the tolerance from their links' geometry:" << far;

  // The written model loads (sidecar + manifest), pairs analysed, arms found.
  const fs::path out = fs::temp_directory_path() / ("sca_real_" + std::string(GetParam().folder) + "_" + std::to_string(::getpid()));
  fs::create_directories(out);
  writeSidecar((out / "m.collision.yaml").string(), fit);
  ArmGuess arms = guessArms(kin);
  placeHandPoints(arms, kin, fit);
  writeManifest((out / "robot.yaml").string(), kin.name, fs::absolute(urdf).string(), "m.collision.yaml", kin, arms, false);
  const RobotDescription robot = loadRobot(out.string());
  ASSERT_EQ(robot.effector_links.size(), 2u);
  // Each hand point is one that at least four arm joints move (H1's elbow
  // link origin is moved by three: its point goes to the forearm's end), at
  // the middle of every joint range.
  {
    VecX q_mid = robot.q_rest;
    for (int i = 0; i < robot.kin.nq; ++i)
      if (std::isfinite(robot.kin.q_lower[i]) && std::isfinite(robot.kin.q_upper[i]))
        q_mid[i] = 0.5 * (robot.kin.q_lower[i] + robot.kin.q_upper[i]);
    KinematicData data(robot.kin);
    forwardKinematics(robot.kin, q_mid, data);
    Eigen::Matrix<double, 3, Eigen::Dynamic> J(3, robot.kin.nq);
    for (int side = 0; side < 2; ++side) {
      const int link = robot.effector_links[static_cast<std::size_t>(side)];
      pointJacobian(robot.kin, data, link, data.X_WL[static_cast<std::size_t>(link)].translation(), J);
      int moving = 0;
      for (int i : arms.arm_q[side]) moving += J.col(i).norm() > 1e-3 ? 1 : 0;
      EXPECT_GE(moving, 4) << robot.effector_names[static_cast<std::size_t>(side)];
    }
  }
  EXPECT_FALSE(robot.locked_q.empty());  // legs (and head) hold their posture
  PairOptions po;
  po.samples = 200;
  const auto verdicts = analysePairs(robot, po);
  const int enabled = writeSrdf((out / "m.srdf").string(), robot, verdicts, false);
  const RobotDescription with_pairs = loadRobot(out.string(), (out / "m.srdf").string());
  EXPECT_EQ(static_cast<int>(with_pairs.collision.allowed_pairs.size()), enabled);
  fs::remove_all(out);

  double med = 0, mx = 0, fmed = 0, fmx = 0;
  volumeRatioStats(fit, med, mx);
  volumeRatioStats(fit, fmed, fmx, true);
  std::size_t fine = 0;
  for (const LinkFit& lf : fit.links) fine += lf.layers.fine.size();
  std::cout << "[" << GetParam().folder << "] " << kin.link_names.size() << " links, " << fit.links.size()
            << " with geometry; coarse " << fit.links.size() << ", fine " << fine << "; " << vertices
            << " points enclosed; joints near geometry " << near << "/" << checked << "; enabled pairs " << enabled
            << "; capsule/hull coarse median " << med << " max " << mx << ", fine median " << fmed << " max " << fmx
            << "\n  arms: " << arms.explanation << "\n";
  for (const auto& n : fit.notes) std::cout << "  note: " << n << "\n";
  printFitReport(fit, std::cout);
  EXPECT_LT(med, 3.0);
}

INSTANTIATE_TEST_SUITE_P(SharedRobots, RealRobot,
                         ::testing::Values(RobotCase{"unitree_h1", "h1_description/urdf/h1.urdf", 0.06},
                                           RobotCase{"icub", "example-robot-data/robots/icub_description/robots/icub.urdf", 0.03},
                                           RobotCase{"unitree_g1", "g1_description/g1_29dof_rev_1_0.urdf", 0.03}),
                         [](const auto& info) { return std::string(info.param.folder); });

// Every point of the collision surface, not only the vertices, lies inside
// both layers: each mesh and box triangle is sampled on a barycentric grid
// (edge midpoints and interior points, which lie between vertices that two
// fine pieces may share out between them), on every shared robot.
struct SurfaceCase {
  const char* folder;
  const char* urdf;          // inside the folder
  const char* package_root;  // inside the folder
};
class SurfaceEnclosure : public ::testing::TestWithParam<SurfaceCase> {};

/// A shared robot read and fitted as `sca fit` does (the root fixed).
struct Fitted {
  KinematicModel kin;
  UrdfGeometry geometry;
  ModelFit fit;
};
Fitted fitShared(const SurfaceCase& c) {
  const fs::path folder = fs::path(SCA_SHARED_DIR) / "robots" / c.folder;
  UrdfOptions uo;
  uo.floating_root_as_fixed = true;
  Fitted f{loadUrdf((folder / c.urdf).string(), uo), {}, {}};
  GeometryOptions go;
  go.package_paths = {(folder / c.package_root).string()};
  f.geometry = readUrdfGeometry((folder / c.urdf).string(), f.kin, go);
  f.fit = fitGeometry(f.geometry, FitUrdfOptions{});
  return f;
}

TEST_P(SurfaceEnclosure, EveryTrianglePointInsideTheFineAndTheCoarseLayer) {
  const fs::path urdf = fs::path(SCA_SHARED_DIR) / "robots" / GetParam().folder / GetParam().urdf;
  if (!fs::exists(urdf)) GTEST_SKIP() << "robot not available: " << urdf << " is absent (../shared/robots)";
  const Fitted f = fitShared(GetParam());
  const UrdfGeometry& geometry = f.geometry;
  const ModelFit& fit = f.fit;
  ASSERT_EQ(fit.links.size(), geometry.links.size());
  constexpr int n = 4;  // grid steps per edge
  std::size_t triangles = 0, samples = 0;
  for (std::size_t l = 0; l < fit.links.size(); ++l) {
    const auto& lf = fit.links[l].layers;
    double worst_fine = -1e9, worst_coarse = -1e9;
    for (const auto& t : geometry.links[l].enclose_L.triangles) {
      ++triangles;
      for (int i = 0; i <= n; ++i)
        for (int j = 0; i + j <= n; ++j) {
          const Vec3 p = t[0] + (t[1] - t[0]) * (double(i) / n) + (t[2] - t[0]) * (double(j) / n);
          worst_fine = std::max(worst_fine, distanceToPrimitives(lf.fine, p));
          worst_coarse = std::max(worst_coarse, sca::collision::segmentDistance(lf.coarse, p) - lf.coarse.radius);
          ++samples;
        }
    }
    EXPECT_LE(worst_fine, 1e-6) << fit.links[l].link << ": a surface point lies outside the fine layer";
    EXPECT_LE(worst_coarse, 1e-6) << fit.links[l].link << ": a surface point lies outside the coarse capsule";
  }
  EXPECT_GT(triangles, 0u);  // H1 is primitives only: its boxes
  std::cout << "[" << GetParam().folder << "] " << triangles << " triangles, " << samples << " surface points checked\n";
}

INSTANTIATE_TEST_SUITE_P(
    SharedRobots, SurfaceEnclosure,
    ::testing::Values(SurfaceCase{"unitree_h1", "h1_description/urdf/h1.urdf", "."},
                      SurfaceCase{"icub", "example-robot-data/robots/icub_description/robots/icub.urdf",
                                  "example-robot-data/robots"},
                      SurfaceCase{"unitree_g1", "g1_description/g1_29dof_rev_1_0.urdf", "."},
                      SurfaceCase{"pr2", "example-robot-data/robots/pr2_description/urdf/pr2.urdf", "example-robot-data"},
                      SurfaceCase{"baxter", "example-robot-data/robots/baxter_description/urdf/baxter.urdf",
                                  "example-robot-data"},
                      SurfaceCase{"dexmate_vega", "dexmate-urdf/robots/humanoid/vega_1/vega.urdf", "dexmate-urdf"}),
    [](const auto& info) { return std::string(info.param.folder); });

// Left and right links fit as mirror images: at the zero posture (clamped to
// the limits), every link named with a side prefix and its twin have coarse
// capsules whose centres mirror across the root's x-z plane (y -> -y). A mesh file read with the wrong up axis puts its
// capsule centimetres off (iCub's r_shoulder_1: 10 cm). The tolerance is
// 2 cm: Baxter's gripper fingers stand 1.4 cm from mirroring at the zero
// posture by their own joint ranges (box primitives, no mesh involved).
TEST_P(SurfaceEnclosure, LeftAndRightLinksFitAsMirrorImages) {
  const fs::path urdf = fs::path(SCA_SHARED_DIR) / "robots" / GetParam().folder / GetParam().urdf;
  if (!fs::exists(urdf)) GTEST_SKIP() << "robot not available: " << urdf << " is absent (../shared/robots)";
  const Fitted f = fitShared(GetParam());
  const KinematicModel& kin = f.kin;
  const UrdfGeometry& geometry = f.geometry;
  const ModelFit& fit = f.fit;
  VecX q = VecX::Zero(kin.nq);
  for (int i = 0; i < kin.nq; ++i) q[i] = std::clamp(0.0, kin.q_lower[i], kin.q_upper[i]);
  KinematicData data(kin);
  forwardKinematics(kin, q, data);
  std::map<std::string, Vec3> centre;
  for (const LinkFit& lf : fit.links) {
    const auto it = std::find(kin.link_names.begin(), kin.link_names.end(), lf.link);
    ASSERT_NE(it, kin.link_names.end());
    const auto l = static_cast<std::size_t>(it - kin.link_names.begin());
    centre[lf.link] = data.X_WL[l] * (0.5 * (lf.layers.coarse.p0 + lf.layers.coarse.p1));
  }
  const std::vector<std::pair<std::string, std::string>> prefixes{
      {"left_", "right_"}, {"l_", "r_"}, {"L_", "R_"}, {"left", "right"}};
  int pairs = 0;
  for (const auto& [name, c] : centre)
    for (const auto& [lp, rp] : prefixes) {
      if (name.rfind(lp, 0) != 0) continue;
      // The twin: the side prefix swapped; for a gripper's fingers named by
      // their side on the gripper (PR2, Baxter: l_gripper_l_finger), the
      // inner side tokens swapped as well.
      const std::string rest = name.substr(lp.size());
      std::string swapped = rest;
      for (std::size_t k = 0; k + 3 <= swapped.size(); ++k)
        if (swapped.compare(k, 3, "_l_") == 0) swapped[k + 1] = 'r';
        else if (swapped.compare(k, 3, "_r_") == 0) swapped[k + 1] = 'l';
      if (centre.find(rp + rest) == centre.end()) continue;
      ++pairs;
      double best = 1e9;
      std::string best_twin;
      for (const std::string& twin : {rp + rest, rp + swapped}) {
        const auto u = centre.find(twin);
        if (u == centre.end()) continue;
        const Vec3 mirrored(u->second.x(), -u->second.y(), u->second.z());
        if ((c - mirrored).norm() < best) best = (c - mirrored).norm(), best_twin = twin;
      }
      EXPECT_LT(best, 0.02) << name << " / " << best_twin << ": centres " << c.transpose() << " and "
                            << centre[best_twin].transpose();
      break;
    }
  std::cout << "[" << GetParam().folder << "] " << pairs << " left/right link pairs compared\n";
  for (const auto& n : geometry.notes) std::cout << "  note: " << n << "\n";
  EXPECT_GT(pairs, 3);
}
