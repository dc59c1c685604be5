#pragma once
// sca::loop -- the one closed control step (../shared/DESIGN.md, data flow):
//
//   q -> forward kinematics -> distance query -> controller -> plant
//
// Everything that runs the paper's controller runs this step: the episodes
// behind every published number (kinematic and MuJoCo), `sca bench`, the
// benchmarks, the real-time tests and a robot's own control loop. Sized in the
// constructor; a step allocates nothing and is deterministic.
//
// Embedding (a robot with a joint-velocity or joint-position interface):
//
//   auto robot = sca::control::loadRobot("models/asimo");
//   sca::loop::Loop loop(robot, sca::loop::LoopConfig{});
//   loop.reset(q_measured);
//   loop.setTarget(0, x_left);
//   every dt:  const VecX& qdot = loop.tick(q_measured);   // send qdot, or loop.positionCommand(q_cmd)
#include <sca/collision/backend.hpp>
#include <sca/control/controller.hpp>
#include <sca/loop/posture_check.hpp>
#include <sca/loop/world.hpp>

#include <memory>
#include <string>
#include <vector>

namespace sca::loop {

using control::Vec3;
using control::VecX;

/// Everything a loop is built from. The only place where controller
/// parameters become distance-query options.
struct LoopConfig {
  std::string controller = "nullspace-task-interval";  ///< a name of control::controllerNames()
  std::string backend = "ssl";                         ///< a name of collision::backendNames()
  control::ControllerParams params;
  double dt = 0.005;           ///< [s] control period
  double query_radius = 0.2;   ///< [m] the distance report holds pairs closer than this
  /// The robot-against-obstacles backend (collision::makeEnvironmentBackend).
  std::string environment_backend = "ssl";
  /// The backend's options: report radius, and the warning zone at which the
  /// fine layer takes over from the coarse one (params.warning_zone).
  collision::QueryOptions queryOptions() const { return {query_radius, params.warning_zone}; }
};

/// What the command drives: the kinematic integration, a physics simulation,
/// or (outside this library) a robot.
class Plant {
 public:
  virtual ~Plant() = default;
  /// Start at q0 at rest.
  virtual void reset(const VecX& q0) = 0;
  /// Applies the command qdot for dt. `report`: the distances at the current
  /// posture (a simulation may compare them with its own). On return q and
  /// qvel hold the plant's new state.
  virtual void advance(const VecX& qdot, double dt, const collision::ProximityReport* report, VecX& q,
                       VecX& qvel) = 0;
  /// The position command the plant's servos follow; null when the plant's
  /// state is the command itself (kinematic).
  virtual const VecX* command() const noexcept { return nullptr; }
};

/// q += qdot dt, within the joint limits; qvel = qdot.
class KinematicPlant final : public Plant {
 public:
  explicit KinematicPlant(const control::KinematicModel& kin) : kin_(kin) {}
  void reset(const VecX&) override {}
  void advance(const VecX& qdot, double dt, const collision::ProximityReport*, VecX& q, VecX& qvel) override;

 private:
  const control::KinematicModel& kin_;
};

class Loop;

/// Hooks into Loop::step and Loop::tick for a caller that records or
/// schedules (the episode runner: targets, metrics, trace).
class StepObserver {
 public:
  virtual ~StepObserver() = default;
  /// After the kinematics and the distance query of the current posture,
  /// before the controller: targets may be set here.
  virtual void sensed(Loop& loop) { (void)loop; }
  /// After the controller (loop.qdot() is the command), before the plant moves.
  virtual void commanded(Loop& loop) { (void)loop; }
};

class Loop {
 public:
  /// `plant`: null for the kinematic integration (owned by the loop); else
  /// the caller's, which must outlive the loop. Throws std::invalid_argument
  /// for an unknown controller or backend, or dt not > 0.
  Loop(const control::RobotDescription& robot, const LoopConfig& config, Plant* plant = nullptr);

  /// Start of an episode at q0: controller and plant reset, every target
  /// inactive, the world's clock at 0 (the obstacles stay).
  void reset(const VecX& q0);
  /// The obstacles of the world (allocates; empty: none, and every step is
  /// the step without a world). Each object becomes one group of the
  /// environment backend; its primitives move with it (world.hpp). Throws
  /// std::invalid_argument for a bad primitive.
  void setObstacles(const std::vector<WorldObstacle>& obstacles);
  bool hasObstacles() const { return world_ != nullptr; }
  const std::vector<WorldObstacle>& obstacles() const { return objects_; }
  /// The world's clock [s]: the time of the step being sensed.
  double time() const { return t_; }
  /// Robot against the obstacles at the current posture (empty without any).
  const collision::EnvironmentReport& environmentReport() const { return env_report_; }
  /// Velocity per obstacle primitive [m/s] (index of ObstacleDistance::obstacle).
  const std::vector<Vec3>& obstacleVelocities() const { return prim_velocity_; }
  /// Offset of object i from its pose at t = 0, at the current time.
  const Vec3& obstacleOffset(int i) const { return object_offset_[static_cast<std::size_t>(i)]; }
  void setTarget(int effector, const Vec3& x_W);
  void clearTarget(int effector);
  std::vector<control::Target>& targets() { return targets_; }

  /// The closed step: sense (kinematics, distances), act (controller,
  /// non-finite guard, the jerk-limited output stage), advance the plant.
  void step() { step(nullptr); }
  void step(StepObserver* observer);
  /// A robot's tick: the measured posture in, the joint-velocity command out
  /// (the plant is not moved; positionCommand() gives q + qdot dt).
  const VecX& tick(const VecX& q_measured, StepObserver* observer = nullptr);
  /// Kinematics and distances of the current posture, no controller step
  /// (e.g. the posture an episode ends in).
  void observe() noexcept;

  /// q + qdot dt within the joint limits (a joint-position interface's command).
  void positionCommand(VecX& q_cmd) const noexcept;

  const VecX& q() const { return q_; }
  const VecX& qdot() const { return qdot_; }
  const VecX& qvel() const { return qvel_; }   ///< the plant's velocity after the last advance
  const control::KinematicData& data() const { return data_; }
  Vec3 effectorPosition(int effector) const;
  const collision::ProximityReport& report() const { return report_; }
  const control::Diagnostics& diagnostics() const { return diag_; }
  control::Controller& controller() { return *controller_; }
  const LoopConfig& config() const { return config_; }
  const control::RobotDescription& robot() const { return robot_; }
  Plant& plant() { return *plant_; }
  double dt() const { return config_.dt; }
  /// Non-finite command entries replaced by zero in the last step (controller and loop).
  int nanReplaced() const { return nan_replaced_; }
  /// Joints whose q + qdot dt lay outside their limits (beyond 1e-9) in the last advance.
  int limitViolations() const { return limit_violations_; }
  /// The jerk-limited output stage (command_shaper.hpp); null when
  /// params.command_shaping = 0.
  const control::CommandShaper* shaper() const { return shaping_ ? &shaper_ : nullptr; }

 private:
  void senseAndAct(StepObserver* observer);
  void advance();

  const control::RobotDescription& robot_;
  LoopConfig config_;
  std::unique_ptr<control::Controller> controller_;
  std::unique_ptr<collision::DistanceBackend> backend_;
  BackendPostureCheck check_;
  KinematicPlant kinematic_;
  Plant* plant_;
  control::KinematicData data_;
  collision::ProximityReport report_;
  collision::QueryOptions options_;
  VecX q_, qdot_, qvel_;
  std::vector<control::Target> targets_;
  control::Diagnostics diag_;
  control::StepInput in_;
  control::CommandShaper shaper_;
  bool shaping_ = false;
  int nan_replaced_ = 0, limit_violations_ = 0;
  // The world (setObstacles): objects, their primitives at t = 0, and now.
  std::unique_ptr<collision::EnvironmentBackend> world_;
  std::vector<WorldObstacle> objects_;
  std::vector<int> prim_object_;        // object of each primitive
  std::vector<collision::Obstacle> prim_base_;
  std::vector<Vec3> prim_velocity_, object_offset_, object_rate_;
  collision::EnvironmentReport env_report_;
  collision::EnvironmentQueryOptions env_options_;
  double t_ = 0.0;
};

}  // namespace sca::loop
