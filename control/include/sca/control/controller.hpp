#pragma once
// One interface for every controller (paper's method and the baselines).
#include <sca/collision/report.hpp>
#include <sca/control/kinematics.hpp>
#include <sca/control/robot.hpp>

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
};

/// Every ControllerParams field by the name target files and summary.json use
/// (one table, so the reader and the writer cannot drift apart).
struct ControllerParamField {
  const char* name;
  double ControllerParams::*member;
  bool strictly_positive;  ///< must be > 0 (else >= 0)
};
const std::vector<ControllerParamField>& controllerParamFields();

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
