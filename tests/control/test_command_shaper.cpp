// The jerk-limited output stage: limits on every command (finite differences),
// the braking distance against a fine-step simulation of the braking law, and
// stopping at a position limit from full speed.
#include <sca/control/command_shaper.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

using sca::control::CommandShaper;
using sca::control::JointType;
using sca::control::KinematicModel;
using sca::control::VecX;

namespace {

constexpr double kDt = 0.005, kA = 10.0, kJ = 500.0, kV = 3.0;

KinematicModel oneJoint(double lo, double hi) {
  KinematicModel m;
  m.nq = 1;
  m.q_names = {"j"};
  m.joint_of_q = {0};
  sca::control::Joint j;
  j.name = "j";
  j.type = JointType::Revolute;
  j.q_index = 0;
  m.joints = {j};
  m.q_lower = VecX::Constant(1, lo);
  m.q_upper = VecX::Constant(1, hi);
  m.qdot_max = VecX::Constant(1, kV);
  return m;
}

struct Trace {
  std::vector<double> v, q;
};

/// The closed chain prepare -> track -> commit with q integrated by the command.
Trace drive(const KinematicModel& m, double q0, const std::vector<double>& desired) {
  CommandShaper s;
  s.configure(m, VecX::Constant(1, kA), VecX::Constant(1, kJ), kDt);
  VecX q = VecX::Constant(1, q0), v(1);
  Trace r;
  for (double vd : desired) {
    s.prepare(q);
    v[0] = vd;
    s.track(v);
    s.commit(v);
    q[0] += v[0] * kDt;
    r.v.push_back(v[0]);
    r.q.push_back(q[0]);
  }
  return r;
}

/// Max |a| and |j| by finite differences of consecutive commands, from rest.
void peaks(const std::vector<double>& v, double& a_peak, double& j_peak) {
  a_peak = j_peak = 0.0;
  double v_prev = 0.0, a_prev = 0.0;
  for (double x : v) {
    const double a = (x - v_prev) / kDt;
    a_peak = std::max(a_peak, std::abs(a));
    j_peak = std::max(j_peak, std::abs(a - a_prev) / kDt);
    v_prev = x;
    a_prev = a;
  }
}

/// Independent oracle of brakingDistance: the braking law simulated in fine
/// steps (jerk -J until the acceleration reaches -A; jerk +J as soon as
/// releasing the acceleration alone stops the joint), integrated until the
/// velocity reaches zero; the largest displacement on the way.
double simulatedBraking(double v, double a, double A, double J) {
  const double h = 1e-6;
  double x = 0.0, x_max = 0.0;
  for (int k = 0; k < 20000000; ++k) {
    if (v <= 0.0 && a <= 0.0) break;
    double jerk;
    if (v > 0.0 && a < 0.0 && a * a >= 2.0 * J * v) jerk = J;  // releasing stops it
    else if (a > -A) jerk = -J;
    else jerk = 0.0;
    if (a < -A) jerk = J;
    a += jerk * h;
    v += a * h;
    x += v * h;
    x_max = std::max(x_max, x);
  }
  return x_max;
}

}  // namespace

TEST(CommandShaper, BrakingDistanceMatchesAFineStepSimulation) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> V(0.0, 3.0), Acc(-10.0, 10.0);
  for (int n = 0; n < 60; ++n) {
    const double v = V(rng), a = Acc(rng);
    const double exact = CommandShaper::brakingDistance(v, a, 8.0, 400.0);
    const double sim = simulatedBraking(v, a, 8.0, 400.0);
    EXPECT_NEAR(exact, sim, 1e-5 + 1e-4 * sim) << "v " << v << " a " << a;
  }
  for (const double v : {0.0, 0.01, 0.16, 0.5, 3.0}) {  // both sides of j v = amax^2 (0.16)
    const double sim = simulatedBraking(v, 0.0, 8.0, 400.0);
    EXPECT_NEAR(CommandShaper::stopDistance(v, 8.0, 400.0), sim, 1e-5 + 1e-4 * sim) << "v " << v;
    EXPECT_NEAR(CommandShaper::stopDistance(v, 8.0, 400.0), CommandShaper::brakingDistance(v, 0.0, 8.0, 400.0), 1e-12);
  }
  EXPECT_EQ(CommandShaper::brakingDistance(-1.0, -2.0, 8.0, 400.0), 0.0);  // moving away, not turning
  EXPECT_GT(CommandShaper::brakingDistance(-0.01, 9.0, 8.0, 400.0), 0.0);  // turning towards the limit
}

TEST(CommandShaper, EveryCommandKeepsTheLimitsForArbitraryRequests) {
  // Steps, noise, NaN and requests far beyond the velocity limit.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-8.0, 8.0);
  std::vector<double> desired;
  for (int k = 0; k < 4000; ++k) {
    double vd = (k / 200) % 2 == 0 ? 2.5 : -2.5;
    if (k > 1000) vd = U(rng);
    if (k == 2500) vd = std::nan("");
    desired.push_back(vd);
  }
  const KinematicModel m = oneJoint(-1e3, 1e3);
  const Trace r = drive(m, 0.0, desired);
  double a_peak, j_peak;
  peaks(r.v, a_peak, j_peak);
  EXPECT_LE(a_peak, kA * (1 + 1e-9));
  EXPECT_LE(j_peak, kJ * (1 + 1e-9));
  for (double v : r.v) {
    ASSERT_TRUE(std::isfinite(v));
    EXPECT_LE(std::abs(v), kV + 1e-12);
  }
}

TEST(CommandShaper, StepResponseSettlesWithoutRinging) {
  std::vector<double> desired(200, 1.0);
  const Trace r = drive(oneJoint(-1e3, 1e3), 0.0, desired);
  // Time-optimal rise: 1 rad/s at 10 rad/s^2 with 20 ms ramps takes 0.12 s.
  int settled = -1;
  for (size_t k = 0; k < r.v.size(); ++k)
    if (std::abs(r.v[k] - 1.0) < 1e-12) {
      settled = static_cast<int>(k);
      break;
    }
  ASSERT_GE(settled, 0) << "never reaches the requested velocity";
  EXPECT_LE(settled * kDt, 0.12 + 6 * kDt);
  double over = 0.0;
  for (double v : r.v) over = std::max(over, v - 1.0);
  EXPECT_LE(over, 0.01);
  for (size_t k = static_cast<size_t>(settled); k < r.v.size(); ++k) EXPECT_NEAR(r.v[k], 1.0, 1e-12) << "step " << k;
  // Monotone rise: no acceleration of the wrong sign on the way.
  for (size_t k = 1; k < r.v.size(); ++k) EXPECT_GE(r.v[k], r.v[k - 1] - 1e-12) << "step " << k;
}

TEST(CommandShaper, StopsAtAPositionLimitFromFullSpeedWithoutCrossingIt) {
  for (double q0 : {0.0, 0.9, 0.99}) {
    std::vector<double> desired(600, kV);  // always asks for full speed towards the limit
    const Trace r = drive(oneJoint(-1.0, 1.0), q0, desired);
    double a_peak, j_peak;
    peaks(r.v, a_peak, j_peak);
    EXPECT_LE(a_peak, kA * (1 + 1e-9)) << q0;
    EXPECT_LE(j_peak, kJ * (1 + 1e-9)) << q0;
    double q_max = -1e9;
    for (double q : r.q) q_max = std::max(q_max, q);
    EXPECT_LE(q_max, 1.0 + 1e-12) << "crossed the limit from " << q0;
    EXPECT_GT(r.q.back(), 0.97) << "stopped far before the limit from " << q0;
    EXPECT_NEAR(r.v.back(), 0.0, 1e-9);
  }
}

TEST(CommandShaper, IsDeterministic) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-4.0, 4.0);
  std::vector<double> desired;
  for (int k = 0; k < 1000; ++k) desired.push_back(U(rng));
  const Trace a = drive(oneJoint(-0.5, 0.5), 0.1, desired), b = drive(oneJoint(-0.5, 0.5), 0.1, desired);
  EXPECT_EQ(a.v, b.v);
  EXPECT_EQ(a.q, b.q);
}
