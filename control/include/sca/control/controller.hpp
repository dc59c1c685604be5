#pragma once
// One interface for every controller (paper's method and the baselines).
#include <sca/collision/environment.hpp>
#include <sca/collision/report.hpp>
#include <sca/control/command_shaper.hpp>
#include <sca/control/kinematics.hpp>
#include <sca/control/robot.hpp>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

namespace sca::control {

enum class Zone { Free = 0, Warning = 1, Yellow = 2, Red = 3 };
const char* zoneName(Zone z);

/// Parameters that target files fill. Defaults are the paper's zones.
struct ControllerParams {
  double warning_zone = 0.100;  ///< [m] coarse -> fine model
  double yellow_zone = 0.050;   ///< [m] avoidance acts (d_yz of eq. 5)
  double red_zone = 0.003;      ///< [m] emergency freeze
  double k = 20.0;              ///< spring constant of eq. 6 (tuned on ASIMO, see tests/control)
  double compliance = 1.0;      ///< C = compliance * I (eq. 8)
  double alpha = 5.0;           ///< convergence step width of eq. 10: x_disp = alpha J dq + accumulated part
  double interval_rate = 5.0;   ///< [1/s] rate at which eq. 10's steps accumulate while avoidance acts
  double nullspace_gain = 0.5;  ///< scale of the nullspace gradient term of eq. 3
  double tau_task = 0.15;       ///< [s] low-pass time constant of the task trajectory (section IV)
  double tau_interval = 0.1;    ///< [s] low-pass time constant of the task interval
  double tau_centre = 0.1;      ///< [s] low-pass time constant of the joint centre shift
  double max_task_speed = 0.5;  ///< [m/s] cap of the effector speed command
  double walking_threshold = 0.05;  ///< [m] position error that starts walking
  double walking_speed = 0.3;   ///< [m/s] translational speed limit of the base
  double walking_yaw_rate = 0.5;///< [rad/s] yaw-rate limit of the base
  double damping = 0.01;        ///< lambda_max of the variable damping of J# (pseudo_inverse.hpp)
  double repulsive_gain = 10.0; ///< gain of the baselines' avoidance terms
  double reconfigure_after = 0.5;  ///< [s] stall time before the arm is reconfigured (0: never; nullspace-task-interval)

  // ---- Additions beyond the paper (docs/method.md, "Parameters of the additions").
  // Each can be switched off; `preset: paper` (target file) or `--preset paper`
  // switches them all off. Defaults are the tuned values of the full controller.

  // Approach-speed guard (nullspace-task-interval, guardApproach).
  double approach_guard = 1.0;      ///< [1/0] bound the closing speed of every fine pair in the warning zone
  double guard_stop_factor = 2.0;   ///< [-] the guard's stop distance d_stop = guard_stop_factor * red_zone
  double guard_brake_time = 0.15;   ///< [s] time constant of the guard: d' >= -(d - d_stop) / guard_brake_time
  double guard_braking = 1.0;       ///< [1/0] with the jerk-limited stage: every guarded pair keeps room to stop above d_stop
  double guard_far_damper = 1.0;    ///< [1/0] with the jerk-limited stage: coarse pairs beyond the warning zone get the damper row too
  double guard_skip_slack = 1.0;    ///< [1/0] ... and no rows for such a pair when they hold for every command in the box
  double braking_reach = 0.19;      ///< [m] with the jerk-limited stage: a stop from the command moves no link farther (0: off)
  double braking_clearance = 1.0;   ///< [1/0] ... or, without obstacles, no pair farther than its coarse distance allows
  double braking_stop_check = 1.0;  ///< [1/0] ... a pair over its room may still brake if it also clears d_stop at where the brake would stop it
  double guard_sweeps = 100;        ///< [count] sweeps of the guard's constraint solve at most (approach_guard.hpp)
  // Hold band of the joint centre above the yellow zone (nullspace-task-interval).
  double hold_band = 0.2;           ///< [fraction of yellow_zone] band above d_yz where the centre follows q (0: off)
  // Prioritised velocity stage: nullspace share given up first (safety.hpp).
  double prioritized_safety = 1.0;  ///< [1/0] scale the nullspace share of qdot first when velocity limits bind
  // Reconfiguration of a stalled arm (superviseArms; on while reconfigure_after > 0).
  double stall_settle = 1e-3;       ///< [m] an effector closer than this to its target is not stalled
  double stall_progress = 2e-4;     ///< [m] improvement of the best error that counts as progress (at least)
  double stall_progress_ratio = 0.3;///< [-] ... and, within stall_creep_band, this fraction of its excess over stall_settle
  double stall_creep_band = 0.02;   ///< [m] error band in which the ratio test applies (a hand creeping in)
  double stall_far_ratio = 0.05;    ///< [-] beyond stall_creep_band, progress must also be this fraction of the excess (0: off)
  double reconfigure_max_tries = 3; ///< [count] reconfigurations per target
  double search_after_walk = 1.0;   ///< [1/0] when a walk ends, arms whose attempts are used up may search again
  double search_iterations = 12;    ///< [count] posture-search IK iterations per control step
  double move_gain = 6.0;           ///< [1/s] joint-space pull towards the found posture
  double move_speed = 3.0;          ///< [rad/s] cap of that pull per joint
  double move_sync = 1.0;           ///< [1/0] with the jerk-limited stage the moved joints are pulled in proportion, along the straight path the search checked
  double move_brake_gain = 20.0;    ///< [1/s] with the jerk-limited stage the pull follows its braking curve, sqrt(2 A e + c^2) - c, c = A / this (0: move_gain e)
  double move_blend = 0.4;          ///< [s] blend-in/-out time of the pull (whole-body move)
  double arm_move_blend = 0.3;      ///< [s] blend-in/-out time of the pull (arm-only move)
  double move_done = 0.01;          ///< [rad] the move ends this close to the found posture
  double move_timeout = 3.0;        ///< [s] ... or after this long
  double move_stall_time = 0.5;     ///< [s] ... or once its distance to it has changed by less than move_done for this long (0: off)
  double move_diverge = 0.3;        ///< [rad] ... or once pushed this much farther from it than it has been
  double move_carry_error = 0.02;   ///< [m] a whole-body move also releases every other hand this far from its target (0: off)
  double move_carry_joint = 1.0;    ///< [rad] ... and every other hand whose arm joints the move takes farther than this (0: off)
  double move_task_fade = 1.0;      ///< [1/0] fade the moving arm's task out during the move (0: task stays at weight 1)
  // Posture search (posture_search.hpp).
  double search_tolerance = 2e-4;   ///< [m] the search accepts a posture this close to every target
  double search_max_seeds = 24;     ///< [count] random starting postures per search
  double search_max_iterations = 60;///< [count] DLS iterations per starting posture
  double search_lambda = 0.02;      ///< [m] damping of the search's DLS step
  double search_polish = 0.01;      ///< [m] within this of every target the damping falls in proportion, to 5 % of search_lambda (0: fixed)
  double search_max_step = 0.3;     ///< [rad] largest joint step per search iteration
  double search_seed_margin = 0.05; ///< [fraction of range] seeds keep this much of each joint range off the limits
  double search_near_seeds = 4;     ///< [count] seeds before the random ones that start the stalled arm near where it is (0: off)
  double search_near_radius = 0.1;  ///< [fraction of range] how far from where it is a near seed starts each arm joint
  double search_near_band = 0.02;   ///< [m] later searches start with near seeds too while the hand is this close (0: first search only)
  double search_min_move = 0.01;    ///< [rad] a posture closer than this (largest joint) to where the body is is not accepted (0: off)
  double search_max_move_time = 3.0;  ///< [s] a posture whose slowest joint needs longer than this to get there (at min(velocity limit, move_speed)) is not accepted (0: off)
  double search_check_below = 0.1;  ///< [m] the clearance is checked once every task error is below this
  double search_settle_band = 0.01; ///< [m] task errors below this: the clearance step only restores the clearance
  double search_clearance_margin = 0.01;  ///< [m] the clearance step aims this far beyond the clearance
  double search_path_step = 0.1;    ///< [rad] a found posture's straight joint path is checked at this spacing (0: off)
  double search_path_penetration = 0.06;  ///< [m] ... and rejected if a sample sinks a pair deeper than this into each other
  double search_clearance_first = 1.0;  ///< [1/0] a pair inside the clearance is restored first, the tasks in what it leaves
  double search_seed_wrists = 1.0;  ///< [1/0] seeds also turn the stalled arm's wrists (joints that turn the hand about its point)
  double search_reach_check = 1.0;  ///< [1/0] a target beyond the effector's reach bound fails the search at once (walking is not held)
  // Walking supervision (whole-body core; the paper gives only walking_threshold).
  double walk_stall_rate = 0.01;    ///< [m/s] an error shrinking slower than this counts as stalled
  double walk_stall_time = 1.0;     ///< [s] stall time before walking starts (0: walk as soon as the error exceeds walking_threshold)
  double walk_give_up_time = 0.4;   ///< [s] stall while walking that stops walking for the target (0: never give up)
  // Joint-limit handling of the whole-body core.
  double limit_margin = 0.1;        ///< [fraction of range] a joint this close to a limit fades out of the task (0: off)
  double limit_fade_tau = 0.05;     ///< [s] low-pass of that fade of W^-1 (0: no filter)
  double velocity_weight_ref = 1.0; ///< [rad/s] joints slower than this take a smaller task share (0: off)
  double limit_passes = 4;          ///< [count] re-solves with joints about to leave their limits taken out (0: off)
  // Task trajectory and eq. (1) of the whole-body core.
  double task_filter_ratio = 0.25;  ///< [-] second low-pass of the task command, tau = ratio * tau_task (0: off)
  double leak_correction = 1.0;     ///< [1/0] correction pass for the damped J#'s nullspace leak (eq. 1)
  // Jerk-limited output stage (command_shaper.hpp; sca::loop::Loop runs it for
  // every controller). Opt-in: its measured cost in reach is in docs/results.md.
  double command_shaping = 0.0;     ///< [1/0] keep robot.yaml's acceleration and jerk limits on every command
  // Damping of J# that keeps the discrete step q += qdot dt stable at a singularity.
  double step_damping_length = 0.5; ///< [m] lever length l: at a singularity lambda^2 >= l dt |xdot| (0: off)
  // Zones of robot-obstacle pairs (docs/method.md, "Obstacles"). The paper
  // avoids only the robot itself; its outlook names external objects. These
  // zones let an obstacle, which may move towards the robot, be met earlier
  // than the robot's own links; equal to the self zones (the paper preset) the
  // obstacle pairs are treated exactly as self pairs.
  double obstacle_warning_zone = 0.15; ///< [m] coarse -> fine model, and the approach guard's rows, for obstacle pairs
  double obstacle_yellow_zone = 0.08;  ///< [m] d_yz of eq. 5 for obstacle pairs
  double obstacle_red_zone = 0.01;     ///< [m] emergency freeze for obstacle pairs
  double obstacle_escape = 0.9;        ///< [0, 1] share of the object's path taken out of the virtual force's direction (0: n, the paper's)
};

/// The share of a joint with velocity limit qdot_max in J# and in the posture
/// search, min(1, qdot_max / velocity_weight_ref) (1 when the reference is 0):
/// W^-1 is scaled by its square.
inline double velocityShare(const ControllerParams& P, double qdot_max) {
  return P.velocity_weight_ref > 0.0 ? std::min(1.0, qdot_max / P.velocity_weight_ref) : 1.0;
}

/// Every ControllerParams field by the name target files and summary.json use
/// (one table, so the reader and the writer cannot drift apart).
struct ControllerParamField {
  enum Kind { Real, Count, Switch };
  const char* name;
  double ControllerParams::*member;
  bool strictly_positive;  ///< must be > 0 (else >= 0)
  Kind kind = Real;        ///< Count: an integer; Switch: 0 or 1
  const char* addition = nullptr;  ///< the addition beyond the paper it belongs to (nullptr: the paper's)
  double paper_value = 0.0;        ///< with `addition`: a value in the paper preset, or NaN when it keeps its value
};
const std::vector<ControllerParamField>& controllerParamFields();

/// nullptr when v is valid for field f, else the problem ("must be > 0", ...).
const char* controllerParamProblem(const ControllerParamField& f, double v) noexcept;

/// The field of that name (target files, summary.json), or nullptr.
const ControllerParamField* findControllerParam(const std::string& name) noexcept;

/// nullptr when the zones keep the paper's order (red < yellow <= warning,
/// for self pairs and for obstacle pairs), else the first broken rule
/// ("red_zone must be smaller than yellow_zone", ...).
const char* zoneOrderProblem(const ControllerParams& p) noexcept;

/// Presets: "paper" (every addition beyond the paper off: eqs. 1-10, zones,
/// filters, walking on the error threshold) and "full" (every addition at its
/// default). They set the fields of the additions only. Throws
/// std::invalid_argument for an unknown name.
void applyControllerPreset(const std::string& name, ControllerParams& params);
std::vector<std::string> controllerPresetNames();

struct Target {
  bool active = false;
  Vec3 x_W = Vec3::Zero();
};

/// Optional service of the caller: the closest pair of a posture (forward
/// kinematics already in `data`) among the pairs that involve at least one
/// link with moved[link] != 0, from the caller's distance backend (finest
/// layer computed per pair), so that a controller can judge and improve a
/// posture it plans to move to (control/ does not depend on a backend).
/// Returns false when no such pair is within the query radius.
class PostureCheck {
 public:
  virtual ~PostureCheck() = default;
  virtual bool closestPair(const KinematicData& data, const std::vector<char>& moved,
                           collision::PairDistance& out) noexcept = 0;
};

struct StepInput {
  const KinematicModel* model = nullptr;
  const KinematicData* data = nullptr;       ///< forwardKinematics(q) already done
  const VecX* q = nullptr;
  const std::vector<Target>* targets = nullptr;  ///< one per effector
  const collision::ProximityReport* report = nullptr;
  double dt = 0.005;
  PostureCheck* posture_check = nullptr;  ///< may be null (see PostureCheck)
  /// The jerk-limited output stage, prepared for this step (its box holds the
  /// admissible next commands); null: the plain stage (velocity scaling and
  /// the position clamp within dt). The caller commits the sent command.
  const CommandShaper* shaper = nullptr;
  /// The robot against the obstacles of the world (environment.hpp); null
  /// without obstacles (then every controller behaves as without a world).
  const collision::EnvironmentReport* environment = nullptr;
  /// With `environment`: the velocity of every obstacle primitive [m/s],
  /// indexed like collision::ObstacleDistance::obstacle.
  const std::vector<Vec3>* obstacle_velocity = nullptr;
};

struct Diagnostics {
  Zone zone = Zone::Free;
  bool has_pair = false;
  int link_a = -1, link_b = -1;
  double min_distance = 0.0;
  Vec3 p = Vec3::Zero();           ///< closest-point vector (a -> b)
  Vec3 f_virtual = Vec3::Zero();   ///< eq. 6
  VecX q_centre;                   ///< current joint centre
  std::vector<Vec3> interval_lo, interval_hi;  ///< per effector, world
  bool walking = false;
  bool emergency_stop = false;
  int nan_replaced = 0;            ///< non-finite qdot entries replaced by zero in this step
  int guard_rows = 0;              ///< rows of the approach guard's solve in this step
  int guard_pairs_skipped = 0;     ///< coarse pairs whose rows could not bind (guard_skip_slack)
  // The closest robot-obstacle pair (StepInput::environment; Free without one).
  Zone obstacle_zone = Zone::Free;
  bool has_obstacle = false;
  int obstacle_link = -1, obstacle_group = -1;
  double obstacle_distance = 0.0;
  bool obstacle_stop = false;      ///< the emergency stop latched on an obstacle pair
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual const char* name() const = 0;
  /// Start of an episode: clear filters, centre = rest posture.
  virtual void reset(const VecX& q0) = 0;
  /// qdot must be pre-sized to nq. Never NaN; never crosses a joint limit within dt.
  virtual void step(const StepInput& in, VecX& qdot, Diagnostics& diag) noexcept = 0;
};

/// Names: nullspace-task-interval, none, emergency-stop, gradient-nullspace,
/// repulsive-task-priority. Throws std::invalid_argument for others.
std::unique_ptr<Controller> makeController(const std::string& name, const RobotDescription& robot,
                                           const ControllerParams& params);
std::vector<std::string> controllerNames();

}  // namespace sca::control
