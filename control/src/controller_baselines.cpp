// Baselines behind the Controller interface (see baselines.hpp).
#include <sca/control/baselines.hpp>
#include <sca/control/safety.hpp>

namespace sca::control {

void freezeUpperBody(const RobotDescription& robot, VecX& qdot) noexcept {
  for (int i : robot.upper_body_q) qdot[i] = 0.0;
}

void fillDiagnostics(const WholeBodyCore& core, const ClosestPair& pair, Zone zone, const VecX& q_centre,
                     Diagnostics& diag) noexcept {
  diag.zone = zone;
  diag.has_pair = pair.valid;
  diag.link_a = pair.link_a;
  diag.link_b = pair.link_b;
  diag.min_distance = pair.valid ? pair.d : 0.0;
  diag.p = pair.p;
  diag.f_virtual.setZero();
  diag.q_centre = q_centre;  // same size every step: allocates on the first call only
  const auto ne = static_cast<size_t>(core.numEffectors());
  diag.interval_lo.resize(ne);
  diag.interval_hi.resize(ne);
  for (size_t e = 0; e < ne; ++e) diag.interval_lo[e] = diag.interval_hi[e] = core.xTask(static_cast<int>(e));
  diag.walking = core.walking();
  diag.emergency_stop = false;
  diag.nan_replaced = 0;
}

BaselineController::BaselineController(Kind kind, const RobotDescription& robot, const ControllerParams& params)
    : kind_(kind), core_(robot, params) {
  pair_.resize(core_.nq());
  jn_.setZero(core_.nq());
  jnN_.setZero(core_.nq());
  corr_.setZero(core_.nq());
}

const char* BaselineController::name() const {
  switch (kind_) {
    case Kind::None: return "none";
    case Kind::EmergencyStop: return "emergency-stop";
    case Kind::GradientNullspace: return "gradient-nullspace";
    case Kind::RepulsiveTaskPriority: return "repulsive-task-priority";
  }
  return "?";
}

void BaselineController::reset(const VecX& q0) {
  core_.reset(q0);
  latched_ = false;
}

void BaselineController::step(const StepInput& in, VecX& qdot, Diagnostics& diag) noexcept {
  const ControllerParams& P = core_.params();
  const RobotDescription& robot = core_.robot();
  core_.begin(in);
  pair_.compute(in);
  const Zone zone = pair_.valid ? classifyZone(pair_.d, P) : Zone::Free;
  const bool near = pair_.valid && pair_.d < P.yellow_zone;
  // Every baseline keeps the core's criterion: centre = rest posture (eq. 4).
  core_.setCentringXi(robot.q_rest);
  Vec3 f = Vec3::Zero();

  if (kind_ == Kind::GradientNullspace && near) {
    // Collision cost H_c = 1/2 g (d_yz - d)^2 added to the criterion (Rcs
    // style): -dH_c/dq^T = g (d_yz - d) (dd/dq)^T = g (d_yz - d) Jp^T n, since
    // dd/dq = n^T Jp. No centre shift, no task interval.
    f = P.repulsive_gain * (P.yellow_zone - pair_.d) * pair_.n;
    jn_.noalias() = pair_.Jp.transpose() * f;
    for (int i : robot.walking_q) jn_[i] = 0.0;
    core_.xi() += jn_;
  }

  core_.solve(qdot);  // eq. (1)

  if (kind_ == Kind::RepulsiveTaskPriority && near) {
    // Second priority in closed form (Maciejewski and Klein 1985):
    //   qdot = J# xdot + N xi + (Jn N)^# (v_rep - Jn qdot_1),
    // Jn = n^T Jp (1 x nq), v_rep = g (d_yz - d) the wanted separation rate,
    // (Jn N)^# the same W^-1-weighted damped inverse as J# (a scalar here),
    // which lies in the nullspace of the targets. Applied as an inequality
    // (only when the pair separates slower than v_rep), so a hand moving away
    // from a near pair is never slowed down.
    const double v_rep = P.repulsive_gain * (P.yellow_zone - pair_.d);
    f = v_rep * pair_.n;
    jn_.noalias() = pair_.Jp.transpose() * pair_.n;
    for (int i : robot.walking_q) jn_[i] = 0.0;
    jnN_.noalias() = core_.N().transpose() * jn_;  // (Jn N)^T
    const double r = v_rep - jn_.dot(qdot);
    if (r > 0.0) {
      double s = P.damping * P.damping;
      for (int i = 0; i < core_.nq(); ++i) s += jnN_[i] * jnN_[i] / core_.w()[i];
      for (int i = 0; i < core_.nq(); ++i) qdot[i] += jnN_[i] / core_.w()[i] * (r / s);
    }
  }

  if (kind_ != Kind::None && zone == Zone::Red) latched_ = true;
  holdLockedJoints(robot, qdot);
  if (latched_) freezeUpperBody(robot, qdot);
  // Latched: the upper body's command is zero; with the jerk-limited stage
  // that is a braking stop at the largest allowed deceleration.
  const int bad = finishCommand(in, core_.q(), qdot);

  fillDiagnostics(core_, pair_, zone, robot.q_rest, diag);
  diag.f_virtual = f;
  diag.emergency_stop = latched_;
  diag.nan_replaced = bad;
}

}  // namespace sca::control
