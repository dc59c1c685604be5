// The whole-body motion core (paper eqs. 1-4, section IV), shared by all controllers.
#include <sca/control/filters.hpp>
#include <sca/control/whole_body.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sca::control {

namespace {
// The constants of the additions beyond the paper are ControllerParams fields
// (controller.hpp): the walking stall test (walk_stall_rate, walk_stall_time,
// walk_give_up_time; the paper gives only the 50 mm walking_threshold), the
// joint-limit weighting (limit_margin, limit_fade_tau, velocity_weight_ref,
// limit_passes), the second low-pass of the task command (task_filter_ratio),
// the leak correction of eq. (1) (leak_correction) and the step-stable
// damping of J# (step_damping_length).

void capNorm(Vec3& v, double vmax) noexcept {
  const double n = v.norm();
  if (n > vmax && n > 0.0) v *= vmax / n;
}
}  // namespace

Zone classifyZone(double d, const ControllerParams& p) noexcept {
  if (d < p.red_zone) return Zone::Red;
  if (d < p.yellow_zone) return Zone::Yellow;
  if (d < p.warning_zone) return Zone::Warning;
  return Zone::Free;
}

void ClosestPair::resize(int nq) {
  Jp.setZero(3, nq);
  Jtmp_.setZero(3, nq);
}

void ClosestPair::compute(const StepInput& in) noexcept {
  valid = in.report != nullptr && in.report->has_min && std::isfinite(in.report->min.distance);
  if (!valid) {
    link_a = link_b = -1;
    d = 0.0;
    p.setZero();
    Jp.setZero();
    return;
  }
  const collision::PairDistance& m = in.report->min;
  link_a = m.link_a;
  link_b = m.link_b;
  d = m.distance;
  n = m.normal_W;
  // Eq. (5) uses the closest-point vector p (a -> b). We take p = n d with the
  // signed distance, which equals p_b - p_a when separated and stays
  // continuous (and keeps its direction) through contact and penetration.
  p = n * d;
  // Eq. (7): Jp is the Jacobian of p itself = J_b(p_b) - J_a(p_a); both segments may move.
  pointJacobian(*in.model, *in.data, link_b, m.p_b_W, Jp);
  pointJacobian(*in.model, *in.data, link_a, m.p_a_W, Jtmp_);
  Jp -= Jtmp_;
}

void jointCentreShift(const ClosestPair& pair, const Vec3& dx, double k, double compliance,
                      VecX& dq) noexcept {
  // Eq. (9): dq = C^-1 Jp^T k dx, C = compliance * I. The transpose, not a
  // pseudo-inverse, so it has no singularity; Jp dq = (k/c) Jp Jp^T dx has a
  // non-negative component along dx, so dq never decreases the distance to first order.
  dq.noalias() = pair.Jp.transpose() * dx;
  dq *= k / compliance;
}

WholeBodyCore::WholeBodyCore(const RobotDescription& robot, const ControllerParams& params)
    : robot_(robot), params_(params) {
  nq_ = robot.kin.nq;
  ne_ = static_cast<int>(robot.effector_links.size());
  nb_ = static_cast<int>(robot.walking_q.size());
  if (robot.q_rest.size() != nq_ || robot.w_diag.size() != nq_)
    throw std::invalid_argument(robot.name + ": q_rest/w_diag size differs from nq");
  if (!(params.damping > 0.0) || !(params.tau_task > 0.0) || !(params.compliance > 0.0) ||
      !(params.max_task_speed > 0.0))
    throw std::invalid_argument("controller params: damping, tau_task, compliance and max_task_speed must be > 0");
  const int m = 3 * ne_;
  q_.setZero(nq_);
  w_ = robot.w_diag;
  w_inv_.resize(nq_);
  w_inv_eff_.setOnes(nq_);
  for (int i = 0; i < nq_; ++i) {
    if (!(w_[i] > 0.0)) throw std::invalid_argument(robot.name + ": W must be positive (w_diag)");
    w_inv_[i] = 1.0 / w_[i];
  }
  xi_.setZero(nq_);
  xdot_.setZero(m);
  xdot_f_.setZero(m);
  xdot_arm_.setZero(m);
  leak_.setZero(m);
  qnull_.setZero(nq_);
  null_part_.setZero(nq_);
  qdot_b_.setZero(nb_);
  qdot_b_filt_.setZero(nb_);
  xdot_b_.setZero(m);
  active_.assign(static_cast<size_t>(ne_), 0);
  walking_mask_.assign(static_cast<size_t>(nq_), 0);
  for (int i : robot.walking_q) {
    if (i < 0 || i >= nq_) throw std::invalid_argument(robot.name + ": walking_q index out of range");
    walking_mask_[static_cast<size_t>(i)] = 1;
  }
  locked_mask_.assign(static_cast<size_t>(nq_), 0);
  for (int i : robot.locked_q) {
    if (i < 0 || i >= nq_) throw std::invalid_argument(robot.name + ": locked_q index out of range");
    locked_mask_[static_cast<size_t>(i)] = 1;
  }
  x_.assign(static_cast<size_t>(ne_), Vec3::Zero());
  x_task_ = x_ref_ = x_;
  task_scale_.assign(static_cast<size_t>(ne_), 1.0);
  J_.setZero(m, nq_);
  Jb_.setZero(m, nb_);
  Jtmp_.setZero(3, nq_);
  pinv_.resize(m, nq_);
  Ab_.setZero(nb_, nb_);
  Ab_.setIdentity(nb_, nb_);  // size the factorisation once (see DampedPseudoInverse::resize)
  llt_b_.compute(Ab_);
  Ab_.setZero(nb_, nb_);
  err_prev_.assign(static_cast<size_t>(ne_), 0.0);
  stall_time_.assign(static_cast<size_t>(ne_), 0.0);
  err_prev_valid_.assign(static_cast<size_t>(ne_), 0);
}

void WholeBodyCore::reset(const VecX& q0) {
  q_ = q0;
  w_inv_eff_ = w_inv_;
  xdot_f_.setZero();
  qdot_b_filt_.setZero();
  walking_ = false;
  walk_blocked_ = false;
  walk_time_ = 0.0;
  command_norm_ = 0.0;
  std::fill(err_prev_.begin(), err_prev_.end(), 0.0);
  std::fill(stall_time_.begin(), stall_time_.end(), 0.0);
  std::fill(err_prev_valid_.begin(), err_prev_valid_.end(), 0);
}

void WholeBodyCore::begin(const StepInput& in) noexcept {
  q_ = *in.q;
  dt_ = in.dt;
  fade_gain_ = lowPassGain(in.dt, params_.limit_fade_tau);
  J_.setZero();
  for (int e = 0; e < ne_; ++e) {
    const auto se = static_cast<size_t>(e);
    const int link = robot_.effector_links[se];
    // Task variable: the origin of the effector link.
    x_[se] = in.data->X_WL[static_cast<size_t>(link)].translation();
    const bool act = in.targets != nullptr && se < in.targets->size() && (*in.targets)[se].active &&
                     (*in.targets)[se].x_W.allFinite();
    if (act && (!active_[se] || (*in.targets)[se].x_W != x_task_[se])) {  // new target
      err_prev_valid_[se] = 0;
      walk_blocked_ = false;
    }
    active_[se] = act ? 1 : 0;
    x_task_[se] = act ? (*in.targets)[se].x_W : x_[se];
    x_ref_[se] = x_task_[se];
    if (act) {
      pointJacobian(*in.model, *in.data, link, x_[se], Jtmp_);
      J_.middleRows(3 * e, 3) = task_scale_[se] * Jtmp_;
    }
  }
  // The walking DOFs never enter J directly: they are locked (zero columns)
  // and, while walking, driven by their own command (walkingCommand), which
  // the arms then compensate. See walkingCommand for why.
  for (int b = 0; b < nb_; ++b) {
    const int i = robot_.walking_q[static_cast<size_t>(b)];
    Jb_.col(b) = J_.col(i);
    J_.col(i).setZero();
  }
  // Joints outside the chains the controller may move hold their posture.
  for (int i : robot_.locked_q) J_.col(i).setZero();
  updateWalking(in.dt);
  // Joint-limit weighting of W^-1 in J# (beyond the paper; limit_margin = 0
  // and velocity_weight_ref = 0 switch it off): a joint closer to a limit than
  // limit_margin of its range takes a proportionally smaller share of the
  // task, down to none at the limit. Continuous in q, so the task smoothly
  // moves to the other joints instead of jumping when a joint saturates; the
  // nullspace criterion (eq. 4) still pulls the joint back towards its centre.
  for (int i = 0; i < nq_; ++i) {
    const double lo = robot_.kin.q_lower[i], hi = robot_.kin.q_upper[i];
    double g = 1.0;
    if (params_.limit_margin > 0.0 && std::isfinite(lo) && std::isfinite(hi) && hi > lo) {
      const double margin = params_.limit_margin * (hi - lo);
      g = std::clamp(std::min(q_[i] - lo, hi - q_[i]) / margin, 0.0, 1.0);
    }
    // Slow joints (velocity limit below velocity_weight_ref) take a smaller share as
    // well, so that one of them rarely forces the velocity scaling of the
    // whole qdot (safety.hpp) to slow every other joint down.
    const double v = velocityShare(params_, robot_.kin.qdot_max[i]);
    // The weight follows the fade through a low-pass (limit_fade_tau): a weight
    // that jumps with q couples back into q within one step and made joints
    // next to a limit chatter with period two (measured on the random set:
    // qdot flipping by +-1 rad/s every step while the hand stood still).
    const double target = w_inv_[i] * g * v * v;
    w_inv_eff_[i] = target < w_inv_eff_[i] ? target : lowPass(w_inv_eff_[i], target, fade_gain_);
  }
  lambda_max_ = stepDamping();
  pinv_.compute(J_, w_inv_eff_, lambda_max_);
  xi_.setZero();
}

double WholeBodyCore::stepDamping() const noexcept {
  // The damping of J# at a singularity also keeps the discrete step
  // q += qdot dt stable (beyond the paper; step_damping_length = 0: lambda_max
  // = damping, the variable damping alone). Along the direction v in which
  // J W^-1/2 loses rank, the damped solution is qdot_v = sigma / (sigma^2 +
  // lambda^2) c, c the component of the task command J# maps (xdot - J N xi)
  // along the matching task direction; its slope in q at sigma = 0 is
  // c (d sigma / dq) / lambda^2. An arm held near a singularity by an error it
  // cannot remove (joint-limited arms short of their targets) sits at a stiff
  // equilibrium of that term, and the step q += qdot dt multiplies a deviation
  // from it by 1 - dt c |d sigma / dq| / lambda^2. Below -1 the deviation flips
  // sign and grows every step: the command alternates at half the control rate
  // until the velocity limits bound it (measured on the bundled 100-target
  // set: factor -2.4 at lambda = damping = 0.01 m, dt = 5 ms, |c| = 0.33 m/s;
  // the factor scales with 1 / lambda^2). |d sigma / dq| is of the order of
  // a lever length l of the chains, so
  //   lambda_max^2 >= l dt |xdot - J N xi|
  // keeps the factor inside (-1, 1) (measured there: -0.23 at l = 0.5 m). The
  // command of the previous solve stands for this step's (its low-pass
  // changes it by a few per cent per step); the bound is capped at half of the
  // variable damping's epsilon, within which the damping law holds.
  double lambda_max = params_.damping;
  if (params_.step_damping_length > 0.0) {
    const double need = std::sqrt(params_.step_damping_length * dt_ * command_norm_);
    lambda_max = std::max(lambda_max, std::min(need, 0.5 * DampedPseudoInverse::kEpsilon));
  }
  return lambda_max;
}

void WholeBodyCore::setCentringXi(const VecX& q_centre) noexcept {
  // Eqs. (3)-(4): H = 1/2 (q - q_c)^T W (q - q_c), dH/dq^T = W (q - q_c); xi = -gain * dH/dq^T.
  xi_.noalias() = -params_.nullspace_gain * w_.asDiagonal() * (q_ - q_centre);
  for (int i : robot_.walking_q) xi_[i] = 0.0;  // the base has no preferred position
  for (int i : robot_.locked_q) xi_[i] = 0.0;
}

void WholeBodyCore::updateWalking(double dt) noexcept {
  if (nb_ == 0) {
    walking_ = false;
    return;
  }
  bool any_stalled = false, walk_stalled = false, all_below = true;
  for (int e = 0; e < ne_; ++e) {
    const auto se = static_cast<size_t>(e);
    if (!active_[se]) {
      err_prev_valid_[se] = 0;
      stall_time_[se] = 0.0;
      continue;
    }
    const double err = (x_task_[se] - x_[se]).norm();
    if (err > params_.walking_threshold) {
      all_below = false;
      const double rate = err_prev_valid_[se] ? (err_prev_[se] - err) / dt : 0.0;
      // Beyond the paper: the stall test (walk_stall_time = 0: walk as soon as
      // the error exceeds the threshold, as the paper reads).
      stall_time_[se] = rate < params_.walk_stall_rate ? stall_time_[se] + dt : 0.0;
      if (!(params_.walk_stall_time > 0.0) || stall_time_[se] >= params_.walk_stall_time) any_stalled = true;
      if (params_.walk_give_up_time > 0.0 && stall_time_[se] >= params_.walk_give_up_time) walk_stalled = true;
    } else {
      stall_time_[se] = 0.0;
    }
    err_prev_[se] = err;
    err_prev_valid_[se] = 1;
  }
  // Walking that stalls too (the error cannot shrink by moving the base, e.g.
  // a target out of reach above the robot) stops and stays off until a new
  // target arrives: otherwise the base would creep and the episode never
  // settle (beyond the paper; walk_give_up_time = 0: never).
  if (walking_ && walk_stalled && walk_time_ >= params_.walk_give_up_time) {
    walking_ = false;
    walk_blocked_ = true;
  }
  if (walking_ && all_below) walking_ = false;
  if (hold_walking_ && !walking_) std::fill(stall_time_.begin(), stall_time_.end(), 0.0);
  if (!walking_ && !walk_blocked_ && !hold_walking_ && any_stalled) {
    walking_ = true;
    walk_time_ = 0.0;
    std::fill(stall_time_.begin(), stall_time_.end(), 0.0);
  }
  if (walking_) walk_time_ += dt;
}

void WholeBodyCore::walkingCommand() noexcept {
  // Section IV / Fig. 7: the robot walks when the error stays above the
  // threshold. The base DOFs are not simply unlocked into the task: the
  // task reference x_ref is where avoidance holds the hand (task interval),
  // so x_ref - x is ~0 exactly when walking is needed. The base is driven by
  // the error to the *target*, (x_task - x) / tau_task, through the walking
  // columns Jb (damped least squares), speed-capped by walking_speed and
  // walking_yaw_rate (scaling the base command as a whole) and low-pass
  // filtered with tau_task so it starts and stops smoothly; solve() lets the
  // arms compensate it so the hands keep following x_ref.
  if (nb_ == 0) return;
  if (walking_) {
    for (int e = 0; e < ne_; ++e) {
      const auto se = static_cast<size_t>(e);
      Vec3 v = Vec3::Zero();
      if (active_[se]) {
        v = (x_task_[se] - x_[se]) / params_.tau_task;
        capNorm(v, params_.max_task_speed);
      }
      xdot_b_.segment<3>(3 * e) = v;
    }
    Ab_.noalias() = Jb_.transpose() * Jb_;
    Ab_.diagonal().array() += params_.damping * params_.damping;
    llt_b_.compute(Ab_);
    qdot_b_.noalias() = Jb_.transpose() * xdot_b_;
    llt_b_.solveInPlace(qdot_b_);
    double v2 = 0.0, s = 1.0;
    for (int b = 0; b < nb_; ++b) {
      const int i = robot_.walking_q[static_cast<size_t>(b)];
      const JointType t = robot_.kin.joints[static_cast<size_t>(robot_.kin.joint_of_q[static_cast<size_t>(i)])].type;
      if (t == JointType::Prismatic) {
        v2 += qdot_b_[b] * qdot_b_[b];
      } else if (std::abs(qdot_b_[b]) > params_.walking_yaw_rate) {
        s = std::min(s, params_.walking_yaw_rate / std::abs(qdot_b_[b]));
      }
    }
    const double v = std::sqrt(v2);
    if (v > params_.walking_speed) s = std::min(s, params_.walking_speed / v);
    qdot_b_ *= s;
  } else {
    qdot_b_.setZero();
  }
  const double a = lowPassGain(dt_, params_.tau_task);
  for (int b = 0; b < nb_; ++b) qdot_b_filt_[b] = lowPass(qdot_b_filt_[b], qdot_b_[b], a);
}

void WholeBodyCore::nullspaceStep(VecX& qdot) noexcept {
  // Eq. (1) with the damped J#: N = I - J# J is then not an exact projector,
  // the nullspace term leaks into the task by J N xi = lambda^2 (J W^-1 J^T +
  // lambda^2)^-1 J xi, which near a singularity leaves a steady task error of
  // several mm. One correction pass removes the leak to second order
  // (beyond the paper; leak_correction = 0 gives eq. 1 as it stands):
  //   qdot = N xi + J# (xdot - J N xi).
  qnull_.noalias() = pinv_.N() * xi_;
  leak_ = xdot_arm_;
  if (params_.leak_correction != 0.0) leak_.noalias() -= J_ * qnull_;
  qdot.noalias() = pinv_.pinv() * leak_;
  qdot += qnull_;
  command_norm_ = leak_.norm();
  // The part of qdot that comes from the nullspace criterion, qdot - J# xdot
  // = N xi - J# J N xi, so the safety stage can give it up first.
  null_part_ = qdot;
  null_part_.noalias() -= pinv_.pinv() * xdot_arm_;
}

void WholeBodyCore::solve(VecX& qdot) noexcept {
  // Section IV trajectory: "low pass filtering the difference between the
  // target and the actual position": xdot = (x_ref - x) / tau_task, capped at
  // max_task_speed (the vector is scaled). The command then passes a second
  // low-pass with tau_task / 4, which makes the closed loop critically damped
  // (no overshoot) and removes the velocity step when a target or the
  // reference jumps (a target appearing, the closest pair switching). The
  // second low-pass is beyond the paper (task_filter_ratio = 0.25 of tau_task;
  // 0 switches it off).
  const double af = lowPassGain(dt_, params_.task_filter_ratio * params_.tau_task);
  for (int e = 0; e < ne_; ++e) {
    const auto se = static_cast<size_t>(e);
    Vec3 v = Vec3::Zero();
    if (active_[se]) {
      v = (x_ref_[se] - x_[se]) / params_.tau_task;
      capNorm(v, params_.max_task_speed);
      v *= task_scale_[se];  // rows of J and xdot scaled alike (setTaskScale)
    }
    for (int k = 0; k < 3; ++k) {
      double& f = xdot_f_[3 * e + k];
      f = active_[se] ? lowPass(f, v[k], af) : 0.0;
    }
  }
  xdot_ = xdot_f_;
  walkingCommand();
  // Eq. (1): qdot = J# xdot + N xi; the arms compensate the base command.
  xdot_arm_ = xdot_;
  if (nb_ > 0) xdot_arm_.noalias() -= Jb_ * qdot_b_filt_;
  // Joints that would leave their limits within dt are taken out of the task
  // (column zeroed, xi_i = 0, so qdot_i = 0) and the inverse is recomputed:
  // the other joints then take over that part of the task instead of the
  // final per-joint clamp silently dropping it. A few passes suffice; the
  // safety stage stays the last-resort guard. (Beyond the paper;
  // limit_passes = 0: one plain solve, the safety stage clamps.)
  const int limit_passes = static_cast<int>(params_.limit_passes);
  if (limit_passes == 0) nullspaceStep(qdot);
  for (int pass = 0; pass < limit_passes; ++pass) {
    nullspaceStep(qdot);
    bool locked = false;
    for (int i = 0; i < nq_; ++i) {
      if (walking_mask_[static_cast<size_t>(i)]) continue;
      const double qn = q_[i] + qdot[i] * dt_;
      if ((qn > robot_.kin.q_upper[i] || qn < robot_.kin.q_lower[i]) && (J_.col(i).squaredNorm() > 0.0 || xi_[i] != 0.0)) {
        J_.col(i).setZero();
        xi_[i] = 0.0;
        locked = true;
      }
    }
    if (!locked) break;
    pinv_.compute(J_, w_inv_eff_, lambda_max_);
    if (pass + 1 == limit_passes) nullspaceStep(qdot);
  }
  for (int b = 0; b < nb_; ++b) qdot[robot_.walking_q[static_cast<size_t>(b)]] += qdot_b_filt_[b];
  holdLockedJoints(robot_, qdot);
}

}  // namespace sca::control
