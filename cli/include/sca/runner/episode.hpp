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

struct TimedTarget {
  double t = 0.0;      ///< [s] time the target becomes active
  int effector = 0;    ///< index into RobotDescription::effector_names
  Vec3 x_W = Vec3::Zero();
};

struct Episode {
  std::string name;
  VecX q_start;                     ///< empty: the rest posture
  std::vector<TimedTarget> targets; ///< sorted by t
  double duration = 0.0;            ///< [s]; 0: RunConfig::duration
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

/// The paper's random test (section V): targets are the effector positions of
/// random joint configurations within limits whose minimum distance is above
/// `clearance` (the yellow zone); all effectors get a target at t = 0.
/// Deterministic for a seed (std::mt19937_64, own uniform mapping).
std::vector<Episode> randomEpisodes(const control::RobotDescription& robot, int n, std::uint64_t seed,
                                    double clearance, double duration);

}  // namespace sca::runner
