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
    // The approach guard gets a braking row for every pair within the query
    // radius, and a stop moves no link farther than braking_reach, so two
    // links closing from beyond the radius stop above d_stop when it reaches
    // 2 braking_reach + d_stop (docs/method.md, "Braking reach").
    const control::ControllerParams& P = config.params;
    if (P.braking_reach > 0.0)
      options_.query_radius =
          std::max(options_.query_radius, 2.0 * P.braking_reach + P.guard_stop_factor * P.red_zone);
  }
  reset(q_);
}

void Loop::reset(const VecX& q0) {
  q_ = q0;
  t_ = 0.0;
  controller_->reset(q_);
  plant_->reset(q_);
  qdot_.setZero();
  qvel_.setZero();
  shaper_.reset();
  for (auto& t : targets_) t = control::Target{};
  nan_replaced_ = 0;
  limit_violations_ = 0;
}

void Loop::setObstacles(const std::vector<WorldObstacle>& obstacles) {
  world_.reset();
  objects_.clear();
  prim_object_.clear();
  prim_base_.clear();
  prim_velocity_.clear();
  env_report_ = collision::EnvironmentReport{};
  in_.environment = nullptr;
  in_.obstacle_velocity = nullptr;
  if (obstacles.empty()) return;
  for (std::size_t g = 0; g < obstacles.size(); ++g)
    for (collision::Obstacle o : obstacles[g].prims) {
      o.group = static_cast<int>(g);
      prim_base_.push_back(o);
      prim_object_.push_back(static_cast<int>(g));
    }
  auto world = collision::makeEnvironmentBackend(config_.environment_backend, robot_.collision);
  world->setObstacles(prim_base_);
  objects_ = obstacles;
  prim_velocity_.assign(prim_base_.size(), Vec3::Zero());
  object_offset_.assign(objects_.size(), Vec3::Zero());
  object_rate_.assign(objects_.size(), Vec3::Zero());
  env_report_.entries.reserve(world->maxReportEntries());
  // The obstacle pairs' own zones: reported out to the obstacle warning zone
  // (at least the self report's radius), fine layer inside it.
  env_options_.query_radius = std::max(config_.query_radius, config_.params.obstacle_warning_zone);
  env_options_.warning_zone = config_.params.obstacle_warning_zone;
  world_ = std::move(world);
  in_.environment = &env_report_;
  in_.obstacle_velocity = &prim_velocity_;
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
  if (world_ == nullptr) return;
  // The world at the time of this step: every object moved by its motion.
  for (std::size_t g = 0; g < objects_.size(); ++g) objects_[g].motionAt(t_, object_offset_[g], object_rate_[g]);
  for (std::size_t i = 0; i < prim_base_.size(); ++i) {
    const auto g = static_cast<std::size_t>(prim_object_[i]);
    const Vec3& off = object_offset_[g];
    world_->moveObstacle(static_cast<int>(i), prim_base_[i].p0_W + off, prim_base_[i].p1_W + off);
    prim_velocity_[i] = object_rate_[g];
  }
  world_->update(data_.X_WL);
  world_->query(env_options_, env_report_);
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
  t_ += config_.dt;
}

const VecX& Loop::tick(const VecX& q_measured, StepObserver* observer) {
  q_ = q_measured;
  senseAndAct(observer);
  t_ += config_.dt;
  return qdot_;
}

void Loop::positionCommand(VecX& q_cmd) const noexcept {
  q_cmd.resize(q_.size());
  for (Eigen::Index i = 0; i < q_.size(); ++i)
    q_cmd[i] = std::min(std::max(q_[i] + qdot_[i] * config_.dt, robot_.kin.q_lower[i]), robot_.kin.q_upper[i]);
}

}  // namespace sca::loop
