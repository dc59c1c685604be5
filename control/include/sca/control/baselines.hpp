#pragma once
// The baselines behind the Controller interface, for side-by-side runs:
//   none                     whole-body core alone (the red curve of Fig. 6)
//   emergency-stop           core + red-zone freeze (the "traditional" system)
//   gradient-nullspace       collision cost gradient in the nullspace (Rcs style)
//   repulsive-task-priority  second-priority repulsion along p (Maciejewski-Klein)
#include <sca/control/whole_body.hpp>

namespace sca::control {

class BaselineController final : public Controller {
 public:
  enum class Kind { None, EmergencyStop, GradientNullspace, RepulsiveTaskPriority };
  BaselineController(Kind kind, const RobotDescription& robot, const ControllerParams& params);
  const char* name() const override;
  void reset(const VecX& q0) override;
  void step(const StepInput& in, VecX& qdot, Diagnostics& diag) noexcept override;

 private:
  Kind kind_;
  WholeBodyCore core_;
  ClosestPair pair_;
  VecX jn_, jnN_, corr_;
  bool latched_ = false;
};

/// Red-zone freeze: qdot = 0 for the upper-body joints.
void freezeUpperBody(const RobotDescription& robot, VecX& qdot) noexcept;

/// Fills the zone / pair / centre / interval / walking fields shared by all controllers.
void fillDiagnostics(const WholeBodyCore& core, const ClosestPair& pair, Zone zone, const VecX& q_centre,
                     Diagnostics& diag) noexcept;

}  // namespace sca::control
