#pragma once
// The paper's method: joint-centre shift by a virtual force (eqs. 5-9) and the
// task interval (eq. 10, Figs. 2-3), on top of the whole-body core (eqs. 1-4).
#include <sca/control/approach_guard.hpp>
#include <sca/control/posture_search.hpp>
#include <sca/control/whole_body.hpp>

namespace sca::control {

class NullspaceTaskIntervalController final : public Controller {
 public:
  NullspaceTaskIntervalController(const RobotDescription& robot, const ControllerParams& params);
  const char* name() const override { return "nullspace-task-interval"; }
  void reset(const VecX& q0) override;
  void step(const StepInput& in, VecX& qdot, Diagnostics& diag) noexcept override;

  // Inspection for tests (state after the last step).
  const VecX& dq() const { return dq_; }            ///< eq. (9)
  const VecX& qCentre() const { return q_centre_; }
  const Vec3& xDisp(int e) const { return x_disp_[static_cast<size_t>(e)]; }
  const Vec3& halfWidth(int e) const { return hw_[static_cast<size_t>(e)]; }
  /// Reconfigurations started in this episode (posture search successes).
  int reconfigurations() const { return reconfigurations_; }

 private:
  void guardApproach(const StepInput& in, const ControllerParams& P, VecX& qdot) noexcept;
  /// Braking displacement and its slope per joint from the command qdot (guard_braking).
  void prepareBraking(const StepInput& in, const VecX& qdot) noexcept;
  /// Scales the requested qdot so that a stop from it moves no link farther
  /// than braking_reach, or than its coarse clearance allows (braking_clearance).
  void limitBrakingReach(const StepInput& in, const ControllerParams& P, VecX& qdot) noexcept;
  /// Eqs. (7)-(9): the joint-centre shift dq, and the centre the criterion pulls to.
  void shiftJointCentre(const StepInput& in, const ControllerParams& P, bool avoid_self, const Vec3& dx_virtual,
                        bool avoid_obstacle, const Vec3& dx_obstacle) noexcept;
  /// The closest robot-obstacle pair of in.environment (obstacle_).
  void computeObstaclePair(const StepInput& in, const ControllerParams& P) noexcept;
  /// The approach guard's rows of the robot-obstacle pairs (relative closing speed).
  void addObstacleRows(const StepInput& in, const ControllerParams& P, const VecX& qdot, bool braking) noexcept;
  /// Eq. (10): the task intervals and the effector references inside them.
  void updateTaskIntervals(const StepInput& in, const ControllerParams& P, bool avoid) noexcept;
  /// The output stage: red-zone latch, velocity and position limits, the
  /// approach guard. Returns the non-finite entries replaced.
  int commandSafety(const StepInput& in, const ControllerParams& P, Zone zone, Zone obstacle_zone, VecX& qdot) noexcept;
  WholeBodyCore core_;
  ClosestPair pair_;
  VecX dq_, q_centre_, centre_target_, xdisp_all_, Jn_;
  std::vector<Vec3> x_disp_, x_acc_, hw_;  // x_acc_: accumulated steps of eq. (10)
  Eigen::Matrix<double, 3, Eigen::Dynamic> Ja_, Jb_;  // point Jacobians of a guarded pair
  ApproachGuardQp guard_;                            // one row per guarded pair
  VecX guard_lo_, guard_hi_;                         // its joint box
  VecX brake_s_, brake_g_;                           // braking displacement per joint and its slope
  Eigen::MatrixXd lever_;                            // [link with geometry][joint]: reach of the joint's motion on it
  std::vector<int> lever_link_;                      // row -> link id
  VecX lever_reach_;                                 // per row: the link's braking displacement bound
  std::vector<int> lever_row_of_link_;               // link id -> row, -1 for links no joint moves
  struct BrakePair {                                 // an allowed pair a joint moves (braking_clearance)
    int la, lb, ca, cb, ka, kb;                      // links, coarse primitives, lever rows
    bool both;                                       // each link has joints of its own
  };
  std::vector<BrakePair> brake_pairs_;
  Eigen::Matrix<signed char, Eigen::Dynamic, Eigen::Dynamic> pair_side_;  // [pair][joint]: 1 moves a alone, 2 b alone, else 0
  Eigen::MatrixXd pair_lever_;                       // [pair][joint]: reach of the joint's motion on the pair
  VecX pair_reach_, pair_room_;                      // per pair: braking displacement bound, and its room
  VecX pair_d_;                                      // per pair: its coarse distance now
  VecX q_brake_;                                     // where braking every joint from the request would stop
  KinematicData brake_data_;                         // forward kinematics at q_brake_
  std::vector<int> over_;                            // pairs over their room at the full request
  std::vector<int> brake_pair_of_;                   // [link a * links + link b] -> brake pair, -1 for none
  bool pair_levers_now_ = false;                     // pair_lever_ holds this step's levers
  int guard_skipped_ = 0;                            // pairs guard_skip_slack left out this step
  VecX guard_move_, guard_speed_;                    // per joint: bounds of a guarded row's terms over the box
  bool latched_ = false;
  bool obstacle_stop_ = false;  // the latch came from an obstacle pair
  int self_rows_ = 0;           // guard rows the robot's own pairs can take

  // The closest robot-obstacle pair: p = n d from the robot point to the
  // obstacle; only the robot point moves with q, so Jp = -J_robot(p_robot).
  struct ObstaclePair {
    bool valid = false;
    int link = -1, group = -1, obstacle = -1;
    double d = 0.0;
    Vec3 push = Vec3::UnitX();  ///< direction of the virtual force: the normal n, or n turned off the object's path
    Eigen::Matrix<double, 3, Eigen::Dynamic> Jp;
  };
  ObstaclePair obstacle_;
  VecX dq_obstacle_;

  // Reconfiguration of a stalled arm (beyond the paper; see step()).
  enum class Phase { Track, Search, Move };
  struct ArmState {
    Phase phase = Phase::Track;
    double best_err = 0.0, stall = 0.0, t_phase = 0.0;
    double pull = 0.0;    // blend factor of the pull towards the found posture
    double move_best = 0.0;  // closest joint distance to the found posture during the move [rad]
    double move_ref = 0.0;    // that distance when it last changed by move_done (move_stall_time) [rad]
    double t_progress = 0.0;  // t_phase then [s]
    bool rejoin = false;  // the move has just ended: the target is taken up again
    bool rides = false;   // carried by another arm's whole-body move (move_carry_error)
    double ride = 0.0;    // blend factor of that release
    int tries = 0;
    bool had_target = false;
    bool arm_only = false;  // the found posture sets this arm's joints only (PostureSearch::foundArmOnly)
    Vec3 target = Vec3::Zero();
  };
  void superviseArms(const StepInput& in, const ControllerParams& P) noexcept;
  /// Track -> Search -> Move -> Track for effector e, whose error is err.
  void advancePhase(int e, double err, const StepInput& in, const ControllerParams& P) noexcept;
  /// Effector e's arm stands farther than move_carry_joint from its found posture (q_home_).
  bool armFar(int e, const ControllerParams& P) const noexcept;
  /// The joints a found posture of effector e sets: its arm's, or the whole body's.
  const std::vector<int>& movedJoints(int e) const {
    return arms_[static_cast<size_t>(e)].arm_only ? search_.armJoints(e) : search_.bodyJoints();
  }
  PostureSearch search_;
  std::vector<ArmState> arms_;
  VecX q_home_;                  // centre outside avoidance: q_rest, or a found posture
  int reconfigurations_ = 0;
  bool was_walking_ = false;     // walking in the previous step (search_after_walk)
};

}  // namespace sca::control
