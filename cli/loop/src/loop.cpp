// sca::loop::Loop (see loop.hpp).
#include <sca/control/kinematics.hpp>
#include <sca/loop/loop.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sca::loop {

namespace {
// A joint whose q + qdot dt lies this far beyond a limit counts as a
// violation of the controller's contract (round-off at the limit does not).
constexpr double kLimitSlack = 1e-9;  // [rad or m]
}  // namespace

void KinematicPlant::advance(const VecX& qdot, double dt, const collision::ProximityReport*, VecX& q,
                             VecX& qvel) {
  for (Eigen::Index i = 0; i < q.size(); ++i)
    q[i] = std::min(std::max(q[i] + qdot[i] * dt, kin_.q_lower[i]), kin_.q_upper[i]);
  qvel = qdot;
}

Loop::Loop(const control::RobotDescription& robot, const LoopConfig& config, Plant* plant)
    : robot_(robot),
      config_(config),
      controller_(control::makeController(config.controller, robot, config.params)),
      backend_(collision::makeBackend(config.backend, robot.collision)),
      check_(config.backend, robot.collision, config.queryOptions()),
      kinematic_(robot.kin),
      plant_(plant != nullptr ? plant : &kinematic_),
      data_(robot.kin),
      options_(config.queryOptions()) {
  if (!(config.dt > 0.0) || !std::isfinite(config.dt)) throw std::invalid_argument("loop config: dt must be > 0");
  const int nq = robot.kin.nq;
  const size_t ne = robot.effector_links.size();
  report_.entries.reserve(collision::maxReportEntries(robot.collision));
  q_ = robot.q_rest;
  qdot_.setZero(nq);
  qvel_.setZero(nq);
  targets_.assign(ne, control::Target{});
  diag_.q_centre.setZero(nq);
  diag_.interval_lo.assign(ne, Vec3::Zero());
  diag_.interval_hi.assign(ne, Vec3::Zero());
  in_.model = &robot.kin;
  in_.data = &data_;
  in_.q = &q_;
  in_.targets = &targets_;
  in_.report = &report_;
  in_.dt = config.dt;
  in_.posture_check = &check_;
  shaping_ = config.params.command_shaping != 0.0;
  if (shaping_) {
    VecX a = robot.qddot_max, j = robot.qdddot_max;
    if (a.size() != nq || j.size() != nq) control::defaultMotionLimits(robot, a, j);  // built in code
    shaper_.configure(robot.kin, a, j, config.dt);
  }
  reset(q_);
}

void Loop::reset(const VecX& q0) {
  q_ = q0;
  controller_->reset(q_);
  plant_->reset(q_);
  qdot_.setZero();
  qvel_.setZero();
  shaper_.reset();
  for (auto& t : targets_) t = control::Target{};
  nan_replaced_ = 0;
  limit_violations_ = 0;
}

void Loop::setTarget(int effector, const Vec3& x_W) {
  auto& t = targets_.at(static_cast<std::size_t>(effector));
  t.active = true;
  t.x_W = x_W;
}

void Loop::clearTarget(int effector) { targets_.at(static_cast<std::size_t>(effector)) = control::Target{}; }

Vec3 Loop::effectorPosition(int effector) const {
  return data_.X_WL[static_cast<size_t>(robot_.effector_links[static_cast<size_t>(effector)])].translation();
}

void Loop::observe() noexcept {
  // Sense: link poses, then the two-layer distance report of this posture.
  control::forwardKinematics(robot_.kin, q_, data_);
  backend_->update(data_.X_WL);
  backend_->query(options_, report_);
}

void Loop::senseAndAct(StepObserver* observer) {
  observe();
  if (observer != nullptr) observer->sensed(*this);
  // The box of admissible next commands (acceleration, jerk, braking room).
  if (shaping_) shaper_.prepare(q_);
  in_.shaper = shaping_ ? &shaper_ : nullptr;
  // Act: the controller's command; a non-finite entry never leaves the loop.
  controller_->step(in_, qdot_, diag_);
  nan_replaced_ = diag_.nan_replaced;
  for (Eigen::Index i = 0; i < qdot_.size(); ++i)
    if (!std::isfinite(qdot_[i])) {
      qdot_[i] = 0.0;
      ++nan_replaced_;
    }
  // Whatever the controller did, the command that leaves keeps the limits;
  // it becomes the stage's state.
  if (shaping_) {
    shaper_.clip(qdot_);
    shaper_.commit(qdot_);
  }
  if (observer != nullptr) observer->commanded(*this);
}

void Loop::advance() {
  // The limit rule is the controller's contract, on the posture it was given.
  limit_violations_ = 0;
  for (Eigen::Index i = 0; i < q_.size(); ++i) {
    const double qi = q_[i] + qdot_[i] * config_.dt;
    if (qi < robot_.kin.q_lower[i] - kLimitSlack || qi > robot_.kin.q_upper[i] + kLimitSlack) ++limit_violations_;
  }
  plant_->advance(qdot_, config_.dt, &report_, q_, qvel_);
}

void Loop::step(StepObserver* observer) {
  senseAndAct(observer);
  advance();
}

const VecX& Loop::tick(const VecX& q_measured, StepObserver* observer) {
  q_ = q_measured;
  senseAndAct(observer);
  return qdot_;
}

void Loop::positionCommand(VecX& q_cmd) const noexcept {
  q_cmd.resize(q_.size());
  for (Eigen::Index i = 0; i < q_.size(); ++i)
    q_cmd[i] = std::min(std::max(q_[i] + qdot_[i] * config_.dt, robot_.kin.q_lower[i]), robot_.kin.q_upper[i]);
}

}  // namespace sca::loop
