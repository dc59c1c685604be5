#pragma once
// Smoothness of a command stream, by finite differences of consecutive
// commands v_k (from rest: v_{-1} = 0, a_{-1} = 0):
//   a_k = (v_k - v_{k-1}) / dt,  j_k = (a_k - a_{k-1}) / dt.
// Counted per step: a step violates the acceleration (jerk) limit when some
// joint's |a_k| (|j_k|) exceeds its limit by more than round-off; a step is a
// chatter step when some joint has changed the sign of its acceleration on at
// least kChatterRun successive steps, each with |a| above the chatter
// threshold (chatter_share of the joint's acceleration limit).
#include <sca/control/kinematic_model.hpp>

namespace sca::runner {

using control::VecX;

class MotionMeter {
 public:
  static constexpr int kChatterRun = 4;           ///< successive sign changes that make chatter
  static constexpr double kChatterShare = 0.5;    ///< threshold: this share of the acceleration limit
  static constexpr double kRelativeSlack = 1e-9;  ///< round-off allowed on the limits

  void configure(const VecX& a_max, const VecX& j_max, double dt);
  void reset() noexcept;
  void add(const VecX& v) noexcept;

  double peak_jump = 0.0;          ///< max |v_k - v_{k-1}| [rad/s]
  double peak_acceleration = 0.0;  ///< max |a_k|
  double peak_jerk = 0.0;          ///< max |j_k|
  long acceleration_violations = 0, jerk_violations = 0, chatter_steps = 0;

 private:
  VecX a_max_, j_max_, v_prev_, a_prev_;
  Eigen::VectorXi run_;  // successive sign changes above the threshold, per joint
  double dt_ = 0.005;
};

}  // namespace sca::runner
