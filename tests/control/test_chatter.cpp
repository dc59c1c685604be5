// The chatter count (control/chatter.hpp) and the closed loop on the bundled
// 100-target set: the paper's controller at its defaults commands no
// period-two oscillation, also in the episodes near singular, joint-limited
// arms where the discrete step is stiffest.
#include <sca/control/chatter.hpp>
#include <sca/control/robot.hpp>
#include <sca/loop/loop.hpp>
#include <sca/runner/episode.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace {

using sca::control::ChatterStats;
using sca::control::VecX;
constexpr double kDt = 0.005;

std::vector<VecX> oneJoint(const std::vector<double>& v) {
  std::vector<VecX> out;
  for (double x : v) {
    VecX q = VecX::Zero(2);
    q[1] = x;
    out.push_back(q);
  }
  return out;
}

const sca::control::RobotDescription& asimoRobot() {
  static const auto robot = sca::control::loadRobot(std::string(SCA_SOURCE_DIR) + "/models/asimo");
  return robot;
}

// The bundled set (models/asimo/random-100.yaml: seed 2007, clearance 50 mm,
// 6 s), one episode on the loop for its full 1,200 steps; the commands.
std::vector<VecX> runEpisode(int index, const sca::control::ControllerParams& params) {
  const auto& robot = asimoRobot();
  static const auto episodes = sca::runner::randomEpisodes(robot, 100, 2007, 0.05, 0.0);
  sca::loop::LoopConfig cfg;
  cfg.params = params;
  sca::loop::Loop loop(robot, cfg);
  loop.reset(robot.q_rest);
  for (const auto& t : episodes.at(static_cast<size_t>(index)).targets) loop.setTarget(t.effector, t.x_W);
  std::vector<VecX> qdot;
  for (int k = 0; k < 1200; ++k) {
    loop.step();
    qdot.push_back(loop.qdot());
  }
  return qdot;
}

double peakJump(const std::vector<VecX>& qdot) {
  double peak = 0.0;
  for (size_t k = 1; k < qdot.size(); ++k) peak = std::max(peak, (qdot[k] - qdot[k - 1]).cwiseAbs().maxCoeff());
  return peak;
}

// The episodes of the bundled set near singular, joint-limited arms (both
// shoulder rolls at their limits, targets out of reach by 3 cm) in which
// lambda = damping alone lets the step overshoot.
const int kStiffEpisodes[] = {32, 44, 83};

}  // namespace

TEST(ChatterCount, AlternatingCommandIsChatterFromTheFirstToTheLastAlternatingStep) {
  // -1, +1, -1, ... rad/s: |a| = 400 rad/s^2, the sign flips every step.
  std::vector<double> v(3, 0.0);
  for (int k = 0; k < 10; ++k) v.push_back(k % 2 == 0 ? -1.0 : 1.0);
  for (int k = 0; k < 5; ++k) v.push_back(1.0);
  const ChatterStats s = sca::control::countChatter(oneJoint(v), kDt);
  // Steps 3..12 alternate (step 3's acceleration is the first -1 from 0).
  EXPECT_EQ(s.steps, 10);
  EXPECT_EQ(s.joint_steps, 10);
  EXPECT_EQ(s.longest_run, 10);
  EXPECT_EQ(s.joints, 1);
}

TEST(ChatterCount, ThreeAlternationsSmoothRampsAndSmallWiggleAreNot) {
  // Three alternating accelerations (a start, an overshoot and a stop) are
  // not chatter: the run must be four steps long.
  EXPECT_EQ(sca::control::countChatter(oneJoint({0, 1, 0.2, 0.9, 0.9, 0.9}), kDt).steps, 0);
  EXPECT_EQ(sca::control::countChatter(oneJoint({0, 1, 0.2, 0.9, 0.1, 0.1}), kDt).steps, 4);
  // A ramp to 3 rad/s and back: large accelerations of one sign, then the other.
  std::vector<double> ramp;
  for (int k = 0; k <= 30; ++k) ramp.push_back(0.1 * k);
  for (int k = 30; k >= 0; --k) ramp.push_back(0.1 * k);
  EXPECT_EQ(sca::control::countChatter(oneJoint(ramp), kDt).steps, 0);
  // Alternation of +-0.02 rad/s: |a| = 8 rad/s^2, below the 10 rad/s^2 threshold.
  std::vector<double> wiggle;
  for (int k = 0; k < 40; ++k) wiggle.push_back(k % 2 == 0 ? 0.02 : -0.02);
  EXPECT_EQ(sca::control::countChatter(oneJoint(wiggle), kDt).steps, 0);
  EXPECT_GT(sca::control::countChatter(oneJoint(wiggle), kDt, 5.0).steps, 30);
}

TEST(ChatterCount, StepsOfSeveralJointsCountOnce) {
  std::vector<VecX> q;
  for (int k = 0; k < 8; ++k) {
    VecX v(3);
    v << (k % 2 == 0 ? 1.0 : -1.0), (k % 2 == 0 ? -1.0 : 1.0), 0.0;
    q.push_back(v);
  }
  const ChatterStats s = sca::control::countChatter(q, kDt);
  EXPECT_EQ(s.steps, 7);
  EXPECT_EQ(s.joint_steps, 14);
  EXPECT_EQ(s.joints, 2);
}

TEST(ChatterInTheLoop, StiffEpisodesOfTheBundledSetCommandNoPeriodTwoOscillation) {
  // On both streams: unshaped (command_shaping = 0) the cause is shown
  // removed in the control law, not hidden by the jerk-limited stage.
  for (const double shaping : {0.0, 1.0})
    for (int e : kStiffEpisodes) {
      sca::control::ControllerParams params;
      params.command_shaping = shaping;
      const std::vector<VecX> qdot = runEpisode(e, params);
      const ChatterStats s = sca::control::countChatter(qdot, kDt);
      std::printf("random-%d, command_shaping %.0f: %ld chatter steps (%ld joint-steps, longest run %d), peak qdot "
                  "jump %.3f rad/s\n",
                  e, shaping, s.steps, s.joint_steps, s.longest_run, peakJump(qdot));
      EXPECT_EQ(s.steps, 0) << "random-" << e << ", command_shaping " << shaping;
    }
}

TEST(ChatterInTheLoop, WithoutTheStepStableDampingTheStiffEpisodesChatter) {
  // The test has teeth: lambda_max = damping alone (step_damping_length = 0)
  // overshoots the stiff equilibrium of these episodes by a factor below -1.
  sca::control::ControllerParams off;
  off.step_damping_length = 0.0;
  // On the unshaped stream, where the fault of the law shows: the
  // jerk-limited stage bounds every change of the command and would mask it.
  off.command_shaping = 0.0;
  // Without the release of the other hand in a whole-body move: with it,
  // random-44 moves both arms to a found posture and does not settle at
  // its stiff equilibrium.
  off.move_carry_error = 0.0;
  // Without the stall test far from the target: with it, random-44's slow
  // approach counts as a stall and a reconfiguration takes the arm away
  // from the stiff equilibrium.
  off.stall_far_ratio = 0.0;
  for (int e : kStiffEpisodes) {
    const ChatterStats s = sca::control::countChatter(runEpisode(e, off), kDt);
    std::printf("random-%d, step_damping_length 0: %ld chatter steps, longest run %d\n", e, s.steps, s.longest_run);
    EXPECT_GE(s.steps, 4) << "random-" << e;
  }
}

TEST(ChatterInTheLoop, WholeBundledSetHasNoChatter) {
  const sca::control::ControllerParams defaults;
  long steps = 0;
  int episodes = 0;
  double peak = 0.0;
  for (int e = 0; e < 100; ++e) {
    const std::vector<VecX> qdot = runEpisode(e, defaults);
    const ChatterStats s = sca::control::countChatter(qdot, kDt);
    steps += s.steps;
    episodes += s.steps > 0 ? 1 : 0;
    peak = std::max(peak, peakJump(qdot));
  }
  std::printf("bundled set: %d episodes with chatter, %ld chatter steps, peak qdot jump %.3f rad/s\n", episodes, steps,
              peak);
  EXPECT_EQ(steps, 0);
}
