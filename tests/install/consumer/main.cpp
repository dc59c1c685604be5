// A downstream user of the installed sca package: parse a two-link URDF, run
// forward kinematics, and ask the ssl backend for a capsule distance.
#include <sca/collision/backend.hpp>
#include <sca/control/kinematics.hpp>

#include <cmath>
#include <iostream>

int main() {
  const char* urdf = R"(<robot name="two">
    <link name="base"/><link name="arm"/>
    <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
      <origin xyz="0 0 1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  </robot>)";
  auto model = sca::control::parseUrdf(urdf, "inline.urdf");
  sca::control::KinematicData data(model);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq);
  sca::control::forwardKinematics(model, q, data);
  const int arm = model.linkIndex("arm");
  if (arm < 0 || std::abs(data.X_WL[arm].translation().z() - 1.0) > 1e-12) return 1;

  sca::collision::CollisionModel cm;
  cm.link_names = model.link_names;
  sca::collision::Primitive a;
  a.link = model.linkIndex("base");
  a.p1_L = {0, 0, 0.2};
  a.radius = 0.1;
  sca::collision::Primitive b = a;
  b.link = arm;
  cm.coarse = {a, b};
  sca::collision::PairExclusions none;
  // Non-adjacent check needs a pair that is allowed: parent -1 for both links.
  sca::collision::finalizeModel(cm, {-1, -1}, none);
  auto backend = sca::collision::makeBackend("ssl", cm);
  backend->update(data.X_WL);
  sca::collision::ProximityReport report;
  sca::collision::QueryOptions options;
  options.query_radius = 1.0;
  backend->query(options, report);
  // base capsule z in [0, 0.2], arm capsule z in [1, 1.2], radii 0.1: distance 0.6.
  if (!report.has_min || std::abs(report.min.distance - 0.6) > 1e-12) return 2;
  std::cout << "consumer ok: nq=" << model.nq << " distance=" << report.min.distance << "\n";
  return 0;
}
