#pragma once
// Finding a humanoid's torso and arms in its kinematic tree, for a manifest
// written without hand-editing (`sca fit --manifest`).
//
// Rule: a limb is a branch with >= 3 moving joints leaving a branching link;
// the torso is the highest (world z at q = 0) branching link with at least two
// limbs; its two limbs whose ends lie farthest apart sideways (|y|) are the
// arms (a head, also a >= 3-DOF limb, sits in the middle), left/right from the
// link names (left/l_, right/r_) or else +y; a hand is the end of
// the arm's moving joints, followed down through fixed joints while the chain
// does not branch. The torso chain is the moving joints from the root to the torso.
//
// The hand point is the hand link's origin, unless fewer than four of the
// arm's joints move that origin (placeHandPoints): then the URDF has no hand
// link and the chain ends at the forearm (Unitree H1: its elbow link's origin
// is the elbow, which only the three shoulder joints move, so the elbow joint
// would never serve the task and the arm would have no redundancy). The point
// goes to the far end of that link's coarse capsule, where the hand is.
// Measured on H1, 100 targets (seed 1): 184/200 reached at the origin,
// 199/200 at the capsule end; 1,000 targets (seed 2007): 89.3 % and 99.2 %.
#include <sca/control/kinematic_model.hpp>
#include <sca/modeling/fit_model.hpp>

#include <ostream>
#include <string>
#include <vector>

namespace sca::modeling {

struct ArmGuess {
  int torso_link = -1;
  std::vector<int> torso_q;              ///< root -> torso moving joints
  std::vector<int> arm_q[2];             ///< [0] left (+y), [1] right
  int hand_link[2] = {-1, -1};
  /// Set by placeHandPoints: the effector is a point on hand_link, not its
  /// origin, when hand_point_name[side] is not empty.
  control::Vec3 hand_point[2] = {control::Vec3::Zero(), control::Vec3::Zero()};  ///< in hand_link's frame
  std::string hand_point_name[2];        ///< name of the effector frame (empty: the link's origin)
  std::string explanation;               ///< one line: what was chosen and why
};

/// Throws ModelError when no torso with two arms is found.
ArmGuess guessArms(const control::KinematicModel& kin);

/// Arm joints (of arms.arm_q[side]) that move the origin of the hand link at
/// q = 0 (clamped into the limits) or at the middle of every range: the
/// origin lies more than 1 mm off the joint's axis (any prismatic).
int jointsMovingHandOrigin(const control::KinematicModel& kin, const ArmGuess& arms, int side);

/// For each hand whose origin fewer than 4 arm joints move, sets the effector
/// to the end of the link's coarse capsule farthest from its origin (when it
/// lies at least 2 cm away) and says so in arms.explanation.
void placeHandPoints(ArmGuess& arms, const control::KinematicModel& kin, const ModelFit& fit);

/// Writes robot.yaml for a fitted model: urdf, collision, effectors, chains
/// (torso, left_arm, right_arm), upper_body_joints, floating_root: fixed.
/// Paths are written as given (relative to the manifest's folder, or absolute).
void writeManifest(const std::string& path, const std::string& name, const std::string& urdf,
                   const std::string& collision, const control::KinematicModel& kin, const ArmGuess& arms,
                   bool virtual_base);

}  // namespace sca::modeling
