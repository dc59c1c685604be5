// The paper's method (section III-B, III-C): nullspace criterion with a joint
// centre shifted by a virtual force, and a task interval around the target.
#include <sca/control/baselines.hpp>
#include <sca/control/filters.hpp>
#include <sca/control/nullspace_task_interval.hpp>
#include <sca/control/safety.hpp>

#include <algorithm>
#include <cmath>

namespace sca::control {

namespace {
constexpr double kBlendBand = 0.2;  // centre blend band above the yellow zone, fraction of d_yz
}  // namespace

NullspaceTaskIntervalController::NullspaceTaskIntervalController(const RobotDescription& robot,
                                                                 const ControllerParams& params)
    : core_(robot, params) {
  const int nq = core_.nq();
  pair_.resize(nq);
  dq_.setZero(nq);
  q_centre_ = robot.q_rest;
  centre_target_.setZero(nq);
  Wdq_.setZero(nq);
  xdisp_all_.setZero(3 * core_.numEffectors());
  x_disp_.assign(static_cast<size_t>(core_.numEffectors()), Vec3::Zero());
  hw_ = x_disp_;
}

void NullspaceTaskIntervalController::reset(const VecX& q0) {
  core_.reset(q0);
  q_centre_ = core_.robot().q_rest;  // the rest posture is the default joint centre (Fig. 5a)
  for (int i : core_.robot().walking_q) q_centre_[i] = q0[i];
  dq_.setZero();
  std::fill(x_disp_.begin(), x_disp_.end(), Vec3::Zero());
  std::fill(hw_.begin(), hw_.end(), Vec3::Zero());
  latched_ = false;
}

void NullspaceTaskIntervalController::step(const StepInput& in, VecX& qdot, Diagnostics& diag) noexcept {
  const ControllerParams& P = core_.params();
  const RobotDescription& robot = core_.robot();
  core_.begin(in);
  pair_.compute(in);
  const Zone zone = pair_.valid ? classifyZone(pair_.d, P) : Zone::Free;
  const bool avoid = zone == Zone::Yellow || zone == Zone::Red;

  // Eqs. (5)-(6): virtual displacement and force along the closest-point vector.
  const Vec3 dx_virtual = virtualDisplacement(pair_, P.yellow_zone);
  const Vec3 f_virtual = P.k * dx_virtual;
  // Eqs. (7)-(9): dq = C^-1 Jp^T k dx.
  if (avoid) {
    jointCentreShift(pair_, dx_virtual, P.k, P.compliance, dq_);
    for (int i : robot.walking_q) dq_[i] = 0.0;
  } else {
    dq_.setZero();
  }

  // Joint centre. Eq. (8) defines dq as the deviation between the actual joint
  // vector and the joint centre, so while avoidance acts the centre is q + dq;
  // otherwise it is the rest posture. The centre used in H (eq. 4) follows
  // that target through a low-pass (tau_centre), so switching avoidance on and
  // off never makes the nullspace term jump.
  //
  // Deviation: a hard switch at d = d_yz (q + dq inside, q_rest outside)
  // makes the posture chatter across the yellow border whenever the rest
  // posture pulls into it (the centre target jumps from q to q_rest), and the
  // chatter keeps the task interval open so the target is never reached. We
  // blend over a band of kBlendBand * d_yz above the yellow zone:
  //   target = beta (q + dq) + (1 - beta) q_rest, beta = 1 inside the yellow
  //   zone, falling linearly to 0 at the top of the band,
  // which is continuous in d, so the posture settles on the border instead.
  double beta = 0.0;
  if (pair_.valid) {
    const double band = kBlendBand * P.yellow_zone;
    beta = pair_.d < P.yellow_zone ? 1.0 : std::max(0.0, 1.0 - (pair_.d - P.yellow_zone) / band);
  }
  const double ac = lowPassGain(in.dt, P.tau_centre);
  const VecX& q = core_.q();
  for (int i = 0; i < core_.nq(); ++i) {
    centre_target_[i] = beta * (q[i] + dq_[i]) + (1.0 - beta) * robot.q_rest[i];
    q_centre_[i] = lowPass(q_centre_[i], centre_target_[i], ac);
  }
  for (int i : robot.walking_q) q_centre_[i] = q[i];
  core_.setCentringXi(q_centre_);  // eqs. (3)-(4)

  // Eq. (10): dx_disp = -alpha (J#)^T dH/dq^T. Only the avoidance part of the
  // centre shift enters, dH_avoid/dq^T = W (q - (q + dq)) = -W dq, so the
  // interval is exactly zero without avoidance (the rest-posture pull is the
  // ordinary nullspace criterion and must not widen the target):
  //   dx_disp = alpha (J#)^T W dq, one 3-vector per effector.
  Wdq_ = core_.w().cwiseProduct(dq_);
  xdisp_all_.noalias() = core_.Jpinv().transpose() * Wdq_;
  xdisp_all_ *= P.alpha;
  const double ai = lowPassGain(in.dt, P.tau_interval);
  for (int e = 0; e < core_.numEffectors(); ++e) {
    const auto se = static_cast<size_t>(e);
    if (!core_.active(e)) {
      x_disp_[se].setZero();
      hw_[se].setZero();
      continue;
    }
    x_disp_[se] = xdisp_all_.segment<3>(3 * e);
    // Half-widths of the box (Figs. 2-3) from |dx_disp| per axis. They follow
    // a growing displacement at once and shrink with the low-pass tau_interval
    // (Fig. 6 bottom: the interval appears at t1 and decays after t2). The
    // displacement is continuous in time while the closest pair is the same
    // (dx_virtual -> 0 at the yellow border), so rising without lag does not
    // make the interval jump, and a hand that enters the yellow zone fast is
    // caught by the interval before it reaches the red zone.
    for (int k = 0; k < 3; ++k) hw_[se][k] = lowPass(hw_[se][k], std::abs(x_disp_[se][k]), ai);
    // Reference: the displaced position clipped to the interval around the
    // target. Inside the box the hand follows the avoidance displacement
    // instead of fighting it; once avoidance stops (dx_disp = 0) the hand stays
    // where it is until the shrinking border reaches it (t4 of Fig. 6) and is
    // then carried by the border to the exact target.
    const Vec3 lo = core_.xTask(e) - hw_[se];
    const Vec3 hi = core_.xTask(e) + hw_[se];
    core_.xRef(e) = (core_.xTask(e) + x_disp_[se]).cwiseMax(lo).cwiseMin(hi);
  }

  core_.solve(qdot);  // eq. (1)

  // Red zone: freeze arm and upper-body motion, emergency stop for the episode.
  if (zone == Zone::Red) latched_ = true;
  if (latched_) freezeUpperBody(robot, qdot);
  const int bad = applyJointSafety(robot.kin, q, in.dt, qdot);

  fillDiagnostics(core_, pair_, zone, q_centre_, diag);
  diag.f_virtual = f_virtual;
  for (int e = 0; e < core_.numEffectors(); ++e) {
    const auto se = static_cast<size_t>(e);
    diag.interval_lo[se] = core_.xTask(e) - hw_[se];
    diag.interval_hi[se] = core_.xTask(e) + hw_[se];
  }
  diag.emergency_stop = latched_;
  diag.nan_replaced = bad;
}

}  // namespace sca::control
