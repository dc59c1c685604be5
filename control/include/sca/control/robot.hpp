#pragma once
// A robot as sca uses it: kinematics, collision model, effectors, the virtual
// walking DOFs and the rest posture (the default joint centre of eq. 4).
// Loaded from a model folder holding `robot.yaml` (see models/asimo/).
#include <sca/collision/model.hpp>
#include <sca/control/kinematic_model.hpp>

#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace sca::control {

struct RobotDescription {
  std::string name;
  std::string folder;                 ///< folder of robot.yaml (paths resolve against it)
  std::vector<std::string> files;     ///< the files it was loaded from: robot.yaml, URDF, sidecar, SRDF
  KinematicModel kin;
  collision::CollisionModel collision;
  std::vector<std::string> effector_names;  ///< links whose origin tracks a target
  std::vector<int> effector_links;
  std::vector<int> walking_q;        ///< q indices of the virtual base DOFs (x, y, yaw): locked unless walking
  std::vector<int> upper_body_q;     ///< q indices frozen in the red zone (arms, head, torso)
  /// q indices the controller must not move: they hold q_rest. Filled when the
  /// manifest names `chains` or `movable_joints` (every other joint, except the
  /// walking DOFs, is locked); empty otherwise (every joint may move).
  std::vector<int> locked_q;
  /// Named chains of the manifest (e.g. torso, left_arm): q indices in order.
  std::vector<std::pair<std::string, std::vector<int>>> chains;
  std::vector<std::string> notes;    ///< loading decisions (floating root treated as fixed, ...)
  /// collision.allowed_pairs before dropRigidPairs: a caller that unlocks
  /// joints (`sca batch --effectors`) starts again from these.
  std::vector<std::pair<int, int>> pairs_before_locking;
  /// Controller parameters the robot brings (robot.yaml `params`, e.g. zones
  /// sized to it): applied over the defaults, under a target file's and the
  /// command line's (applyRobotParams).
  std::vector<std::pair<std::string, double>> params;
  VecX q_rest;                       ///< rest posture = default joint centre
  /// The closest checked pair at q_rest (fine layer; infinite without a pair
  /// inside the default warning zone), and its links "a and b".
  double rest_min_distance = std::numeric_limits<double>::infinity();
  std::string rest_closest_pair;
  VecX w_diag;                       ///< diagonal of W (eq. 4)
  /// Acceleration and jerk limits per q index (robot.yaml `limits`; defaults
  /// below), kept by the jerk-limited output stage (command_shaper.hpp).
  VecX qddot_max, qdddot_max;
};

/// Defaults of robot.yaml's `limits` (docs/method.md, "Executable commands").
struct MotionLimitDefaults {
  static constexpr double acceleration = 10.0;      ///< [rad/s^2 or m/s^2] body joints
  static constexpr double jerk = 500.0;             ///< [rad/s^3 or m/s^3] body joints
  static constexpr double base_acceleration = 1.0;  ///< [m/s^2 or rad/s^2] walking joints
  static constexpr double base_jerk = 10.0;         ///< [m/s^3 or rad/s^3] walking joints
  static constexpr double velocity_cap = 10.0;      ///< [rad/s] URDF velocity limits above this are capped
  static constexpr double velocity_cap_prismatic = 2.0;  ///< [m/s] the same for prismatic joints
};

/// The default acceleration and jerk limits of `robot` (walking joints: the base defaults).
void defaultMotionLimits(const RobotDescription& robot, VecX& a_max, VecX& j_max);

/// An arm joint of the description: it moves exactly one effector and the
/// controller may move it (not a walking DOF, not in locked_q). Torso joints
/// move several effectors; legs and head none.
bool isArmJoint(const RobotDescription& robot, int q_index);

/// Removes from collision.allowed_pairs every rigidly joined pair (below);
/// returns how many went.
std::size_t dropRigidPairs(RobotDescription& robot);

/// True when no movable joint (every joint not in locked_q) moves links a and
/// b relative to each other: both are moved by exactly the same movable
/// joints, so their distance is constant once the locked joints hold.
bool rigidlyJoined(const RobotDescription& robot, int link_a, int link_b);

/// `path` is a model folder (containing robot.yaml) or a robot.yaml file.
/// Manifest keys besides the ASIMO ones: `floating_root: fixed` (a floating
/// root joint is treated as fixed), `virtual_base: true` (adds virtual_base_x,
/// _y, _yaw at the root; they become the walking joints unless
/// `walking_joints` names others), `chains: {name: [joints]}` and/or
/// `movable_joints: [joints]` (the joints the controller may move; the rest
/// go to locked_q). Link pairs that are rigidly joined (rigidlyJoined) are
/// removed from collision.allowed_pairs, with a note.
/// `srdf` overrides/adds a MoveIt SRDF for pair exclusions (may be empty).
/// Throws ModelError / collision::LoadError with a one-line "file:line: problem".
RobotDescription loadRobot(const std::string& path, const std::string& srdf = "");

struct ControllerParams;
/// Sets every parameter of robot.params in `params` (names checked on load).
void applyRobotParams(const RobotDescription& robot, ControllerParams& params);

/// A one-line warning when the rest posture has a checked pair inside
/// `yellow_zone` (avoidance then acts from the first step and pulls back
/// there after every motion); empty when it is clear.
std::string restPostureWarning(const RobotDescription& robot, double yellow_zone);

}  // namespace sca::control
