// Links sca::control alone (what a robot loop needs besides a backend): URDF
// kinematics must work without assimp anywhere on the link line.
#include <sca/control/kinematics.hpp>

#include <cmath>
#include <iostream>

int main() {
  const char* urdf = R"(<robot name="one">
    <link name="base"/><link name="arm"/>
    <joint name="j" type="prismatic"><parent link="base"/><child link="arm"/>
      <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  </robot>)";
  auto model = sca::control::parseUrdf(urdf, "inline.urdf");
  sca::control::KinematicData data(model);
  Eigen::VectorXd q = Eigen::VectorXd::Constant(model.nq, 0.5);
  sca::control::forwardKinematics(model, q, data);
  const int arm = model.linkIndex("arm");
  if (arm < 0 || std::abs(data.X_WL[arm].translation().x() - 0.5) > 1e-12) return 1;
  std::cout << "control_only ok: nq=" << model.nq << "\n";
  return 0;
}
