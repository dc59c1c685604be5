#pragma once
// The pseudo-inverse of eqs. (1)-(3): a W^-1-weighted *damped* least-squares
// inverse that stays bounded near singularities,
//   J# = W^-1 J^T (J W^-1 J^T + lambda^2 I)^-1,
// and its nullspace projector N = I - J# J (eq. 2).
// All buffers are sized once (resize); compute() never allocates.
#include <sca/control/kinematic_model.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace sca::control {

class DampedPseudoInverse {
 public:
  DampedPseudoInverse() = default;
  DampedPseudoInverse(int rows, int cols) { resize(rows, cols); }
  void resize(int rows, int cols);

  /// J is rows x cols, w_inv the diagonal of W^-1 (cols), lambda the damping.
  void compute(const Eigen::MatrixXd& J, const VecX& w_inv, double lambda) noexcept;

  const Eigen::MatrixXd& pinv() const { return pinv_; }  ///< J#, cols x rows
  const Eigen::MatrixXd& N() const { return N_; }        ///< I - J# J, cols x cols

 private:
  Eigen::MatrixXd WinvJt_;  // W^-1 J^T
  Eigen::MatrixXd A_;       // J W^-1 J^T + lambda^2 I
  Eigen::MatrixXd pinvT_;   // (J#)^T
  Eigen::MatrixXd pinv_;
  Eigen::MatrixXd N_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
};

}  // namespace sca::control
