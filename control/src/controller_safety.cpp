// Final safety stage of every controller (see safety.hpp for the order and why).
#include <sca/control/safety.hpp>

#include <algorithm>
#include <cmath>

namespace sca::control {

double velocityScale(const VecX& qdot_max, const VecX& qdot) noexcept {
  double s = 1.0;
  for (Eigen::Index i = 0; i < qdot.size(); ++i) {
    const double a = std::abs(qdot[i]);
    const double m = qdot_max[i];
    if (a > m && a > 0.0) s = std::min(s, m / a);
  }
  return s;
}

int applyJointSafety(const KinematicModel& model, const VecX& q, double dt, VecX& qdot) noexcept {
  int bad = 0;
  for (Eigen::Index i = 0; i < qdot.size(); ++i) {
    if (!std::isfinite(qdot[i])) {
      qdot[i] = 0.0;
      ++bad;
    }
  }
  // Velocity limits: scale the whole vector, never clip a single joint.
  const double s = velocityScale(model.qdot_max, qdot);
  if (s < 1.0) qdot *= s;
  // Last-resort position guard: per joint, so that q + qdot dt stays in [lower, upper].
  if (dt > 0.0) {
    for (Eigen::Index i = 0; i < qdot.size(); ++i) {
      const double lo = (model.q_lower[i] - q[i]) / dt;
      const double hi = (model.q_upper[i] - q[i]) / dt;
      // lower <= upper, so lo <= hi (also when q itself lies outside the limits).
      if (qdot[i] > hi) qdot[i] = hi;
      if (qdot[i] < lo) qdot[i] = lo;
    }
  }
  return bad;
}

}  // namespace sca::control
