// Posture search for a stalled effector: seeded damped least-squares IK over
// one arm's joints (see posture_search.hpp).
#include <sca/control/posture_search.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace sca::control {

namespace {
constexpr std::uint64_t kSeed = 0x5ca5eed2007ULL;
constexpr double kLambda = 0.02;      // DLS damping of the search [m]
constexpr double kMaxStep = 0.3;      // [rad] largest joint step per iteration
constexpr double kSeedMargin = 0.05;  // seeds keep this fraction of each range off the limits
constexpr double kPi = 3.141592653589793;
constexpr double kClearanceMargin = 0.01;  // [m] the clearance step aims this far beyond the clearance
}  // namespace

PostureSearch::PostureSearch(const RobotDescription& robot) : robot_(robot), data_(robot.kin) {
  const KinematicModel& kin = robot.kin;
  J_.setZero(3, kin.nq);
  // A joint whose axis passes through the effector point (ASIMO's wrist yaw)
  // cannot move it: seeding it would only spin the hand. Judged at the rest
  // posture and at the middle of every range.
  VecX q_mid = robot.q_rest;
  for (int i = 0; i < kin.nq; ++i)
    if (std::isfinite(kin.q_lower[i]) && std::isfinite(kin.q_upper[i])) q_mid[i] = 0.5 * (kin.q_lower[i] + kin.q_upper[i]);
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
  const size_t ne = robot.effector_links.size();
  arm_.resize(ne);
  moved_.assign(ne, std::vector<char>(kin.link_names.size(), 0));
  size_t widest = 0;
  for (size_t e = 0; e < ne; ++e) {
    for (int i = 0; i < kin.nq; ++i)
      if (isArmJoint(robot, i) && kin.moves(i, robot.effector_links[e]) && movesPoint(i, e)) arm_[e].push_back(i);
    for (size_t l = 0; l < kin.link_names.size(); ++l)
      for (int i : arm_[e])
        if (kin.moves(i, static_cast<int>(l))) moved_[e][l] = 1;
    widest = std::max(widest, arm_[e].size());
  }
  for (int i = 0; i < kin.nq; ++i) {
    int count = 0;
    for (int link : robot.effector_links) count += kin.moves(i, link) ? 1 : 0;
    const bool walking = std::find(robot.walking_q.begin(), robot.walking_q.end(), i) != robot.walking_q.end();
    if (count >= 2 && !walking) trunk_.push_back(i);
  }
  q_base_.setZero(kin.nq);
  q_s_ = q_found_ = q_base_;
  Jtmp_.setZero(3, kin.nq);
  Ja_.setZero(3, static_cast<Eigen::Index>(widest));
  dq_.setZero(static_cast<Eigen::Index>(widest));
  jn_ = v_ = dq_;
  reset();
}

void PostureSearch::reset() {
  state_ = State::Idle;
  effector_ = -1;
  rng_ = kSeed;
}

double PostureSearch::uniform() noexcept {
  // splitmix64: a fixed, portable sequence (determinism across platforms).
  rng_ += 0x9E3779B97F4A7C15ULL;
  std::uint64_t z = rng_;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

void PostureSearch::start(int e, const VecX& q, const Vec3& x_target) noexcept {
  effector_ = e;
  x_target_ = x_target;
  // The rest of the body as it will be once both effectors are settled: the
  // trunk (joints that move several effectors) at its rest posture, where
  // the nullspace criterion returns it, the other arms and the base where
  // they are now.
  q_base_ = q;
  for (int i : trunk_) q_base_[i] = robot_.q_rest[i];
  seeds_ = 0;
  state_ = arm_[static_cast<size_t>(e)].empty() ? State::Failed : State::Running;
  if (state_ == State::Running) newSeed();
}

void PostureSearch::newSeed() noexcept {
  const KinematicModel& kin = robot_.kin;
  q_s_ = q_base_;
  for (int i : arm_[static_cast<size_t>(effector_)]) {
    double lo = kin.q_lower[i], hi = kin.q_upper[i];
    if (!std::isfinite(lo) || !std::isfinite(hi)) {
      lo = -kPi;
      hi = kPi;
    }
    const double m = kSeedMargin * (hi - lo);
    q_s_[i] = lo + m + (hi - lo - 2.0 * m) * uniform();
  }
  ++seeds_;
  iter_ = 0;
}

PostureSearch::State PostureSearch::iterate(int iterations, PostureCheck* check, double clearance) noexcept {
  if (state_ != State::Running) return state_;
  const KinematicModel& kin = robot_.kin;
  const std::vector<int>& arm = arm_[static_cast<size_t>(effector_)];
  const std::vector<char>& moved = moved_[static_cast<size_t>(effector_)];
  const int na = static_cast<int>(arm.size());
  const int link = robot_.effector_links[static_cast<size_t>(effector_)];
  for (int it = 0; it < iterations; ++it) {
    forwardKinematics(kin, q_s_, data_);
    const Vec3 x = data_.X_WL[static_cast<size_t>(link)].translation();
    const Vec3 err = x_target_ - x;
    const bool near = check != nullptr && check->closestPair(data_, moved, pair_);
    const double d = near ? pair_.distance : std::numeric_limits<double>::infinity();
    if (err.norm() < kTolerance && d > clearance) {
      q_found_ = q_s_;
      state_ = State::Found;
      return state_;
    }
    if (iter_ >= kMaxIterations) {
      if (seeds_ >= kMaxSeeds) {
        state_ = State::Failed;
        return state_;
      }
      newSeed();
      continue;
    }
    ++iter_;
    // Task step, damped least squares over the arm joints:
    //   dq = Ja# err,  Ja# = Ja^T (Ja Ja^T + lambda^2 I)^-1.
    pointJacobian(kin, data_, link, x, J_);
    for (int c = 0; c < na; ++c) Ja_.col(c) = J_.col(arm[static_cast<size_t>(c)]);
    A_.noalias() = Ja_.leftCols(na) * Ja_.leftCols(na).transpose();
    A_.diagonal().array() += kLambda * kLambda;
    ldlt_.compute(A_);
    dq_.head(na).noalias() = Ja_.leftCols(na).transpose() * ldlt_.solve(err);
    // Clearance step in the task's nullspace: the closest pair closer than
    // clearance + kClearanceMargin is pushed apart along its normal by the
    // minimum-norm joint step of its distance Jacobian Jn = n^T (J_b - J_a)
    // (eq. 7), projected by I - Ja# Ja so the effector keeps its position.
    if (near && d < clearance + kClearanceMargin) {
      pointJacobian(kin, data_, pair_.link_b, pair_.p_b_W, J_);
      pointJacobian(kin, data_, pair_.link_a, pair_.p_a_W, Jtmp_);
      J_ -= Jtmp_;
      for (int c = 0; c < na; ++c) jn_[c] = pair_.normal_W.dot(J_.col(arm[static_cast<size_t>(c)]));
      const double jj = jn_.head(na).squaredNorm();
      if (jj > 1e-12) {
        v_.head(na) = jn_.head(na) * ((clearance + kClearanceMargin - d) / jj);
        const Vec3 jv = Ja_.leftCols(na) * v_.head(na);
        v_.head(na).noalias() -= Ja_.leftCols(na).transpose() * ldlt_.solve(jv);
        dq_.head(na) += v_.head(na);
      }
    }
    const double step = dq_.head(na).cwiseAbs().maxCoeff();
    if (step > kMaxStep) dq_.head(na) *= kMaxStep / step;
    for (int c = 0; c < na; ++c) {
      const int i = arm[static_cast<size_t>(c)];
      q_s_[i] = std::clamp(q_s_[i] + dq_[c], kin.q_lower[i], kin.q_upper[i]);
    }
  }
  return state_;
}

}  // namespace sca::control
