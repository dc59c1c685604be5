#pragma once
// The physics simulation behind the episode loop (`--sim mujoco`):
// the robot as a MuJoCo model generated from our description, joint servos
// following the controller's command, and MuJoCo's own contact detection as
// an independent oracle of our distances. MuJoCo's headers stay in
// sim_mujoco.cpp.
//
// The model (mujocoMjcf):
//   - one body per link, in the kinematic tree's order; a body's pos/quat is
//     the URDF joint origin, its joint (hinge or slide) sits at the body
//     origin with the URDF axis and limits (`limited`, `range`); fixed joints
//     give jointless bodies; the root link is the world body (base fixed;
//     the virtual base DOFs are ordinary actuated joints).
//   - geoms: the fine layer (capsules via fromto, spheres), every geom with
//     contype = conaffinity = 0, so MuJoCo's own broadphase collides nothing;
//     one explicit <pair> per fine primitive pair of every link pair our
//     filter allows (collision::CollisionModel::allowed_pairs). Explicit pairs
//     mirror our filter exactly: contype/conaffinity with <exclude> would add
//     MuJoCo's own parent-child and same-weld-body filters on top of ours
//     (links joined by fixed joints share a weld body), and we need the
//     one-to-one geom pair <-> fine pair map for the distance comparison.
//     Each pair has margin = gap = contact_margin: MuJoCo reports every pair
//     closer than the margin with its distance (contact.dist), and only
//     penetrating ones (dist < margin - gap = 0) become active constraints.
//   - mass: the URDF <inertial> where given; otherwise from the link's fine
//     geoms at `density` (MuJoCo's inertiafromgeom); links with neither get a
//     virtual 1 g (compiler boundmass/boundinertia).
//   - one motor actuator per DOF, ctrlrange = the torque limit (the URDF
//     effort; the virtual base unlimited, see SimOptions).
//
// Rates: the whole-body controller keeps the target file's dt (5 ms, 200 Hz:
// the same controller, filters and gains as the kinematic run, so the two
// runs differ by the physics only); the joint servos run at 1 kHz and hold
// their torque for two MuJoCo steps of 0.5 ms (semi-implicit Euler). Between
// two controller steps the servo reference is the controller's own ramp,
// q_cmd + qdot (t - t_k), so the command is continuous.
//
// The servo (MujocoSim::advance): computed-torque PD with gravity and
// Coriolis feed-forward, tau = M(q) (w^2 (q_ref - q) + 2 zeta w (qdot_ref -
// qdot)) + bias(q, qdot), w = 2 pi 15 Hz, zeta = 1, clamped per joint to its
// torque limit: every joint and every coupled mode is a critically damped
// loop of 15 Hz bandwidth (joint position servos of humanoids sit at 10-30
// Hz). Its equivalent per-joint stiffness at rest, M_ii w^2, is 3.3e3 N m/rad
// at ASIMO's shoulder pitch, 9.5e2 at the elbow, 93 at the wrist (MujocoSim::kp).
// The command q_cmd is integrated from the controller's qdot (clamped to the
// limits), not reset to the simulated q: a servo follows its command, and the
// controller, which reads the simulated q, closes the loop on what is left.
#include <sca/collision/report.hpp>
#include <sca/control/kinematics.hpp>
#include <sca/control/robot.hpp>
#include <sca/loop/loop.hpp>

#include <memory>
#include <string>
#include <vector>

namespace sca::runner {

struct SimOptions {
  double timestep = 0.0005;          ///< [s] MuJoCo's integration step (Euler)
  double servo_period = 0.001;       ///< [s] joint servo update (1 kHz); a multiple of timestep
  double servo_bandwidth_hz = 15.0;  ///< natural frequency of every joint's PD loop [Hz]
  double servo_damping_ratio = 1.0;  ///< critically damped
  double armature = 0.01;            ///< [kg m^2 or kg] reflected rotor inertia per DOF
  double density = 1000.0;           ///< [kg/m^3] links without a URDF <inertial>
  double contact_margin = 0.1;       ///< [m] MuJoCo reports pairs closer than this
  bool gravity = true;
  bool gravity_compensation = true;  ///< servo adds MuJoCo's bias force (gravity + Coriolis)
  /// The virtual base DOFs (every joint on the path from the root to the
  /// first link with geometry or mass, that link's joint included: ASIMO's
  /// base_x .. base_roll) stand for walking and the legs, not for one motor:
  /// true = no torque limit on them (the URDF's effort="100" would have
  /// base_x push 76 kg with 100 N and base_z hold it with 100 N); listed in
  /// MujocoSim::notes().
  bool unlimited_virtual_base = true;
};

/// The MJCF document (see above). `effort` holds the torque limit per q
/// index (+inf: unlimited); empty: from robot.kin.effort_max.
std::string mujocoMjcf(const control::RobotDescription& robot, const SimOptions& options,
                       const std::vector<double>& effort = {});

/// Per-episode counts of the simulation (reset by MujocoSim::reset).
struct SimStats {
  long physics_steps = 0;
  long contacts = 0;              ///< contact onsets: a geom pair going from dist >= 0 to dist < 0
  long contact_steps = 0;         ///< physics steps with at least one penetrating geom pair
  double max_penetration = 0.0;   ///< [m] deepest -dist seen (0: none)
  double tracking_error_max = 0.0;     ///< max over control instants and DOFs of |q_cmd - q_sim| [rad or m]
  double tracking_error_sq = 0.0;      ///< sum of squares over control instants and DOFs (for the rms)
  long tracking_samples = 0;
  double effector_tracking_max = 0.0;  ///< max |x_eff(q_cmd) - x_eff(q_sim)| [m]
  double distance_max_diff = 0.0;  ///< max |MuJoCo dist - our fine distance| over matched pairs [m]
  long distance_compared = 0;      ///< matched (MuJoCo contact, our fine entry) pairs
  long distance_unmatched = 0;     ///< pairs one side reports below margin - 1 mm and the other not at all
  long warnings = 0;               ///< MuJoCo warnings (contact list full, bad qacc, ...)
};

/// One allowed fine primitive pair and MuJoCo's distance for it.
struct SimPairDistance {
  int prim_a = -1, prim_b = -1;   ///< indices into robot.collision.fine, prim_a's link < prim_b's link
  double distance = 0.0;          ///< min contact.dist; +inf when MuJoCo reports nothing (>= margin)
};

class MujocoSim {
 public:
  /// Throws std::runtime_error (one line) when MuJoCo rejects the model.
  explicit MujocoSim(const control::RobotDescription& robot, const SimOptions& options = {});
  ~MujocoSim();
  MujocoSim(const MujocoSim&) = delete;
  MujocoSim& operator=(const MujocoSim&) = delete;

  /// Posture q at rest (qvel = 0), command q, statistics cleared.
  void reset(const control::VecX& q);
  /// One control period of `dt` (a multiple of servo_period): the servo
  /// reference ramps from the command q_cmd to clamp(q_cmd + qdot dt) within
  /// the limits with velocity qdot; the servo (above) every servo_period;
  /// MuJoCo steps at its timestep.
  /// `report` (may be null) holds our distances at the current posture; they
  /// are compared with MuJoCo's contacts of the first physics step (same
  /// posture). On return q and qvel hold the simulated state.
  void advance(const control::VecX& qdot, double dt, const collision::ProximityReport* report, control::VecX& q,
               control::VecX& qvel);
  /// Oracle at posture q (kinematics and collision only, state untouched
  /// afterwards is not guaranteed: call reset before simulating again).
  void pairDistances(const control::VecX& q, std::vector<SimPairDistance>& out);

  const control::VecX& command() const;
  const SimStats& stats() const;
  const SimOptions& options() const;
  double totalMass() const;               ///< [kg]
  const control::VecX& kp() const;        ///< equivalent joint stiffness at rest, M_ii w^2, per q index
  const control::VecX& kd() const;        ///< equivalent joint damping at rest, 2 zeta M_ii w
  const control::VecX& torqueLimit() const;
  const std::vector<std::string>& notes() const;
  const std::string& mjcf() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// MuJoCo as the loop's plant (sca::loop::Plant): the command goes to the
/// joint servos, and the loop reads the simulated joints.
class MujocoPlant final : public loop::Plant {
 public:
  MujocoPlant(const control::RobotDescription& robot, const SimOptions& options) : sim_(robot, options) {}
  void reset(const control::VecX& q0) override { sim_.reset(q0); }
  void advance(const control::VecX& qdot, double dt, const collision::ProximityReport* report, control::VecX& q,
               control::VecX& qvel) override {
    sim_.advance(qdot, dt, report, q, qvel);
  }
  const control::VecX* command() const noexcept override { return &sim_.command(); }
  MujocoSim& sim() { return sim_; }

 private:
  MujocoSim sim_;
};

}  // namespace sca::runner
