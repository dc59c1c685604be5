// Posture search for a stalled effector: seeded, weighted damped
// least-squares IK over the upper body (see posture_search.hpp).
#include <sca/control/posture_search.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace sca::control {

namespace {
constexpr std::uint64_t kSeed = 0x5ca5eed2007ULL;
// The near seeds draw from a stream of their own, so that the random seeds
// after them are the same with and without them.
constexpr std::uint64_t kNearStream = 0x6e656172ULL;
constexpr double kPi = 3.141592653589793;
// The tunable constants (DLS damping, step cap, seed margin, the clearance
// check's bands, the tolerance and the iteration budget) are ControllerParams
// fields search_* (controller.hpp).
}  // namespace

PostureSearch::PostureSearch(const RobotDescription& robot, const ControllerParams& params)
    : robot_(robot),
      data_(robot.kin),
      tolerance_(params.search_tolerance),
      max_seeds_(static_cast<int>(params.search_max_seeds)),
      near_seeds_(static_cast<int>(params.search_near_seeds)),
      max_iterations_(static_cast<int>(params.search_max_iterations)),
      lambda_(params.search_lambda),
      max_step_(params.search_max_step),
      seed_margin_(params.search_seed_margin),
      near_radius_(params.search_near_radius),
      check_below_(params.search_check_below),
      settle_band_(params.search_settle_band),
      clearance_margin_(params.search_clearance_margin),
      path_step_(params.search_path_step),
      path_penetration_(params.search_path_penetration),
      polish_(params.search_polish),
      min_move_(params.search_min_move),
      max_move_time_(params.search_max_move_time),
      move_speed_(params.move_speed),
      seed_wrists_(params.search_seed_wrists != 0.0),
      clearance_first_(params.search_clearance_first != 0.0),
      search_reach_check_(params.search_reach_check != 0.0) {
  const KinematicModel& kin = robot.kin;
  J_.setZero(3, kin.nq);
  // A joint whose axis passes through the effector point (ASIMO's wrist yaw)
  // cannot move it: seeding it would only spin the hand. Judged at the rest
  // posture and at the middle of every range.
  VecX q_mid = robot.q_rest;
  for (int i = 0; i < kin.nq; ++i)
    if (std::isfinite(kin.q_lower[i]) && std::isfinite(kin.q_upper[i]))
      q_mid[i] = 0.5 * (kin.q_lower[i] + kin.q_upper[i]);
  auto movesPoint = [&](int i, size_t e) {
    const int link = robot.effector_links[e];
    const VecX* postures[2] = {&robot.q_rest, &q_mid};
    for (const VecX* qp : postures) {
      forwardKinematics(kin, *qp, data_);
      pointJacobian(kin, data_, link, data_.X_WL[static_cast<size_t>(link)].translation(), J_);
      if (J_.col(i).norm() > 1e-9) return true;
    }
    return false;
  };
  // A wrist that turns geometry: some capsule end of a link it carries lies
  // off its axis (ASIMO's hand capsules lie on the wrist yaw axis, and
  // turning it changes nothing a distance sees).
  const collision::CollisionModel& cm = robot.collision;
  auto turnsGeometry = [&](int i) {
    const VecX* postures[2] = {&robot.q_rest, &q_mid};
    for (const VecX* qp : postures) {
      forwardKinematics(kin, *qp, data_);
      for (int l = 0; l < cm.numLinks() && static_cast<size_t>(l) < kin.link_names.size(); ++l) {
        if (!kin.moves(i, l)) continue;
        const auto lu = static_cast<size_t>(l);
        const auto ends = [&](const collision::Primitive& p) {
          for (const Vec3& e_L : {p.p0_L, p.p1_L}) {
            pointJacobian(kin, data_, l, data_.X_WL[lu] * e_L, J_);
            if (J_.col(i).norm() > 1e-9) return true;
          }
          return false;
        };
        if (cm.coarse_of_link[lu] >= 0 && ends(cm.coarse[static_cast<size_t>(cm.coarse_of_link[lu])])) return true;
        for (int f = cm.fine_range_of_link[lu].first; f < cm.fine_range_of_link[lu].second; ++f)
          if (ends(cm.fine[static_cast<size_t>(f)])) return true;
      }
    }
    return false;
  };
  const size_t ne = robot.effector_links.size();
  const auto has = [](const std::vector<int>& v, int i) { return std::find(v.begin(), v.end(), i) != v.end(); };
  arm_.resize(ne);
  seeded_wrist_.resize(ne);
  for (size_t e = 0; e < ne; ++e)
    for (int i = 0; i < kin.nq; ++i)
      if (isArmJoint(robot, i) && kin.moves(i, robot.effector_links[e])) {
        if (movesPoint(i, e)) {
          arm_[e].push_back(i);
        } else {
          wrist_.push_back(i);
          if (turnsGeometry(i)) seeded_wrist_[e].push_back(i);
        }
      }
  // The search moves the whole upper body: the trunk (joints that move
  // several effectors) and every arm, so that the posture it finds is one the
  // body can hold with all targets at once (an arm-only search assumes the
  // trunk somewhere it may not be: measured on the 2007 set, the trunk stood
  // 0.2-0.8 rad from the assumed posture after the move, the hand 5-24 cm off).
  for (int i = 0; i < kin.nq; ++i) {
    if (has(robot.walking_q, i) || has(robot.locked_q, i)) continue;
    int count = 0;
    for (int link : robot.effector_links) count += kin.moves(i, link) ? 1 : 0;
    if (count >= 2) trunk_.push_back(i);
    if (count == 0) free_.push_back(i);  // moves no effector (the head): it settles at its centre
  }
  for (int i = 0; i < kin.nq; ++i) {
    bool in_arm = false;
    for (const auto& a : arm_) in_arm = in_arm || has(a, i);
    // The wrists (arm joints that turn the hand about its point) are in the
    // body too: no task moves them, but the clearance step does, since the
    // hand's geometry turns with them (measured on iCub: with the wrists
    // held, every seed of a search ended with the target reached and the
    // hand 3-4 cm from the thigh, the search failed and the hand stayed
    // 7 cm off; 1,000 targets, seed 2007: 1,979 -> 1,986 of 2,000 reached).
    if (in_arm || has(trunk_, i) || has(wrist_, i)) body_.push_back(i);
  }
  // A bound on each effector's reach, for targets no posture can reach
  // (beyond the paper; they would only hold walking while every seed fails).
  // Along the path from the first joint the search moves to the effector,
  // the distance between consecutive joint origins is constant (a revolute
  // joint turns the next origin about an axis through its own; a prismatic
  // one shifts it by at most its travel from rest), so by the triangle
  // inequality the effector stays within their sum of that first origin,
  // which only the joints above it (walking) move.
  reach_joint_.assign(ne, -1);
  reach_.assign(ne, std::numeric_limits<double>::infinity());
  forwardKinematics(kin, robot.q_rest, data_);
  const auto origin = [&](int j) {
    const Joint& J = kin.joints[static_cast<size_t>(j)];
    return Vec3(data_.X_WL[static_cast<size_t>(J.parent_link)] * J.X_PJ.translation());
  };
  for (size_t e = 0; e < ne; ++e) {
    std::vector<int> path;  // moving joints, root first
    for (int l = robot.effector_links[e]; l >= 0 && kin.parent_joint[static_cast<size_t>(l)] >= 0;
         l = kin.parent_link[static_cast<size_t>(l)]) {
      const int j = kin.parent_joint[static_cast<size_t>(l)];
      if (kin.joints[static_cast<size_t>(j)].type != JointType::Fixed) path.insert(path.begin(), j);
    }
    size_t first = path.size();
    for (size_t k = 0; k < path.size() && first == path.size(); ++k) {
      const Joint& J = kin.joints[static_cast<size_t>(path[k])];
      const int i = J.q_index >= 0 ? J.q_index : J.mimic_q;
      if (i >= 0 && has(body_, i)) first = k;
    }
    if (first == path.size()) continue;
    double bound = 0.0;
    for (size_t k = first; k < path.size(); ++k) {
      const Vec3 next = k + 1 < path.size() ? origin(path[k + 1])
                                            : Vec3(data_.X_WL[static_cast<size_t>(robot.effector_links[e])].translation());
      bound += (next - origin(path[k])).norm();
      const Joint& J = kin.joints[static_cast<size_t>(path[k])];
      if (J.type != JointType::Prismatic) continue;
      const int i = J.q_index >= 0 ? J.q_index : J.mimic_q;
      const double m = J.q_index >= 0 ? 1.0 : std::abs(J.mimic_multiplier);
      bound += m * std::max(kin.q_upper[i] - robot.q_rest[i], robot.q_rest[i] - kin.q_lower[i]);
    }
    reach_joint_[e] = path[first];
    reach_[e] = bound;
  }
  moved_.assign(kin.link_names.size(), 0);
  for (size_t l = 0; l < kin.link_names.size(); ++l)
    for (int i : body_)
      if (kin.moves(i, static_cast<int>(l))) moved_[l] = 1;
  const auto rows = static_cast<Eigen::Index>(3 * ne);
  const auto nb = static_cast<Eigen::Index>(body_.size());
  active_.assign(ne, 0);
  x_target_.assign(ne, Vec3::Zero());
  q_start_.setZero(kin.nq);
  q_s_ = q_found_ = q_path_ = q_start_;
  Jtmp_.setZero(3, kin.nq);
  Js_.setZero(rows, nb);
  A_.setZero(rows, rows);
  // Sized once by a first factorisation (copy-assigning a size-constructed
  // LDLT reads its uninitialised status: UBSan reports it).
  A_.setIdentity(rows, rows);
  ldlt_.compute(A_);
  err_.setZero(rows);
  w_ = err_;
  dq_.setZero(nb);
  jn_ = v_ = dq_;
  w_isqrt_.setZero(nb);
  mask_.setOnes(nb);
  for (Eigen::Index c = 0; c < nb; ++c) {
    const double w = robot.w_diag.size() == kin.nq ? robot.w_diag[body_[static_cast<size_t>(c)]] : 1.0;
    // Slow joints as the controller's J# weighs them (velocity_weight_ref):
    // the move to a found posture takes as long as its slowest joint needs,
    // and the nullspace share of qdot is scaled as a whole to the velocity
    // limits, so a slow joint asked to move far slows every other joint of
    // the move with it (measured on PR2, torso lift 0.013 m/s: moves asking
    // the torso for 7 cm ran into move_timeout 0.5 rad short; 1,000 targets,
    // seed 1: 1,516 -> 1,898 of 2,000 reached; the other shared robots, whose
    // joints are all above 1 rad/s, unchanged).
    w_isqrt_[c] = velocityShare(params, kin.qdot_max[body_[static_cast<size_t>(c)]]) / std::sqrt(w > 0.0 ? w : 1.0);
  }
  reset();
}

void PostureSearch::reset() {
  state_ = State::Idle;
  effector_ = -1;
  arm_only_ = found_arm_only_ = false;
  rng_ = kSeed;
  rng_near_ = kSeed ^ kNearStream;
}

double PostureSearch::uniform(std::uint64_t& state) noexcept {
  // splitmix64: a fixed, portable sequence (determinism across platforms).
  state += 0x9E3779B97F4A7C15ULL;
  std::uint64_t z = state;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

void PostureSearch::start(int e, const VecX& q, const Vec3& x_target) noexcept {
  std::fill(active_.begin(), active_.end(), 0);
  begin(e, q, x_target);
}

void PostureSearch::start(int e, const VecX& q, const std::vector<Target>& targets, bool near_first) noexcept {
  for (size_t k = 0; k < active_.size(); ++k) {
    const bool act = k < targets.size() && targets[k].active && targets[k].x_W.allFinite();
    active_[k] = act ? 1 : 0;
    if (act) x_target_[k] = targets[k].x_W;
  }
  begin(e, q, e >= 0 && static_cast<size_t>(e) < targets.size() ? targets[static_cast<size_t>(e)].x_W : Vec3::Zero(),
        near_first);
}

bool PostureSearch::beyondReach(int e, const VecX& q, const Vec3& x_target) noexcept {
  const auto se = static_cast<size_t>(e);
  if (se >= reach_joint_.size() || reach_joint_[se] < 0) return false;
  forwardKinematics(robot_.kin, q, data_);
  const Joint& J = robot_.kin.joints[static_cast<size_t>(reach_joint_[se])];
  const Vec3 o = data_.X_WL[static_cast<size_t>(J.parent_link)] * J.X_PJ.translation();
  return (x_target - o).norm() > reach_[se] + tolerance_;
}

void PostureSearch::begin(int e, const VecX& q, const Vec3& x_target, bool near_first) noexcept {
  effector_ = e;
  near_ = near_first ? near_seeds_ : 0;
  const bool valid = e >= 0 && static_cast<size_t>(e) < arm_.size() && x_target.allFinite();
  if (valid) {
    active_[static_cast<size_t>(e)] = 1;
    x_target_[static_cast<size_t>(e)] = x_target;
  }
  // The body as it is now, except the joints that move no effector: no task
  // holds them, so once the targets are settled they are at their centre
  // (the rest posture).
  q_start_ = q;
  for (int i : free_) q_start_[i] = robot_.q_rest[i];
  seeds_ = 0;
  state_ = valid && !arm_[static_cast<size_t>(e)].empty() ? State::Running : State::Failed;
  if (state_ == State::Running && search_reach_check_ && beyondReach(e, q, x_target)) state_ = State::Failed;
  if (state_ == State::Running) newSeed();
}

void PostureSearch::newSeed() noexcept {
  const KinematicModel& kin = robot_.kin;
  const auto randomise = [&](int i) {
    double lo = kin.q_lower[i], hi = kin.q_upper[i];
    if (!std::isfinite(lo) || !std::isfinite(hi)) {
      lo = -kPi;
      hi = kPi;
    }
    const double m = seed_margin_ * (hi - lo);
    q_s_[i] = lo + m + (hi - lo - 2.0 * m) * uniform(rng_);
  };
  // The stalled arm always starts at a random posture, the other arms where
  // they are. When the arm has redundancy of its own (more than three joints
  // move its point), the seeds search the whole upper body, with the trunk
  // alternately where it is now (where the other arms' targets hold it) and
  // at rest (where the nullspace criterion returns it when the targets
  // allow). An arm of three joints has none: its three shoulder axes nearly
  // meet (H1: within 1.7 cm), so they move its point on about a sphere and
  // mostly the trunk changes the radius, which couples both arms through the
  // trunk and left the stacked
  // IK short by 1-2 mm (measured on H1: 149/200 targets reached against 178
  // with the arm-only search); its seeds move the arm alone, the trunk at rest.
  q_s_ = q_start_;
  const auto& arm = arm_[static_cast<size_t>(effector_)];
  arm_only_ = arm.size() <= 3;
  // Every fourth seed also holds the trunk at rest (its columns masked): the
  // arms alone, each with its target. A DLS step over the trunk as well can
  // settle with trunk and both arms against their limits, 10 cm short
  // (measured on iCub: every seed of four searches ended so, while the
  // targets were reachable with the trunk at rest). 1,000 targets, seeds
  // 2007 / 5: iCub 1,988 -> 1,991 / 1,983 -> 1,987, H1 1,994 -> 1,992 /
  // 1,988, G1 unchanged, ASIMO 10,000: 19,964 -> 19,962.
  // The first search_near_seeds seeds start the stalled arm near where it
  // is (each joint within search_near_radius of its range), the trunk where
  // it is: a posture found there is a short move (measured with the command
  // shaper on H1: hands 1-20 mm off, stalled, were sent to postures on
  // another branch, swung 0.5-0.9 m away and were still coming back when
  // the episode ended). The random seeds follow, their schedule unchanged.
  const bool near = seeds_ < near_;
  const int k = seeds_ - near_;  // index among the random seeds
  const bool trunk_at_rest = !near && k % 4 == 3;
  // From the third random seed on, a pair inside the clearance comes first
  // in the step (search_clearance_first, see iterate). The near seeds and the
  // first two random ones (the trunk where it is and at rest) keep the tasks
  // first: where both find a posture the chain of moves after it is the one
  // the other additions were measured with (with the pair first from the
  // first seed, the bundled table scenario's second arm was sent to a
  // posture its move could not reach past the table, and it ended 6 cm off).
  pair_first_ = clearance_first_ && !near && k >= 2;
  if (arm_only_ || (!near && k % 2 == 1))
    for (int i : trunk_) q_s_[i] = robot_.q_rest[i];
  ++seeds_;
  iter_ = 0;
  if (near) {
    for (int i : arm) {
      double lo = kin.q_lower[i], hi = kin.q_upper[i];
      if (!std::isfinite(lo) || !std::isfinite(hi)) {
        lo = q_start_[i] - kPi;
        hi = q_start_[i] + kPi;
      }
      const double m = seed_margin_ * (hi - lo);
      q_s_[i] = std::clamp(q_start_[i] + near_radius_ * (hi - lo) * (2.0 * uniform(rng_near_) - 1.0), lo + m, hi - m);
    }
  } else {
    for (int i : arm) randomise(i);
  }
  // After the first cycle of four seeds (the trunk where it is, at rest,
  // where it is, at rest and held), the stalled arm's wrists (its joints
  // that turn the hand about its point, wrist_, and with it geometry) start
  // at random too (search_seed_wrists). Held where they are, only the clearance step turns
  // them, and it pushes the closest pair alone: a gripper whose fingers lie
  // around the head or the other shoulder swaps one finger's contact for
  // the other's, and every seed ends on the target 2-3 cm inside the yellow
  // zone (PR2, 1,000 episodes, seed 1: 14 of the 17 episodes with a missed
  // target ended so). The first cycle keeps them where the controller
  // holds them, which is clear in most searches and keeps the move short.
  if (seed_wrists_ && k >= 4)
    for (int i : seeded_wrist_[static_cast<size_t>(effector_)]) randomise(i);
  const auto has = [](const std::vector<int>& v, int i) { return std::find(v.begin(), v.end(), i) != v.end(); };
  for (size_t c = 0; c < body_.size(); ++c)
    mask_[static_cast<Eigen::Index>(c)] =
        (!arm_only_ || has(arm, body_[c])) && !(trunk_at_rest && has(trunk_, body_[c])) ? 1.0 : 0.0;
}

double PostureSearch::largestMove() const noexcept {
  double span = 0.0;
  for (int i : body_) span = std::max(span, std::abs(q_s_[i] - q_start_[i]));
  return span;
}

double PostureSearch::moveTime() const noexcept {
  double t = 0.0;
  for (int i : body_) {
    const double v = std::min(robot_.kin.qdot_max[i], move_speed_);
    if (v > 0.0) t = std::max(t, std::abs(q_s_[i] - q_start_[i]) / v);
  }
  return t;
}

bool PostureSearch::pathClear(PostureCheck* check, double span) noexcept {
  // The move to a found posture runs about along the straight joint path to
  // it (the nullspace share of qdot is scaled as a whole, so its direction is
  // kept). A path that runs an arm through the other arm or the torso is
  // blocked by avoidance, and the hand is released far from its target
  // (measured on dexmate_vega, 1,000 episodes, seed 1: 1,966 -> 1,992 of
  // 2,000 targets reached with the check). The whole path is checked in the
  // iteration that found the posture, at most 5.6 rad / path_step_ samples
  // (a forward kinematics and a distance query each; 6 us on dexmate_vega):
  // spread over the following steps, the 10-50 ms the check then delays the
  // move cost H1 3 of 2,000 targets.
  if (check == nullptr || !(path_step_ > 0.0)) return true;
  const int n = static_cast<int>(std::ceil(span / path_step_));
  q_path_ = q_start_;
  for (int k = 1; k < n; ++k) {  // the ends are the start and the checked candidate
    const double s = static_cast<double>(k) / static_cast<double>(n);
    for (int i : body_) q_path_[i] = q_start_[i] + s * (q_s_[i] - q_start_[i]);
    forwardKinematics(robot_.kin, q_path_, data_);
    if (check->closestPair(data_, moved_, pair_) && pair_.distance < -path_penetration_) return false;
  }
  return true;
}

PostureSearch::State PostureSearch::iterate(int iterations, PostureCheck* check, double clearance) noexcept {
  if (state_ != State::Running) return state_;
  const KinematicModel& kin = robot_.kin;
  const auto nb = static_cast<Eigen::Index>(body_.size());
  const size_t ne = active_.size();
  for (int it = 0; it < iterations; ++it) {
    forwardKinematics(kin, q_s_, data_);
    // Task error of every effector with a target (rows of the others stay zero).
    double worst = 0.0;
    for (size_t k = 0; k < ne; ++k) {
      const auto r = static_cast<Eigen::Index>(3 * k);
      if (!active_[k] || (arm_only_ && static_cast<int>(k) != effector_)) {
        err_.segment<3>(r).setZero();
        continue;
      }
      err_.segment<3>(r) = x_target_[k] - data_.X_WL[static_cast<size_t>(robot_.effector_links[k])].translation();
      worst = std::max(worst, err_.segment<3>(r).norm());
    }
    // The self-distance only matters for a posture near the targets: far from
    // them (the first iterations from a random seed) the task step dominates,
    // and the distance query, most of an iteration's cost, is skipped
    // (measured: 8 iterations without it 13 us, with it 30 us; reach on the
    // random sets unchanged at 0.1 m, lower at 0.02 m).
    const bool near = check != nullptr && worst < check_below_ && check->closestPair(data_, moved_, pair_);
    const double d = near ? pair_.distance : std::numeric_limits<double>::infinity();
    if (worst < tolerance_ && d > clearance) {
      // A posture within search_min_move of where the body is would be no
      // move (the move ends at once, within move_done): the stall is not the
      // posture's, and the try would be spent for nothing (measured on ASIMO:
      // a near seed of a hand stalled 1.7 mm off found a posture 0.007 rad
      // away, and the hand ended 1.4 mm off). The seed ends, the next runs.
      const double span = largestMove();
      if (span < min_move_) {
        iter_ = max_iterations_;
      } else if (max_move_time_ > 0.0 && moveTime() > max_move_time_) {
        // A move its slowest joint needs longer for than search_max_move_time
        // (the move's share of qdot is scaled as a whole, so every joint
        // waits for it) would leave the hand released for most of
        // move_timeout (measured on PR2, torso lift 0.013 m/s: a whole-body
        // posture asking the torso for 4-5 cm timed out after 3 s with the
        // hand 0.15-0.25 m off). The seed ends, the next runs (every other
        // seed holds the trunk at rest).
        iter_ = max_iterations_;
      } else if (pathClear(check, span)) {
        q_found_ = q_s_;
        found_arm_only_ = arm_only_;
        state_ = State::Found;
        return state_;
      } else {
        iter_ = max_iterations_;  // a path through the body ends this seed
      }
    }
    if (iter_ >= max_iterations_) {
      if (seeds_ >= max_seeds_ + near_) {
        state_ = State::Failed;
        return state_;
      }
      newSeed();
      continue;
    }
    ++iter_;
    // Task step, damped least squares over the body joints with the tasks of
    // all effectors stacked (rows of effectors without a target are zero, so
    // their part of A is lambda^2 I and solves to zero):
    //   dq = Js# err,  Js# = Js^T (Js Js^T + lambda^2 I)^-1.
    // The joints are weighted as the controller weighs them (W of eq. 4), so
    // the search moves the trunk and the virtual base as reluctantly as the
    // controller would: with Js scaled to Js W^-1/2 the step is
    //   dq = W^-1/2 Js'^T (Js' Js'^T + lambda^2 I)^-1 err.
    // A joint at a limit that the step would push further is taken out (its
    // column zeroed, one re-solve), so the others do its share instead of
    // stalling against it.
    for (size_t k = 0; k < ne; ++k) {
      const auto r = static_cast<Eigen::Index>(3 * k);
      if (!active_[k] || (arm_only_ && static_cast<int>(k) != effector_)) {
        Js_.middleRows<3>(r).setZero();
        continue;
      }
      const int link = robot_.effector_links[k];
      pointJacobian(kin, data_, link, data_.X_WL[static_cast<size_t>(link)].translation(), J_);
      for (Eigen::Index c = 0; c < nb; ++c) Js_.block<3, 1>(r, c) = J_.col(body_[static_cast<size_t>(c)]) * (w_isqrt_[c] * mask_[c]);
    }
    // The closest pair's distance row in the weighted coordinates,
    // Jn = n^T (J_b - J_a) (eq. 7), a joint at a limit taken out.
    const auto clearanceRow = [&]() {
      pointJacobian(kin, data_, pair_.link_b, pair_.p_b_W, J_);
      pointJacobian(kin, data_, pair_.link_a, pair_.p_a_W, Jtmp_);
      J_ -= Jtmp_;
      for (Eigen::Index c = 0; c < nb; ++c) {
        const int i = body_[static_cast<size_t>(c)];
        const bool at_limit = q_s_[i] <= kin.q_lower[i] || q_s_[i] >= kin.q_upper[i];
        jn_[c] = at_limit ? 0.0 : pair_.normal_W.dot(J_.col(i)) * (w_isqrt_[c] * mask_[c]);
      }
      return jn_.squaredNorm();
    };
    // A pair inside the clearance comes first (search_clearance_first): the
    // step restores the pair's distance with the minimum-norm step along Jn
    // and does the tasks in what Jn leaves,
    //   dq = Jn# gap + Jsp# (err - Js Jn# gap),  Jsp = Js (I - Jn# Jn),
    // so the tasks can only move the body along the pair's border. With the
    // tasks first, a pair whose distance the tasks' own directions decide
    // (an elbow the hand's target pulls into the head) keeps only the part of
    // its push the tasks leave (measured on Baxter: 5 % of it), and every
    // seed ends on the target with the pair inside.
    bool cleared = false;
    if (pair_first_ && near && d < clearance) {
      const double jj = clearanceRow();
      if (jj > 1e-12) {
        const double gap = clearance + clearance_margin_ - d;
        w_.noalias() = Js_ * jn_;
        err_.noalias() -= w_ * (gap / jj);
        Js_.noalias() -= w_ * (jn_.transpose() / jj);
        v_ = jn_ * (gap / jj);
        cleared = true;
      }
    }
    // Damping that falls with the error (search_polish): within polish_ of
    // every target lambda shrinks in proportion, to a twentieth at the
    // least, so the last millimetre converges. With a fixed lambda the
    // step along a weak direction (singular value sigma) keeps only
    // sigma^2 / (sigma^2 + lambda^2) of the error per iteration (measured on
    // PR2: every seed of a search ended 0.7-0.9 mm off after 60 iterations
    // against the 0.2 mm tolerance, and the search failed).
    const double lambda = polish_ > 0.0 ? lambda_ * std::clamp(worst / polish_, 0.05, 1.0) : lambda_;
    for (int pass = 0; pass < 2; ++pass) {
      A_.noalias() = Js_ * Js_.transpose();
      A_.diagonal().array() += lambda * lambda;
      ldlt_.compute(A_);
      w_ = ldlt_.solve(err_);
      dq_.noalias() = Js_.transpose() * w_;
      bool blocked = false;
      for (Eigen::Index c = 0; c < nb; ++c) {
        const int i = body_[static_cast<size_t>(c)];
        const double step = dq_[c] * w_isqrt_[c];
        if ((step < 0.0 && q_s_[i] <= kin.q_lower[i]) || (step > 0.0 && q_s_[i] >= kin.q_upper[i])) {
          Js_.col(c).setZero();
          blocked = true;
        }
      }
      if (!blocked) break;
    }
    // Clearance step in the tasks' nullspace: the closest pair closer than
    // clearance + clearance_margin_ is pushed apart along its normal by the
    // minimum-norm joint step of its distance Jacobian Jn = n^T (J_b - J_a)
    // (eq. 7), projected by I - Js# Js so the effectors keep their positions.
    //
    // Once the pair is clear and the tasks are within settle_band_, the step
    // stops aiming for the margin: the damped projector is not an exact
    // nullspace, so pushing on leaves the tasks 0.2-0.5 mm off and the
    // posture is never accepted (measured: iCub 194 -> 200 and G1 195 -> 200
    // of 200 targets).
    const bool push = d < clearance || worst > settle_band_;
    if (cleared) {
      dq_ += v_;
    } else if (near && d < clearance + clearance_margin_ && push) {
      const double jj = clearanceRow();
      if (jj > 1e-12) {
        v_ = jn_ * ((clearance + clearance_margin_ - d) / jj);
        w_.noalias() = Js_ * v_;
        err_ = ldlt_.solve(w_);
        v_.noalias() -= Js_.transpose() * err_;
        dq_ += v_;
      }
    }
    dq_.array() *= w_isqrt_.array();  // back from the weighted coordinates
    const double step = dq_.cwiseAbs().maxCoeff();
    if (step > max_step_) dq_ *= max_step_ / step;
    for (Eigen::Index c = 0; c < nb; ++c) {
      const int i = body_[static_cast<size_t>(c)];
      q_s_[i] = std::clamp(q_s_[i] + dq_[c], kin.q_lower[i], kin.q_upper[i]);
    }
  }
  return state_;
}

}  // namespace sca::control
