#pragma once
// Forward kinematics and Jacobians over (model, data). No allocation per call:
// KinematicData is sized once from the model.
#include <sca/control/kinematic_model.hpp>

#include <vector>

namespace sca::control {

struct KinematicData {
  explicit KinematicData(const KinematicModel& model);
  std::vector<Pose> X_WL;      ///< link poses in world
  std::vector<Vec3> axis_W;    ///< q index -> joint axis in world
  std::vector<Vec3> origin_W;  ///< q index -> joint origin in world
  std::vector<Vec3> follower_axis_W;    ///< mimic slot -> the follower's axis in world
  std::vector<Vec3> follower_origin_W;  ///< mimic slot -> the follower's origin in world
};

/// The value of joint `j` at q: q[q_index], for a mimic follower
/// multiplier * q[master] + offset, 0 for a fixed joint.
double jointValue(const Joint& j, const VecX& q);

/// X_WL for every link, and the joint axes/origins in world.
void forwardKinematics(const KinematicModel& model, const VecX& q, KinematicData& data);

/// 3 x nq Jacobian of a point p_W fixed on `link` (world coordinates). A mimic
/// follower on the path adds multiplier * (its own column) to its master's.
/// Requires forwardKinematics() for the same q. J must be 3 x nq.
void pointJacobian(const KinematicModel& model, const KinematicData& data, int link, const Vec3& p_W,
                   Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> J);

/// 6 x nq geometric Jacobian of `link`'s origin: rows 0-2 linear, 3-5 angular (world).
void geometricJacobian(const KinematicModel& model, const KinematicData& data, int link,
                       Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> J);

}  // namespace sca::control
