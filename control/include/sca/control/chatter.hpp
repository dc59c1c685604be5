#pragma once
// Chatter of a commanded joint-velocity sequence: a period-two oscillation
// of the command at the control rate. A joint chatters in a run of at least
// `min_run` successive steps whose acceleration a_k = (qdot_k - qdot_{k-1}) / dt
// changes sign from each step to the next, every one with |a_k| above
// `min_acceleration`. Such a run is the signature of a control law whose
// discrete-time loop gain exceeds 2 (or of a set membership toggled on
// alternate steps); smooth motion, including a fast start or stop, gives
// runs of one or two.
#include <sca/control/kinematic_model.hpp>

#include <vector>

namespace sca::control {

struct ChatterStats {
  long steps = 0;        ///< steps at which at least one joint is inside a chatter run
  long joint_steps = 0;  ///< the same, summed over joints
  int longest_run = 0;   ///< longest run of one joint [steps]
  int joints = 0;        ///< joints with at least one chatter run
};

/// qdot[k] is the command of step k (all of one size). Step k >= 1 has the
/// acceleration (qdot[k] - qdot[k-1]) / dt; a run of at least min_run such
/// steps of one joint with alternating signs, each |a| > min_acceleration,
/// counts every step in it.
ChatterStats countChatter(const std::vector<VecX>& qdot, double dt, double min_acceleration = 10.0,
                          int min_run = 4);

}  // namespace sca::control
