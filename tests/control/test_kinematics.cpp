// Forward kinematics against hand-computed poses, and both Jacobians against
// central finite differences of forwardKinematics (the independent oracle).
#include <sca/control/kinematics.hpp>
#include <sca/control/robot.hpp>

#include "urdf_fixtures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

namespace sca::control {
namespace {

using test::joint;
using test::limit;
using test::robot;

// base -j1 (rev z, origin 0 0 0.5)-> l1 -j2 (rev y, origin 0.4 0 0)-> l2
//      -j3 (prism x, origin 0.3 0 0)-> l3 -fixed (0.1 0 0, yaw pi/2)-> tool
std::string armUrdf() {
  return robot("  <link name=\"base\"/>\n  <link name=\"l1\"/>\n  <link name=\"l2\"/>\n"
               "  <link name=\"l3\"/>\n  <link name=\"tool\"/>\n" +
               joint("j1", "revolute", "base", "l1",
                     "    <origin xyz=\"0 0 0.5\"/>\n    <axis xyz=\"0 0 1\"/>\n" + limit(-3.2, 3.2, 1)) +
               joint("j2", "revolute", "l1", "l2",
                     "    <origin xyz=\"0.4 0 0\"/>\n    <axis xyz=\"0 1 0\"/>\n" + limit(-3.2, 3.2, 1)) +
               joint("j3", "prismatic", "l2", "l3",
                     "    <origin xyz=\"0.3 0 0\"/>\n    <axis xyz=\"1 0 0\"/>\n" + limit(-0.2, 0.2, 1)) +
               joint("tool_mount", "fixed", "l3", "tool", "    <origin xyz=\"0.1 0 0\" rpy=\"0 0 1.5707963267948966\"/>\n"));
}

Eigen::Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix(); }
Eigen::Matrix3d Ry(double a) { return Eigen::AngleAxisd(a, Vec3::UnitY()).toRotationMatrix(); }

TEST(ForwardKinematics, ThreeJointArmMatchesHandComputedPoses) {
  const KinematicModel m = parseUrdf(armUrdf(), "arm.urdf");
  ASSERT_EQ(m.nq, 3);
  KinematicData d(m);
  const int tool = m.linkIndex("tool"), l3 = m.linkIndex("l3"), l2 = m.linkIndex("l2");

  // q = (pi/2, 0, 0): the arm points along +y at height 0.5, tool yawed by pi.
  VecX q(3);
  q << M_PI / 2, 0.0, 0.0;
  forwardKinematics(m, q, d);
  EXPECT_TRUE(d.X_WL[static_cast<std::size_t>(tool)].translation().isApprox(Vec3(0, 0.8, 0.5), 1e-12));
  EXPECT_TRUE(d.X_WL[static_cast<std::size_t>(tool)].linear().isApprox(Rz(M_PI), 1e-12));

  // General q: with a = 0.3 + q3, p_l3 = ((0.4 + a c2) c1, (0.4 + a c2) s1, 0.5 - a s2).
  const double q1 = 0.7, q2 = -0.4, q3 = 0.15;
  q << q1, q2, q3;
  forwardKinematics(m, q, d);
  const double c1 = std::cos(q1), s1 = std::sin(q1), c2 = std::cos(q2), s2 = std::sin(q2);
  const double a = 0.3 + q3, b = 0.4 + q3;
  EXPECT_TRUE(d.X_WL[static_cast<std::size_t>(l2)].translation().isApprox(Vec3(0.4 * c1, 0.4 * s1, 0.5), 1e-12));
  EXPECT_TRUE(d.X_WL[static_cast<std::size_t>(l2)].linear().isApprox(Rz(q1) * Ry(q2), 1e-12));
  EXPECT_TRUE(d.X_WL[static_cast<std::size_t>(l3)].translation().isApprox(
      Vec3((0.4 + a * c2) * c1, (0.4 + a * c2) * s1, 0.5 - a * s2), 1e-12));
  EXPECT_TRUE(d.X_WL[static_cast<std::size_t>(tool)].translation().isApprox(
      Vec3((0.4 + b * c2) * c1, (0.4 + b * c2) * s1, 0.5 - b * s2), 1e-12));
  EXPECT_TRUE(d.X_WL[static_cast<std::size_t>(tool)].linear().isApprox(Rz(q1) * Ry(q2) * Rz(M_PI / 2), 1e-12));
  // Joint axes and origins in world.
  EXPECT_TRUE(d.axis_W[1].isApprox(Rz(q1) * Vec3::UnitY(), 1e-12));
  EXPECT_TRUE(d.origin_W[1].isApprox(Vec3(0.4 * c1, 0.4 * s1, 0.5), 1e-12));
  EXPECT_TRUE(d.axis_W[2].isApprox(Rz(q1) * Ry(q2) * Vec3::UnitX(), 1e-12));
}

// A random tree with every joint type, tilted origins and skew axes.
std::string randomTreeUrdf(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto v3 = [&](double s) {
    return std::to_string(s * u(rng)) + " " + std::to_string(s * u(rng)) + " " + std::to_string(s * u(rng));
  };
  std::string body = "  <link name=\"L0\"/>\n";
  const char* types[] = {"revolute", "prismatic", "continuous", "revolute", "fixed", "revolute"};
  const int parents[] = {0, 1, 2, 1, 4, 5, 0, 7, 8, 3, 6, 11};
  for (int i = 1; i <= 12; ++i) {
    const std::string name = "L" + std::to_string(i);
    body += "  <link name=\"" + name + "\"/>\n";
    const std::string type = types[i % 6];
    std::string extra = "    <origin xyz=\"" + v3(0.3) + "\" rpy=\"" + v3(3.0) + "\"/>\n";
    if (type != "fixed") extra += "    <axis xyz=\"" + v3(1.0) + "\"/>\n";
    if (type == "revolute") extra += limit(-3, 3, 1);
    if (type == "prismatic") extra += limit(-0.5, 0.5, 1);
    body += joint("J" + std::to_string(i), type, "L" + std::to_string(parents[i - 1]), name, extra);
  }
  return robot(body);
}

VecX randomConfiguration(const KinematicModel& m, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  VecX q(m.nq);
  for (int i = 0; i < m.nq; ++i) {
    const double lo = std::isfinite(m.q_lower[i]) ? m.q_lower[i] : -M_PI;
    const double hi = std::isfinite(m.q_upper[i]) ? m.q_upper[i] : M_PI;
    q[i] = lo + (hi - lo) * u(rng);
  }
  return q;
}

/// Max |J - J_fd| over every link and `n` random configurations; J_fd by central differences.
double maxJacobianError(const KinematicModel& m, int n, std::mt19937& rng) {
  const double h = 1e-6;
  KinematicData d(m), dp(m), dm(m);
  Eigen::Matrix<double, 3, Eigen::Dynamic> Jp(3, m.nq);
  Eigen::Matrix<double, 6, Eigen::Dynamic> Jg(6, m.nq);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  double worst = 0.0;
  for (int trial = 0; trial < n; ++trial) {
    const VecX q = randomConfiguration(m, rng);
    forwardKinematics(m, q, d);
    for (int link = 0; link < static_cast<int>(m.link_names.size()); ++link) {
      const auto l = static_cast<std::size_t>(link);
      const Vec3 p_L(u(rng), u(rng), u(rng));  // a point fixed on the link
      const Vec3 p_W = d.X_WL[l] * p_L;
      pointJacobian(m, d, link, p_W, Jp);
      geometricJacobian(m, d, link, Jg);
      for (int i = 0; i < m.nq; ++i) {
        VecX qp = q, qm = q;
        qp[i] += h;
        qm[i] -= h;
        forwardKinematics(m, qp, dp);
        forwardKinematics(m, qm, dm);
        const Vec3 dp_fd = (dp.X_WL[l] * p_L - dm.X_WL[l] * p_L) / (2 * h);
        const Vec3 do_fd = (dp.X_WL[l].translation() - dm.X_WL[l].translation()) / (2 * h);
        // omega from R(q+h) R(q-h)^T = exp([omega] 2h).
        const Eigen::AngleAxisd dR(dp.X_WL[l].linear() * dm.X_WL[l].linear().transpose());
        const Vec3 w_fd = dR.axis() * dR.angle() / (2 * h);
        worst = std::max(worst, (Jp.col(i) - dp_fd).cwiseAbs().maxCoeff());
        worst = std::max(worst, (Jg.col(i).head<3>() - do_fd).cwiseAbs().maxCoeff());
        worst = std::max(worst, (Jg.col(i).tail<3>() - w_fd).cwiseAbs().maxCoeff());
      }
    }
  }
  return worst;
}

TEST(Jacobians, MatchFiniteDifferencesOnARandomTree) {
  std::mt19937 rng(20070402);
  const KinematicModel m = parseUrdf(randomTreeUrdf(rng), "random_tree.urdf");
  ASSERT_EQ(m.nq, 10);
  const double err = maxJacobianError(m, 1000, rng);
  std::cout << "  random tree: nq " << m.nq << ", " << m.link_names.size()
            << " links, 1000 configurations, max |J - J_fd| = " << err << "\n";
  EXPECT_LT(err, 1e-6);
}

TEST(Jacobians, MatchFiniteDifferencesOnTheAsimoModel) {
  const KinematicModel m = loadUrdf(std::string(SCA_SOURCE_DIR) + "/models/asimo/asimo.urdf");
  std::mt19937 rng(5);
  const double err = maxJacobianError(m, 1000, rng);
  std::cout << "  asimo: nq " << m.nq << ", " << m.link_names.size()
            << " links, 1000 configurations, max |J - J_fd| = " << err << "\n";
  EXPECT_LT(err, 1e-6);
}

TEST(Jacobians, GeometricLinearPartIsThePointJacobianOfTheOrigin) {
  std::mt19937 rng(7);
  const KinematicModel m = parseUrdf(randomTreeUrdf(rng), "random_tree.urdf");
  KinematicData d(m);
  Eigen::Matrix<double, 3, Eigen::Dynamic> Jp(3, m.nq);
  Eigen::Matrix<double, 6, Eigen::Dynamic> Jg(6, m.nq);
  forwardKinematics(m, randomConfiguration(m, rng), d);
  for (int link = 0; link < static_cast<int>(m.link_names.size()); ++link) {
    pointJacobian(m, d, link, d.X_WL[static_cast<std::size_t>(link)].translation(), Jp);
    geometricJacobian(m, d, link, Jg);
    EXPECT_TRUE(Jp.isApprox(Jg.topRows<3>()) || (Jp.isZero() && Jg.topRows<3>().isZero()));
    for (int i = 0; i < m.nq; ++i)  // columns of joints off the path are zero
      if (!m.moves(i, link)) {
        EXPECT_TRUE(Jg.col(i).isZero());
      }
  }
}

}  // namespace
}  // namespace sca::control
