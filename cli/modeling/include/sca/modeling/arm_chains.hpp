#pragma once
// Finding a humanoid's torso and arms in its kinematic tree, for a manifest
// written without hand-editing (`sca fit --manifest`).
//
// Rule: a limb is a branch with >= 3 independent moving joints leaving a
// branching link that reaches at least 15 % of the robot's size (the diagonal
// of the box around every link origin at q = 0), so fingers under a palm are
// never limbs; the torso is the highest (world z at q = 0) branching link with
// at least two limbs; its two limbs whose hands lie farthest apart sideways
// (|y|) are the arms (a head, also a limb, sits in the middle), left/right
// from the link names (left/l_, right/r_) or else +y. An arm's joints are
// followed down while the chain leads to exactly one moving sub-chain; where
// it branches into two or more (fingers, the two jaws of a gripper, mimic
// followers included) the arm ends, so finger joints never enter the arm
// chains. The hand is the link of the arm's last joint, followed down through
// fixed joints while the chain does not branch: the palm or wrist link (PR2's
// gripper palm, Baxter's hand link, Vega's wrist flange L_arm_l8 above the
// hand base, G1's rubber hand). The torso chain is the moving joints from the
// root to the torso. Doubtful guesses (another pair of limbs nearly as far
// apart, arms of different lengths, fingers on one arm only, a hand named like
// a finger) set ArmGuess::warning, which names the candidates.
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
  std::string warning;                   ///< one line when the guess is doubtful (names the candidates), else empty
};

/// Throws ModelError when no torso with two arms is found.
ArmGuess guessArms(const control::KinematicModel& kin);

/// The arms of two given hand links (`sca fit --hands L,R`): the torso is
/// their deepest common ancestor, each arm the moving joints from it to the
/// hand. Throws ModelError (unknown link, the same link twice, one hand on
/// the other's chain, an arm without a moving joint).
ArmGuess armsFromHands(const control::KinematicModel& kin, const std::string& left, const std::string& right);

/// The deepest link that is an ancestor of (or equal to) every one of `links`.
int commonAncestor(const control::KinematicModel& kin, const std::vector<int>& links);

struct EffectorChains {
  std::vector<int> torso_q;                  ///< root -> common ancestor of the effectors
  std::vector<std::vector<int>> effector_q;  ///< per effector: common ancestor -> effector
};

/// The chains that move a set of effectors (`sca batch --effectors`): the
/// moving joints from the root to the effectors' common ancestor, and from
/// there to each effector; the joints in `exclude` (the walking joints) are
/// left out. Mimic followers are not DOFs and never appear.
EffectorChains chainsToEffectors(const control::KinematicModel& kin, const std::vector<int>& effector_links,
                                 const std::vector<int>& exclude);

/// Arm joints (of arms.arm_q[side]) that move the origin of the hand link at
/// q = 0 (clamped into the limits) or at the middle of every range: the
/// origin lies more than 1 mm off the joint's axis (any prismatic).
int jointsMovingHandOrigin(const control::KinematicModel& kin, const ArmGuess& arms, int side);

/// For each hand whose origin fewer than 4 arm joints move, sets the effector
/// to the end of the link's coarse capsule farthest from its origin (when it
/// lies at least 2 cm away) and says so in arms.explanation.
void placeHandPoints(ArmGuess& arms, const control::KinematicModel& kin, const ModelFit& fit);

/// An arm's length, the mean over both arms of the path from the arm's first
/// joint through its joint origins to the hand (the effector point): fixed
/// by the links, whatever the posture [m].
double armLength(const control::KinematicModel& kin, const ArmGuess& arms);

/// ASIMO's armLength (models/asimo, the robot the paper's zones were set on).
constexpr double kReferenceArmLength = 0.53;

/// Zones sized to a robot: the paper's yellow (50 mm) and warning (100 mm)
/// zones times s = armLength / kReferenceArmLength, for robots smaller than
/// ASIMO only (s in [0.5, 1)); larger robots keep the paper's, and the red
/// zone (3 mm, a margin for the model's error) is never scaled. Returns s.
double zoneScale(double arm_length);

/// The effector speed cap sized to a robot: the paper's controller caps the
/// hand at max_task_speed (0.5 m/s, set on ASIMO); for arms longer than
/// ASIMO's the cap is multiplied by s = armLength / kReferenceArmLength, at
/// most kMaxSpeedScale, so the hand moves at ASIMO's angular rates (a long,
/// slow arm otherwise spends most of an episode travelling: Baxter's arm is
/// 2.4 times ASIMO's). Smaller robots keep the paper's cap. Returns s in
/// [1, kMaxSpeedScale].
constexpr double kMaxSpeedScale = 2.0;
double speedScale(double arm_length);

/// Writes robot.yaml for a fitted model: urdf, collision, effectors, chains
/// (torso, left_arm, right_arm), upper_body_joints, floating_root: fixed, and
/// with zone_scale < 1 the zones, with speed_scale > 1 the effector speed
/// cap sized to the robot (params).
/// Paths are written as given (relative to the manifest's folder, or absolute).
void writeManifest(const std::string& path, const std::string& name, const std::string& urdf,
                   const std::string& collision, const control::KinematicModel& kin, const ArmGuess& arms,
                   bool virtual_base, double zone_scale = 1.0, double speed_scale = 1.0);

}  // namespace sca::modeling
