#pragma once
// The approach guard's constraint solve (beyond the paper; see
// controller_nullspace_task_interval.cpp for where it acts and why).
//
// Given the controller's command qdot0, find the qdot closest to it in the
// W-norm (the whole-body core's joint weights) that keeps every guarded pair's
// distance rate above its bound and every joint inside its box:
//
//   min 1/2 (qdot - qdot0)^T W (qdot - qdot0)
//   s.t. a_k^T qdot >= b_k   for every pair row k   (a_k = (n^T Jp)^T, b_k = d'_min)
//        lo <= qdot <= hi                           (velocity and position limits within dt)
//
// Solved by Hildreth's method: coordinate ascent on the dual, written in the
// primal variable. Every row is visited in a fixed order, so the result is
// deterministic; unlike successive projections onto each row in turn (which
// stop wherever the last row left them: two or three pairs on the same
// forearm, e.g. an elbow against a head camera cluster, then undo each
// other's corrections), it converges to the solution of the whole problem
// whenever one exists. Its rate is linear and can be slow when rows are
// nearly dependent, so every few sweeps the active set it has found is
// tried exactly (polish(): the equality-constrained problem on that set,
// solved by a Cholesky factorisation, accepted only when it satisfies every
// optimality condition). Sized once by reserve(); solve() never allocates.
#include <sca/control/kinematics.hpp>

#include <vector>

namespace sca::control {

class ApproachGuardQp {
 public:
  /// Room for `max_rows` pair rows of `nq` joints (allocates).
  void reserve(int nq, int max_rows);
  void clear() noexcept { rows_ = 0; }
  int rows() const noexcept { return rows_; }
  int capacity() const noexcept { return static_cast<int>(b_.size()); }
  /// Adds a_k^T qdot >= b_k. Returns false (row dropped) when full or a_k is zero.
  bool addRow(const VecX& a, double b) noexcept;

  struct Result {
    int sweeps = 0;            ///< sweeps of Hildreth's iteration used
    bool feasible = true;      ///< every row and box bound holds within the tolerance at the end
    double max_violation = 0;  ///< largest b_k - a_k^T qdot left [m/s] (0 when feasible)
    bool exact = false;        ///< the solution came from polish() (the exact optimum of its active set)
  };
  /// qdot (in: qdot0, out: the solution). w: the diagonal of W (> 0); lo, hi:
  /// the box (lo <= hi). The box always holds on return; when the rows cannot
  /// all be met inside it (more sweeps than `max_sweeps`), the last iterate is
  /// returned clamped to the box and `feasible` is false.
  Result solve(const VecX& w, const VecX& lo, const VecX& hi, VecX& qdot, int max_sweeps = 200) noexcept;

  /// Largest violation b_k - a_k^T qdot over the rows (<= 0 when all hold).
  double maxRowViolation(const VecX& qdot) const noexcept;

 private:
  bool polish(const VecX& w, const VecX& lo, const VecX& hi, const VecX& qdot0, VecX& qdot) noexcept;
  int nq_ = 0, rows_ = 0;
  Eigen::MatrixXd A_;      // nq x capacity: a_k in column k
  Eigen::MatrixXd WinvA_;  // W^-1 a_k
  VecX b_, g_, lam_;       // bounds, a_k^T W^-1 a_k, row multipliers
  VecX mu_lo_, mu_hi_;     // box multipliers
  // polish() workspace: active rows S, free joints F, M = A_SF W_F^-1 A_SF^T.
  std::vector<int> active_, free_;
  Eigen::MatrixXd M_;
  VecX rhs_, lam_s_, x_try_, qdot0_;
};

}  // namespace sca::control
