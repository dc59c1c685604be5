#pragma once
// A robot as sca uses it: kinematics, collision model, effectors, the virtual
// walking DOFs and the rest posture (the default joint centre of eq. 4).
// Loaded from a model folder holding `robot.yaml` (see models/asimo/).
#include <sca/collision/model.hpp>
#include <sca/control/kinematic_model.hpp>

#include <string>
#include <vector>

namespace sca::control {

struct RobotDescription {
  std::string name;
  std::string folder;                 ///< folder of robot.yaml (paths resolve against it)
  KinematicModel kin;
  collision::CollisionModel collision;
  std::vector<std::string> effector_names;  ///< links whose origin tracks a target
  std::vector<int> effector_links;
  std::vector<int> walking_q;        ///< q indices of the virtual base DOFs (x, y, yaw): locked unless walking
  std::vector<int> upper_body_q;     ///< q indices frozen in the red zone (arms, head, torso)
  VecX q_rest;                       ///< rest posture = default joint centre
  VecX w_diag;                       ///< diagonal of W (eq. 4)
};

/// `path` is a model folder (containing robot.yaml) or a robot.yaml file.
/// `srdf` overrides/adds a MoveIt SRDF for pair exclusions (may be empty).
/// Throws ModelError / collision::LoadError with a one-line "file:line: problem".
RobotDescription loadRobot(const std::string& path, const std::string& srdf = "");

}  // namespace sca::control
