// ControlLoop (see control_loop.hpp).
#include <sca/runner/control_loop.hpp>

#include <algorithm>

namespace sca::runner {

ControlLoop::ControlLoop(const control::RobotDescription& robot, const std::string& controller,
                         const std::string& backend, const control::ControllerParams& params, double dt)
    : robot_(robot),
      controller_(control::makeController(controller, robot, params)),
      backend_(collision::makeBackend(backend, robot.collision)),
      check_(backend, robot.collision),
      data_(robot.kin) {
  report_.entries.reserve(collision::maxReportEntries(robot.collision));
  options_.warning_zone = params.warning_zone;
  q_ = robot.q_rest;
  qdot_.setZero(robot.kin.nq);
  targets_.assign(robot.effector_links.size(), control::Target{});
  diag_.q_centre.setZero(robot.kin.nq);
  diag_.interval_lo.assign(robot.effector_links.size(), Vec3::Zero());
  diag_.interval_hi.assign(robot.effector_links.size(), Vec3::Zero());
  in_.model = &robot.kin;
  in_.data = &data_;
  in_.q = &q_;
  in_.targets = &targets_;
  in_.report = &report_;
  in_.dt = dt;
  in_.posture_check = &check_;
  reset(q_);
}

void ControlLoop::reset(const VecX& q0) {
  q_ = q0;
  qdot_.setZero();
  for (auto& t : targets_) t = control::Target{};
  controller_->reset(q_);
}

void ControlLoop::setTarget(int effector, const Vec3& x_W) {
  auto& t = targets_.at(static_cast<std::size_t>(effector));
  t.active = true;
  t.x_W = x_W;
}

void ControlLoop::sense() noexcept {
  control::forwardKinematics(robot_.kin, q_, data_);
  backend_->update(data_.X_WL);
  backend_->query(options_, report_);
}

void ControlLoop::act() noexcept { controller_->step(in_, qdot_, diag_); }

void ControlLoop::integrate() noexcept {
  for (int i = 0; i < q_.size(); ++i)
    q_[i] = std::clamp(q_[i] + qdot_[i] * in_.dt, robot_.kin.q_lower[i], robot_.kin.q_upper[i]);
}

}  // namespace sca::runner
