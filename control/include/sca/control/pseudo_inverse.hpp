#pragma once
// The pseudo-inverse of eqs. (1)-(3): a W^-1-weighted *damped* least-squares
// inverse that stays bounded near singularities,
//   J# = W^-1 J^T (J W^-1 J^T + lambda^2 I)^-1,
// and its nullspace projector N = I - J# J (eq. 2). The damping is variable
// (Nakamura and Hanafusa; Chiaverini): lambda^2 = lambda_0^2 far from
// singularities and grows to lambda_0^2 + lambda_max^2 as the smallest
// singular value sigma_min of J W^-1/2 falls below epsilon,
//   lambda^2 = lambda_0^2 + lambda_max^2 (1 - (sigma_min / epsilon)^2).
// A constant large damping lags the task everywhere (measured on ASIMO: 38%
// of the random targets reached at lambda = 0.1), a constant small one gives
// joint-speed spikes near stretched arms; the variable one gives neither.
// The whole-body core raises lambda_max where the control step needs it
// (WholeBodyCore::stepDamping, step_damping_length): the slope of the damped
// solution at a singularity is ~ |xdot| / lambda^2, and q += qdot dt is stable
// only while dt times that slope stays below 2.
// All buffers are sized once (resize); compute() never allocates.
#include <sca/control/kinematic_model.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace sca::control {

class DampedPseudoInverse {
 public:
  DampedPseudoInverse() = default;
  DampedPseudoInverse(int rows, int cols) { resize(rows, cols); }
  void resize(int rows, int cols);

  /// J is rows x cols, w_inv the diagonal of W^-1 (cols), lambda_max the
  /// damping at a singularity. Zero rows (effectors without target) are decoupled.
  void compute(const Eigen::MatrixXd& J, const VecX& w_inv, double lambda_max) noexcept;

  static constexpr double kLambda0 = 2e-3;   ///< damping far from singularities
  static constexpr double kEpsilon = 0.08;   ///< sigma_min below which damping grows [m/rad]
  double lastLambda() const { return lambda_; }

  const Eigen::MatrixXd& pinv() const { return pinv_; }  ///< J#, cols x rows
  const Eigen::MatrixXd& N() const { return N_; }        ///< I - J# J, cols x cols

 private:
  Eigen::MatrixXd WinvJt_;  // W^-1 J^T
  Eigen::MatrixXd A_;       // J W^-1 J^T + lambda^2 I
  Eigen::MatrixXd pinvT_;   // (J#)^T
  Eigen::MatrixXd pinv_;
  Eigen::MatrixXd N_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 12, 12>;
  Small Asmall_, Ashift_;
  Eigen::LLT<Small> shift_llt_;  // the test sigma_min^2 > epsilon^2
  Eigen::SelfAdjointEigenSolver<Small> eig_;
  double lambda_ = 0.0;
};

}  // namespace sca::control
