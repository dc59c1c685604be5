#pragma once
// URDF loading for real robots: a floating root joint is accepted and treated
// as fixed (sca controls the upper body against a fixed base), and the
// paper's virtual walking DOFs (x, y, yaw) can be added at the root.
// The default loadUrdf() keeps rejecting floating joints.
#include <sca/control/kinematic_model.hpp>

#include <string>
#include <vector>

namespace sca::control {

struct UrdfOptions {
  bool floating_root_as_fixed = false;  ///< a floating joint whose parent is the root link becomes fixed
  bool virtual_base = false;            ///< add joints virtual_base_x, _y (prismatic), _yaw (revolute) at the root
};

/// Names of the virtual base joints, in q order.
const std::vector<std::string>& virtualBaseJoints();

/// loadUrdf with options; `notes` (optional) receives one line per decision
/// ("joint 'floating_base' is floating: treated as fixed"). Line numbers in
/// errors stay those of the file (the edits keep every line in place).
KinematicModel loadUrdf(const std::string& path, const UrdfOptions& options, std::vector<std::string>* notes = nullptr);
KinematicModel parseUrdf(const std::string& xml, const std::string& source, const UrdfOptions& options,
                         std::vector<std::string>* notes = nullptr);

}  // namespace sca::control
