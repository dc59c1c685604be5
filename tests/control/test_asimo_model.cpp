// The bundled ASIMO-class model: size, DOFs, limits, the two-layer collision
// model's enclosure property and a collision-free rest posture, all computed
// here on the geometry (no backend involved).
#include <sca/control/kinematics.hpp>
#include <sca/control/robot.hpp>

#include "segment_distance.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

namespace sca::control {
namespace {

const std::string kAsimo = std::string(SCA_SOURCE_DIR) + "/models/asimo";

class AsimoModel : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { robot_ = new RobotDescription(loadRobot(kAsimo)); }
  static void TearDownTestSuite() {
    delete robot_;
    robot_ = nullptr;
  }
  static RobotDescription* robot_;
};
RobotDescription* AsimoModel::robot_ = nullptr;

TEST_F(AsimoModel, DegreesOfFreedomAsInThePaper) {
  const KinematicModel& kin = robot_->kin;
  std::cout << "  nq = " << kin.nq << ":";
  for (const auto& n : kin.q_names) std::cout << " " << n;
  std::cout << "\n";
  EXPECT_GE(kin.nq, 19);
  EXPECT_LE(kin.nq, 23);
  int arm = 0, head = 0;
  for (const auto& n : kin.q_names) {
    if (n.find("shoulder") != std::string::npos || n.find("elbow") != std::string::npos ||
        n.find("wrist") != std::string::npos)
      ++arm;
    if (n.rfind("neck", 0) == 0) ++head;
  }
  EXPECT_EQ(arm, 10) << "5-DOF arms";
  EXPECT_EQ(head, 2) << "2-DOF head";
  for (int i = 0; i < kin.nq; ++i) {
    EXPECT_TRUE(std::isfinite(kin.q_lower[i]) && std::isfinite(kin.q_upper[i])) << kin.q_names[static_cast<std::size_t>(i)];
    EXPECT_LT(kin.q_lower[i], kin.q_upper[i]);
    EXPECT_TRUE(std::isfinite(kin.qdot_max[i]) && kin.qdot_max[i] > 0) << kin.q_names[static_cast<std::size_t>(i)];
  }
  for (const char* e : {"l_hand", "r_hand"}) EXPECT_GE(kin.linkIndex(e), 0);
}

TEST_F(AsimoModel, RestPostureWithinLimits) {
  const KinematicModel& kin = robot_->kin;
  ASSERT_EQ(robot_->q_rest.size(), kin.nq);
  for (int i = 0; i < kin.nq; ++i) {
    EXPECT_GE(robot_->q_rest[i], kin.q_lower[i]) << kin.q_names[static_cast<std::size_t>(i)];
    EXPECT_LE(robot_->q_rest[i], kin.q_upper[i]) << kin.q_names[static_cast<std::size_t>(i)];
  }
}

TEST_F(AsimoModel, StandsOnTheGroundAndIsAbout130cmTall) {
  KinematicData d(robot_->kin);
  forwardKinematics(robot_->kin, VecX::Zero(robot_->kin.nq), d);
  double z_lo = 1e9, z_hi = -1e9, y_lo = 1e9, y_hi = -1e9;
  for (const auto& p : robot_->collision.coarse) {
    const Pose& X = d.X_WL[static_cast<std::size_t>(p.link)];
    for (const Vec3& e : {X * p.p0_L, X * p.p1_L}) {
      z_lo = std::min(z_lo, e.z() - p.radius);
      z_hi = std::max(z_hi, e.z() + p.radius);
      y_lo = std::min(y_lo, e.y() - p.radius);
      y_hi = std::max(y_hi, e.y() + p.radius);
    }
  }
  std::cout << "  height " << z_hi - z_lo << " m (lowest point z = " << z_lo << "), width " << y_hi - y_lo << " m\n";
  EXPECT_NEAR(z_lo, 0.0, 1e-9) << "feet on the ground";
  EXPECT_NEAR(z_hi, 1.30, 0.03);
  EXPECT_NEAR(y_hi - y_lo, 0.45, 0.05);
}

/// A encloses B iff both end spheres of B lie in A: dist(B.p_i, segment A) + r_B <= r_A.
TEST_F(AsimoModel, EveryCoarsePrimitiveEnclosesItsFinePrimitives) {
  const collision::CollisionModel& cm = robot_->collision;
  int checked = 0;
  for (const auto& f : cm.fine) {
    const int c = cm.coarse_of_link[static_cast<std::size_t>(f.link)];
    ASSERT_GE(c, 0) << "fine primitive on a link without a coarse one";
    const auto& A = cm.coarse[static_cast<std::size_t>(c)];
    for (const Vec3& e : {f.p0_L, f.p1_L}) {
      const double slack = A.radius - (test::pointSegmentDistance(e, A.p0_L, A.p1_L) + f.radius);
      EXPECT_GE(slack, -1e-12) << cm.link_names[static_cast<std::size_t>(f.link)] << "/" << f.name;
    }
    ++checked;
  }
  EXPECT_GT(checked, 20);
  // The upper body has a real fine layer (more primitives than the coarse one).
  const auto [b, e] = cm.fine_range_of_link[static_cast<std::size_t>(cm.linkIndex("torso"))];
  EXPECT_GE(e - b, 3);
  EXPECT_LE(e - b, 10);
}

TEST_F(AsimoModel, RestPostureKeepsEveryAllowedPairOutsideTheWarningZone) {
  const collision::CollisionModel& cm = robot_->collision;
  KinematicData d(robot_->kin);
  forwardKinematics(robot_->kin, robot_->q_rest, d);
  // Finest layer per pair: the fine primitives (a link without a fine list has its coarse one there).
  double best = 1e9;
  std::string best_pair;
  for (const auto& [la, lb] : cm.allowed_pairs) {
    const auto [a0, a1] = cm.fine_range_of_link[static_cast<std::size_t>(la)];
    const auto [b0, b1] = cm.fine_range_of_link[static_cast<std::size_t>(lb)];
    for (int i = a0; i < a1; ++i)
      for (int j = b0; j < b1; ++j) {
        const auto& A = cm.fine[static_cast<std::size_t>(i)];
        const auto& B = cm.fine[static_cast<std::size_t>(j)];
        const Pose& XA = d.X_WL[static_cast<std::size_t>(la)];
        const Pose& XB = d.X_WL[static_cast<std::size_t>(lb)];
        const double dist =
            test::segmentDistance(XA * A.p0_L, XA * A.p1_L, XB * B.p0_L, XB * B.p1_L) - A.radius - B.radius;
        if (dist < best) {
          best = dist;
          best_pair = cm.link_names[static_cast<std::size_t>(la)] + "/" + A.name + " - " +
                      cm.link_names[static_cast<std::size_t>(lb)] + "/" + B.name;
        }
      }
  }
  std::cout << "  rest posture: " << cm.allowed_pairs.size() << " allowed pairs, min distance " << best
            << " m (" << best_pair << ")\n";
  EXPECT_GT(best, 0.1);
}

}  // namespace
}  // namespace sca::control
