// The jerk-limited output stage (see command_shaper.hpp).
#include <sca/control/command_shaper.hpp>
#include <sca/control/robot.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace sca::control {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Displacement until a joint at velocity v >= 0 with acceleration a < 0
/// stops while its acceleration is released towards zero with jerk +j
/// (v(t) = v + a t + j t^2 / 2; its first zero).
double releaseStop(double v, double a, double j) noexcept {
  const double t = (-a - std::sqrt(std::max(0.0, a * a - 2.0 * j * v))) / j;
  return v * t + 0.5 * a * t * t + j * t * t * t / 6.0;
}

/// Largest w in [w_lo, w_hi] with w h + brakingDistance(w, (w - v0) / h) <= room
/// (the next command from which the joint still stops within `room`); w_lo
/// when none (the strongest braking the step allows).
double largestStoppable(double room, double v0, double w_lo, double w_hi, double h, double amax, double j) noexcept {
  const auto excess = [&](double w) {
    return w * h + CommandShaper::brakingDistance(w, (w - v0) / h, amax, j) - room;
  };
  if (excess(w_hi) <= 0.0) return w_hi;
  if (excess(w_lo) > 0.0) return w_lo;
  double lo = w_lo, hi = w_hi;  // excess(lo) <= 0 < excess(hi); excess grows with w
  for (int it = 0; it < 48 && hi - lo > 1e-12; ++it) {
    const double mid = 0.5 * (lo + hi);
    (excess(mid) <= 0.0 ? lo : hi) = mid;
  }
  return lo;
}

/// Largest x >= 0 with x + x^2 / (2 j h^2) <= r (r >= 0): the velocity
/// increase of one step after which ramping the acceleration x / h back to
/// zero with jerk j adds no more than r.
double stepWithin(double r, double j, double h) noexcept {
  const double c = 1.0 / (2.0 * j * h * h);
  return (-1.0 + std::sqrt(1.0 + 4.0 * c * r)) / (2.0 * c);
}

}  // namespace

double CommandShaper::brakingDistance(double v, double a, double amax, double j) noexcept {
  if (v <= 0.0) {
    if (a <= 0.0) return 0.0;
    v = 0.0;  // turning towards the limit: bounded by the stop from rest at a (it starts farther away)
  }
  // The release alone stops it.
  if (a < 0.0 && a * a >= 2.0 * j * v) return releaseStop(v, a, j);
  // Triangular profile: ramp down to a_p, release to zero exactly at the stop
  // (v + (a^2 - a_p^2) / 2j = a_p^2 / 2j).
  const double ap = -std::sqrt(j * v + 0.5 * a * a);
  if (ap >= -amax) {
    const double t1 = (a - ap) / j;
    const double x1 = v * t1 + 0.5 * a * t1 * t1 - j * t1 * t1 * t1 / 6.0;
    const double v1 = v + a * t1 - 0.5 * j * t1 * t1;
    return x1 + releaseStop(std::max(v1, 0.0), ap, j);
  }
  // Trapezoid: ramp to -amax, hold it, release.
  double x = 0.0, vv = v;
  if (a > -amax) {
    const double t1 = (a + amax) / j;
    x += vv * t1 + 0.5 * a * t1 * t1 - j * t1 * t1 * t1 / 6.0;
    vv += a * t1 - 0.5 * j * t1 * t1;
  } else if (a < -amax) {
    const double t1 = (-amax - a) / j;
    x += vv * t1 + 0.5 * a * t1 * t1 + j * t1 * t1 * t1 / 6.0;
    vv += a * t1 + 0.5 * j * t1 * t1;
  }
  if (vv <= 0.0) return x;
  const double v_release = amax * amax / (2.0 * j);
  if (vv > v_release) {
    const double t2 = (vv - v_release) / amax;
    x += vv * t2 - 0.5 * amax * t2 * t2;
    vv = v_release;
  }
  return x + releaseStop(vv, -amax, j);
}

void CommandShaper::configure(const KinematicModel& kin, const VecX& a_max, const VecX& j_max, double dt,
                              double braking_share) {
  const Eigen::Index n = kin.nq;
  if (a_max.size() != n || j_max.size() != n)
    throw std::invalid_argument("command shaper: one acceleration and one jerk limit per joint");
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("command shaper: dt must be > 0");
  if (!(braking_share > 0.0 && braking_share <= 1.0))
    throw std::invalid_argument("command shaper: braking share must lie in (0, 1]");
  for (Eigen::Index i = 0; i < n; ++i)
    if (!(a_max[i] > 0.0) || !std::isfinite(a_max[i]) || !(j_max[i] > 0.0) || !std::isfinite(j_max[i]))
      throw std::invalid_argument("command shaper: acceleration and jerk limits must be finite and > 0");
  v_max_ = kin.qdot_max;
  q_lower_ = kin.q_lower;
  q_upper_ = kin.q_upper;
  a_max_ = a_max;
  j_max_ = j_max;
  dt_ = dt;
  share_ = braking_share;
  v_.setZero(n);
  a_.setZero(n);
  lo_.setZero(n);
  hi_.setZero(n);
}

void CommandShaper::configure(const RobotDescription& robot, double dt, double braking_share) {
  configure(robot.kin, robot.qddot_max, robot.qdddot_max, dt, braking_share);
}

void CommandShaper::reset() noexcept {
  v_.setZero();
  a_.setZero();
  lo_.setZero();
  hi_.setZero();
}

void CommandShaper::prepare(const VecX& q) noexcept {
  const double h = dt_;
  for (Eigen::Index i = 0; i < v_.size(); ++i) {
    const double v0 = v_[i], a0 = a_[i], A = a_max_[i], J = j_max_[i], V = v_max_[i];
    // One step: |a| <= A and |a - a0| <= J h.
    const double acc_lo = v0 + std::max(-A, a0 - J * h) * h;
    const double acc_hi = v0 + std::min(A, a0 + J * h) * h;
    // Velocity limit with room to ramp the acceleration back to zero:
    // v1 + max(a1, 0)^2 / 2J <= V (and its mirror). Recursively feasible:
    // the next step's a1 - J h keeps the bound with J h^2 / 2 to spare.
    double up = kInf, dn = -kInf;
    if (std::isfinite(V)) {
      up = v0 <= V ? v0 + stepWithin(V - v0, J, h) : V;
      dn = v0 >= -V ? v0 - stepWithin(V + v0, J, h) : -V;
    }
    // Position limits: only where a jerk-limited braking at share_ of the
    // limits still stops the joint before the limit.
    const double Ab = share_ * A, Jb = share_ * J;
    if (std::isfinite(q_upper_[i]))
      up = std::min(up, largestStoppable(q_upper_[i] - q[i], v0, acc_lo, acc_hi, h, Ab, Jb));
    if (std::isfinite(q_lower_[i]))
      dn = std::max(dn, -largestStoppable(q[i] - q_lower_[i], -v0, -acc_hi, -acc_lo, h, Ab, Jb));
    double lo = std::max(acc_lo, dn), hi = std::min(acc_hi, up);
    if (lo > hi) {
      // No admissible command: brake as hard as the step allows on the side
      // that is violated (a state the plan above does not enter; the first
      // step of a posture given outside its limits can).
      if (up < acc_lo) lo = hi = acc_lo;
      else if (dn > acc_hi) lo = hi = acc_hi;
      else lo = hi = std::min(std::max(0.5 * (up + dn), acc_lo), acc_hi);
    }
    lo_[i] = lo;
    hi_[i] = hi;
  }
}

void CommandShaper::track(VecX& v) const noexcept {
  const double h = dt_;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const double v0 = v_[i], a0 = a_[i], A = a_max_[i], J = j_max_[i];
    const double e = std::isfinite(v[i]) ? v[i] - v0 : -v0;
    const double a_hit = e / h;
    double a1;
    if (std::abs(a_hit - a0) <= J * h && std::abs(a_hit) <= std::min(J * h, A)) {
      a1 = a_hit;  // lands this step, and the acceleration can return to zero the next
    } else {
      // The acceleration a1 from which ramping back to zero in steps of J h
      // adds the rest of e: a1 h / 2 + a1^2 / 2J = |e|.
      const double m = std::abs(e);
      const double as = J * (-0.5 * h + std::sqrt(0.25 * h * h + 2.0 * m / J));
      a1 = std::copysign(std::min(as, A), e);
      a1 = std::min(std::max(a1, a0 - J * h), a0 + J * h);
    }
    v[i] = std::min(std::max(v0 + a1 * h, lo_[i]), hi_[i]);
  }
}

void CommandShaper::clip(VecX& v) const noexcept {
  for (Eigen::Index i = 0; i < v.size(); ++i)
    v[i] = std::isfinite(v[i]) ? std::min(std::max(v[i], lo_[i]), hi_[i]) : std::min(std::max(0.0, lo_[i]), hi_[i]);
}

void CommandShaper::commit(const VecX& v) noexcept {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    a_[i] = (v[i] - v_[i]) / dt_;
    v_[i] = v[i];
  }
}

}  // namespace sca::control
