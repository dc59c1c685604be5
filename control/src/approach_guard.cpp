// Hildreth's dual coordinate ascent for the approach guard (approach_guard.hpp).
#include <sca/control/approach_guard.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace sca::control {

namespace {
// A row counts as met when b_k - a_k^T qdot is at most this [m/s]: far below
// anything a step of dt can turn into distance (1e-12 m/s * 5 ms = 5e-15 m).
constexpr double kRowTolerance = 1e-12;
// A sweep whose largest joint change is below this [rad/s] has converged
// (5e-13 rad in a step of 5 ms).
constexpr double kStepTolerance = 1e-10;
// Sweeps between two tries of the exact solve on the current active set.
constexpr int kPolishEvery = 8;
}  // namespace

void ApproachGuardQp::reserve(int nq, int max_rows) {
  nq_ = nq;
  rows_ = 0;
  const int cap = std::max(0, max_rows);
  A_.setZero(nq, cap);
  WinvA_.setZero(nq, cap);
  b_.setZero(cap);
  g_.setZero(cap);
  lam_.setZero(cap);
  mu_lo_.setZero(nq);
  mu_hi_.setZero(nq);
  active_.reserve(static_cast<size_t>(nq));
  free_.reserve(static_cast<size_t>(nq));
  M_.setZero(nq, nq);
  rhs_.setZero(nq);
  lam_s_.setZero(nq);
  x_try_.setZero(nq);
  qdot0_.setZero(nq);
}

bool ApproachGuardQp::addRow(const VecX& a, double b) noexcept {
  if (rows_ >= capacity() || a.size() != nq_ || !std::isfinite(b) || !a.allFinite()) return false;
  if (!(a.squaredNorm() > 0.0)) return false;
  A_.col(rows_) = a;
  b_[rows_] = b;
  ++rows_;
  return true;
}

double ApproachGuardQp::maxRowViolation(const VecX& qdot) const noexcept {
  double v = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < rows_; ++k) v = std::max(v, b_[k] - A_.col(k).dot(qdot));
  return v;
}

bool ApproachGuardQp::polish(const VecX& w, const VecX& lo, const VecX& hi, const VecX& qdot0,
                             VecX& qdot) noexcept {
  // The active set the iteration has found: rows with lambda_k > 0, joints
  // held at a bound (mu > 0), the rest free.
  active_.clear();
  free_.clear();
  for (int k = 0; k < rows_; ++k)
    if (lam_[k] > 0.0) {
      if (static_cast<int>(active_.size()) == nq_) return false;  // more active rows than joints: dependent
      active_.push_back(k);
    }
  for (int i = 0; i < nq_; ++i) {
    x_try_[i] = mu_lo_[i] > 0.0 ? lo[i] : mu_hi_[i] > 0.0 ? hi[i] : qdot0[i];
    if (!(mu_lo_[i] > 0.0) && !(mu_hi_[i] > 0.0)) free_.push_back(i);
  }
  const int s = static_cast<int>(active_.size());
  if (s > static_cast<int>(free_.size())) return false;
  // Rows held with equality on the free joints: a_SF^T x_F = b_S - a_SB^T x_B,
  // x_F = x0_F + W_F^-1 A_SF^T lambda_S  =>  M lambda_S = b_S - A_S^T x_try.
  for (int r = 0; r < s; ++r) {
    const int kr = active_[static_cast<size_t>(r)];
    rhs_[r] = b_[kr] - A_.col(kr).dot(x_try_);
    for (int c = 0; c <= r; ++c) {
      const int kc = active_[static_cast<size_t>(c)];
      double m = 0.0;
      for (int i : free_) m += A_(i, kr) * A_(i, kc) / w[i];
      M_(r, c) = m;
    }
  }
  // Cholesky of M in place (lower triangle), then two triangular solves.
  for (int j = 0; j < s; ++j) {
    double d = M_(j, j);
    for (int c = 0; c < j; ++c) d -= M_(j, c) * M_(j, c);
    if (!(d > 1e-14 * (1.0 + std::abs(M_(j, j))))) return false;  // (nearly) dependent rows
    d = std::sqrt(d);
    M_(j, j) = d;
    for (int r = j + 1; r < s; ++r) {
      double v = M_(r, j);
      for (int c = 0; c < j; ++c) v -= M_(r, c) * M_(j, c);
      M_(r, j) = v / d;
    }
  }
  for (int r = 0; r < s; ++r) {
    double v = rhs_[r];
    for (int c = 0; c < r; ++c) v -= M_(r, c) * lam_s_[c];
    lam_s_[r] = v / M_(r, r);
  }
  for (int r = s - 1; r >= 0; --r) {
    double v = lam_s_[r];
    for (int c = r + 1; c < s; ++c) v -= M_(c, r) * lam_s_[c];
    lam_s_[r] = v / M_(r, r);
  }
  // Optimality: lambda_S >= 0, every row met, free joints inside their box,
  // and the held joints' multipliers of the right sign.
  for (int r = 0; r < s; ++r)
    if (lam_s_[r] < 0.0) return false;
  for (int i : free_) {
    double v = 0.0;
    for (int r = 0; r < s; ++r) v += A_(i, active_[static_cast<size_t>(r)]) * lam_s_[r];
    x_try_[i] = qdot0[i] + v / w[i];
    if (x_try_[i] < lo[i] || x_try_[i] > hi[i]) return false;
  }
  for (int i = 0; i < nq_; ++i) {
    if (!(mu_lo_[i] > 0.0) && !(mu_hi_[i] > 0.0)) continue;
    double v = 0.0;
    for (int r = 0; r < s; ++r) v += A_(i, active_[static_cast<size_t>(r)]) * lam_s_[r];
    const double mu = w[i] * (x_try_[i] - qdot0[i]) - v;  // > 0 pushes up (lower bound held)
    if (mu_lo_[i] > 0.0 ? mu < 0.0 : mu > 0.0) return false;
  }
  if (maxRowViolation(x_try_) > kRowTolerance) return false;
  qdot = x_try_;
  return true;
}

ApproachGuardQp::Result ApproachGuardQp::solve(const VecX& w, const VecX& lo, const VecX& hi, VecX& qdot,
                                               int max_sweeps) noexcept {
  Result r;
  for (int k = 0; k < rows_; ++k) {
    WinvA_.col(k) = A_.col(k).cwiseQuotient(w);
    g_[k] = A_.col(k).dot(WinvA_.col(k));
    lam_[k] = 0.0;
  }
  mu_lo_.setZero();
  mu_hi_.setZero();
  qdot0_ = qdot;
  for (int sweep = 0; sweep < max_sweeps; ++sweep) {
    r.sweeps = sweep + 1;
    double change = 0.0;
    // Pair rows: lambda_k <- max(0, lambda_k + (b_k - a_k^T qdot) / g_k),
    // qdot += W^-1 a_k (change of lambda_k).
    for (int k = 0; k < rows_; ++k) {
      const double residual = b_[k] - A_.col(k).dot(qdot);
      const double delta = std::max(-lam_[k], residual / g_[k]);
      if (delta == 0.0) continue;
      lam_[k] += delta;
      qdot.noalias() += delta * WinvA_.col(k);
      change = std::max(change, std::abs(delta) * WinvA_.col(k).cwiseAbs().maxCoeff());
    }
    // Box rows qdot_i >= lo_i and -qdot_i >= -hi_i (a = +-e_i, g = 1 / w_i).
    for (int i = 0; i < nq_; ++i) {
      const double x0 = qdot[i];
      double x = std::max(x0 - mu_lo_[i] / w[i], lo[i]);
      mu_lo_[i] += (x - x0) * w[i];
      const double x1 = x;
      x = std::min(x1 + mu_hi_[i] / w[i], hi[i]);
      mu_hi_[i] -= (x - x1) * w[i];
      qdot[i] = x;
      change = std::max(change, std::abs(x - x0));
    }
    if (change < kStepTolerance && maxRowViolation(qdot) <= kRowTolerance) break;
    // Every kPolishEvery sweeps while not converged: try the active set exactly.
    if ((sweep + 1) % kPolishEvery == 0 && polish(w, lo, hi, qdot0_, qdot)) {
      r.exact = true;
      break;
    }
  }
  const double v = rows_ > 0 ? maxRowViolation(qdot) : 0.0;
  r.feasible = v <= kRowTolerance;
  r.max_violation = r.feasible ? 0.0 : v;
  return r;
}

}  // namespace sca::control
