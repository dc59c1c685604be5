// The approach guard's constraint solve (ApproachGuardQp) against an
// independent oracle: every active set of a small problem enumerated, each
// equality-constrained QP solved in closed form, the best feasible one kept.
// Also the failure mode it replaces: successive projections onto the rows in
// turn leave a row violated when several rows share joints.
#include <sca/control/approach_guard.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

using sca::control::ApproachGuardQp;
using sca::control::VecX;

namespace {

struct Problem {
  int n = 0;
  std::vector<VecX> a;
  std::vector<double> b;
  VecX w, lo, hi, x0;
};

// Constraint i of the stacked set: rows, then lower bounds, then upper bounds
// (as g^T x >= h).
void constraint(const Problem& p, int i, VecX& g, double& h) {
  const int m = static_cast<int>(p.a.size());
  g.setZero(p.n);
  if (i < m) {
    g = p.a[static_cast<size_t>(i)];
    h = p.b[static_cast<size_t>(i)];
  } else if (i < m + p.n) {
    g[i - m] = 1.0;
    h = p.lo[i - m];
  } else {
    g[i - m - p.n] = -1.0;
    h = -p.hi[i - m - p.n];
  }
}

double objective(const Problem& p, const VecX& x) { return 0.5 * (x - p.x0).cwiseProduct(p.w).dot(x - p.x0); }

bool feasible(const Problem& p, const VecX& x, double tol) {
  for (size_t k = 0; k < p.a.size(); ++k)
    if (p.a[k].dot(x) < p.b[k] - tol) return false;
  for (int i = 0; i < p.n; ++i)
    if (x[i] < p.lo[i] - tol || x[i] > p.hi[i] + tol) return false;
  return true;
}

// Brute force: for every subset S of constraints held with equality, the
// minimiser of the objective on {g_i^T x = h_i, i in S} is
// x = x0 + W^-1 G^T mu with (G W^-1 G^T) mu = h - G x0; the best feasible one
// over all subsets is the QP's solution (the problem is strictly convex).
bool bruteForce(const Problem& p, VecX& best) {
  const int total = static_cast<int>(p.a.size()) + 2 * p.n;
  double best_f = std::numeric_limits<double>::infinity();
  VecX g;
  for (int mask = 0; mask < (1 << total); ++mask) {
    std::vector<int> S;
    for (int i = 0; i < total; ++i)
      if (mask & (1 << i)) S.push_back(i);
    if (static_cast<int>(S.size()) > p.n) continue;
    Eigen::MatrixXd G(static_cast<Eigen::Index>(S.size()), p.n);
    VecX h(static_cast<Eigen::Index>(S.size()));
    for (size_t r = 0; r < S.size(); ++r) {
      double hr = 0.0;
      constraint(p, S[r], g, hr);
      G.row(static_cast<Eigen::Index>(r)) = g.transpose();
      h[static_cast<Eigen::Index>(r)] = hr;
    }
    VecX x = p.x0;
    if (!S.empty()) {
      const Eigen::MatrixXd GW = G * p.w.cwiseInverse().asDiagonal();
      const Eigen::MatrixXd M = GW * G.transpose();
      Eigen::FullPivLU<Eigen::MatrixXd> lu(M);
      if (lu.rank() < M.rows()) continue;
      const VecX mu = lu.solve(h - G * p.x0);
      x = p.x0 + GW.transpose() * mu;
    }
    if (!feasible(p, x, 1e-9)) continue;
    const double f = objective(p, x);
    if (f < best_f) {
      best_f = f;
      best = x;
    }
  }
  return std::isfinite(best_f);
}

Problem randomProblem(std::mt19937_64& rng, int n, int m) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.2, 3.0);
  Problem p;
  p.n = n;
  p.w.resize(n);
  p.lo.resize(n);
  p.hi.resize(n);
  p.x0.resize(n);
  for (int i = 0; i < n; ++i) {
    p.w[i] = pos(rng);
    p.lo[i] = -pos(rng);
    p.hi[i] = pos(rng);
    p.x0[i] = p.lo[i] + (p.hi[i] - p.lo[i]) * 0.5 * (u(rng) + 1.0);  // the command starts inside its box
  }
  for (int k = 0; k < m; ++k) {
    VecX a(n);
    for (int i = 0; i < n; ++i) a[i] = u(rng);
    p.a.push_back(a);
    p.b.push_back(a.dot(p.x0) + 0.8 * std::abs(u(rng)));  // violated at x0
  }
  return p;
}

VecX solveGuard(const Problem& p, ApproachGuardQp::Result* res = nullptr) {
  ApproachGuardQp qp;
  qp.reserve(p.n, static_cast<int>(p.a.size()));
  for (size_t k = 0; k < p.a.size(); ++k) EXPECT_TRUE(qp.addRow(p.a[k], p.b[k]));
  VecX x = p.x0;
  const ApproachGuardQp::Result r = qp.solve(p.w, p.lo, p.hi, x, 5000);
  if (res != nullptr) *res = r;
  return x;
}

}  // namespace

TEST(ApproachGuardQp, MatchesTheBruteForceSolutionOnRandomProblems) {
  std::mt19937_64 rng(11);
  int solved = 0, infeasible = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 2 + trial % 3, m = 1 + trial % 3;
    const Problem p = randomProblem(rng, n, m);
    VecX oracle;
    const bool has = bruteForce(p, oracle);
    ApproachGuardQp::Result r;
    const VecX x = solveGuard(p, &r);
    for (int i = 0; i < n; ++i) {  // the box holds in every case
      EXPECT_GE(x[i], p.lo[i]);
      EXPECT_LE(x[i], p.hi[i]);
    }
    if (has) {
      ++solved;
      ASSERT_TRUE(r.feasible) << "trial " << trial << " sweeps " << r.sweeps << " violation " << r.max_violation;
      EXPECT_LT((x - oracle).cwiseAbs().maxCoeff(), 1e-7) << "trial " << trial;
    } else {
      ++infeasible;
      EXPECT_FALSE(r.feasible) << "trial " << trial;
      EXPECT_GT(r.max_violation, 0.0);
    }
  }
  EXPECT_GT(solved, 200);     // most random problems have a solution
  EXPECT_GT(infeasible, 0);   // and some do not: both branches are exercised
}

TEST(ApproachGuardQp, SatisfiedRowsLeaveTheCommandUntouched) {
  std::mt19937_64 rng(3);
  Problem p = randomProblem(rng, 4, 2);
  for (size_t k = 0; k < p.a.size(); ++k) p.b[k] = p.a[k].dot(p.x0) - 0.1;  // all met at x0
  const VecX x = solveGuard(p);
  EXPECT_EQ(x, p.x0);  // bit for bit: no correction at all
}

TEST(ApproachGuardQp, MeetsCoupledRowsThatSuccessiveProjectionsLeaveViolated) {
  // Two pairs of one forearm whose distance gradients are more than 90
  // degrees apart (d1' = x0, d2' = x1 - x0): correcting one undoes the other.
  // Two sweeps of successive projections onto each row in turn leave row 1
  // violated (at 0.5 instead of 1); the QP meets both, at (1, 2).
  Problem p;
  p.n = 3;
  p.w = VecX::Ones(3);
  p.lo = VecX::Constant(3, -10.0);
  p.hi = VecX::Constant(3, 10.0);
  p.x0 = VecX::Zero(3);
  p.a.push_back((VecX(3) << 1.0, 0.0, 0.0).finished());
  p.a.push_back((VecX(3) << -1.0, 1.0, 0.0).finished());
  p.b = {1.0, 1.0};
  // Successive projections, two sweeps (the oracle of what fails).
  VecX y = p.x0;
  for (int sweep = 0; sweep < 2; ++sweep)
    for (size_t k = 0; k < p.a.size(); ++k) {
      const double r = p.a[k].dot(y);
      if (r < p.b[k]) y += (p.b[k] - r) / p.a[k].squaredNorm() * p.a[k];
    }
  bool projections_ok = true;
  for (size_t k = 0; k < p.a.size(); ++k) projections_ok = projections_ok && p.a[k].dot(y) >= p.b[k] - 1e-9;
  ASSERT_FALSE(projections_ok) << "the case must defeat successive projections";
  VecX oracle;
  ASSERT_TRUE(bruteForce(p, oracle));
  ApproachGuardQp::Result r;
  const VecX x = solveGuard(p, &r);
  EXPECT_TRUE(r.feasible);
  for (size_t k = 0; k < p.a.size(); ++k) EXPECT_GE(p.a[k].dot(x), p.b[k] - 1e-12);
  EXPECT_LT((x - oracle).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(x[0], 1.0, 1e-9);
  EXPECT_NEAR(x[1], 2.0, 1e-9);
}

TEST(ApproachGuardQp, AJointAtItsLimitTakesNoShareOfTheCorrection) {
  // Joint 0 sits at its upper position limit (hi = 0): the correction must
  // come from joint 1 alone, instead of being clipped away afterwards.
  Problem p;
  p.n = 2;
  p.w = VecX::Ones(2);
  p.lo = VecX::Constant(2, -5.0);
  p.hi = (VecX(2) << 0.0, 5.0).finished();
  p.x0 = VecX::Zero(2);
  p.a.push_back((VecX(2) << 1.0, 1.0).finished());
  p.b = {0.5};
  const VecX x = solveGuard(p);
  EXPECT_EQ(x[0], 0.0);
  EXPECT_NEAR(x[1], 0.5, 1e-12);
}

TEST(ApproachGuardQp, RefusesRowsItCannotHold) {
  ApproachGuardQp qp;
  qp.reserve(2, 1);
  EXPECT_FALSE(qp.addRow(VecX::Zero(2), 1.0));                                        // zero row
  EXPECT_FALSE(qp.addRow(VecX::Ones(2), std::numeric_limits<double>::quiet_NaN()));  // NaN bound
  EXPECT_FALSE(qp.addRow(VecX::Ones(3), 1.0));                                        // wrong size
  EXPECT_TRUE(qp.addRow(VecX::Ones(2), 1.0));
  EXPECT_FALSE(qp.addRow(VecX::Ones(2), 1.0));  // full
  EXPECT_EQ(qp.rows(), 1);
}

// ---- The guard inside the paper's controller, on the closed loop -----------
#include <sca/control/kinematics.hpp>
#include <sca/loop/loop.hpp>
#include <sca/runner/episode.hpp>

namespace {

const sca::control::RobotDescription& asimoRobot() {
  static const auto robot = sca::control::loadRobot(std::string(SCA_SOURCE_DIR) + "/models/asimo");
  return robot;
}

// Per step, from the report and the kinematics the controller saw and the
// command it gave: the rate d' = n^T (J_b(p_b) - J_a(p_a)) qdot of every
// fine pair inside the warning zone, against the guard's bound
// -(d - d_stop) / tau_brake (computed here, independently of the guard).
struct RateWatch final : sca::loop::StepObserver {
  double d_stop = 0.0, tau = 0.0, warning = 0.0;
  double worst = 1e9;          // min over steps and pairs of (d' - bound) [m/s]
  double d_min = 1e9;          // closest fine distance seen
  double first_guard_d = -1;   // set by the comparison below
  long steps = 0;
  Eigen::Matrix<double, 3, Eigen::Dynamic> Ja, Jb;
  void commanded(sca::loop::Loop& loop) override {
    const auto& kin = loop.robot().kin;
    Ja.setZero(3, kin.nq);
    Jb.setZero(3, kin.nq);
    for (const auto& e : loop.report().entries) {
      if (e.layer != sca::collision::Layer::Fine || !(e.distance < warning)) continue;
      sca::control::pointJacobian(kin, loop.data(), e.link_a, e.p_a_W, Ja);
      sca::control::pointJacobian(kin, loop.data(), e.link_b, e.p_b_W, Jb);
      const double rate = e.normal_W.dot((Jb - Ja) * loop.qdot());
      worst = std::min(worst, rate + (e.distance - d_stop) / tau);
      d_min = std::min(d_min, e.distance);
    }
    ++steps;
  }
};

// The guard's rate bound on the unshaped stream (command_shaping = 0), where
// every command of the box is admissible: with the jerk-limited stage the
// command is also bounded by the stage's box, which the rate bound cannot
// always be met in, and the guard's promise there is its braking rows (the
// shaped runs of tests/realrobot/test_safety_search.cpp hold the distance at
// the stop).
sca::loop::LoopConfig paperConfig(bool guard) {
  sca::loop::LoopConfig c;
  c.params.approach_guard = guard ? 1.0 : 0.0;
  c.params.command_shaping = 0.0;
  return c;
}

// The bundled 100-target set (models/asimo/random-100.yaml: seed 2007,
// clearance 50 mm, 6 s), each episode run on the loop with the paper's
// controller; per episode the rate watch and the commands.
struct EpisodeRun {
  RateWatch watch;
  std::vector<VecX> qdot;
  std::vector<double> d;  // the report's minimum per step
};

std::vector<EpisodeRun> runBundledSet(bool guard) {
  const auto& robot = asimoRobot();
  const sca::loop::LoopConfig cfg = paperConfig(guard);
  static const auto episodes = sca::runner::randomEpisodes(robot, 100, 2007, 0.05, 0.0);
  sca::loop::Loop loop(robot, cfg);
  std::vector<EpisodeRun> out;
  for (const auto& ep : episodes) {
    EpisodeRun r;
    r.watch.d_stop = cfg.params.guard_stop_factor * cfg.params.red_zone;
    r.watch.tau = cfg.params.guard_brake_time;
    r.watch.warning = cfg.params.warning_zone;
    loop.reset(robot.q_rest);
    for (const auto& t : ep.targets) loop.setTarget(t.effector, t.x_W);
    for (int k = 0; k < 1200; ++k) {
      loop.step(&r.watch);
      r.qdot.push_back(loop.qdot());
      r.d.push_back(loop.report().has_min ? loop.report().min.distance : 1.0);
    }
    out.push_back(std::move(r));
  }
  return out;
}

const std::vector<EpisodeRun>& bundled(bool guard) {
  static const std::vector<EpisodeRun> on = runBundledSet(true), off = runBundledSet(false);
  return guard ? on : off;
}

}  // namespace

TEST(ApproachGuardInTheLoop, EveryPairClosesNoFasterThanTheBoundAndStopsAtTheStopDistance) {
  double worst_on = 1e9, worst_off = 1e9, dmin_on = 1e9;
  for (const EpisodeRun& r : bundled(true)) {
    worst_on = std::min(worst_on, r.watch.worst);
    dmin_on = std::min(dmin_on, r.watch.d_min);
  }
  for (const EpisodeRun& r : bundled(false)) worst_off = std::min(worst_off, r.watch.worst);
  std::printf("guard on: closest fine distance %.5f m, worst margin to the bound %.3g m/s; guard off: %.3g m/s\n",
              dmin_on, worst_on, worst_off);
  EXPECT_GE(worst_on, -1e-9);            // every command meets every guarded pair's bound
  EXPECT_LT(dmin_on, 0.0075);            // a pair really came down towards the stop distance ...
  EXPECT_GE(dmin_on, 0.006 - 2e-4);      // ... and stopped there
  EXPECT_LT(worst_off, -0.05);           // without the guard the same set breaks the bound (the test has teeth)
}

TEST(ApproachGuardInTheLoop, ActsFromTheWarningZoneBeforeTheYellowZone) {
  // Per episode, the first step at which the guard changes the command. In
  // some episodes that step lies in the warning band (50-100 mm), before
  // the yellow zone: the guard brakes fast approaches from the fine layer
  // on, not only once avoidance acts.
  int in_band = 0, acted = 0;
  const auto& on = bundled(true);
  const auto& off = bundled(false);
  for (size_t e = 0; e < on.size(); ++e)
    for (size_t k = 0; k < on[e].qdot.size(); ++k)
      if (on[e].qdot[k] != off[e].qdot[k]) {
        ++acted;
        if (on[e].d[k] > 0.05 && on[e].d[k] < 0.10) ++in_band;
        break;
      }
  std::printf("the guard acted in %d episodes, first in the warning band in %d\n", acted, in_band);
  EXPECT_GT(acted, 0);
  EXPECT_GT(in_band, 0);
}
