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
constexpr double kStopFactor = 2.0;   // approach guard: d_stop = kStopFactor * red_zone
constexpr double kBrakeTime = 0.15;   // [s] approach guard time constant
constexpr double kHoldBand = 0.2;  // centre hold band above the yellow zone, fraction of d_yz
}  // namespace

NullspaceTaskIntervalController::NullspaceTaskIntervalController(const RobotDescription& robot,
                                                                 const ControllerParams& params)
    : core_(robot, params) {
  const int nq = core_.nq();
  pair_.resize(nq);
  dq_.setZero(nq);
  q_centre_ = robot.q_rest;
  centre_target_.setZero(nq);
  xdisp_all_.setZero(3 * core_.numEffectors());
  x_disp_.assign(static_cast<size_t>(core_.numEffectors()), Vec3::Zero());
  hw_ = x_disp_;
  x_acc_ = x_disp_;
  Jn_.setZero(nq);
  Ja_.setZero(3, nq);
  Jb_.setZero(3, nq);
}

void NullspaceTaskIntervalController::reset(const VecX& q0) {
  core_.reset(q0);
  q_centre_ = core_.robot().q_rest;  // the rest posture is the default joint centre (Fig. 5a)
  for (int i : core_.robot().walking_q) q_centre_[i] = q0[i];
  dq_.setZero();
  std::fill(x_disp_.begin(), x_disp_.end(), Vec3::Zero());
  std::fill(hw_.begin(), hw_.end(), Vec3::Zero());
  std::fill(x_acc_.begin(), x_acc_.end(), Vec3::Zero());
  latched_ = false;
}

void NullspaceTaskIntervalController::guardApproach(const StepInput& in, const ControllerParams& P,
                                                     VecX& qdot) noexcept {
  // One constraint per fine-layer pair inside the warning zone (two arms can
  // approach the body at once, and only one of them is the minimum pair),
  // enforced by two sweeps of successive projections.
  const double d_stop = kStopFactor * P.red_zone;
  for (int sweep = 0; sweep < 2; ++sweep) {
    for (const collision::PairDistance& e : in.report->entries) {
      if (e.layer != collision::Layer::Fine || !(e.distance < P.warning_zone)) continue;
      pointJacobian(*in.model, *in.data, e.link_b, e.p_b_W, Jb_);
      pointJacobian(*in.model, *in.data, e.link_a, e.p_a_W, Ja_);
      Jb_ -= Ja_;                                      // Jp of this pair (eq. 7)
      Jn_.noalias() = Jb_.transpose() * e.normal_W;    // (n^T Jp)^T
      const double rate = Jn_.dot(qdot);               // d' for this qdot
      const double rate_min = -(e.distance - d_stop) / kBrakeTime;
      if (rate >= rate_min) continue;
      // Minimum W-norm correction: dqdot = W^-1 Jn (rate_min - rate) / (Jn^T W^-1 Jn).
      // Joints that the correction would push past a limit within dt are
      // left out and the correction recomputed over the others (the final
      // per-joint position guard would otherwise clip it away: measured on
      // the 10,000-target soak, arms pinned at a shoulder limit crept into
      // the red zone while the guard asked them to separate).
      const VecX& q = core_.q();
      const KinematicModel& kin = *in.model;
      for (int pass = 0; pass < 3; ++pass) {
        double denom = 0.0;
        for (int i = 0; i < core_.nq(); ++i) denom += Jn_[i] * Jn_[i] / core_.w()[i];
        if (!(denom > 1e-12)) break;
        const double s = (rate_min - rate) / denom;
        bool dropped = false;
        for (int i = 0; i < core_.nq(); ++i) {
          if (Jn_[i] == 0.0) continue;
          const double qn = q[i] + (qdot[i] + s * Jn_[i] / core_.w()[i]) * in.dt;
          if (pass < 2 && (qn > kin.q_upper[i] || qn < kin.q_lower[i])) {
            Jn_[i] = 0.0;
            dropped = true;
          }
        }
        if (dropped) continue;
        for (int i = 0; i < core_.nq(); ++i) qdot[i] += s * Jn_[i] / core_.w()[i];
        break;
      }
    }
  }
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
  // vector and the joint centre, so while avoidance acts (inside the yellow
  // zone) the centre target is q + dq: the nullspace criterion (eqs. 3-4)
  // then pulls with W dq along Jp^T dx, away from the closest pair, for as
  // long as the pair stays inside the yellow zone.
  //
  // Reading of "returns to the rest centre afterwards": a hard switch back to
  // q_rest at d = d_yz pulls the posture straight back into the zone (the
  // rest posture is what brought it there), so the arm chatters on the border
  // and the target is never reached exactly. We add a hold band of
  // kHoldBand * d_yz above the yellow zone: inside it the centre keeps its
  // last value (no pull in either direction), and only beyond it does the
  // centre return to the rest posture. At rest the pair then sits outside
  // the yellow zone, dq = 0, the task interval is zero and the hand is
  // exactly at its target (the paper's "targets outside the yellow zone are
  // reached exactly"). The centre follows its target through a low-pass
  // (tau_centre), so switching never makes the nullspace term jump.
  const VecX& q = core_.q();
  const double ac = lowPassGain(in.dt, P.tau_centre);
  const bool hold = pair_.valid && !avoid && pair_.d < P.yellow_zone * (1.0 + kHoldBand);
  if (!hold) {
    for (int i = 0; i < core_.nq(); ++i) {
      centre_target_[i] = avoid ? q[i] + dq_[i] : robot.q_rest[i];
      q_centre_[i] = lowPass(q_centre_[i], centre_target_[i], ac);
    }
  }
  for (int i : robot.walking_q) q_centre_[i] = q[i];
  core_.setCentringXi(q_centre_);  // eqs. (3)-(4)

  // Eq. (10): delta x_disp = alpha dH/dx = alpha dH/dq dq/dx. Only the
  // avoidance part of the criterion enters (dH_avoid/dq^T = W (q - (q + dq))
  // = -W dq), so the interval is exactly zero without avoidance: the
  // rest-posture pull is the ordinary nullspace criterion and must not widen
  // the target.
  //
  // Two readings, argued here and in the README:
  // 1. dq/dx. Mapping the gradient with (J#)^T gives (J W^-1 J^T + lambda^2)^-1
  //    J dq, whose inverse grows like 1/lambda^2 near a singularity
  //    (measured: half-widths of about 1 m on ASIMO). We map the joint
  //    displacement forward instead, J dq: the task-space motion of the
  //    effector if the joints followed the centre shift. The two maps differ
  //    by a positive definite matrix, so they point the same way (within 90
  //    degrees), and J dq stays bounded everywhere.
  // 2. "alpha is a convergence step width": delta x_disp is a step of an
  //    iteration, so the displacement accumulates, x_disp += alpha dt J dq,
  //    while avoidance acts (alpha in 1/s). A displacement proportional to
  //    the penetration of the yellow zone would need an ever larger gain to
  //    hold a hand whose target lies deep inside the body; the accumulated
  //    one keeps growing until the pair is back at the yellow border, however
  //    deep the target. Outside the yellow zone it decays with tau_interval,
  //    so the hand goes on to the target (Fig. 6 after t2).
  xdisp_all_.noalias() = core_.J() * dq_;
  const double ai = lowPassGain(in.dt, P.tau_interval);
  for (int e = 0; e < core_.numEffectors(); ++e) {
    const auto se = static_cast<size_t>(e);
    if (!core_.active(e)) {
      x_disp_[se].setZero();
      x_acc_[se].setZero();
      hw_[se].setZero();
      continue;
    }
    const Vec3 step = xdisp_all_.segment<3>(3 * e);
    if (avoid) {
      x_acc_[se] += (P.interval_rate * P.alpha * in.dt) * step;
    } else {
      x_acc_[se] *= 1.0 - ai;
    }
    x_disp_[se] = P.alpha * step + x_acc_[se];
    // Half-widths of the box (Figs. 2-3) from |x_disp| per axis. They open
    // at once with a growing displacement (a hand entering the yellow zone
    // fast must be caught before the red zone) and shrink back with the
    // low-pass tau_interval once avoidance stops (section IV; Fig. 6 bottom:
    // the interval appears at t1 and decays after t2).
    for (int k = 0; k < 3; ++k)
      hw_[se][k] = std::max(std::abs(x_disp_[se][k]), lowPass(hw_[se][k], std::abs(x_disp_[se][k]), ai));
    // Reference: "the actual target position is changed from x_task to
    // x_task + x_disp", clipped to the interval around the target. Inside the
    // box the hand follows the avoidance displacement instead of fighting it.
    const Vec3 lo = core_.xTask(e) - hw_[se];
    const Vec3 hi = core_.xTask(e) + hw_[se];
    core_.xRef(e) = (core_.xTask(e) + x_disp_[se]).cwiseMax(lo).cwiseMin(hi);
  }

  core_.solve(qdot);  // eq. (1)

  // Beyond the paper: an approach-speed guard (a velocity damper in the sense
  // of Faverjon and Tournassoud) on the closest pair inside the yellow zone.
  // The joint centre and the task interval act through filters and the
  // nullspace, so a hand that enters the yellow zone at full task speed
  // can cross the 47 mm between yellow and red before they take hold
  // (measured on the random test set: 5 to 10 red-zone entries out of 100).
  // The guard only bounds how fast the distance may shrink,
  //   d' = n^T Jp qdot >= -(d - d_stop) / tau_brake,
  // so the distance can approach d_stop (above the red zone) no faster than
  // exponentially and never crosses it; when the bound is violated it adds
  // the smallest W-weighted correction along Jn = n^T Jp. It never acts on a
  // pair that is separating, so retreating motions keep their full speed.
  // It acts from the warning zone on, where the fine model is in use.
  if (pair_.valid && pair_.d < P.warning_zone) guardApproach(in, P, qdot);

  // Red zone: freeze arm and upper-body motion, emergency stop for the episode.
  if (zone == Zone::Red) latched_ = true;
  if (latched_) freezeUpperBody(robot, qdot);
  // Frozen joints must stay frozen: the prioritised stage would put their
  // nullspace share back, so a latched emergency stop uses the plain one.
  const int bad = latched_ ? applyJointSafety(robot.kin, q, in.dt, qdot)
                           : applyJointSafetyPrioritized(robot.kin, q, in.dt, core_.nullPart(), qdot);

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
