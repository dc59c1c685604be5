// Damped, W^-1-weighted least-squares inverse of eqs. (1)-(3).
#include <sca/control/pseudo_inverse.hpp>

#include <algorithm>
#include <cmath>

namespace sca::control {

void DampedPseudoInverse::resize(int rows, int cols) {
  WinvJt_.setZero(cols, rows);
  A_.setZero(rows, rows);
  pinvT_.setZero(rows, cols);
  pinv_.setZero(cols, rows);
  N_.setIdentity(cols, cols);
  // Size the factorisation by factorising an identity once (Eigen 3.4's
  // LLT(Index) constructor leaves its info member uninitialised; UBSan).
  A_.setIdentity(rows, rows);
  llt_.compute(A_);
  A_.setZero(rows, rows);
  if (rows <= 12) {
    Asmall_.setZero(rows, rows);
    Ashift_.setIdentity(rows, rows);
    shift_llt_.compute(Ashift_);  // sized once (see llt_ above)
  }
}

void DampedPseudoInverse::compute(const Eigen::MatrixXd& J, const VecX& w_inv, double lambda_max) noexcept {
  // Damped (not singular-value filtered): J# = W^-1 J^T (J W^-1 J^T + lambda^2 I)^-1.
  // With lambda > 0 the inner matrix is positive definite for any J (zero rows
  // included: an effector without target contributes zero rows and zero
  // columns of J#, exactly the reduced inverse), so LLT never fails.
  WinvJt_.noalias() = w_inv.asDiagonal() * J.transpose();
  A_.noalias() = J * WinvJt_;
  // sigma_min^2 = smallest eigenvalue of J W^-1 J^T over the active rows
  // (a zero row is an effector without target: it is decoupled, so it is
  // given eigenvalue 1 here and does not count as a singularity).
  double sigma2 = kEpsilon * kEpsilon;
  if (A_.rows() <= 12 && A_.rows() > 0) {
    Asmall_ = A_;
    for (Eigen::Index i = 0; i < Asmall_.rows(); ++i)
      if (Asmall_(i, i) == 0.0) Asmall_(i, i) = 1.0;
    // The damping needs sigma_min^2 only when it is below epsilon^2. Most
    // steps are far from a singularity, and there a Cholesky factorisation of
    // Asmall - epsilon^2 (1 + 1e-9) I succeeds, which proves sigma_min^2 >
    // epsilon^2 (the 1e-9 margin, 6e-12, is far above the factorisation's
    // rounding of ~1e-14 on these entries): the growth term is 0, as the
    // eigenvalues would give, and the eigensolver (a fifth of a control step,
    // measured with perf) is skipped. Otherwise the eigenvalues decide.
    Ashift_ = Asmall_;
    Ashift_.diagonal().array() -= kEpsilon * kEpsilon * (1.0 + 1e-9);
    shift_llt_.compute(Ashift_);
    if (shift_llt_.info() == Eigen::Success) {
      sigma2 = kEpsilon * kEpsilon;
    } else {
      eig_.compute(Asmall_, Eigen::EigenvaluesOnly);
      if (eig_.info() == Eigen::Success) sigma2 = std::max(0.0, eig_.eigenvalues()[0]);
    }
  } else {
    sigma2 = 0.0;  // no estimate: damp fully
  }
  const double e2 = kEpsilon * kEpsilon;
  const double grow = sigma2 < e2 ? 1.0 - sigma2 / e2 : 0.0;
  lambda_ = std::sqrt(kLambda0 * kLambda0 + lambda_max * lambda_max * grow);
  A_.diagonal().array() += lambda_ * lambda_;
  llt_.compute(A_);
  pinvT_ = WinvJt_.transpose();
  llt_.solveInPlace(pinvT_);   // (J#)^T = A^-1 (W^-1 J^T)^T, A symmetric
  pinv_ = pinvT_.transpose();
  // Eq. (2): N = I - J# J.
  N_.noalias() = -pinv_ * J;
  N_.diagonal().array() += 1.0;
}

}  // namespace sca::control
