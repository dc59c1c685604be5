// Forward kinematics and Jacobians of a kinematic tree (links ordered parents
// first, so one forward sweep suffices). Nothing here allocates: KinematicData
// is sized by its constructor.
#include <sca/control/kinematics.hpp>

#include <Eigen/Geometry>

namespace sca::control {

KinematicData::KinematicData(const KinematicModel& model)
    : X_WL(model.link_names.size(), Pose::Identity()),
      axis_W(static_cast<std::size_t>(model.nq), Vec3::UnitZ()),
      origin_W(static_cast<std::size_t>(model.nq), Vec3::Zero()) {}

void forwardKinematics(const KinematicModel& model, const VecX& q, KinematicData& data) {
  const std::size_t nl = model.link_names.size();
  data.X_WL[static_cast<std::size_t>(model.root_link)] = Pose::Identity();
  for (std::size_t l = 0; l < nl; ++l) {
    const int ji = model.parent_joint[l];
    if (ji < 0) continue;
    const Joint& j = model.joints[static_cast<std::size_t>(ji)];
    // X_WJ: the joint frame before the joint's own motion.
    const Pose X_WJ = data.X_WL[static_cast<std::size_t>(j.parent_link)] * j.X_PJ;
    Pose& X_WL = data.X_WL[l];
    X_WL = X_WJ;
    if (j.q_index < 0) continue;
    const auto i = static_cast<std::size_t>(j.q_index);
    const double qi = q[j.q_index];
    // The joint motion leaves its own axis unchanged, so axis_W and origin_W
    // can be taken from X_WJ.
    data.axis_W[i] = X_WJ.linear() * j.axis_J;
    data.origin_W[i] = X_WJ.translation();
    if (j.type == JointType::Prismatic) {
      X_WL.translation() += data.axis_W[i] * qi;  // X_WL = X_WJ * Trans(axis_J * q)
    } else {
      X_WL.linear() = X_WJ.linear() * Eigen::AngleAxisd(qi, j.axis_J).toRotationMatrix();
    }
  }
}

void pointJacobian(const KinematicModel& model, const KinematicData& data, int link, const Vec3& p_W,
                   Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> J) {
  const std::vector<char>& on_path = model.supports[static_cast<std::size_t>(link)];
  for (int i = 0; i < model.nq; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!on_path[k]) {
      J.col(i).setZero();
      continue;
    }
    const Joint& j = model.joints[static_cast<std::size_t>(model.joint_of_q[k])];
    if (j.type == JointType::Prismatic)
      J.col(i) = data.axis_W[k];                                  // dp/dq = a
    else
      J.col(i) = data.axis_W[k].cross(p_W - data.origin_W[k]);   // dp/dq = a x (p - o)
  }
}

void geometricJacobian(const KinematicModel& model, const KinematicData& data, int link,
                       Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> J) {
  const std::vector<char>& on_path = model.supports[static_cast<std::size_t>(link)];
  const Vec3 p_W = data.X_WL[static_cast<std::size_t>(link)].translation();
  for (int i = 0; i < model.nq; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!on_path[k]) {
      J.col(i).setZero();
      continue;
    }
    const Joint& j = model.joints[static_cast<std::size_t>(model.joint_of_q[k])];
    if (j.type == JointType::Prismatic) {
      J.col(i).head<3>() = data.axis_W[k];
      J.col(i).tail<3>().setZero();
    } else {
      J.col(i).head<3>() = data.axis_W[k].cross(p_W - data.origin_W[k]);
      J.col(i).tail<3>() = data.axis_W[k];  // angular velocity per unit qdot
    }
  }
}

}  // namespace sca::control
