// The paper's method (section III-B, III-C): nullspace criterion with a joint
// centre shifted by a virtual force, and a task interval around the target.
#include <sca/control/baselines.hpp>
#include <sca/control/filters.hpp>
#include <sca/control/nullspace_task_interval.hpp>
#include <sca/control/safety.hpp>
#include <sca/collision/segment_distance.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace sca::control {

// The constants of the additions beyond the paper are ControllerParams fields
// (controller.hpp; docs/method.md, "Parameters of the additions"); the notes
// on how their defaults were measured:
// - search_iterations (12): a search through all its seeds takes 0.6 s of
//   the episode instead of 1.2 s at 6 (bench_control BM_PostureSearchStep,
//   ASIMO: a searching step costs 18.5 us at 6, 31 us at 12, 39 us at 24;
//   the p99.9 of `sca bench`'s control step stays at 39 us either way).
//   Reach, 1,000 episodes, seed 1 / seed 7, 6 -> 12: H1 1,994 -> 1,996 /
//   1,986 -> 1,990, Baxter 1,978 -> 1,983 / 1,981 -> 1,985, dexmate_vega
//   1,994 -> 1,993 / 1,996 -> 1,997, iCub, G1 and PR2 unchanged; ASIMO
//   10,000 episodes, seeds 2007 / 5555: 19,953 -> 19,971 / 19,975 -> 19,973
//   (with search_after_walk: 19,976 / 19,981).
// - move_speed (3 rad/s): the safety stage scales qdot to the URDF limits.
// - arm_move_blend (0.3 s) for a move of the arm alone (a shorter move;
//   measured: 0.4 cost H1 7 of 200 targets, 0.3 for whole-body moves broke
//   the qdot-jump bound).
// - move_done (0.01 rad): the pull stops with the move, and on the yellow
//   border the hold band then lets the centre follow q; a move ended 0.03
//   rad short left the hand 4-9 mm off, to creep along the border at 1.2 mm
//   (1,000 targets, seed 1: PR2 1,960 -> 1,974, Baxter 1,963 -> 1,969).
// - move_diverge (0.3 rad): measured on H1, 1,000 targets: a move that
//   avoidance drove 4 rad away ran to its timeout with the hands released,
//   0.5 m off; ending it took seed 2007 from 1,985 to 1,993 of 2,000 and seed
//   5 from 1,982 to 1,985; 0.15 and 0.5 rad gave 1,990.

NullspaceTaskIntervalController::NullspaceTaskIntervalController(const RobotDescription& robot,
                                                                 const ControllerParams& params)
    : core_(robot, params), brake_data_(robot.kin), search_(robot, params) {
  const int nq = core_.nq();
  arms_.assign(static_cast<size_t>(core_.numEffectors()), ArmState{});
  q_home_ = robot.q_rest;
  pair_.resize(nq);
  dq_.setZero(nq);
  q_centre_ = robot.q_rest;
  centre_target_.setZero(nq);
  xdisp_all_.setZero(3 * core_.numEffectors());
  x_disp_.assign(static_cast<size_t>(core_.numEffectors()), Vec3::Zero());
  hw_ = x_disp_;
  x_acc_ = x_disp_;
  Jn_.setZero(nq);
  Ja_.setZero(3, nq);
  Jb_.setZero(3, nq);
  // Guard rows: at most one per fine primitive pair of an allowed link pair.
  const collision::CollisionModel& cm = robot.collision;
  int max_rows = 0;
  for (const auto& [la, lb] : cm.allowed_pairs) {
    const auto& ra = cm.fine_range_of_link[static_cast<size_t>(la)];
    const auto& rb = cm.fine_range_of_link[static_cast<size_t>(lb)];
    max_rows += (ra.second - ra.first) * (rb.second - rb.first);
  }
  // With the jerk-limited stage every pair also gets a braking row, and every
  // coarse pair beyond the warning zone one braking row.
  self_rows_ = 2 * max_rows + static_cast<int>(cm.allowed_pairs.size());
  guard_.reserve(nq, self_rows_);
  obstacle_.Jp.setZero(3, nq);
  dq_obstacle_.setZero(nq);
  brake_s_.setZero(nq);
  brake_g_.setZero(nq);
  lever_link_.clear();
  lever_row_of_link_.assign(static_cast<size_t>(cm.numLinks()), -1);
  for (int l = 0; l < cm.numLinks(); ++l) {
    const auto lu = static_cast<size_t>(l);
    if (cm.coarse_of_link[lu] < 0 || lu >= robot.kin.supports.size()) continue;
    bool moved = false;
    for (int i = 0; i < nq; ++i) moved = moved || robot.kin.supports[lu][static_cast<size_t>(i)] != 0;
    if (!moved) continue;
    lever_row_of_link_[lu] = static_cast<int>(lever_link_.size());
    lever_link_.push_back(l);
  }
  lever_.setZero(static_cast<Eigen::Index>(lever_link_.size()), nq);
  lever_reach_.setZero(static_cast<Eigen::Index>(lever_link_.size()));
  brake_pairs_.clear();
  pair_side_.setZero(static_cast<Eigen::Index>(cm.allowed_pairs.size()), nq);
  for (const auto& [la, lb] : cm.allowed_pairs) {
    const int ka = lever_row_of_link_[static_cast<size_t>(la)], kb = lever_row_of_link_[static_cast<size_t>(lb)];
    const int ca = cm.coarse_of_link[static_cast<size_t>(la)], cb = cm.coarse_of_link[static_cast<size_t>(lb)];
    if ((ka < 0 && kb < 0) || ca < 0 || cb < 0) continue;
    // A link no joint moves has no lever row (its index is never read).
    // Both links moved by joints of their own (an arm against the other
    // arm), or only one (an arm against the chest, the torso joint moving
    // both): see limitBrakingReach.
    // pair_side_ row: which link each joint moves alone (1: a, 2: b, 0: both or neither).
    const auto row = static_cast<Eigen::Index>(brake_pairs_.size());
    bool own_a = false, own_b = false;
    for (int i = 0; i < nq; ++i) {
      const bool on_a = robot.kin.supports[static_cast<size_t>(la)][static_cast<size_t>(i)] != 0;
      const bool on_b = robot.kin.supports[static_cast<size_t>(lb)][static_cast<size_t>(i)] != 0;
      pair_side_(row, i) = static_cast<signed char>(on_a == on_b ? 0 : (on_a ? 1 : 2));
      own_a = own_a || (on_a && !on_b);
      own_b = own_b || (on_b && !on_a);
    }
    brake_pairs_.push_back(BrakePair{la, lb, ca, cb, std::max(ka, 0), std::max(kb, 0), own_a && own_b});
  }
  brake_pair_of_.assign(static_cast<size_t>(cm.numLinks()) * static_cast<size_t>(cm.numLinks()), -1);
  for (size_t p = 0; p < brake_pairs_.size(); ++p) {
    const auto a = static_cast<size_t>(brake_pairs_[p].la), b = static_cast<size_t>(brake_pairs_[p].lb);
    const auto nl = static_cast<size_t>(cm.numLinks());
    brake_pair_of_[a * nl + b] = brake_pair_of_[b * nl + a] = static_cast<int>(p);
  }
  guard_move_.setZero(nq);
  guard_speed_.setZero(nq);
  pair_side_.conservativeResize(static_cast<Eigen::Index>(brake_pairs_.size()), nq);
  pair_lever_.setZero(static_cast<Eigen::Index>(brake_pairs_.size()), nq);
  pair_reach_.setZero(static_cast<Eigen::Index>(brake_pairs_.size()));
  pair_room_.setZero(static_cast<Eigen::Index>(brake_pairs_.size()));
  pair_d_.setZero(static_cast<Eigen::Index>(brake_pairs_.size()));
  q_brake_.setZero(nq);
  over_.reserve(brake_pairs_.size());
  guard_lo_.setZero(nq);
  guard_hi_.setZero(nq);
}

void NullspaceTaskIntervalController::reset(const VecX& q0) {
  core_.reset(q0);
  q_centre_ = core_.robot().q_rest;  // the rest posture is the default joint centre (Fig. 5a)
  for (int i : core_.robot().walking_q) q_centre_[i] = q0[i];
  dq_.setZero();
  std::fill(x_disp_.begin(), x_disp_.end(), Vec3::Zero());
  std::fill(hw_.begin(), hw_.end(), Vec3::Zero());
  std::fill(x_acc_.begin(), x_acc_.end(), Vec3::Zero());
  latched_ = false;
  obstacle_stop_ = false;
  search_.reset();
  std::fill(arms_.begin(), arms_.end(), ArmState{});
  q_home_ = core_.robot().q_rest;
  reconfigurations_ = 0;
  was_walking_ = false;
}

void NullspaceTaskIntervalController::advancePhase(int e, double err, const StepInput& in,
                                                   const ControllerParams& P) noexcept {
  // One step of an arm's reconfiguration state machine (see superviseArms).
  const auto se = static_cast<size_t>(e);
  ArmState& a = arms_[se];
  const int max_tries = static_cast<int>(P.reconfigure_max_tries);
  const VecX& q = *in.q;
  switch (a.phase) {
    case Phase::Track: {
      // Progress: the best error shrinks by at least stall_progress, and, for a
      // hand within stall_creep_band of its target, by stall_progress_ratio of its
      // excess over the tolerance, within reconfigure_after. A hand that
      // creeps in slower than that (a time constant above about 1.4 s)
      // counts as stalled: measured on the 2007 and seed-42 sets, hands
      // creeping along the yellow border at 0.2-0.5 mm per 0.5 s started
      // their search too late to finish within the episode. Farther out
      // the ratio is stall_far_ratio (a time constant of about 10 s): a
      // hand being deflected around the body (Fig. 6) makes slow progress
      // for a while and needs no search, but one that creeps along a pair
      // at 0.5 mm per 0.3 s, 0.28 m off, would need minutes (measured on
      // dexmate_vega: the hand ended 0.28 m off with no search started).
      const double needed =
          a.best_err < P.stall_creep_band
              ? std::max(P.stall_progress, P.stall_progress_ratio * (a.best_err - P.stall_settle))
              : std::max(P.stall_progress, P.stall_far_ratio * (a.best_err - P.stall_settle));
      if (!std::isfinite(a.best_err) || err < a.best_err - needed) {
        a.best_err = err;
        a.stall = 0.0;
      } else {
        a.stall += in.dt;
      }
      bool others_busy = false;  // one reconfiguration at a time: the search moves the whole upper body
      for (size_t k = 0; k < arms_.size(); ++k)
        others_busy = others_busy || (k != se && arms_[k].phase != Phase::Track);
      if (P.reconfigure_after > 0.0 && err > P.stall_settle && a.stall >= P.reconfigure_after && a.tries < max_tries &&
          search_.state() != PostureSearch::State::Running && !others_busy && !core_.walking() && !latched_) {
        // Near seeds first on the first try, and on a later one while the
        // hand is within search_near_band of its target: after a move the
        // arm is on another branch, and a hand that stalls a few millimetres
        // short there needs a short move, not a random posture (measured on
        // Baxter: hands 2-22 mm off after a move were sent 0.3-1 m away by
        // the second search and were still coming back when the episode
        // ended). Farther off, a near posture the hand did not reach from is
        // not sought again. Only without obstacles: the search sees the body
        // alone, and a hand held short by an object (a table edge between it
        // and its target) finds a near posture on the blocked side, where
        // the move stalls again (measured on the bundled table scenario: 2
        // -> 0 of 2 reached).
        search_.start(e, q, *in.targets, (a.tries == 0 || err < P.search_near_band) && in.environment == nullptr);
        if (search_.state() == PostureSearch::State::Running) {
          a.phase = Phase::Search;
        } else {  // beyond the arm's reach (search_reach_check): nothing to search, walking not held
          a.tries = max_tries;
          search_.cancel();
        }
      }
      break;
    }
    case Phase::Search: {
      const PostureSearch::State st = search_.iterate(static_cast<int>(P.search_iterations), in.posture_check, P.yellow_zone);
      if (st == PostureSearch::State::Found) {
        a.arm_only = search_.foundArmOnly();
        for (int i : movedJoints(e)) q_home_[i] = search_.result()[i];
        a.phase = Phase::Move;
        a.t_phase = 0.0;
        a.move_best = std::numeric_limits<double>::infinity();
        ++a.tries;
        ++reconfigurations_;
        search_.cancel();
      } else if (st != PostureSearch::State::Running) {
        a.phase = Phase::Track;
        a.tries = max_tries;
        a.stall = 0.0;
        search_.cancel();
      }
      break;
    }
    case Phase::Move: {
      a.t_phase += in.dt;
      double dist = 0.0;
      for (int i : movedJoints(e)) dist = std::max(dist, std::abs(q[i] - q_home_[i]));
      a.move_best = std::min(a.move_best, dist);
      // A move whose distance to its posture has changed by less than
      // move_done, either way, for move_stall_time is held up (a pair at the
      // approach guard's stop on its path: measured on H1, an elbow against
      // the head camera at 6 mm held a move 0.85 rad short for 2.3 s until
      // move_timeout): it ends, and the arm takes up its target again with
      // the time the timeout would have spent. A move that avoidance pushes
      // away is left to move_diverge.
      if (std::abs(dist - a.move_ref) > P.move_done || a.t_phase <= in.dt) {  // first step: the reference
        a.move_ref = dist;
        a.t_progress = a.t_phase;
      }
      const bool held_up = P.move_stall_time > 0.0 && a.t_phase - a.t_progress > P.move_stall_time;
      if (dist < P.move_done || a.t_phase > P.move_timeout || dist > a.move_best + P.move_diverge || held_up || latched_) {
        a.rejoin = true;
        a.phase = Phase::Track;
        a.best_err = std::numeric_limits<double>::infinity();
        a.stall = 0.0;
      }
      break;
    }
  }
}

bool NullspaceTaskIntervalController::armFar(int e, const ControllerParams& P) const noexcept {
  // A hand on its target whose arm the whole-body posture puts far from
  // where it is (move_carry_joint) is released for the move too: the posture
  // may lie on another branch of that arm's inverse kinematics, which its
  // task, holding the hand, cannot reach (measured on H1: the other arm stood
  // 2.3-2.4 rad from its found posture until the move timed out or was held
  // up, and the stalled hand ended 0.1-0.34 m off).
  if (!(P.move_carry_joint > 0.0)) return false;
  const VecX& q = core_.q();
  double far = 0.0;
  for (int i : search_.armJoints(e)) far = std::max(far, std::abs(q[i] - q_home_[i]));
  return far > P.move_carry_joint;
}

void NullspaceTaskIntervalController::superviseArms(const StepInput& in, const ControllerParams& P) noexcept {
  // Beyond the paper: reconfiguration of a stalled arm. The controller is
  // local; from the rest posture it can end in a constrained local minimum
  // (an arm against its joint limits, 5-35 mm short of a reachable target,
  // where no joint velocity reduces the error; see posture_search.hpp). When
  // an effector has made no progress for reconfigure_after seconds while
  // more than stall_settle from its target (and is not walking), a posture
  // search finds another IK branch that reaches the target with a clearance
  // above the yellow zone (walking waits meanwhile: it is for targets the
  // arm cannot reach). The arm then moves there in the nullspace: its task
  // is faded out for the move (so it does not hold the arm on the old
  // branch), the found posture becomes the arm's joint
  // centre outside avoidance, and avoidance (joint-centre shift, approach
  // guard, red-zone freeze) keeps acting throughout. The move ends at the
  // posture, after move_timeout, or once avoidance has pushed the body
  // move_diverge farther from the posture than it had come (a blocked move
  // would otherwise leave the hand released until the timeout). After the
  // move the target is taken up again from the new branch. At most
  // reconfigure_max_tries per target; a search that fails ends the attempts (the target is then held
  // with a bounded error, as before).
  // Switched off (reconfigure_after = 0): no search, no move, every task at
  // full weight, walking never held.
  if (!(P.reconfigure_after > 0.0)) {
    for (int e = 0; e < core_.numEffectors(); ++e) core_.setTaskScale(e, 1.0);
    core_.holdWalking(false);
    return;
  }
  const RobotDescription& robot = core_.robot();
  // After a walk the body stands elsewhere: a search that failed before it
  // judged the target from the old stance, so every tracking arm may search
  // again (search_after_walk = 0: the attempts stay used up; measured on
  // Fig. 7: the left hand, walked onto its target, is pulled 2.8 cm off by
  // the right arm reaching its own and stays there, short of the walking
  // threshold, when its one failed search came before the walk).
  const bool walking = core_.walking();
  if (was_walking_ && !walking && P.search_after_walk != 0.0)
    for (ArmState& a : arms_)
      if (a.phase == Phase::Track) {
        a.tries = 0;
        a.best_err = std::numeric_limits<double>::infinity();
        a.stall = 0.0;
      }
  was_walking_ = walking;
  bool hold_walk = false;
  for (int e = 0; e < core_.numEffectors(); ++e) {
    const auto se = static_cast<size_t>(e);
    ArmState& a = arms_[se];
    Target T;
    if (in.targets != nullptr && se < in.targets->size()) T = (*in.targets)[se];
    const bool act = T.active && T.x_W.allFinite();
    if (act != a.had_target || (act && T.x_W != a.target)) {  // a new target, or none: start afresh
      if (a.phase == Phase::Search) search_.cancel();
      const double pull = a.pull, ride = a.ride;  // a task faded out by a move fades back in
      const bool arm_only = a.arm_only;
      a = ArmState{};
      a.pull = pull;
      a.ride = ride;
      a.arm_only = arm_only;
      a.had_target = act;
      a.target = T.x_W;
      a.best_err = std::numeric_limits<double>::infinity();
      // The arm's centre returns to rest; so does the trunk's, unless another
      // arm holds a found posture for its present target (which includes it).
      for (int i : search_.armJoints(e)) q_home_[i] = robot.q_rest[i];
      bool trunk_held = false;
      for (size_t k = 0; k < arms_.size(); ++k) trunk_held = trunk_held || (k != se && arms_[k].tries > 0);
      if (!trunk_held)
        for (int i : search_.trunkJoints()) q_home_[i] = robot.q_rest[i];
    }
    if (!act) {
      core_.setTaskScale(e, 1.0);
      continue;
    }
    const Vec3 x = in.data->X_WL[static_cast<size_t>(robot.effector_links[se])].translation();
    const double err = (T.x_W - x).norm();
    advancePhase(e, err, in, P);
    const double blend = a.arm_only ? P.arm_move_blend : P.move_blend;
    a.pull = a.phase == Phase::Move ? std::min(1.0, a.pull + in.dt / blend) : std::max(0.0, a.pull - in.dt / blend);
    // A whole-body move sets every arm to a posture that reaches its target.
    // A hand held far from its target when the move starts is released for
    // the move as well: its task would hold its arm, and through it the
    // trunk, against the move (measured on PR2: a hand stalled 0.3 m off
    // kept the torso at its velocity limit and the move never left its
    // start). It is taken up again where the hand is once the move ends.
    // The found posture is checked against the robot's own body only, so in
    // a world with obstacles the other hands keep their targets.
    bool carried = false;
    for (size_t k = 0; k < arms_.size() && in.environment == nullptr; ++k)
      carried = carried || (k != se && arms_[k].phase == Phase::Move && !arms_[k].arm_only);
    if (a.phase != Phase::Track || !carried || !(P.move_carry_error > 0.0)) {
      if (a.rides) {
        a.rejoin = true;
        a.best_err = std::numeric_limits<double>::infinity();
        a.stall = 0.0;
      }
      a.rides = false;
    } else if (a.ride == 0.0 && !a.rides && (err > P.move_carry_error || armFar(e, P))) {
      a.rides = true;
    }
    a.ride = a.rides ? std::min(1.0, a.ride + in.dt / P.move_blend) : std::max(0.0, a.ride - in.dt / P.move_blend);
    const double release = std::max(a.pull, a.ride);
    // The target is released and taken up again through the weight of its
    // task rows, s = (1 - pull) exp(-6 pull): the damped J# then behaves as
    // if its damping grew like lambda / s, so the task fades out (and back
    // in) over about a quarter of move_blend instead of in one step (an
    // abrupt release hands the full nullspace term to the arm at once).
    // move_task_fade = 0: the task keeps its full weight during the move.
    core_.setTaskScale(e, P.move_task_fade != 0.0 ? (1.0 - release) * std::exp(-6.0 * release) : 1.0);
    if (a.phase != Phase::Track) hold_walk = true;
  }
  // Section IV: the robot walks when a hand cannot get close enough. While a
  // posture search or the move to its result is under way, the arm may still
  // get there, so walking waits; a failed search releases it.
  core_.holdWalking(hold_walk);
}

void NullspaceTaskIntervalController::prepareBraking(const StepInput& in, const VecX& qdot) noexcept {
  // Per joint, the signed displacement s_i if it were braked to rest from the
  // command qdot_i (the shaper's braking plan, command_shaper.hpp), and its
  // slope g_i = ds_i/dqdot_i (the acceleration (qdot_i - v_i)/dt moves with it).
  const CommandShaper& sh = *in.shaper;
  const double h = sh.dt();
  const auto disp = [&](int i, double v) {
    const double a = (v - sh.velocity()[i]) / h;
    const double A = sh.brakingShare() * sh.accelerationLimit()[i], J = sh.brakingShare() * sh.jerkLimit()[i];
    return v >= 0.0 ? CommandShaper::brakingDistance(v, a, A, J) : -CommandShaper::brakingDistance(-v, -a, A, J);
  };
  constexpr double dv = 1e-4;  // [rad/s] central difference
  for (int i = 0; i < core_.nq(); ++i) {
    brake_s_[i] = disp(i, qdot[i]);
    brake_g_[i] = (disp(i, qdot[i] + dv) - disp(i, qdot[i] - dv)) / (2.0 * dv);
  }
}

void NullspaceTaskIntervalController::limitBrakingReach(const StepInput& in, const ControllerParams& P,
                                                         VecX& qdot) noexcept {
  // Beyond the paper (braking_reach = 0: off). With bounded deceleration a
  // joint at speed v needs s(v) to come to rest (the shaper's braking plan),
  // and a link point r from the joint's origin moves up to r s meanwhile. The
  // guard sees a pair only once it is within the distance query's radius,
  // so a pair closing from beyond it must be stoppable within it: the
  // request is scaled so that every link's braking displacement, bounded by
  // sum_i r_i |s_i|, stays below braking_reach, and the loop raises the
  // radius to 2 braking_reach + d_stop (two links closing on each other then
  // stop above d_stop from where they are first seen). Without it a reconfiguration move pulling ten joints at
  // 2-3 rad/s carries a hand at over 2 m/s, which needs half a metre to stop.
  const CommandShaper& sh = *in.shaper;
  const KinematicModel& kin = *in.model;
  const collision::CollisionModel& cm = core_.robot().collision;
  const int nq = core_.nq();
  for (Eigen::Index k = 0; k < lever_.rows(); ++k) {
    const auto l = static_cast<size_t>(lever_link_[static_cast<size_t>(k)]);
    const collision::Primitive& c = cm.coarse[static_cast<size_t>(cm.coarse_of_link[l])];
    const Vec3 p0 = in.data->X_WL[l] * c.p0_L, p1 = in.data->X_WL[l] * c.p1_L;
    for (int i = 0; i < nq; ++i) {
      double r = 0.0;
      if (kin.supports[l][static_cast<size_t>(i)] != 0) {
        const auto iu = static_cast<size_t>(i);
        r = kin.joints[static_cast<size_t>(kin.joint_of_q[iu])].type == JointType::Prismatic
                ? 1.0
                : std::max((p0 - in.data->origin_W[iu]).norm(), (p1 - in.data->origin_W[iu]).norm()) + c.radius;
      }
      lever_(k, i) = r;
    }
  }
  const auto brake = [&](double scale) {
    for (int i = 0; i < nq; ++i) {
      const double A = sh.brakingShare() * sh.accelerationLimit()[i], J = sh.brakingShare() * sh.jerkLimit()[i];
      brake_s_[i] = CommandShaper::stopDistance(scale * std::abs(qdot[i]), A, J);
    }
  };
  // The largest scale in [0, 1] at which `within` holds; it fails at 1, and
  // the reach grows with the scale.
  const auto largestScale = [](const auto& within) {
    double lo = 0.0, hi = 1.0;  // within(lo), !within(hi)
    for (int it = 0; it < 30; ++it) {
      const double mid = 0.5 * (lo + hi);
      (within(mid) ? lo : hi) = mid;
    }
    return lo;
  };
  if (P.braking_clearance == 0.0 || in.environment != nullptr) {
    // Obstacles are seen only within their own radius: with an environment
    // every link keeps braking_reach.
    const auto within = [&](double scale) {
      brake(scale);
      if (lever_.rows() == 0) return true;
      lever_reach_.noalias() = lever_ * brake_s_;
      return lever_reach_.maxCoeff() <= P.braking_reach;
    };
    if (!within(1.0)) qdot *= largestScale(within);
    return;
  }
  // braking_clearance: the robot's own pairs, each by its coarse distance D.
  // A joint that moves both links of a pair (the torso for an arm against
  // the chest) does not change their distance, so a pair's braking
  // displacement sums only the joints that move one of its links. The pair
  // may brake over D - d_stop, the room it has, and never over less than
  // braking_reach allows it: 2 braking_reach when each link has joints of
  // its own, braking_reach when one link has none (from beyond the query
  // radius R = 2 braking_reach + d_stop both stop above d_stop, as before).
  // Inside R the bound is then that of braking_reach alone, whose pairs the
  // guard's braking rows take over; measured: a floor of 2 braking_reach
  // for a pair with one link fixed let an H1 elbow reach the head lidar at
  // 0.8 m/s from 0.11 m, where the guard was not yet on, and end at -23 mm.
  // Beyond R the room grows with D, so an arm swinging through free space
  // keeps its speed, and it falls continuously as a pair closes.
  const double d_stop = P.guard_stop_factor * P.red_zone;
  // The coarse distance of a pair with its links at the poses X_WL.
  const auto coarseDistance = [&cm](const BrakePair& bp, const std::vector<Pose>& X_WL) {
    const collision::Primitive& A = cm.coarse[static_cast<size_t>(bp.ca)];
    const collision::Primitive& B = cm.coarse[static_cast<size_t>(bp.cb)];
    const Pose& Xa = X_WL[static_cast<size_t>(bp.la)];
    const Pose& Xb = X_WL[static_cast<size_t>(bp.lb)];
    Vec3 pa, pb, n;
    return collision::capsuleDistance(Xa * A.p0_L, Xa * A.p1_L, A.radius, Xb * B.p0_L, Xb * B.p1_L, B.radius, pa, pb,
                                      n);
  };
  for (size_t p = 0; p < brake_pairs_.size(); ++p) {
    const BrakePair& bp = brake_pairs_[p];
    for (int i = 0; i < nq; ++i) {
      const signed char side = pair_side_(static_cast<Eigen::Index>(p), i);
      pair_lever_(static_cast<Eigen::Index>(p), i) = side == 0 ? 0.0 : lever_(side == 1 ? bp.ka : bp.kb, i);
    }
  }
  if (pair_lever_.rows() == 0) return;
  pair_levers_now_ = true;
  brake(1.0);
  pair_reach_.noalias() = pair_lever_ * brake_s_;
  // The reach grows with the scale, so only the pairs over their room at the
  // full request can bind: the scale is bisected on those. A pair within its
  // floor is never over its room, so its distance is not needed.
  over_.clear();
  for (Eigen::Index p = 0; p < pair_reach_.size(); ++p) {
    const BrakePair& bp = brake_pairs_[static_cast<size_t>(p)];
    const double floor = bp.both ? 2.0 * P.braking_reach : P.braking_reach;
    if (pair_reach_[p] <= floor) continue;
    const double D = coarseDistance(bp, in.data->X_WL);
    pair_room_[p] = std::max(D - d_stop, floor);
    pair_d_[p] = D;
    if (pair_reach_[p] > pair_room_[p]) over_.push_back(static_cast<int>(p));
  }
  if (over_.empty()) return;
  // braking_stop_check: a pair over its room may still brake safely when
  // it is moving apart or past. With D_b its coarse distance at q_b, where
  // braking every joint now would stop (each joint runs monotonically from
  // q to q_b), any configuration on the way lies, in the lever bound, t from
  // q and S - t from q_b (S = the pair's braking displacement), so its
  // distance is at least max(D - t, D_b - (S - t)) >= (D + D_b - S) / 2; the
  // pair stays above d_stop if S <= D + D_b - 2 d_stop.
  const VecX& q = *in.q;
  const bool stop_check = P.braking_stop_check != 0.0;
  const auto within = [&](double scale) {
    brake(scale);
    bool fk = false;
    for (int p : over_) {
      const double S = pair_lever_.row(p).dot(brake_s_);
      if (S <= pair_room_[p]) continue;
      if (!stop_check) return false;
      if (!fk) {
        for (int i = 0; i < nq; ++i) q_brake_[i] = q[i] + std::copysign(brake_s_[i], qdot[i]);
        forwardKinematics(kin, q_brake_, brake_data_);
        fk = true;
      }
      const double Db = coarseDistance(brake_pairs_[static_cast<size_t>(p)], brake_data_.X_WL);
      if (S > pair_d_[p] + Db - 2.0 * d_stop) return false;
    }
    return true;
  };
  qdot *= largestScale(within);
}

void NullspaceTaskIntervalController::guardApproach(const StepInput& in, const ControllerParams& P,
                                                    VecX& qdot) noexcept {
  // One row per fine-layer pair inside the warning zone (two arms can
  // approach the body at once, a forearm can close on several primitives at
  // once, and only one of them is the minimum pair), all solved together
  // with the joint box (approach_guard.hpp): the smallest W-weighted change
  // of qdot that meets every bound. The box is the one the final safety
  // stage enforces (velocity limits, and the position limits within dt), so
  // that stage cannot clip a guard correction away: a joint pinned at its
  // limit simply takes no share of the correction.
  //
  // With the jerk-limited stage (command_shaper.hpp) a joint cannot stop
  // within one step, so every guarded pair also gets a braking row (on
  // `guard_braking`): were every joint braked to rest after this command, the
  // pair would still end above d_stop,
  //   d + Jn^T qdot dt + sum_i Jn_i s_i(qdot_i) >= d_stop,
  // linearised about the shaped command (s_i, g_i of prepareBraking); both
  // links' joints enter through Jn, so the pair's relative closing must be
  // stoppable. Coarse pairs beyond the warning zone get no row: their
  // distance underestimates the fine one by the layers' difference, and rows
  // on it kept the arms centimetres away from the body (measured: 179 of 200
  // targets on the bundled set instead of 200).
  const double d_stop = P.guard_stop_factor * P.red_zone;
  const bool braking = in.shaper != nullptr && P.guard_braking != 0.0;
  if (braking) prepareBraking(in, qdot);
  guard_.clear();
  if (in.environment != nullptr) addObstacleRows(in, P, qdot, braking);
  // A coarse pair beyond the warning zone whose rows hold for every command
  // in the shaper's box gets none (guard_skip_slack): with |Jn_i| bounded by
  // the pair's lever r_i (limitBrakingReach), its damper row holds when
  // sum_i r_i max|qdot_i| <= (d - d_stop) / tau_brake, and its braking row
  // when sum_i r_i (max|qdot_i| dt + |s_i| + |g_i| (hi_i - lo_i)) <= d - d_stop
  // (the linearised braking displacement over the box). Such rows cannot bind,
  // so the solution is the same without them and their Jacobians.
  const bool skip_slack = braking && pair_levers_now_ && P.guard_skip_slack != 0.0;
  if (skip_slack)
    for (int i = 0; i < core_.nq(); ++i) {
      const double lo = in.shaper->lower()[i], hi = in.shaper->upper()[i];
      guard_speed_[i] = std::max(std::abs(lo), std::abs(hi));
      guard_move_[i] = guard_speed_[i] * in.dt + std::abs(brake_s_[i]) + std::abs(brake_g_[i]) * (hi - lo);
    }
  const auto nl = static_cast<size_t>(core_.robot().collision.numLinks());
  for (const collision::PairDistance& e : in.report->entries) {
    const bool fine = e.layer == collision::Layer::Fine && e.distance < P.warning_zone;
    const bool far = braking && e.layer == collision::Layer::Coarse && !(e.distance < P.warning_zone);
    if (!fine && !far) continue;
    if (far && skip_slack) {
      const int bp = brake_pair_of_[static_cast<size_t>(e.link_a) * nl + static_cast<size_t>(e.link_b)];
      if (bp >= 0) {
        const double slack = e.distance - d_stop;
        const auto row = pair_lever_.row(bp);
        const bool damper_holds = P.guard_far_damper == 0.0 || row.dot(guard_speed_) * P.guard_brake_time < slack;
        if (damper_holds && row.dot(guard_move_) < slack) {
          ++guard_skipped_;
          continue;
        }
      }
    }
    pointJacobian(*in.model, *in.data, e.link_b, e.p_b_W, Jb_);
    pointJacobian(*in.model, *in.data, e.link_a, e.p_a_W, Ja_);
    Jb_ -= Ja_;                                         // Jp of this pair (eq. 7)
    Jn_.noalias() = Jb_.transpose() * e.normal_W;       // (n^T Jp)^T: d' = Jn^T qdot
    for (int i : core_.robot().locked_q) Jn_[i] = 0.0;  // locked joints hold
    // Beyond the warning zone a coarse pair (with the jerk-limited stage)
    // gets the damper row as well (guard_far_damper): the fine pair's row
    // would otherwise come on at the warning zone, asking a pair closing
    // faster than (warning_zone - d_stop) / tau_brake (0.63 m/s) to slow
    // down within one step, which the jerk-limited command cannot; the
    // infeasible rows then pull each other off, the braking rows with them
    // (measured on Baxter at a task speed of 1 m/s: fingers closing on the
    // torso at 0.93 m/s when their fine pair entered at 96 mm, and an elbow
    // braking 7.9 mm from the head ended at 4.9 mm). Bounded by the coarse
    // distance, the row lets a pair close no faster than 0.63 m/s at the
    // warning zone and so hands it over to the fine row continuously (the
    // fine distance is never smaller). It binds only on fast approaches.
    if (fine || (far && P.guard_far_damper != 0.0))
      guard_.addRow(Jn_, -(e.distance - d_stop) / P.guard_brake_time);  // d' >= -(d - d_stop) / tau_brake
    if (braking) {
      double rhs = d_stop - e.distance;
      for (int i = 0; i < core_.nq(); ++i) {
        rhs -= Jn_[i] * (brake_s_[i] - brake_g_[i] * qdot[i]);
        Jn_[i] *= in.dt + brake_g_[i];
      }
      guard_.addRow(Jn_, rhs);
    }
  }
  if (guard_.rows() == 0) return;
  const VecX& q = core_.q();
  const KinematicModel& kin = *in.model;
  for (int i = 0; i < core_.nq(); ++i) {
    if (in.shaper != nullptr) {  // the box of the jerk-limited stage
      guard_lo_[i] = in.shaper->lower()[i];
      guard_hi_[i] = in.shaper->upper()[i];
      continue;
    }
    double lo = -kin.qdot_max[i], hi = kin.qdot_max[i];
    if (in.dt > 0.0) {
      lo = std::max(lo, (kin.q_lower[i] - q[i]) / in.dt);
      hi = std::min(hi, (kin.q_upper[i] - q[i]) / in.dt);
    }
    if (lo > hi) hi = lo;  // q outside its limits: the final stage's clamp gives lo as well
    guard_lo_[i] = lo;
    guard_hi_[i] = hi;
  }
  for (int i : core_.robot().locked_q) guard_lo_[i] = guard_hi_[i] = qdot[i];
  guard_.solve(core_.w(), guard_lo_, guard_hi_, qdot, static_cast<int>(P.guard_sweeps));
}

namespace {
/// Velocity of obstacle `i` in the step's input (zero when none is given).
Vec3 obstacleVelocity(const StepInput& in, int i) noexcept {
  const std::vector<Vec3>* vel = in.obstacle_velocity;
  if (vel == nullptr || i < 0 || static_cast<std::size_t>(i) >= vel->size()) return Vec3::Zero();
  return (*vel)[static_cast<std::size_t>(i)];
}
}  // namespace

void NullspaceTaskIntervalController::computeObstaclePair(const StepInput& in, const ControllerParams& P) noexcept {
  const collision::EnvironmentReport* env = in.environment;
  obstacle_.valid = env != nullptr && env->has_min && std::isfinite(env->min.distance) && env->min.link >= 0;
  if (!obstacle_.valid) {
    obstacle_.link = obstacle_.group = obstacle_.obstacle = -1;
    obstacle_.d = 0.0;
    return;
  }
  const collision::ObstacleDistance& m = env->min;
  obstacle_.link = m.link;
  obstacle_.group = m.group;
  obstacle_.obstacle = m.obstacle;
  obstacle_.d = m.distance;
  // Beyond the paper (obstacle_escape = 0: the paper's direction, n): the
  // virtual force on an approaching object's pair acts along n less the part
  // of n along the object's path, u = v / |v|, by the fraction
  // obstacle_escape. Pushed along n alone, a point in the object's path flees
  // in the object's direction of travel and keeps ahead of it (measured: an
  // upper arm chased for a second at the object's 0.37 m/s until a second
  // object pinned it); turned off the path, it steps out of the way.
  obstacle_.push = m.normal_W;
  if (P.obstacle_escape > 0.0) {
    const Vec3 v = obstacleVelocity(in, m.obstacle);
    const double speed = v.norm();
    if (speed > 1e-9) {
      const Vec3 u = v / speed;
      const double c = m.normal_W.dot(u);  // < 0: the object comes towards the robot point
      if (c < 0.0) {
        const Vec3 p = m.normal_W - std::min(P.obstacle_escape, 1.0) * c * u;
        if (p.norm() > 1e-6) obstacle_.push = p.normalized();
      }
    }
  }
  // Eq. (7) for a robot-obstacle pair: p runs from the robot point to the
  // obstacle point, and only the robot point depends on q.
  pointJacobian(*in.model, *in.data, m.link, m.p_robot_W, obstacle_.Jp);
  obstacle_.Jp *= -1.0;
}

void NullspaceTaskIntervalController::addObstacleRows(const StepInput& in, const ControllerParams& P, const VecX& qdot,
                                                      bool braking) noexcept {
  // One row per robot link and obstacle group inside the obstacle warning
  // zone (fine layer). The distance rate is the relative closing speed,
  //   d' = n^T (v_obstacle - J_robot qdot) >= -(d - d_stop) / tau_brake,
  // so an obstacle that approaches by itself asks the robot to give way at
  // the difference, and one that moves away lets it come closer.
  const double d_stop = P.guard_stop_factor * P.obstacle_red_zone;
  for (const collision::ObstacleDistance& e : in.environment->entries) {
    if (e.layer != collision::Layer::Fine || !(e.distance < P.obstacle_warning_zone) || e.link < 0) continue;
    pointJacobian(*in.model, *in.data, e.link, e.p_robot_W, Ja_);
    Jn_.noalias() = -(Ja_.transpose() * e.normal_W);  // d' = Jn^T qdot + n^T v_obstacle
    for (int i : core_.robot().locked_q) Jn_[i] = 0.0;
    const double nv = e.normal_W.dot(obstacleVelocity(in, e.obstacle));
    guard_.addRow(Jn_, -(e.distance - d_stop) / P.guard_brake_time - nv);
    if (braking) {
      // Braking row: the obstacle's own motion over the step enters the
      // distance; the robot's braking displacement as for self pairs.
      double rhs = d_stop - e.distance - nv * in.dt;
      for (int i = 0; i < core_.nq(); ++i) {
        rhs -= Jn_[i] * (brake_s_[i] - brake_g_[i] * qdot[i]);
        Jn_[i] *= in.dt + brake_g_[i];
      }
      guard_.addRow(Jn_, rhs);
    }
  }
}

void NullspaceTaskIntervalController::shiftJointCentre(const StepInput& in, const ControllerParams& P,
                                                       bool avoid_self, const Vec3& dx_virtual, bool avoid_obstacle,
                                                       const Vec3& dx_obstacle) noexcept {
  const RobotDescription& robot = core_.robot();
  const bool avoid = avoid_self || avoid_obstacle;
  // Eqs. (7)-(9): dq = C^-1 Jp^T k dx.
  if (avoid_self) {
    jointCentreShift(pair_, dx_virtual, P.k, P.compliance, dq_);
    for (int i : robot.walking_q) dq_[i] = 0.0;
  } else {
    dq_.setZero();
  }
  // The closest robot-obstacle pair adds its own shift, eq. (9) with the
  // Jacobian of the robot point alone (Jp = -J_robot).
  if (avoid_obstacle) {
    dq_obstacle_.noalias() = obstacle_.Jp.transpose() * dx_obstacle;
    dq_obstacle_ *= P.k / P.compliance;
    for (int i : robot.walking_q) dq_obstacle_[i] = 0.0;
    dq_ += dq_obstacle_;
  }

  // Joint centre. Eq. (8) defines dq as the deviation between the actual joint
  // vector and the joint centre, so while avoidance acts (inside the yellow
  // zone) the centre target is q + dq: the nullspace criterion (eqs. 3-4)
  // then pulls with W dq along Jp^T dx, away from the closest pair, for as
  // long as the pair stays inside the yellow zone.
  //
  // Reading of "returns to the rest centre afterwards": a hard switch back to
  // q_rest at d = d_yz pulls the posture straight back into the zone (the
  // rest posture is what brought it there), so the arm chatters on the border
  // and the target is never reached exactly. We add a hold band of
  // hold_band * d_yz above the yellow zone: inside it the centre follows the
  // posture (no pull in either direction: the self-motion stops), and only
  // beyond it does the centre return to the rest posture. At rest the pair
  // then sits outside the yellow zone, dq = 0, the task interval is zero and
  // the hand is exactly at its target (the paper's "targets outside the
  // yellow zone are reached exactly"). The centre follows its target through
  // a low-pass (tau_centre), so switching never makes the nullspace term jump.
  // (Keeping the centre's last value in the band instead would keep, for a
  // pair entering from outside, the rest posture's pull, which drives the
  // self-motion into the yellow zone with the hands on their targets, where
  // the interval lets them creep off.)
  const VecX& q = core_.q();
  const double ac = lowPassGain(in.dt, P.tau_centre);
  // hold_band = 0 switches the band off: the centre returns to rest right at
  // the yellow border, as the paper reads.
  const bool hold = P.hold_band > 0.0 && !avoid &&
                    ((pair_.valid && pair_.d < P.yellow_zone * (1.0 + P.hold_band)) ||
                     (obstacle_.valid && obstacle_.d < P.obstacle_yellow_zone * (1.0 + P.hold_band)));
  // Outside the yellow zone the centre target is q_home (q_rest unless
  // reconfigured), or q in the hold band; a reconfiguring arm's joints follow
  // their found posture (q_home) in the band too: the band is there for the
  // rest posture. One target per joint, one low-pass.
  centre_target_ = q_home_;
  if (hold) {
    for (int i = 0; i < core_.nq(); ++i) centre_target_[i] = q[i];
    for (int e = 0; e < core_.numEffectors(); ++e)
      if (arms_[static_cast<size_t>(e)].phase == Phase::Move)
        for (int i : movedJoints(e)) centre_target_[i] = q_home_[i];
  }
  for (int i = 0; i < core_.nq(); ++i) {
    if (avoid) centre_target_[i] = q[i] + dq_[i];  // eq. (8)
    q_centre_[i] = lowPass(q_centre_[i], centre_target_[i], ac);
  }
  for (int i : robot.walking_q) q_centre_[i] = q[i];
  core_.setCentringXi(q_centre_);  // eqs. (3)-(4)
  // A reconfiguring arm (superviseArms) is pulled towards the found posture
  // faster than the centring gain would: the pull (blended in and out over
  // move_blend, capped per joint) adds to the criterion's gradient, which
  // inside the yellow zone carries the avoidance shift (eq. 9); the approach
  // guard below bounds how fast any pair may close (measured: slowing the
  // pull near the body as well cost reach and bought no clearance).
  for (int e = 0; e < core_.numEffectors(); ++e) {
    const ArmState& a = arms_[static_cast<size_t>(e)];
    if (!(a.pull > 0.0)) continue;
    const auto speed = [&](int i) {
      const double off = std::abs(q[i] - q_home_[i]);
      double v = P.move_gain * off;
      if (in.shaper != nullptr && P.move_brake_gain > 0.0) {
        const double A = in.shaper->brakingShare() * in.shaper->accelerationLimit()[i], c = A / P.move_brake_gain;
        v = std::sqrt(2.0 * A * off + c * c) - c;
      }
      return std::min(v, P.move_speed);
    };
    // move_sync: every moved joint at the same fraction of its offset per
    // second, the smallest any joint allows, so the arm runs the straight
    // path to the found posture that the search checked for clearance.
    double rate = std::numeric_limits<double>::infinity();
    if (in.shaper != nullptr && P.move_sync != 0.0)
      for (int i : movedJoints(e)) {
        const double off = std::abs(q[i] - q_home_[i]);
        if (off > P.move_done) rate = std::min(rate, speed(i) / off);
      }
    for (int i : movedJoints(e)) {
      const double off = q[i] - q_home_[i];
      const double v = std::isfinite(rate) ? std::min(speed(i), rate * std::abs(off)) : speed(i);
      core_.xi()[i] += a.pull * std::copysign(v, -off);
    }
  }
}

void NullspaceTaskIntervalController::updateTaskIntervals(const StepInput& in, const ControllerParams& P,
                                                          bool avoid) noexcept {
  // Eq. (10): delta x_disp = alpha dH/dx = alpha dH/dq dq/dx. Only the
  // avoidance part of the criterion enters (dH_avoid/dq^T = W (q - (q + dq))
  // = -W dq), so the interval is exactly zero without avoidance: the
  // rest-posture pull is the ordinary nullspace criterion and must not widen
  // the target.
  //
  // Two readings, argued here and in the README:
  // 1. dq/dx. Mapping the gradient with (J#)^T gives (J W^-1 J^T + lambda^2)^-1
  //    J dq, whose inverse grows like 1/lambda^2 near a singularity
  //    (measured: half-widths of about 1 m on ASIMO). We map the joint
  //    displacement forward instead, J dq: the task-space motion of the
  //    effector if the joints followed the centre shift. The two maps differ
  //    by a positive definite matrix, so they point the same way (within 90
  //    degrees), and J dq stays bounded everywhere.
  // 2. "alpha is a convergence step width": delta x_disp is a step of an
  //    iteration, so the displacement accumulates, x_disp += alpha dt J dq,
  //    while avoidance acts (alpha in 1/s). A displacement proportional to
  //    the penetration of the yellow zone would need an ever larger gain to
  //    hold a hand whose target lies deep inside the body; the accumulated
  //    one keeps growing until the pair is back at the yellow border, however
  //    deep the target. Outside the yellow zone it decays with tau_interval,
  //    so the hand goes on to the target (Fig. 6 after t2).
  xdisp_all_.noalias() = core_.J() * dq_;
  const double ai = lowPassGain(in.dt, P.tau_interval);
  for (int e = 0; e < core_.numEffectors(); ++e) {
    const auto se = static_cast<size_t>(e);
    if (!core_.active(e)) {
      x_disp_[se].setZero();
      x_acc_[se].setZero();
      hw_[se].setZero();
      continue;
    }
    const Vec3 step = xdisp_all_.segment<3>(3 * e);
    // An arm that rejoins its target after a reconfiguration starts from a
    // displacement that puts the reference where the hand is; it decays with
    // tau_interval like any other, so the hand goes on to the target smoothly.
    ArmState& arm = arms_[se];
    if (arm.rejoin) {
      x_acc_[se] = core_.x(e) - core_.xTask(e);
      arm.rejoin = false;
    }
    if (avoid) {
      x_acc_[se] += (P.interval_rate * P.alpha * in.dt) * step;
    } else {
      x_acc_[se] *= 1.0 - ai;
    }
    x_disp_[se] = P.alpha * step + x_acc_[se];
    // Half-widths of the box (Figs. 2-3) from |x_disp| per axis. They open
    // at once with a growing displacement (a hand entering the yellow zone
    // fast must be caught before the red zone) and shrink back with the
    // low-pass tau_interval once avoidance stops (section IV; Fig. 6 bottom:
    // the interval appears at t1 and decays after t2).
    for (int k = 0; k < 3; ++k)
      hw_[se][k] = std::max(std::abs(x_disp_[se][k]), lowPass(hw_[se][k], std::abs(x_disp_[se][k]), ai));
    // Reference: "the actual target position is changed from x_task to
    // x_task + x_disp", clipped to the interval around the target. Inside the
    // box the hand follows the avoidance displacement instead of fighting it.
    const Vec3 lo = core_.xTask(e) - hw_[se];
    const Vec3 hi = core_.xTask(e) + hw_[se];
    core_.xRef(e) = (core_.xTask(e) + x_disp_[se]).cwiseMax(lo).cwiseMin(hi);
  }
}

int NullspaceTaskIntervalController::commandSafety(const StepInput& in, const ControllerParams& P, Zone zone,
                                                   Zone obstacle_zone, VecX& qdot) noexcept {
  const RobotDescription& robot = core_.robot();
  const VecX& q = core_.q();
  guard_.clear();  // no rows in a step without the guard (Diagnostics::guard_rows)
  guard_skipped_ = 0;
  // Beyond the paper: an approach-speed guard (a velocity damper in the sense
  // of Faverjon and Tournassoud) on the closest pair inside the yellow zone.
  // The joint centre and the task interval act through filters and the
  // nullspace, so a hand that enters the yellow zone at full task speed
  // can cross the 47 mm between yellow and red before they take hold
  // (measured on the random test set: 5 to 10 red-zone entries out of 100).
  // The guard only bounds how fast the distance may shrink,
  //   d' = n^T Jp qdot >= -(d - d_stop) / tau_brake,
  // so the distance can approach d_stop (above the red zone) no faster than
  // exponentially and never crosses it; when the bound is violated it adds
  // the smallest W-weighted correction along Jn = n^T Jp. It never acts on a
  // pair that is separating, so retreating motions keep their full speed.
  // It acts from the warning zone on, where the fine model is in use.
  //
  // The guard acts on the qdot that the velocity limits leave: the
  // prioritised stage (which gives up nullspace share first) runs before it,
  // because shrinking the nullspace share after the guard can undo the
  // guard's correction (measured: a reconfiguration move whose pull the
  // guard had cancelled was half removed again, and the arm reached the red
  // zone). After the guard only the plain stage runs: a uniform scaling
  // s <= 1 keeps d' >= s rate_min >= rate_min, since rate_min < 0.
  // Red zone: freeze arm and upper-body motion, emergency stop for the episode.
  if (zone == Zone::Red) latched_ = true;
  // An obstacle pair in its red zone stops the robot in the same way.
  if (obstacle_zone == Zone::Red && !latched_) latched_ = obstacle_stop_ = true;
  const bool guard_obstacle = obstacle_.valid && obstacle_.d < P.obstacle_warning_zone;
  int bad = 0;
  // prioritized_safety = 0: no prioritised stage (the plain one below runs
  // anyway); approach_guard = 0: no guard.
  if (!latched_ && P.prioritized_safety != 0.0)
    bad += applyJointSafetyPrioritized(robot.kin, q, in.dt, core_.nullPart(), qdot);
  holdLockedJoints(robot, qdot);
  if (in.shaper != nullptr) {
    // Jerk-limited output stage: the latched upper body is commanded to rest
    // (a braking stop at the largest allowed deceleration, not a freeze),
    // the command is shaped, and the guard then solves inside the shaper's
    // box, so its correction keeps the acceleration and jerk limits and the
    // braking room to the position limits. A latched stop is not corrected:
    // the upper body comes to rest and stays there.
    if (latched_) freezeUpperBody(robot, qdot);
    pair_levers_now_ = false;
    if (!latched_ && P.braking_reach > 0.0) limitBrakingReach(in, P, qdot);
    bad += finishCommand(in, q, qdot);
    if (!latched_ && P.approach_guard != 0.0 && ((pair_.valid && pair_.d < P.warning_zone) || guard_obstacle))
      guardApproach(in, P, qdot);
    in.shaper->clip(qdot);
    return bad;
  }
  if (P.approach_guard != 0.0 && ((pair_.valid && pair_.d < P.warning_zone) || guard_obstacle))
    guardApproach(in, P, qdot);
  // Frozen joints must stay frozen: the prioritised stage would put their
  // nullspace share back, so a latched emergency stop uses the plain one.
  if (latched_) freezeUpperBody(robot, qdot);
  bad += applyJointSafety(robot.kin, q, in.dt, qdot);
  return bad;
}

void NullspaceTaskIntervalController::step(const StepInput& in, VecX& qdot, Diagnostics& diag) noexcept {
  const ControllerParams& P = core_.params();
  superviseArms(in, P);
  core_.begin(in);
  pair_.compute(in);
  const Zone zone = pair_.valid ? classifyZone(pair_.d, P) : Zone::Free;
  const bool avoid = zone == Zone::Yellow || zone == Zone::Red;
  // Robot-obstacle pairs: their own zones (docs/method.md, "Obstacles").
  computeObstaclePair(in, P);
  Zone obstacle_zone = Zone::Free;
  if (obstacle_.valid) {
    const double d = obstacle_.d;
    obstacle_zone = d < P.obstacle_red_zone      ? Zone::Red
                    : d < P.obstacle_yellow_zone ? Zone::Yellow
                    : d < P.obstacle_warning_zone ? Zone::Warning
                                                  : Zone::Free;
  }
  const bool avoid_obstacle = obstacle_zone == Zone::Yellow || obstacle_zone == Zone::Red;
  const Vec3 dx_obstacle =
      avoid_obstacle ? Vec3((P.obstacle_yellow_zone - obstacle_.d) * obstacle_.push) : Vec3(Vec3::Zero());
  if (in.environment != nullptr) {
    // Guard rows: the robot's own pairs and every (link, group) of the report.
    const int need = self_rows_ + 2 * static_cast<int>(in.environment->entries.capacity());
    if (guard_.capacity() < need) guard_.reserve(core_.nq(), need);  // once per world size
  }

  // Eqs. (5)-(6): virtual displacement and force along the closest-point vector.
  const Vec3 dx_virtual = virtualDisplacement(pair_, P.yellow_zone);
  const Vec3 f_virtual = P.k * dx_virtual;
  shiftJointCentre(in, P, avoid, dx_virtual, avoid_obstacle, dx_obstacle);  // eqs. (7)-(9), centre of eqs. (3)-(4)
  updateTaskIntervals(in, P, avoid || avoid_obstacle);                       // eq. (10)

  core_.solve(qdot);  // eq. (1)
  const int bad = commandSafety(in, P, zone, obstacle_zone, qdot);  // the output stage, with the approach guard

  fillDiagnostics(core_, pair_, zone, q_centre_, diag);
  diag.f_virtual = f_virtual;
  for (int e = 0; e < core_.numEffectors(); ++e) {
    const auto se = static_cast<size_t>(e);
    diag.interval_lo[se] = core_.xTask(e) - hw_[se];
    diag.interval_hi[se] = core_.xTask(e) + hw_[se];
  }
  diag.emergency_stop = latched_;
  diag.obstacle_zone = obstacle_zone;
  diag.has_obstacle = obstacle_.valid;
  diag.obstacle_link = obstacle_.link;
  diag.obstacle_group = obstacle_.group;
  diag.obstacle_distance = obstacle_.valid ? obstacle_.d : 0.0;
  diag.obstacle_stop = obstacle_stop_;
  diag.nan_replaced = bad;
  diag.guard_rows = guard_.rows();
  diag.guard_pairs_skipped = guard_skipped_;
}

}  // namespace sca::control
