// Forward kinematics and Jacobians of a kinematic tree (links ordered parents
// first, so one forward sweep suffices). Nothing here allocates: KinematicData
// is sized by its constructor.
#include <sca/control/kinematics.hpp>

#include <Eigen/Geometry>

namespace sca::control {

KinematicData::KinematicData(const KinematicModel& model)
    : X_WL(model.link_names.size(), Pose::Identity()),
      axis_W(static_cast<std::size_t>(model.nq), Vec3::UnitZ()),
      origin_W(static_cast<std::size_t>(model.nq), Vec3::Zero()),
      follower_axis_W(model.followers.size(), Vec3::UnitZ()),
      follower_origin_W(model.followers.size(), Vec3::Zero()) {}

double jointValue(const Joint& j, const VecX& q) {
  if (j.q_index >= 0) return q[j.q_index];
  if (j.mimic_q >= 0) return j.mimic_multiplier * q[j.mimic_q] + j.mimic_offset;
  return 0.0;
}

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
    Vec3* axis = nullptr;
    if (j.q_index >= 0) {
      const auto i = static_cast<std::size_t>(j.q_index);
      axis = &data.axis_W[i];
      data.origin_W[i] = X_WJ.translation();
    } else if (j.mimic_slot >= 0) {
      const auto s = static_cast<std::size_t>(j.mimic_slot);
      axis = &data.follower_axis_W[s];
      data.follower_origin_W[s] = X_WJ.translation();
    } else {
      continue;
    }
    const double qi = jointValue(j, q);  // a follower: computed from its master, never clamped
    // The joint motion leaves its own axis unchanged, so the axis and origin
    // can be taken from X_WJ.
    *axis = X_WJ.linear() * j.axis_J;
    if (j.type == JointType::Prismatic) {
      X_WL.translation() += *axis * qi;  // X_WL = X_WJ * Trans(axis_J * q)
    } else {
      X_WL.linear() = X_WJ.linear() * Eigen::AngleAxisd(qi, j.axis_J).toRotationMatrix();
    }
  }
}

void pointJacobian(const KinematicModel& model, const KinematicData& data, int link, const Vec3& p_W,
                   Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> J) {
  const auto l = static_cast<std::size_t>(link);
  const std::vector<char>& on_path = model.direct_supports[l];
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
  // Followers: d(value)/dq_master = multiplier, added to the master's column.
  for (int s : model.path_followers[l]) {
    const auto k = static_cast<std::size_t>(s);
    const Joint& j = model.joints[static_cast<std::size_t>(model.followers[k])];
    const Vec3 col = j.type == JointType::Prismatic ? data.follower_axis_W[k]
                                                    : Vec3(data.follower_axis_W[k].cross(p_W - data.follower_origin_W[k]));
    J.col(j.mimic_q) += j.mimic_multiplier * col;
  }
}

void geometricJacobian(const KinematicModel& model, const KinematicData& data, int link,
                       Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> J) {
  const auto l = static_cast<std::size_t>(link);
  const std::vector<char>& on_path = model.direct_supports[l];
  const Vec3 p_W = data.X_WL[l].translation();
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
  for (int s : model.path_followers[l]) {
    const auto k = static_cast<std::size_t>(s);
    const Joint& j = model.joints[static_cast<std::size_t>(model.followers[k])];
    const double m = j.mimic_multiplier;
    if (j.type == JointType::Prismatic) {
      J.col(j.mimic_q).head<3>() += m * data.follower_axis_W[k];
    } else {
      J.col(j.mimic_q).head<3>() += m * data.follower_axis_W[k].cross(p_W - data.follower_origin_W[k]);
      J.col(j.mimic_q).tail<3>() += m * data.follower_axis_W[k];
    }
  }
}

}  // namespace sca::control
