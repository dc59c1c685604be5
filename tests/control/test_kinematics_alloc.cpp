// forwardKinematics / pointJacobian / geometricJacobian never touch the heap:
// a replaced global operator new counts every allocation in this program.
#include <sca/control/kinematics.hpp>

#include <gtest/gtest.h>

#include "../counting_new.hpp"

using sca_test::g_allocations;

namespace sca::control {
namespace {

TEST(KinematicsAllocation, NoHeapAllocationPerCall) {
  const KinematicModel m = loadUrdf(std::string(SCA_SOURCE_DIR) + "/models/asimo/asimo.urdf");
  KinematicData d(m);
  Eigen::Matrix<double, 3, Eigen::Dynamic> Jp(3, m.nq);
  Eigen::Matrix<double, 6, Eigen::Dynamic> Jg(6, m.nq);
  VecX q = VecX::Constant(m.nq, 0.1);
  const long before = g_allocations.load();
  for (int k = 0; k < 10; ++k) {
    q[k % m.nq] += 0.01;
    forwardKinematics(m, q, d);
    for (int link = 0; link < static_cast<int>(m.link_names.size()); ++link) {
      pointJacobian(m, d, link, Vec3(0.1, 0.2, 0.3), Jp);
      geometricJacobian(m, d, link, Jg);
    }
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_GT(before, 0) << "the counter works (loading allocated)";
}

}  // namespace
}  // namespace sca::control
