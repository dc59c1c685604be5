// Damped, W^-1-weighted least-squares inverse of eqs. (1)-(3).
#include <sca/control/pseudo_inverse.hpp>

namespace sca::control {

void DampedPseudoInverse::resize(int rows, int cols) {
  WinvJt_.setZero(cols, rows);
  A_.setZero(rows, rows);
  pinvT_.setZero(rows, cols);
  pinv_.setZero(cols, rows);
  N_.setIdentity(cols, cols);
  llt_ = Eigen::LLT<Eigen::MatrixXd>(rows);
}

void DampedPseudoInverse::compute(const Eigen::MatrixXd& J, const VecX& w_inv, double lambda) noexcept {
  // Damped (not singular-value filtered): J# = W^-1 J^T (J W^-1 J^T + lambda^2 I)^-1.
  // With lambda > 0 the inner matrix is positive definite for any J (zero rows
  // included: an effector without target contributes zero rows and zero
  // columns of J#, exactly the reduced inverse), so LLT never fails.
  WinvJt_.noalias() = w_inv.asDiagonal() * J.transpose();
  A_.noalias() = J * WinvJt_;
  A_.diagonal().array() += lambda * lambda;
  llt_.compute(A_);
  pinvT_ = WinvJt_.transpose();
  llt_.solveInPlace(pinvT_);   // (J#)^T = A^-1 (W^-1 J^T)^T, A symmetric
  pinv_ = pinvT_.transpose();
  // Eq. (2): N = I - J# J.
  N_.noalias() = -pinv_ * J;
  N_.diagonal().array() += 1.0;
}

}  // namespace sca::control
