#pragma once
// The jerk-limited output stage shared by every controller (docs/method.md,
// "Executable commands").
//
// A real joint interface expects a command whose velocity and acceleration
// are continuous and within limits. The stage keeps, on every step and for
// every joint, by finite differences of consecutive commands v_k:
//
//   |v_k| <= v_max,   |a_k| = |v_k - v_{k-1}| / dt <= a_max,
//   |j_k| = |a_k - a_{k-1}| / dt <= j_max,
//
// and never lets a joint run into a position limit: the command is only
// allowed where a jerk-limited braking manoeuvre (at braking_share of the
// limits) still stops the joint before the limit.
//
// Per step:
//   prepare(q)   the box [lower, upper] of admissible next commands, from the
//                last command (v, a), the limits and the braking distance to
//                the position limits;
//   track(v)     the controller's command -> the next command of the box that
//                steers towards it without overshoot (time-optimal for a
//                jerk-limited double integrator: the acceleration is chosen
//                so that ramping it back to zero lands on the desired
//                velocity);
//   clip(v)      any command -> into the box (after corrections such as the
//                approach guard, which solves inside the box);
//   commit(v)    the command that was sent becomes the state.
// Sized once (configure); no allocation per step; deterministic.
#include <sca/control/kinematic_model.hpp>

#include <cmath>

namespace sca::control {

struct RobotDescription;

class CommandShaper {
 public:
  /// Limits per q index (a_max, j_max > 0; v_max > 0, +inf allowed).
  /// braking_share in (0, 1]: the fraction of a_max and j_max the braking
  /// distance to a position limit is planned with (the rest is the margin the
  /// discrete step needs).
  void configure(const KinematicModel& kin, const VecX& a_max, const VecX& j_max, double dt,
                 double braking_share = 0.8);
  void configure(const RobotDescription& robot, double dt, double braking_share = 0.8);
  bool configured() const { return v_.size() > 0; }
  int size() const { return static_cast<int>(v_.size()); }

  /// At rest (v = a = 0): the start of an episode.
  void reset() noexcept;
  /// The box of admissible next commands at posture q.
  void prepare(const VecX& q) noexcept;
  const VecX& lower() const { return lo_; }
  const VecX& upper() const { return hi_; }

  /// v (desired) -> the shaped next command, inside the box.
  void track(VecX& v) const noexcept;
  /// v -> into the box (per joint).
  void clip(VecX& v) const noexcept;
  /// The command that was sent (inside the box) becomes the state.
  void commit(const VecX& v) noexcept;

  const VecX& velocity() const { return v_; }      ///< last command
  const VecX& acceleration() const { return a_; }  ///< (v_k - v_{k-1}) / dt of the last command
  const VecX& accelerationLimit() const { return a_max_; }
  const VecX& jerkLimit() const { return j_max_; }
  double dt() const { return dt_; }
  double brakingShare() const { return share_; }

  /// Largest displacement towards +q of a joint at velocity v, acceleration
  /// a, braked with jerk j (to an acceleration of at most -amax) until it
  /// stops: the braking distance the position limits are kept with (>= 0).
  static double brakingDistance(double v, double a, double amax, double j) noexcept;
  /// brakingDistance(v, 0, amax, j) in closed form, for v >= 0: v sqrt(v/j)
  /// while the triangular profile's peak sqrt(j v) stays within amax, else
  /// v^2 / 2amax + v amax / 2j (ramp, hold, release).
  static double stopDistance(double v, double amax, double j) noexcept {
    return j * v <= amax * amax ? v * std::sqrt(v / j) : v * (v / (2.0 * amax) + amax / (2.0 * j));
  }

 private:
  double upperFromLimit(int i, double q, double v_lo, double v_hi) const noexcept;
  VecX v_max_, a_max_, j_max_, q_lower_, q_upper_;
  VecX v_, a_, lo_, hi_;
  double dt_ = 0.005, share_ = 0.8;
};

}  // namespace sca::control
