#pragma once
// The constant kinematic model (Pinocchio-style Model/Data split): a tree of
// links joined by revolute, continuous, prismatic and fixed joints, read from
// a URDF. The paper's virtual base DOFs are ordinary joints at the root.
//
// Mimic joints (URDF <mimic joint="M" multiplier="m" offset="o">) are not
// DOFs: a follower has no entry in q (q_index = -1) and its value is always
// m * q[M] + o, computed by forwardKinematics from its master (a follower of a
// follower is resolved to the independent joint at the end of the chain, the
// multipliers and offsets composed). So q, the limits, the Jacobians and every
// controller see only independent DOFs and a follower can never disagree with
// its master; the master's Jacobian column holds the follower's motion too,
// and the master's limits are narrowed to where every follower stays within
// its own <limit> (see parseUrdf).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <stdexcept>
#include <string>
#include <vector>

namespace sca::control {

using Vec3 = Eigen::Vector3d;
using Pose = Eigen::Isometry3d;
using VecX = Eigen::VectorXd;

enum class JointType { Revolute, Continuous, Prismatic, Fixed };

struct Joint {
  std::string name;
  JointType type = JointType::Fixed;
  int parent_link = -1;
  int child_link = -1;
  Pose X_PJ = Pose::Identity();  ///< joint frame in the parent link frame (URDF <origin>)
  Vec3 axis_J = Vec3::UnitZ();   ///< unit axis in the joint frame
  int q_index = -1;              ///< index into q, -1 for fixed joints and mimic followers
  /// Mimic follower: value = mimic_multiplier * q[mimic_q] + mimic_offset,
  /// mimic_q the independent joint at the end of the chain of masters; -1: not a follower.
  int mimic_q = -1;
  double mimic_multiplier = 1.0;
  double mimic_offset = 0.0;
  int mimic_slot = -1;           ///< index into KinematicModel::followers (-1: not a follower)
  std::string mimic_master;      ///< the joint the URDF's <mimic> names (empty: not a follower)
};

/// A link's mass properties as the URDF's <inertial> gives them (dynamics
/// only: the kinematic loop ignores them; the MuJoCo backend uses them).
struct LinkInertial {
  bool given = false;                          ///< the URDF has an <inertial> for this link
  double mass = 0.0;                           ///< [kg]
  Pose X_LI = Pose::Identity();                ///< inertial frame (centre of mass) in the link frame
  Eigen::Matrix3d I_I = Eigen::Matrix3d::Zero();  ///< [kg m^2] about the centre of mass, inertial frame
};

/// Load error whose what() is one line naming the file and the problem.
struct ModelError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct KinematicModel {
  std::string name;
  std::vector<std::string> link_names;  ///< link id -> name; parents come before children
  std::vector<int> parent_link;         ///< link id -> parent link id (-1 for the root)
  std::vector<int> parent_joint;        ///< link id -> index into joints (-1 for the root)
  std::vector<Joint> joints;            ///< in topological order (parent before child)
  int root_link = 0;

  int nq = 0;                            ///< number of moving DOFs
  std::vector<std::string> q_names;      ///< q index -> joint name
  std::vector<int> joint_of_q;           ///< q index -> index into joints
  VecX q_lower, q_upper;                 ///< position limits (+-inf for continuous)
  VecX qdot_max;                         ///< velocity limits (> 0; +inf when the URDF gives none)
  /// Dynamics only (may be empty for hand-built models; then: unlimited, none given).
  VecX effort_max;                       ///< q index -> effort limit [N m or N] (+inf when the URDF gives none or 0)
  VecX damping;                          ///< q index -> URDF <dynamics damping> (0 when absent)
  std::vector<LinkInertial> link_inertial;  ///< link id -> URDF <inertial> (given = false when absent)

  /// Mimic followers: indices into joints, in joint order; Joint::mimic_slot indexes it.
  std::vector<int> followers;
  /// Loading decisions worth a line (a follower limit that cannot hold, ...).
  std::vector<std::string> notes;

  int linkIndex(const std::string& name) const;   ///< -1 when unknown
  int qIndex(const std::string& joint) const;     ///< -1 when unknown, fixed or a mimic follower
  int jointIndex(const std::string& joint) const; ///< index into joints, -1 when unknown
  /// True when joint q index `i` lies on the path from the root to `link`.
  bool moves(int i, int link) const;
  std::vector<std::vector<char>> supports;        ///< supports[link][i] = moves(i, link), directly or through a follower
  std::vector<std::vector<char>> direct_supports; ///< [link][i]: joint i itself lies on the path root -> link
  std::vector<std::vector<int>> path_followers;   ///< [link]: mimic slots of the followers on the path root -> link
};

/// Adds a massless link `name` fixed to `parent_link` at X_PF (a frame, as a
/// URDF fixed joint to an empty link would; e.g. a hand point on a forearm
/// that has no hand link). Returns its link id (the last). Throws ModelError
/// when the name is taken or the parent unknown.
int addFixedFrame(KinematicModel& kin, const std::string& name, int parent_link, const Pose& X_PF);

/// Reads a URDF with urdfdom. Floating and planar joints are rejected with a
/// ModelError, as are several roots, missing files, malformed XML and mimic
/// joints that name an unknown or fixed joint or form a cycle. Each mimic
/// follower's <limit> narrows its master's range to
/// [lo_f - offset, hi_f - offset] / multiplier (ends swapped for a negative
/// multiplier), and its velocity limit the master's to v_f / |multiplier|;
/// a follower limit that would leave the master no motion (it contradicts the
/// mimic, e.g. the sign of the multiplier) is ignored, with a note in notes.
KinematicModel loadUrdf(const std::string& path);
/// Same from a string; `source` names it in error messages.
KinematicModel parseUrdf(const std::string& xml, const std::string& source);

}  // namespace sca::control
