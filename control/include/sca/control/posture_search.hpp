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
// PostureSearch finds one: damped least-squares IK over the arm joints of one
// effector (the joints that move it and no other effector), from seeded
// random starting postures within the limits, with the rest of the body at
// the current posture. A solution is accepted when the effector is within
// kTolerance of the target and, if a PostureCheck is given, the posture
// keeps a minimum self-distance on every pair involving a link the arm
// moves (the rest of the body keeps its current posture, so its own pairs
// are not the search's business). The work is split into a bounded number of
// iterations per control step (iterate), so a step stays within the
// real-time budget; nothing allocates after construction and the seed
// sequence is reset with the episode, so runs are deterministic.
#include <sca/control/controller.hpp>

#include <cstdint>
#include <vector>

namespace sca::control {

class PostureSearch {
 public:
  enum class State { Idle, Running, Found, Failed };
  static constexpr double kTolerance = 2e-4;  ///< [m] IK accepts a posture this close to the target
  static constexpr int kMaxSeeds = 24;        ///< random starting postures per search
  static constexpr int kMaxIterations = 60;   ///< DLS iterations per starting posture

  explicit PostureSearch(const RobotDescription& robot);

  /// Start of an episode: idle, seed sequence restarted.
  void reset();
  /// Search a posture for effector e reaching x_target, starting from q
  /// (non-arm joints stay at q).
  void start(int e, const VecX& q, const Vec3& x_target) noexcept;
  /// Up to `iterations` IK iterations; `check` may be null (no distance test).
  State iterate(int iterations, PostureCheck* check, double clearance) noexcept;
  void cancel() noexcept { state_ = State::Idle; }

  State state() const { return state_; }
  int effector() const { return effector_; }
  const VecX& result() const { return q_found_; }
  /// q indices of the joints that move effector e and no other (walking DOFs excluded).
  const std::vector<int>& armJoints(int e) const { return arm_[static_cast<size_t>(e)]; }

 private:
  void newSeed() noexcept;
  double uniform() noexcept;

  const RobotDescription& robot_;
  KinematicData data_;
  std::vector<std::vector<int>> arm_;
  std::vector<int> trunk_;  // joints that move several effectors (walking DOFs excluded)
  std::vector<std::vector<char>> moved_;  // per effector: links its arm joints move
  State state_ = State::Idle;
  int effector_ = -1, seeds_ = 0, iter_ = 0;
  std::uint64_t rng_ = 0;
  Vec3 x_target_ = Vec3::Zero();
  VecX q_base_, q_s_, q_found_;
  Eigen::Matrix<double, 3, Eigen::Dynamic> J_, Jtmp_;
  Eigen::MatrixXd Ja_;  // 3 x (arm joints of the current effector), max size
  Eigen::VectorXd dq_, jn_, v_;
  Eigen::Matrix3d A_;
  Eigen::LDLT<Eigen::Matrix3d> ldlt_;
  collision::PairDistance pair_;
};

}  // namespace sca::control
