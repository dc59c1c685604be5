// Smoothness of a command stream (see motion_metrics.hpp).
#include <sca/runner/motion_metrics.hpp>

#include <algorithm>
#include <cmath>

namespace sca::runner {

void MotionMeter::configure(const VecX& a_max, const VecX& j_max, double dt) {
  a_max_ = a_max;
  j_max_ = j_max;
  dt_ = dt;
  v_prev_.setZero(a_max.size());
  a_prev_.setZero(a_max.size());
  run_.setZero(a_max.size());
  reset();
}

void MotionMeter::reset() noexcept {
  peak_jump = peak_acceleration = peak_jerk = 0.0;
  acceleration_violations = jerk_violations = chatter_steps = 0;
  v_prev_.setZero();
  a_prev_.setZero();
  run_.setZero();
}

void MotionMeter::add(const VecX& v) noexcept {
  bool acc_bad = false, jerk_bad = false, chatter = false;
  for (Eigen::Index i = 0; i < v.size() && i < a_max_.size(); ++i) {
    const double jump = std::abs(v[i] - v_prev_[i]);
    const double a = (v[i] - v_prev_[i]) / dt_;
    const double j = (a - a_prev_[i]) / dt_;
    peak_jump = std::max(peak_jump, jump);
    peak_acceleration = std::max(peak_acceleration, std::abs(a));
    peak_jerk = std::max(peak_jerk, std::abs(j));
    if (std::abs(a) > a_max_[i] * (1.0 + kRelativeSlack)) acc_bad = true;
    if (std::abs(j) > j_max_[i] * (1.0 + kRelativeSlack)) jerk_bad = true;
    const double thr = kChatterShare * a_max_[i];
    const bool flip = std::abs(a) > thr && std::abs(a_prev_[i]) > thr && (a > 0.0) != (a_prev_[i] > 0.0);
    run_[i] = flip ? run_[i] + 1 : 0;
    if (run_[i] >= kChatterRun) chatter = true;
    v_prev_[i] = v[i];
    a_prev_[i] = a;
  }
  acceleration_violations += acc_bad ? 1 : 0;
  jerk_violations += jerk_bad ? 1 : 0;
  chatter_steps += chatter ? 1 : 0;
}

}  // namespace sca::runner
