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
#include <sca/control/kinematic_model.hpp>

#include <ostream>
#include <string>
#include <vector>

namespace sca::control {

struct ArmGuess {
  int torso_link = -1;
  std::vector<int> torso_q;              ///< root -> torso moving joints
  std::vector<int> arm_q[2];             ///< [0] left (+y), [1] right
  int hand_link[2] = {-1, -1};
  std::string explanation;               ///< one line: what was chosen and why
};

/// Throws ModelError when no torso with two arms is found.
ArmGuess guessArms(const KinematicModel& kin);

/// Writes robot.yaml for a fitted model: urdf, collision, effectors, chains
/// (torso, left_arm, right_arm), upper_body_joints, floating_root: fixed.
/// Paths are written as given (relative to the manifest's folder, or absolute).
void writeManifest(const std::string& path, const std::string& name, const std::string& urdf,
                   const std::string& collision, const KinematicModel& kin, const ArmGuess& arms,
                   bool virtual_base);

}  // namespace sca::control
