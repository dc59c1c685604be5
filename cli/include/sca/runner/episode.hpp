#pragma once
// One episode on the closed loop (sca::loop::Loop, DESIGN.md data flow):
// q -> FK -> distances -> controller -> plant. The plant is the kinematic
// integration q += qdot dt within the joint limits, or with RunConfig::sim =
// "mujoco" a physics simulation (sim_mujoco.hpp): the controller's command
// goes to joint servos, and FK, distances and the controller read the
// simulated joints. The runner keeps the target schedule, metrics and output.
#include <sca/collision/backend.hpp>
#include <sca/control/controller.hpp>
#include <sca/control/robot.hpp>
#include <sca/loop/loop.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace sca::runner {

using control::Vec3;
using control::VecX;

/// A point of a moving target's path: time since the target became active.
struct PathPoint {
  double t = 0.0;  ///< [s] >= 0, increasing along the path, the first 0
  Vec3 x_W = Vec3::Zero();
};

struct TimedTarget {
  double t = 0.0;      ///< [s] time the target becomes active
  int effector = 0;    ///< index into RobotDescription::effector_names
  Vec3 x_W = Vec3::Zero();  ///< the position (with a path: its first point)
  /// Interactive targets: with two or more points the target moves along the
  /// path (linear between points, a hand following a moving object) and
  /// holds its last point, or with `repeat` starts over (a closed path ends
  /// where it starts). Empty: the target stands at x_W.
  std::vector<PathPoint> path{};
  bool repeat = false;

  /// The target's position at episode time t_episode (>= t); no allocation.
  Vec3 positionAt(double t_episode) const noexcept;
};

struct Episode {
  std::string name;
  VecX q_start;                     ///< empty: the rest posture
  std::vector<TimedTarget> targets; ///< sorted by t
  double duration = 0.0;            ///< [s]; 0: RunConfig::duration
  std::vector<loop::WorldObstacle> obstacles;  ///< the world of this episode (world.hpp); empty: none
};

struct RunConfig {
  std::string controller = "nullspace-task-interval";
  std::string backend = "ssl";
  double dt = 0.005;                ///< [s] control period
  double duration = 6.0;            ///< [s] default episode length
  double reach_tolerance = 0.001;   ///< [m]
  double query_radius = 0.2;        ///< [m] distance report radius
  /// "kinematic" (q += qdot dt) or "mujoco" (servos in a MuJoCo simulation:
  /// the controller still runs every dt, dt a multiple of the 1 ms servo period).
  std::string sim = "kinematic";
  /// The robot-against-obstacles backend (collision::environmentBackendNames()).
  std::string environment_backend = "ssl";
  control::ControllerParams params;
};


/// One control step as seen by a trace writer. Views are valid during the callback only.
struct StepView {
  double t = 0.0;
  const VecX* q = nullptr;
  const VecX* qdot = nullptr;
  const std::vector<Vec3>* x_effector = nullptr;      ///< per effector, world
  const std::vector<control::Target>* targets = nullptr;
  const control::Diagnostics* diag = nullptr;
  const collision::ProximityReport* report = nullptr;
  const VecX* q_cmd = nullptr;  ///< sim = "mujoco": the servos' command (q is the simulated state); else null
  const loop::Loop* loop = nullptr;  ///< the loop (world, obstacle report); may be null
};

class TraceSink {
 public:
  virtual ~TraceSink() = default;
  virtual void onStep(const StepView& step) = 0;
  /// After the last step: the posture the episode ends in (q, effector
  /// positions and the distance report measured there; the controller's
  /// diagnostics are those of the last step). Default: ignored.
  virtual void onFinal(const StepView& final) { (void)final; }
};

struct EpisodeResult {
  std::string name;
  std::string status;               ///< "reached", "unreachable", "emergency_stop"
  bool interrupted = false;         ///< ended early by a stop request (EpisodeRunner::stopOnRequest)
  long steps = 0;
  int targets_total = 0;
  int targets_reached = 0;          ///< error below reach_tolerance at the end of the target's window
  double min_distance = 0.0;        ///< smallest signed distance seen [m]
  double final_error = 0.0;         ///< largest effector error at the end [m]
  double mean_time_to_reach = 0.0;  ///< [s] over reached targets (first time within tolerance)
  bool red_zone_entered = false;
  bool emergency_stop = false;
  long nan_count = 0;                ///< NaN in the command (replaced by 0); with sim mujoco also MuJoCo warnings
  long joint_limit_violations = 0;
  double peak_qdot_jump = 0.0;      ///< max_i |qdot_k - qdot_{k-1}| over the episode [rad/s]
  double peak_acceleration = 0.0;   ///< [rad/s^2]
  double peak_jerk = 0.0;           ///< [rad/s^3]
  long acceleration_limit_violations = 0;  ///< steps with some |qdot_k - qdot_{k-1}| / dt above the joint's limit
  long jerk_limit_violations = 0;          ///< steps with some jerk (second difference) above the joint's limit
  long chatter_steps = 0;                  ///< steps of period-two acceleration sign changes (motion_metrics.hpp)
  bool walked = false;
  // ---- sim = "mujoco" only (0 otherwise) ----
  long sim_contacts = 0;             ///< MuJoCo self-contact onsets (a geom pair starts to penetrate)
  double sim_max_penetration = 0.0;  ///< [m] deepest MuJoCo penetration
  double tracking_error_max = 0.0;   ///< max |q_cmd - q_sim| over control steps and DOFs [rad or m]
  double tracking_error_rms = 0.0;   ///< rms of q_cmd - q_sim over control steps and DOFs
  double effector_tracking_max = 0.0;  ///< max |x_eff(q_cmd) - x_eff(q_sim)| [m]
  double sim_distance_max_diff = 0.0;  ///< max |MuJoCo distance - ours| over matched fine pairs [m]
  long sim_distance_unmatched = 0;   ///< fine pairs one side sees well inside the margin and the other not
  // ---- obstacles (docs/method.md, "Obstacles"); without any: query_radius, 0, 0, 0 ----
  double obstacle_min_distance = 0.0;  ///< smallest signed robot-obstacle distance [m]
  long obstacle_red_zone_steps = 0;    ///< steps with a robot-obstacle pair inside obstacle_red_zone
  bool obstacle_stop = false;          ///< the emergency stop latched on an obstacle pair (not in emergency_stop)
  int obstacle_unavoidable = 0;        ///< obstacles (objects) judged unavoidable when they entered a yellow zone
  int obstacle_avoidable_red = 0;      ///< objects that entered the red zone without being judged unavoidable
};

/// Owns backend, controller and buffers; reusable across episodes (no allocation per step).
class EpisodeRunner {
 public:
  EpisodeRunner(const control::RobotDescription& robot, const RunConfig& config);
  ~EpisodeRunner();
  EpisodeResult run(const Episode& episode, TraceSink* sink = nullptr);
  /// With `on`, run() ends the episode at the step where stopRequested()
  /// (parallel_runner.hpp) is first seen, and marks the result interrupted.
  void stopOnRequest(bool on);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// What the episode sets, postures and shard plans of one process may hold
/// (estimated up front; a larger request is refused before any work).
constexpr double kMemoryBudgetBytes = 1024.0 * 1024.0 * 1024.0;

/// Estimated bytes of a set of `n` episodes with `targets` targets each, as
/// held by a batch (the episodes, their targets and the shard's index list).
double episodeSetBytes(long n, std::size_t targets);

/// "about X MB, above the limit of 1024 MB" for a refusal.
std::string memoryText(double bytes);

/// The paper's random test (section V): targets are the effector positions of
/// random joint configurations within limits whose minimum distance is above
/// `clearance` (the yellow zone); all effectors get a target at t = 0.
/// Deterministic for a seed (std::mt19937_64, own uniform mapping).
std::vector<Episode> randomEpisodes(const control::RobotDescription& robot, int n, std::uint64_t seed,
                                    double clearance, double duration);

/// Interactive re-targeting of a random set: after the targets at t = 0,
/// every effector gets a new random target (a further collision-free random
/// posture, drawn from the same generator) at intervals drawn uniformly from
/// [min, max] while the robot is moving, until `horizon` (the episode's
/// length). min = 0: off (the paper's set, unchanged draw for draw).
struct Retarget {
  double min = 0.0;      ///< [s]
  double max = 0.0;      ///< [s] >= min
  double horizon = 0.0;  ///< [s] episode length the stream fills
  bool enabled() const { return min > 0.0; }
};
std::vector<Episode> randomEpisodes(const control::RobotDescription& robot, int n, std::uint64_t seed,
                                    double clearance, double duration, const Retarget& retarget);

}  // namespace sca::runner
