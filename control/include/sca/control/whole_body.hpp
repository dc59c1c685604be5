#pragma once
// The whole-body motion core shared by every controller (paper section III-A
// and IV): position tasks of the effectors that have a target, the damped
// weighted pseudo-inverse, the nullspace term of eq. (3), the low-pass
// trajectory of section IV and the walking release of section IV / Fig. 7.
//
// One step, as the controllers use it:
//   core.begin(in)             effector positions, errors, walking state, J, J#, N
//   (controller sets x_ref and xi)
//   core.solve(qdot)           qdot = J# xdot_task + N xi  (+ walking base command)
// Everything is sized in the constructor; begin/solve never allocate.
#include <sca/control/controller.hpp>
#include <sca/control/pseudo_inverse.hpp>

#include <vector>

namespace sca::control {

/// Red < red_zone <= Yellow < yellow_zone <= Warning < warning_zone <= Free.
Zone classifyZone(double distance, const ControllerParams& params) noexcept;

/// qdot_i = 0 for every joint of robot.locked_q (the joints outside the
/// chains the controller may move). The controllers call it after their last
/// additive term, before the safety stage.
inline void holdLockedJoints(const RobotDescription& robot, VecX& qdot) noexcept {
  for (int i : robot.locked_q) qdot[i] = 0.0;
}

/// The report's minimum pair as the avoidance terms need it: signed distance d,
/// unit normal n (a -> b), p = n d (eq. 5; continuous through contact), and the
/// Jacobian of p itself, Jp = J_b(p_b) - J_a(p_a) (eq. 7; both segments move).
struct ClosestPair {
  bool valid = false;
  int link_a = -1, link_b = -1;
  double d = 0.0;
  Vec3 n = Vec3::UnitX();
  Vec3 p = Vec3::Zero();
  Eigen::Matrix<double, 3, Eigen::Dynamic> Jp;  ///< 3 x nq
  Eigen::Matrix<double, 3, Eigen::Dynamic> Jtmp_;

  void resize(int nq);
  /// Needs in.report, in.model, in.data. valid = false without a minimum pair.
  void compute(const StepInput& in) noexcept;
};

/// Eq. (5): dx = (d_yz / |p| - 1) p = (d_yz - d) n for d < d_yz, else 0.
inline Vec3 virtualDisplacement(const ClosestPair& pair, double yellow_zone) noexcept {
  if (!pair.valid || !(pair.d < yellow_zone)) return Vec3::Zero();
  return (yellow_zone - pair.d) * pair.n;
}

/// Eq. (9): dq = C^-1 Jp^T k dx with C = compliance * I.
void jointCentreShift(const ClosestPair& pair, const Vec3& dx, double k, double compliance,
                      VecX& dq) noexcept;

class WholeBodyCore {
 public:
  WholeBodyCore(const RobotDescription& robot, const ControllerParams& params);

  void reset(const VecX& q0);
  /// Effector positions and errors, walking state, J (walking columns locked),
  /// J# and N. Sets x_ref = x_task and xi = 0 for the controller to change.
  void begin(const StepInput& in) noexcept;
  /// qdot = J# xdot_task + N xi (eq. 1); while walking, adds the base command
  /// and lets the arms compensate it. No safety stage (see safety.hpp).
  void solve(VecX& qdot) noexcept;

  /// Eq. (3)-(4) term: xi = -nullspace_gain * W (q - q_centre); walking DOFs get 0.
  void setCentringXi(const VecX& q_centre) noexcept;

  const RobotDescription& robot() const { return robot_; }
  const ControllerParams& params() const { return params_; }
  int nq() const { return nq_; }
  int numEffectors() const { return ne_; }

  // ---- state of the current step (valid after begin) ----
  const VecX& q() const { return q_; }
  bool active(int e) const { return active_[static_cast<size_t>(e)] != 0; }
  const Vec3& x(int e) const { return x_[static_cast<size_t>(e)]; }
  const Vec3& xTask(int e) const { return x_task_[static_cast<size_t>(e)]; }
  Vec3& xRef(int e) { return x_ref_[static_cast<size_t>(e)]; }
  const Eigen::MatrixXd& J() const { return J_; }        ///< 3 ne x nq, zero rows for inactive
  const Eigen::MatrixXd& Jpinv() const { return pinv_.pinv(); }
  const Eigen::MatrixXd& N() const { return pinv_.N(); }
  const VecX& w() const { return w_; }
  VecX& xi() { return xi_; }
  bool walking() const { return walking_; }
  /// Walking stalled for the current targets and stays off until a new one.
  bool walkBlocked() const { return walk_blocked_; }
  bool hasWalkingDofs() const { return nb_ > 0; }
  /// While set, walking does not start (its stall timers stay at zero):
  /// the controller is trying another way to reach the target first.
  void holdWalking(bool hold) noexcept { hold_walking_ = hold; }
  /// Weight in [0, 1] of effector e's task rows (J and xdot scaled alike, so
  /// the damped J# fades the task out continuously; 0 = no task). Set before
  /// begin(); 1 unless a controller releases an effector (reconfiguration).
  void setTaskScale(int e, double s) noexcept { task_scale_[static_cast<size_t>(e)] = s; }
  /// The nullspace share of the last solve()'s qdot (qdot - J# xdot).
  const VecX& nullPart() const { return null_part_; }
  bool isWalkingDof(int i) const { return walking_mask_[static_cast<size_t>(i)] != 0; }
  /// A joint of RobotDescription::locked_q: it holds its posture (zero J
  /// column, zero xi, zero qdot).
  bool isLocked(int i) const { return locked_mask_[static_cast<size_t>(i)] != 0; }
  const VecX& xdotTask() const { return xdot_; }

 private:
  void updateWalking(double dt) noexcept;
  void walkingCommand() noexcept;
  void nullspaceStep(VecX& qdot) noexcept;
  double stepDamping() const noexcept;

  const RobotDescription& robot_;
  ControllerParams params_;
  int nq_ = 0, ne_ = 0, nb_ = 0;
  double dt_ = 0.005;
  VecX q_, w_, w_inv_, w_inv_eff_, xi_, xdot_, xdot_f_, xdot_arm_, leak_, qnull_, null_part_, qdot_b_, qdot_b_filt_, xdot_b_;
  std::vector<char> active_, walking_mask_, locked_mask_;
  std::vector<Vec3> x_, x_task_, x_ref_;
  std::vector<double> task_scale_;
  Eigen::MatrixXd J_, Jb_;   // task Jacobian (walking locked), walking columns
  Eigen::Matrix<double, 3, Eigen::Dynamic> Jtmp_;
  DampedPseudoInverse pinv_;
  Eigen::MatrixXd Ab_;       // Jb^T Jb + lambda^2 I
  Eigen::LLT<Eigen::MatrixXd> llt_b_;
  // walking state
  double fade_gain_ = 1.0;
  double lambda_max_ = 0.0;  // damping of J# at a singularity this step (stepDamping)
  double command_norm_ = 0.0;  // |xdot - J N xi| of the last solve: the task command J# maps
  bool walking_ = false;
  bool walk_blocked_ = false;  // walking stalled for the current targets
  bool hold_walking_ = false;  // see holdWalking
  double walk_time_ = 0.0;     // [s] since walking started
  std::vector<double> err_prev_, stall_time_;
  std::vector<char> err_prev_valid_;
};

}  // namespace sca::control
