#pragma once
// One closed control step as the episode loop runs it -- forward kinematics,
// the distance query, the controller (with the loop's PostureCheck) and the
// integration q += qdot dt within the limits -- for the benchmarks, `sca
// bench` and the real-time tests, which time or watch a step on its own.
// Everything is sized in the constructor; a step allocates nothing.
#include <sca/collision/backend.hpp>
#include <sca/control/controller.hpp>
#include <sca/runner/posture_check.hpp>

#include <memory>
#include <string>
#include <vector>

namespace sca::runner {

using control::Vec3;
using control::VecX;

class ControlLoop {
 public:
  ControlLoop(const control::RobotDescription& robot, const std::string& controller, const std::string& backend,
              const control::ControllerParams& params = {}, double dt = 0.005);

  /// Start of an episode at q0: controller reset, every target inactive.
  void reset(const VecX& q0);
  void setTarget(int effector, const Vec3& x_W);

  void sense() noexcept;      ///< forward kinematics, backend update and query
  void act() noexcept;        ///< the controller step (qdot, diagnostics)
  void integrate() noexcept;  ///< q += qdot dt, within the joint limits
  void step() noexcept {
    sense();
    act();
    integrate();
  }

  const VecX& q() const { return q_; }
  const VecX& qdot() const { return qdot_; }
  const collision::ProximityReport& report() const { return report_; }
  const control::Diagnostics& diagnostics() const { return diag_; }
  control::Controller& controller() { return *controller_; }
  double dt() const { return in_.dt; }

 private:
  const control::RobotDescription& robot_;
  std::unique_ptr<control::Controller> controller_;
  std::unique_ptr<collision::DistanceBackend> backend_;
  BackendPostureCheck check_;
  control::KinematicData data_;
  collision::ProximityReport report_;
  collision::QueryOptions options_;
  VecX q_, qdot_;
  std::vector<control::Target> targets_;
  control::Diagnostics diag_;
  control::StepInput in_;
};

}  // namespace sca::runner
