#pragma once
// Posture search for a stalled effector (beyond the paper; see
// NullspaceTaskIntervalController and the README, "Reconfiguration").
//
// The velocity-level controller of eqs. (1)-(4) is a local method: started
// from the rest posture it can end in a constrained local minimum of the task
// error, where every joint that would reduce the error sits at a limit or the
// remaining joints are singular in the error direction (measured on ASIMO:
// an overhead target approached by raising the arm sideways until shoulder
// roll and yaw hit their limits, 5-35 mm short). No nullspace pull escapes
// that: it needs another branch of the inverse kinematics.
//
// PostureSearch finds one: weighted damped least-squares IK over the upper
// body (the trunk, the joints that move several effectors, every arm, and
// the wrists, which turn a hand about its point: only the clearance step
// moves them),
// with the tasks of all effectors that have targets stacked, from seeded
// random starting postures of the stalled arm, its wrists included
// (search_seed_wrists) (the trunk alternately where it
// is and at rest, every fourth seed held at rest; the other arms where they
// are). The joints are weighted by
// W (eq. 4), as the controller weighs them, and the joints that move no
// effector (the head) are set to their rest posture, where they settle. A
// solution is accepted when every effector with a target is within
// search_tolerance of it and, if a PostureCheck is given, the posture keeps a
// minimum self-distance on every pair involving a link the body joints move.
// An arm whose point only three joints move (no redundancy of its own, e.g.
// a point at an elbow) is searched alone with the trunk at rest (see
// newSeed); foundArmOnly() says whether the found posture sets that arm's
// joints only. Every other arm is searched with the trunk: an arm-only search
// assumes the trunk at rest, and once the other arm holds its target the
// trunk stands 0.2-0.8 rad from there (measured on the 2007 set: the hand
// ended 5-24 cm off after the move).
// The work is split into a bounded number of iterations per control step
// (iterate), so a step stays within the real-time budget; nothing allocates
// after construction and the seed sequence is reset with the episode, so
// runs are deterministic.
#include <cstdint>
#include <sca/control/controller.hpp>
#include <vector>

namespace sca::control {

class PostureSearch {
 public:
  enum class State { Idle, Running, Found, Failed };
  // Defaults of ControllerParams::search_tolerance, search_max_seeds and
  // search_max_iterations (the search uses the params it was built with).
  static constexpr double kTolerance = 2e-4;  ///< [m] IK accepts a posture this close to the target
  static constexpr int kMaxSeeds = 24;        ///< random starting postures per search
  static constexpr int kMaxIterations = 60;   ///< DLS iterations per starting posture

  explicit PostureSearch(const RobotDescription& robot, const ControllerParams& params = {});

  /// Start of an episode: idle, seed sequence restarted.
  void reset();
  /// Search a posture for effector e reaching x_target, starting from q;
  /// no other effector has a target.
  void start(int e, const VecX& q, const Vec3& x_target) noexcept;
  /// Search a posture for effector e reaching targets[e] while every other
  /// effector with an active target reaches it too, starting from q.
  /// `near_first`: begin with the search_near_seeds seeds near q (the
  /// controller passes it on an arm's first try in a world without
  /// obstacles only).
  void start(int e, const VecX& q, const std::vector<Target>& targets, bool near_first = true) noexcept;
  /// Up to `iterations` IK iterations; `check` may be null (no distance test).
  State iterate(int iterations, PostureCheck* check, double clearance) noexcept;
  void cancel() noexcept { state_ = State::Idle; }

  State state() const { return state_; }
  /// Seeds started by the present search (near seeds included).
  int seeds() const { return seeds_; }
  int effector() const { return effector_; }
  const VecX& result() const { return q_found_; }
  /// q indices of the joints that move effector e and no other (walking DOFs
  /// excluded).
  const std::vector<int>& armJoints(int e) const { return arm_[static_cast<size_t>(e)]; }
  /// q indices of the trunk: joints that move several effectors (walking and
  /// locked DOFs excluded).
  const std::vector<int>& trunkJoints() const { return trunk_; }
  /// q indices the search moves: the trunk and every arm (result() differs from
  /// the start only there).
  const std::vector<int>& bodyJoints() const { return body_; }
  /// Bound on effector e's reach: no posture of the body joints puts it
  /// farther than this from the origin of reachJoint(e) (+inf: no bound).
  double reach(int e) const { return reach_[static_cast<size_t>(e)]; }
  /// Index into kin.joints of the first joint the search moves on effector
  /// e's path (-1: none).
  int reachJoint(int e) const { return reach_joint_[static_cast<size_t>(e)]; }
  /// True when x_target lies beyond reach(e) + the search tolerance of
  /// reachJoint(e)'s origin at posture q: no posture the search could find
  /// reaches it (start() then fails at once, with search_reach_check).
  bool beyondReach(int e, const VecX& q, const Vec3& x_target) noexcept;
  /// True when result() came from an arm-only seed: it changed the stalled arm's joints only, else the body's.
  bool foundArmOnly() const { return found_arm_only_; }

 private:
  /// The largest body-joint distance of the candidate q_s_ from q_start_ [rad].
  double largestMove() const noexcept;
  /// The time the candidate's move needs at least: the largest body-joint
  /// distance over min(velocity limit, move_speed) [s].
  double moveTime() const noexcept;
  /// The straight joint path from the start to the candidate q_s_, `span` =
  /// largestMove(), sinks no pair deeper than search_path_penetration (true
  /// without a check).
  bool pathClear(PostureCheck* check, double span) noexcept;
  void begin(int e, const VecX& q, const Vec3& x_target, bool near_first = true) noexcept;
  void newSeed() noexcept;
  static double uniform(std::uint64_t& state) noexcept;

  const RobotDescription& robot_;
  KinematicData data_;
  // ControllerParams search_* (controller.hpp)
  double tolerance_;
  int max_seeds_, near_seeds_, max_iterations_;
  int near_ = 0;  // near seeds of this search (near_seeds_ or 0)
  double lambda_, max_step_, seed_margin_, near_radius_, check_below_, settle_band_, clearance_margin_;
  double path_step_, path_penetration_, polish_;
  double min_move_, max_move_time_, move_speed_;
  bool seed_wrists_, clearance_first_, search_reach_check_;
  std::vector<std::vector<int>> arm_;
  std::vector<int> trunk_;      // joints that move several effectors (walking DOFs excluded)
  std::vector<int> wrist_;      // arm joints that move an effector's link but not its point
  std::vector<std::vector<int>> seeded_wrist_;  // per effector: its wrists that turn geometry
  std::vector<int> free_;       // joints that move no effector (set to their rest posture)
  std::vector<int> body_;       // trunk and arms: the search's variables
  std::vector<char> moved_;     // links the body joints move
  std::vector<int> reach_joint_;  // per effector: see reachJoint
  std::vector<double> reach_;     // per effector: see reach
  std::vector<char> active_;    // per effector: has a target in this search
  std::vector<Vec3> x_target_;  // per effector
  State state_ = State::Idle;
  int effector_ = -1, seeds_ = 0, iter_ = 0;
  std::uint64_t rng_ = 0, rng_near_ = 0;
  VecX q_start_, q_s_, q_found_, q_path_;
  Eigen::Matrix<double, 3, Eigen::Dynamic> J_, Jtmp_;
  Eigen::MatrixXd Js_;  // (3 x effectors) x body joints: the stacked task Jacobian
  Eigen::MatrixXd A_;
  Eigen::LDLT<Eigen::MatrixXd> ldlt_;
  Eigen::VectorXd err_, w_, dq_, jn_, v_;
  Eigen::VectorXd w_isqrt_;
  Eigen::VectorXd mask_;  // per body joint: 1 when this seed moves it
  bool pair_first_ = false;  // this seed restores a pair inside the clearance first
  bool arm_only_ = false, found_arm_only_ = false;  // this seed / the found posture moves the stalled arm alone
  collision::PairDistance pair_;
};

}  // namespace sca::control
