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

int finishCommand(const StepInput& in, const VecX& q, VecX& qdot) noexcept {
  if (in.shaper == nullptr) return applyJointSafety(*in.model, q, in.dt, qdot);
  int bad = 0;
  for (Eigen::Index i = 0; i < qdot.size(); ++i) {
    if (!std::isfinite(qdot[i])) {
      qdot[i] = 0.0;
      ++bad;
    }
  }
  const double s = velocityScale(in.model->qdot_max, qdot);
  if (s < 1.0) qdot *= s;
  in.shaper->track(qdot);
  return bad;
}

int applyJointSafetyPrioritized(const KinematicModel& model, const VecX& q, double dt, const VecX& null_part,
                                VecX& qdot) noexcept {
  if (velocityScale(model.qdot_max, qdot) < 1.0 && null_part.allFinite() && qdot.allFinite()) {
    // The task part t = qdot - n keeps its direction: when it alone is too
    // fast for a joint it is scaled by c < 1, as the plain stage would scale
    // it, and the nullspace share keeps the room the scaled task leaves.
    // Dropping the share there instead dropped a reconfiguration move on
    // every step in which another hand's task drove a slow joint at its limit
    // (PR2, torso lift 0.013 m/s; 1,000 targets, seed 1: 1,958 -> 1,960).
    double c = 1.0;
    for (Eigen::Index i = 0; i < qdot.size(); ++i) {
      const double t = std::abs(qdot[i] - null_part[i]), m = model.qdot_max[i];
      if (t > m) c = std::min(c, m / t);
    }
    // Largest s in [0, 1] with |c t_i + s n_i| <= m_i for every joint (s = 0
    // meets it).
    double s = 1.0;
    for (Eigen::Index i = 0; i < qdot.size(); ++i) {
      const double n = null_part[i], t = c * (qdot[i] - n), m = model.qdot_max[i];
      if (n == 0.0) continue;
      const double a = (-m - t) / n, b = (m - t) / n;
      s = std::min(s, std::max(0.0, std::max(a, b)));
    }
    qdot = c * (qdot - null_part) + s * null_part;
  }
  return applyJointSafety(model, q, dt, qdot);
}

}  // namespace sca::control
