// Properties every controller must have: smooth switching, an unslowed
// retreat, determinism, no NaN, limits respected, the eq. (9) direction
// checked by finite differences, and the factory.
#include "controller_fixtures.hpp"

#include <sca/control/kinematics.hpp>
#include <sca/control/safety.hpp>
#include <sca/control/whole_body.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

using namespace sca;
using sca::test::asimo;

namespace {
const control::Vec3 kFig6Target(-0.1526, 0.0615, 1.3824);

double distanceAt(const control::RobotDescription& robot, const control::VecX& q, collision::ProximityReport& rep) {
  static thread_local control::KinematicData* data = nullptr;
  static thread_local std::unique_ptr<collision::DistanceBackend> be;
  if (data == nullptr) {
    data = new control::KinematicData(robot.kin);
    be = collision::makeBackend("ssl", robot.collision);
  }
  control::forwardKinematics(robot.kin, q, *data);
  be->update(data->X_WL);
  be->query({0.3, 0.1}, rep);
  return rep.has_min ? rep.min.distance : std::numeric_limits<double>::infinity();
}

/// A start posture whose minimum distance lies inside the yellow zone (left
/// forearm near the pelvis/thigh), found by lowering the shoulder roll.
control::VecX nearPosture(const control::RobotDescription& robot, double lo, double hi) {
  collision::ProximityReport rep;
  control::VecX q = robot.q_rest;
  const int roll = robot.kin.qIndex("l_shoulder_roll");
  const int elbow = robot.kin.qIndex("l_elbow_pitch");
  for (double r = 0.35; r > -0.6; r -= 0.01) {
    for (double e = -0.6; e > -2.0; e -= 0.05) {
      q[roll] = r;
      q[elbow] = e;
      const double d = distanceAt(robot, q, rep);
      if (d > lo && d < hi) return q;
    }
  }
  return control::VecX();
}

double peakJumpNear(const test::Recorder& rec, bool switching_only) {
  double peak = 0.0;
  for (size_t k = 1; k < rec.qdot.size(); ++k) {
    bool near = !switching_only;
    for (size_t j = (k > 5 ? k - 5 : 1); j <= std::min(rec.qdot.size() - 1, k + 5) && !near; ++j) {
      const bool a = rec.zone[j] >= control::Zone::Yellow, b = rec.zone[j - 1] >= control::Zone::Yellow;
      near = a != b;
    }
    if (near) peak = std::max(peak, (rec.qdot[k] - rec.qdot[k - 1]).cwiseAbs().maxCoeff());
  }
  return peak;
}
}  // namespace

TEST(Smoothness, QdotJumpWhenAvoidanceSwitchesIsBounded) {
  const auto& robot = asimo();
  auto cfg = test::config("nullspace-task-interval");
  runner::EpisodeRunner filtered(robot, cfg);
  cfg.params.tau_centre = 1e-6;
  cfg.params.tau_interval = 1e-6;
  runner::EpisodeRunner unfiltered(robot, cfg);
  test::Recorder a, b;
  const auto ra = filtered.run(test::oneTarget("fig6", 0, kFig6Target, 6.0), &a);
  const auto rb = unfiltered.run(test::oneTarget("fig6", 0, kFig6Target, 6.0), &b);
  const double ja = peakJumpNear(a, true), jb = peakJumpNear(b, true);
  std::printf("switching qdot jump: filtered %.4f rad/s, unfiltered %.4f rad/s\n", ja, jb);
  std::printf("filtered:   peak acceleration %.1f rad/s^2, peak jerk %.0f rad/s^3\n", ra.peak_acceleration, ra.peak_jerk);
  std::printf("unfiltered: peak acceleration %.1f rad/s^2, peak jerk %.0f rad/s^3\n", rb.peak_acceleration, rb.peak_jerk);
  // Bound: 0.1 rad/s per 5 ms step (20 rad/s^2) around every on/off switch
  // (measured 0.080 filtered against 0.19 with the filters off).
  EXPECT_LT(ja, 0.1);
  EXPECT_LE(ja, jb);
}

TEST(Retreat, MovingAwayFromANearPairKeepsFullTaskSpeed) {
  const auto& robot = asimo();
  const control::ControllerParams P;
  const control::VecX q0 = nearPosture(robot, P.red_zone + 0.01, P.yellow_zone - 0.015);
  ASSERT_EQ(q0.size(), robot.kin.nq) << "no start posture inside the yellow zone";
  collision::ProximityReport rep;
  distanceAt(robot, q0, rep);
  control::KinematicData data(robot.kin);
  control::forwardKinematics(robot.kin, q0, data);
  const int hand = robot.effector_links[0];
  const control::Vec3 x0 = data.X_WL[static_cast<size_t>(hand)].translation();
  // Away from the body: along the normal, oriented from the body to the arm.
  const bool arm_is_b = rep.min.link_b != robot.kin.linkIndex("pelvis") && rep.min.link_b != robot.kin.linkIndex("torso") &&
                        rep.min.link_b != robot.kin.linkIndex("l_thigh");
  const control::Vec3 away = arm_is_b ? rep.min.normal_W : control::Vec3(-rep.min.normal_W);
  runner::Episode ep = test::oneTarget("retreat", 0, x0 + 0.25 * away, 1.0);
  ep.q_start = q0;
  test::Recorder with, without;
  runner::EpisodeRunner(robot, test::config("nullspace-task-interval")).run(ep, &with);
  runner::EpisodeRunner(robot, test::config("none")).run(ep, &without);
  ASSERT_LT(with.d.front(), P.yellow_zone);
  // While the pair is inside the yellow zone, the hand moves as fast as without avoidance.
  int compared = 0;
  double min_ratio = 1e9;
  for (size_t k = 1; k < std::min(with.x0.size(), without.x0.size()); ++k) {
    if (with.d[k] >= P.yellow_zone) break;
    const double v_with = (with.x0[k] - with.x0[k - 1]).norm();
    const double v_without = (without.x0[k] - without.x0[k - 1]).norm();
    // Full speed: when the joint velocity limits bind, the safety stage gives
    // up the nullspace share (the avoidance push) before the task share.
    EXPECT_GE(v_with, 0.999 * v_without - 1e-12) << "step " << k;
    min_ratio = std::min(min_ratio, v_without > 0 ? v_with / v_without : 1.0);
    ++compared;
  }
  EXPECT_GT(compared, 3);
  std::printf("retreat: slowest step at %.3f of the speed without avoidance\n", min_ratio);
}

TEST(PrioritizedVelocity, ATaskTooFastForOneJointLeavesTheNullspaceShareItsRoom) {
  // Joint a: task part twice its limit. Joint b: no task part, a nullspace
  // share at half its limit. The task is scaled to a's limit, and b keeps its
  // share: dropping the share whenever the task alone is too fast stops every
  // nullspace motion (a reconfiguration move) while one slow joint is driven
  // at its limit.
  const control::KinematicModel& kin = asimo().kin;
  const int a = 0, b = 1;
  const double ma = kin.qdot_max[a], mb = kin.qdot_max[b];
  const control::VecX q = asimo().q_rest;
  control::VecX null_part = control::VecX::Zero(kin.nq), qdot = null_part;
  null_part[b] = 0.5 * mb;
  qdot[a] = 2.0 * ma;
  qdot[b] = null_part[b];
  control::applyJointSafetyPrioritized(kin, q, 1e-4, null_part, qdot);
  EXPECT_NEAR(qdot[a], ma, 1e-12);
  EXPECT_NEAR(qdot[b], 0.5 * mb, 1e-12);
  // A share that pushes the saturated joint on is given up entirely, and the
  // task part keeps its direction.
  null_part[a] = 0.1 * ma;
  qdot[a] = 2.0 * ma + null_part[a];
  qdot[b] = 0.5 * mb + null_part[b];
  control::applyJointSafetyPrioritized(kin, q, 1e-4, null_part, qdot);
  EXPECT_NEAR(qdot[a], ma, 1e-12);
  EXPECT_NEAR(qdot[b], 0.25 * mb, 1e-12);
}

TEST(Determinism, SameEpisodeTwiceIsBitIdentical) {
  for (const auto& name : control::controllerNames()) {
    runner::EpisodeRunner run(asimo(), test::config(name));
    test::Recorder a, b;
    run.run(test::oneTarget("fig6", 0, kFig6Target, 2.0), &a);
    run.run(test::oneTarget("fig6", 0, kFig6Target, 2.0), &b);
    ASSERT_EQ(a.qdot.size(), b.qdot.size()) << name;
    for (size_t k = 0; k < a.qdot.size(); ++k) ASSERT_TRUE(a.qdot[k] == b.qdot[k]) << name << " step " << k;
  }
}

TEST(Safety, NeverNaNAndLimitsRespectedOnBadInput) {
  const auto& robot = asimo();
  for (const auto& name : control::controllerNames()) {
    auto c = control::makeController(name, robot, control::ControllerParams{});
    control::KinematicData data(robot.kin);
    control::VecX q = robot.q_rest;
    // A joint exactly at its upper limit and a target far out of reach.
    const int elbow = robot.kin.qIndex("l_elbow_pitch");
    q[elbow] = robot.kin.q_upper[elbow];
    control::forwardKinematics(robot.kin, q, data);
    std::vector<control::Target> t(robot.effector_links.size());
    t[0].active = true;
    t[0].x_W = control::Vec3(5.0, 5.0, 5.0);
    collision::ProximityReport rep;
    distanceAt(robot, q, rep);
    control::StepInput in;
    in.model = &robot.kin;
    in.data = &data;
    in.q = &q;
    in.targets = &t;
    in.report = &rep;
    control::VecX qdot(robot.kin.nq);
    control::Diagnostics diag;
    c->reset(q);
    c->step(in, qdot, diag);
    ASSERT_TRUE(qdot.allFinite()) << name;
    for (int i = 0; i < robot.kin.nq; ++i) {
      EXPECT_LE(std::abs(qdot[i]), robot.kin.qdot_max[i] * (1 + 1e-12)) << name;
      EXPECT_LE(q[i] + qdot[i] * in.dt, robot.kin.q_upper[i] + 1e-12) << name;
      EXPECT_GE(q[i] + qdot[i] * in.dt, robot.kin.q_lower[i] - 1e-12) << name;
    }
  }
}

TEST(VirtualForce, JointShiftIncreasesTheDistanceFiniteDifference) {
  // Eq. (9): dq = C^-1 Jp^T k dx. Moving q along dq must increase |p| at the
  // rate n^T Jp dq = |Jp^T n|^2 (k / C), checked against the backend distance.
  const auto& robot = asimo();
  const control::ControllerParams P;
  const control::VecX q0 = nearPosture(robot, P.red_zone + 0.005, P.yellow_zone - 0.005);
  ASSERT_EQ(q0.size(), robot.kin.nq);
  collision::ProximityReport rep;
  const double d0 = distanceAt(robot, q0, rep);
  control::KinematicData data(robot.kin);
  control::forwardKinematics(robot.kin, q0, data);
  control::StepInput in;
  in.model = &robot.kin;
  in.data = &data;
  in.q = &q0;
  in.report = &rep;
  control::ClosestPair pair;
  pair.resize(robot.kin.nq);
  pair.compute(in);
  ASSERT_TRUE(pair.valid);
  control::VecX dq(robot.kin.nq);
  control::jointCentreShift(pair, control::virtualDisplacement(pair, P.yellow_zone), 1.0, 1.0, dq);
  ASSERT_GT(dq.norm(), 0.0);
  const control::VecX u = dq / dq.norm();
  const double predicted = (pair.Jp * u).dot(pair.n);
  const double eps = 1e-5;
  const double d1 = distanceAt(robot, q0 + eps * u, rep);
  const double fd = (d1 - d0) / eps;
  EXPECT_GT(predicted, 0.0);
  EXPECT_GT(d1, d0);
  EXPECT_NEAR(fd, predicted, 0.05 * std::abs(predicted) + 1e-6);
}

TEST(Factory, NamesAndUnknownName) {
  const auto names = control::controllerNames();
  EXPECT_EQ(names.size(), 5u);
  for (const auto& n : names) EXPECT_STREQ(control::makeController(n, asimo(), {})->name(), n.c_str());
  EXPECT_THROW(control::makeController("nope", asimo(), {}), std::invalid_argument);
}

// Joints outside the chains the controller may move (RobotDescription::
// locked_q, from a manifest's `chains`) hold their posture in every
// controller, and the random set does not use them either.
TEST(LockedJoints, HoldTheirPostureInEveryController) {
  control::RobotDescription robot = asimo();
  for (const char* name : {"waist_yaw", "base_z", "base_pitch", "base_roll", "l_shoulder_yaw", "r_wrist_yaw"})
    robot.locked_q.push_back(robot.kin.qIndex(name));
  const auto episodes = runner::randomEpisodes(robot, 8, 3, control::ControllerParams{}.yellow_zone, 3.0);
  // The generator kept the locked arm joints at rest: the targets differ from
  // those of the unlocked robot.
  const auto unlocked = runner::randomEpisodes(asimo(), 8, 3, control::ControllerParams{}.yellow_zone, 3.0);
  EXPECT_NE(episodes[0].targets[0].x_W, unlocked[0].targets[0].x_W);
  struct Watch : runner::TraceSink {
    explicit Watch(const control::RobotDescription& r) : robot(r) {}
    const control::RobotDescription& robot;
    double max_motion = 0.0, max_other = 0.0;
    void onStep(const runner::StepView& v) override {
      for (int i : robot.locked_q) max_motion = std::max(max_motion, std::abs((*v.q)[i] - robot.q_rest[i]));
      max_other = std::max(max_other, v.qdot->cwiseAbs().maxCoeff());
    }
  };
  for (const auto& name : control::controllerNames()) {
    runner::EpisodeRunner run(robot, test::config(name));
    Watch w(robot);
    for (const auto& ep : episodes) run.run(ep, &w);
    EXPECT_EQ(w.max_motion, 0.0) << name;
    EXPECT_GT(w.max_other, 0.1) << name << ": the other joints should move";
  }
}
