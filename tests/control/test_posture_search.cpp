// The posture search of a stalled arm (control/posture_search.hpp) and the
// reconfiguration it drives in the paper's controller. Oracles: forward
// kinematics of the result, the joint limits, and a distance query of the
// ssl backend made here, independent of the search's own check.
#include "controller_fixtures.hpp"
#include "reach_bound_check.hpp"

#include <sca/collision/backend.hpp>
#include <sca/control/kinematics.hpp>
#include <sca/control/nullspace_task_interval.hpp>
#include <sca/control/posture_search.hpp>
#include <sca/loop/loop.hpp>
#include <sca/modeling/collision_pairs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>

using namespace sca;
using sca::test::asimo;

namespace {

/// The check the runner gives the controller, counting its calls.
class SslCheck final : public loop::BackendPostureCheck {
 public:
  explicit SslCheck(const control::RobotDescription& robot) : loop::BackendPostureCheck("ssl", robot.collision, loop::LoopConfig{}.queryOptions()) {}
  bool closestPair(const control::KinematicData& data, const std::vector<char>& moved,
                   collision::PairDistance& out) noexcept override {
    ++calls;
    return loop::BackendPostureCheck::closestPair(data, moved, out);
  }
  int calls = 0;
};

/// Smallest fine-layer distance over pairs touching a moved link, at q.
/// Every pair within 0.3 m at q, on the fine layer (an independent query).
collision::ProximityReport reportAt(const control::RobotDescription& robot, const control::VecX& q) {
  control::KinematicData data(robot.kin);
  control::forwardKinematics(robot.kin, q, data);
  auto be = collision::makeBackend("ssl", robot.collision);
  be->update(data.X_WL);
  collision::ProximityReport rep;
  rep.entries.reserve(8192);
  be->query({0.3, 0.3}, rep);  // fine layer for every pair within 0.3 m
  return rep;
}

double clearanceAt(const control::RobotDescription& robot, const control::VecX& q, const std::vector<int>& arm) {
  const collision::ProximityReport rep = reportAt(robot, q);
  double d = std::numeric_limits<double>::infinity();
  for (const auto& e : rep.entries) {
    bool moved = false;
    for (int i : arm) moved = moved || robot.kin.moves(i, e.link_a) || robot.kin.moves(i, e.link_b);
    if (moved && e.layer == collision::Layer::Fine) d = std::min(d, e.distance);
  }
  return d;
}

/// Hand positions of random left-arm postures (rest elsewhere) with clearance above `clearance`.
std::vector<control::Vec3> reachableTargets(const control::RobotDescription& robot, const std::vector<int>& arm, int n,
                                            double clearance, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<control::Vec3> out;
  control::KinematicData data(robot.kin);
  while (static_cast<int>(out.size()) < n) {
    control::VecX q = robot.q_rest;
    for (int i : arm) q[i] = std::uniform_real_distribution<double>(robot.kin.q_lower[i], robot.kin.q_upper[i])(rng);
    if (clearanceAt(robot, q, arm) <= clearance) continue;
    control::forwardKinematics(robot.kin, q, data);
    out.push_back(data.X_WL[static_cast<size_t>(robot.effector_links[0])].translation());
  }
  return out;
}

control::PostureSearch::State runToEnd(control::PostureSearch& s, control::PostureCheck* check, double clearance,
                                       int* iterations) {
  int it = 0;
  while (s.state() == control::PostureSearch::State::Running && it < 100000) {
    s.iterate(1, check, clearance);
    ++it;
  }
  if (iterations) *iterations = it;
  return s.state();
}

}  // namespace

// The search's check judges a pair by the finest layer computed for it. A
// link whose coarse capsule is much larger than its fine primitives (a
// pedestal: 0.7 m coarse radius on Baxter) has coarse distances far below
// the fine ones; inside the warning zone the backend refines such a pair,
// and when no fine entry lies within the query radius the pair is farther
// than the radius, however deep the coarse overlap. Oracle: the fine
// distance computed here from the primitives.
TEST(BackendPostureCheck, JudgesARefinedPairByItsFineLayerNotByAFatCoarseCapsule) {
  collision::CollisionModel cm;
  cm.link_names = {"pedestal", "hand"};
  const auto prim = [](int link, collision::Layer layer, double radius) {
    collision::Primitive p;
    p.link = link;
    p.layer = layer;
    p.p0_L = p.p1_L = control::Vec3::Zero();
    p.radius = radius;
    return p;
  };
  cm.coarse = {prim(0, collision::Layer::Coarse, 0.7), prim(1, collision::Layer::Coarse, 0.03)};
  cm.fine = {prim(0, collision::Layer::Fine, 0.05), prim(1, collision::Layer::Fine, 0.03)};
  collision::finalizeModel(cm, {-1, -1}, {});
  ASSERT_EQ(cm.allowed_pairs.size(), 1u);
  const collision::QueryOptions options{0.2, 0.1};
  loop::BackendPostureCheck check("ssl", cm, options);
  control::KinematicModel km;
  control::KinematicData data(km);
  data.X_WL.assign(2, control::Pose::Identity());
  const std::vector<char> moved{0, 1};
  struct Case {
    double x;         // hand centre from the pedestal's [m]
    bool expect_pair; // a pair within the query radius
    double expect_d;  // its distance [m]
  };
  // Coarse -0.13 m, fine 0.52 m: beyond the radius. Coarse -0.53 m, fine
  // 0.12 m: the fine entry. Coarse 0.17 m (beyond the warning zone, not
  // refined): the coarse entry, a lower bound of the fine 0.82 m.
  for (const Case& c : {Case{0.6, false, 0.0}, Case{0.2, true, 0.2 - 0.08}, Case{0.9, true, 0.9 - 0.73}}) {
    data.X_WL[1].translation() = control::Vec3(c.x, 0.0, 0.0);
    collision::PairDistance out;
    const bool found = check.closestPair(data, moved, out);
    EXPECT_EQ(found, c.expect_pair) << "hand at " << c.x << " m: reported " << out.distance << " m";
    if (found && c.expect_pair) {
      EXPECT_NEAR(out.distance, c.expect_d, 1e-12) << "hand at " << c.x << " m";
    }
  }
}

TEST(PostureSearch, ArmJointsAreTheJointsThatMoveOneHandPosition) {
  const auto& robot = asimo();
  control::PostureSearch s(robot);
  std::vector<std::string> names;
  for (int i : s.armJoints(0)) names.push_back(robot.kin.q_names[static_cast<size_t>(i)]);
  // The wrist yaw turns about an axis through the hand origin: it cannot move it.
  const std::vector<std::string> expected = {"l_shoulder_pitch", "l_shoulder_roll", "l_shoulder_yaw", "l_elbow_pitch"};
  EXPECT_EQ(names, expected);
  // ... but it turns the hand's geometry, so the body the clearance step may
  // move includes it (and the head, which moves no effector, stays out).
  const auto& body = s.bodyJoints();
  const auto in_body = [&](const char* j) {
    return std::find(body.begin(), body.end(), robot.kin.qIndex(j)) != body.end();
  };
  EXPECT_TRUE(in_body("l_wrist_yaw"));
  EXPECT_TRUE(in_body("r_wrist_yaw"));
  EXPECT_TRUE(in_body("l_elbow_pitch"));
  EXPECT_FALSE(in_body("neck_yaw"));
}

TEST(PostureSearch, FindsReachingPosturesWithinLimitsAndClearance) {
  const auto& robot = asimo();
  const double clearance = control::ControllerParams{}.yellow_zone;
  control::PostureSearch s(robot);
  SslCheck check(robot);
  const auto& arm = s.armJoints(0);
  const auto targets = reachableTargets(robot, arm, 30, clearance, 17);
  control::KinematicData data(robot.kin);
  int found = 0;
  for (const auto& x : targets) {
    s.start(0, robot.q_rest, x);
    if (runToEnd(s, &check, clearance, nullptr) != control::PostureSearch::State::Found) continue;
    ++found;
    const control::VecX& q = s.result();
    control::forwardKinematics(robot.kin, q, data);
    const control::Vec3 hand = data.X_WL[static_cast<size_t>(robot.effector_links[0])].translation();
    EXPECT_LT((hand - x).norm(), control::PostureSearch::kTolerance);
    for (int i = 0; i < robot.kin.nq; ++i) {
      EXPECT_GE(q[i], robot.kin.q_lower[i]);
      EXPECT_LE(q[i], robot.kin.q_upper[i]);
    }
    EXPECT_GT(clearanceAt(robot, q, s.bodyJoints()), clearance);
    // Joints outside the body (walking DOFs, legs, head) keep the start
    // posture, here the rest posture.
    const auto& body = s.bodyJoints();
    for (int i = 0; i < robot.kin.nq; ++i)
      if (std::find(body.begin(), body.end(), i) == body.end()) {
        EXPECT_EQ(q[i], robot.q_rest[i]) << robot.kin.q_names[i];
      }
  }
  std::printf("posture search: %d of %zu reachable targets found\n", found, targets.size());
  EXPECT_GE(found,
            27);  // measured 30/30; a few may need more than kMaxSeeds seeds
}

// With both hands given targets, the search for the left hand keeps the right
// hand on its target: the posture it finds is one the body can hold with
// both (the trunk moves for the left hand only as far as the right arm can
// make up for it). Oracle: forward kinematics of the result.
TEST(PostureSearch, KeepsTheOtherEffectorOnItsTarget) {
  const auto& robot = asimo();
  const double clearance = control::ControllerParams{}.yellow_zone;
  control::PostureSearch s(robot);
  SslCheck check(robot);
  const auto targets_l = reachableTargets(robot, s.armJoints(0), 10, clearance, 23);
  control::KinematicData data(robot.kin);
  // The start: the right hand on a target it reaches with the waist turned.
  control::VecX q0 = robot.q_rest;
  const auto waist =
      std::find(robot.kin.q_names.begin(), robot.kin.q_names.end(), "waist_yaw") - robot.kin.q_names.begin();
  ASSERT_LT(waist, robot.kin.nq);
  q0[waist] = 0.35;
  control::forwardKinematics(robot.kin, q0, data);
  std::vector<control::Target> targets(2);
  targets[1] = {true, data.X_WL[static_cast<size_t>(robot.effector_links[1])].translation()};
  int found = 0, trunk_moved = 0;
  for (const auto& x : targets_l) {
    targets[0] = {true, x};
    s.start(0, q0, targets);
    if (runToEnd(s, &check, clearance, nullptr) != control::PostureSearch::State::Found) continue;
    ++found;
    control::forwardKinematics(robot.kin, s.result(), data);
    EXPECT_LT((data.X_WL[static_cast<size_t>(robot.effector_links[0])].translation() - x).norm(),
              control::PostureSearch::kTolerance);
    EXPECT_LT((data.X_WL[static_cast<size_t>(robot.effector_links[1])].translation() - targets[1].x_W).norm(),
              control::PostureSearch::kTolerance);
    EXPECT_GT(clearanceAt(robot, s.result(), s.bodyJoints()), clearance);
    if (std::abs(s.result()[waist] - q0[waist]) > 1e-3) ++trunk_moved;
  }
  std::printf(
      "posture search with the other hand held: %d of %zu found, %d "
      "moved the waist\n",
      found, targets_l.size(), trunk_moved);
  EXPECT_GE(found, 8);
  EXPECT_GT(trunk_moved, 0) << "the trunk is one of the search's variables";
}

// The search weighs the joints as the controller's J# does, slow joints
// included (velocity_weight_ref): a trunk joint that moves at 0.013 rad/s
// (as PR2's torso lift, 0.013 m/s) would need seconds for the move a found
// posture asks of it, so the search leaves it nearly where it is and the
// arms make up for it. The targets of the test above, from the rest posture.
TEST(PostureSearch, LeavesASlowTrunkJointNearlyWhereItIs) {
  control::RobotDescription robot = asimo();
  const auto waist =
      std::find(robot.kin.q_names.begin(), robot.kin.q_names.end(), "waist_yaw") - robot.kin.q_names.begin();
  ASSERT_LT(waist, robot.kin.nq);
  const double clearance = control::ControllerParams{}.yellow_zone;
  const auto largestWaistMove = [&](const control::RobotDescription& r, int* found) {
    control::PostureSearch s(r);
    SslCheck check(r);
    const auto targets_l = reachableTargets(r, s.armJoints(0), 10, clearance, 23);
    control::KinematicData data(r.kin);
    const control::VecX q0 = r.q_rest;  // the waist at rest: seeds hold it there, so only the steps move it
    control::forwardKinematics(r.kin, q0, data);
    std::vector<control::Target> targets(2);
    targets[1] = {true, data.X_WL[static_cast<size_t>(r.effector_links[1])].translation()};
    double largest = 0.0;
    *found = 0;
    for (const auto& x : targets_l) {
      targets[0] = {true, x};
      s.start(0, q0, targets);
      if (runToEnd(s, &check, clearance, nullptr) != control::PostureSearch::State::Found) continue;
      ++*found;
      control::forwardKinematics(r.kin, s.result(), data);
      EXPECT_LT((data.X_WL[static_cast<size_t>(r.effector_links[0])].translation() - x).norm(),
                control::PostureSearch::kTolerance);
      largest = std::max(largest, std::abs(s.result()[waist] - q0[waist]));
    }
    return largest;
  };
  int found_fast = 0, found_slow = 0;
  const double fast = largestWaistMove(robot, &found_fast);
  robot.kin.qdot_max[waist] = 0.013;
  const double slow = largestWaistMove(robot, &found_slow);
  std::printf(
      "largest waist move of a found posture: %.4f rad (%d found), with the waist at 0.013 rad/s %.4f rad (%d "
      "found)\n",
      fast, found_fast, slow, found_slow);
  EXPECT_GT(fast, 0.2);   // measured 0.68 rad
  EXPECT_LT(slow, 0.05);  // measured 0.012 rad
  EXPECT_GE(found_slow, 8);
}

TEST(PostureSearch, GivesUpOnAnUnreachableTargetWithinItsBudget) {
  const auto& robot = asimo();
  control::ControllerParams p;  // the budget itself: the reach bound would refuse this target at once
  p.search_reach_check = 0.0;
  control::PostureSearch s(robot, p);
  s.start(0, robot.q_rest, control::Vec3(2.0, 0.0, 1.0));  // 2 m in front: beyond the arm
  int iterations = 0;
  EXPECT_EQ(runToEnd(s, nullptr, 0.05, &iterations), control::PostureSearch::State::Failed);
  EXPECT_LE(iterations, (control::PostureSearch::kMaxSeeds + static_cast<int>(p.search_near_seeds)) *
                            (control::PostureSearch::kMaxIterations + 1));
}

// The reach bound (search_reach_check): over random postures of ASIMO's
// body joints each hand stays within it, the farthest sample comes within
// 20 % of it, and a target beyond it fails the search before any iteration.
TEST(PostureSearch, RefusesOnlyTargetsBeyondTheBoundOnTheHandsReach) {
  const auto& robot = asimo();
  for (int e = 0; e < 2; ++e) {
    const double tight = sca::test::expectReachBoundHolds(robot, e, 20000, 5 + static_cast<unsigned>(e));
    std::printf("  effector %d: farthest sample %.3f of the bound\n", e, tight);
    EXPECT_GT(tight, 0.8);
  }
}

// The near seeds (search_near_seeds): for an arm stalled at q0 with its
// target reachable from a posture nearby (each arm joint within 0.15 rad),
// the search finds a posture closer to q0 than the random seeds alone do.
// They draw from a stream of their own: a search that goes on past them to
// the random seeds finds bit for bit what it finds without them (targets
// from random postures, searched from rest). Oracles: the same searches with
// search_near_seeds 0, and joint distances of the results.
TEST(PostureSearch, NearSeedsFindShortMovesAndLeaveTheRandomSeedsAsTheyWere) {
  const auto& robot = asimo();
  const double clearance = control::ControllerParams{}.yellow_zone;
  control::ControllerParams on, off;
  off.search_near_seeds = 0.0;
  ASSERT_GT(on.search_near_seeds, 0.0);
  const int near = static_cast<int>(on.search_near_seeds);
  control::PostureSearch a(robot, on), b(robot, off);
  SslCheck check(robot);
  const auto& arm = a.armJoints(0);
  std::mt19937 rng(31);
  control::KinematicData data(robot.kin);
  double dist_on = 0.0, dist_off = 0.0;
  int both = 0, found_on = 0, found_off = 0;
  for (int n = 0; both < 20 && n < 2000; ++n) {
    control::VecX q0 = robot.q_rest, q1;
    for (int i : arm) q0[i] = std::uniform_real_distribution<double>(robot.kin.q_lower[i], robot.kin.q_upper[i])(rng);
    q1 = q0;
    for (int i : arm)
      q1[i] = std::clamp(q0[i] + std::uniform_real_distribution<double>(-0.15, 0.15)(rng), robot.kin.q_lower[i],
                         robot.kin.q_upper[i]);
    if (clearanceAt(robot, q0, arm) <= clearance || clearanceAt(robot, q1, arm) <= clearance) continue;
    control::forwardKinematics(robot.kin, q1, data);
    const control::Vec3 x = data.X_WL[static_cast<size_t>(robot.effector_links[0])].translation();
    a.start(0, q0, x);
    b.start(0, q0, x);
    const bool fa = runToEnd(a, &check, clearance, nullptr) == control::PostureSearch::State::Found;
    const bool fb = runToEnd(b, &check, clearance, nullptr) == control::PostureSearch::State::Found;
    found_on += fa ? 1 : 0;
    found_off += fb ? 1 : 0;
    if (!fa || !fb) continue;
    ++both;
    double da = 0.0, db = 0.0;
    for (int i : a.bodyJoints()) {
      da = std::max(da, std::abs(a.result()[i] - q0[i]));
      db = std::max(db, std::abs(b.result()[i] - q0[i]));
    }
    dist_on += da;
    dist_off += db;
  }
  std::printf("near targets: found %d with near seeds, %d without; mean largest joint move %.3f vs %.3f rad over %d\n",
              found_on, found_off, dist_on / both, dist_off / both, both);
  ASSERT_EQ(both, 20);
  EXPECT_GE(found_on, found_off);
  EXPECT_LT(dist_on, 0.5 * dist_off);
  // Past the near seeds, the same search: with 3 iterations per seed most
  // seeds end unconverged, so most searches go on past the near ones.
  on.search_max_iterations = off.search_max_iterations = 3;
  control::PostureSearch c(robot, on), d(robot, off);
  const auto targets = reachableTargets(robot, arm, 30, clearance, 37);
  int past = 0;
  for (const auto& x : targets) {
    c.start(0, robot.q_rest, x);
    d.start(0, robot.q_rest, x);
    const auto sa = runToEnd(c, &check, clearance, nullptr), sb = runToEnd(d, &check, clearance, nullptr);
    if (c.seeds() <= near) continue;  // found by a near seed
    ++past;
    EXPECT_EQ(sa, sb);
    EXPECT_EQ(c.seeds() - near, d.seeds());
    if (sa == control::PostureSearch::State::Found && sb == sa) {
      EXPECT_TRUE(c.result() == d.result());
    }
  }
  std::printf("%d of %zu far searches went past the near seeds\n", past, targets.size());
  EXPECT_GE(past, 10);
}

// search_seed_wrists starts only the wrists that turn geometry at random:
// ASIMO's hand capsules lie on its wrist yaw axis, so turning the yaw
// changes no distance, and its searches are bit-identical with the switch on
// and off (a draw for the yaw would change every later seed). Searches
// with 3 iterations per seed, so that most run through more than the first
// cycle of four seeds, after which the wrists would be drawn. Oracle: the
// same searches with the switch off.
TEST(PostureSearch, SeedsNoWristThatTurnsNoGeometry) {
  const auto& robot = asimo();
  const double clearance = control::ControllerParams{}.yellow_zone;
  control::ControllerParams on, off;
  on.search_max_iterations = off.search_max_iterations = 3;
  off.search_seed_wrists = 0.0;
  ASSERT_NE(on.search_seed_wrists, 0.0);
  control::PostureSearch a(robot, on), b(robot, off);
  SslCheck check_a(robot), check_b(robot);
  const auto targets = reachableTargets(robot, a.armJoints(0), 20, clearance, 23);
  int found = 0, long_searches = 0;
  for (const auto& x : targets) {
    a.start(0, robot.q_rest, x);
    b.start(0, robot.q_rest, x);
    int it_a = 0, it_b = 0;
    const auto sa = runToEnd(a, &check_a, clearance, &it_a), sb = runToEnd(b, &check_b, clearance, &it_b);
    ASSERT_EQ(sa, sb);
    EXPECT_EQ(it_a, it_b);
    long_searches += it_a > 4 * (on.search_max_iterations + 1) ? 1 : 0;
    if (sa != control::PostureSearch::State::Found) continue;
    ++found;
    EXPECT_EQ(0, std::memcmp(a.result().data(), b.result().data(), sizeof(double) * static_cast<size_t>(robot.kin.nq)));
  }
  std::printf("%d of %zu found, %d past the first four seeds\n", found, targets.size(), long_searches);
  EXPECT_GE(long_searches, 5);
}

TEST(PostureSearch, IsDeterministicAcrossResets) {
  const auto& robot = asimo();
  control::PostureSearch a(robot), b(robot);
  const control::Vec3 x(-0.037, 0.460, 1.468);  // overhead, left
  for (int round = 0; round < 2; ++round) {
    a.reset();
    b.reset();
    a.start(0, robot.q_rest, x);
    b.start(0, robot.q_rest, x);
    ASSERT_EQ(runToEnd(a, nullptr, 0.0, nullptr), control::PostureSearch::State::Found);
    ASSERT_EQ(runToEnd(b, nullptr, 0.0, nullptr), control::PostureSearch::State::Found);
    EXPECT_EQ(0, std::memcmp(a.result().data(), b.result().data(), sizeof(double) * static_cast<size_t>(robot.kin.nq)));
  }
}

// Both hands overhead (the hand positions of a random posture of the 2007 set,
// arms raised forward with shoulder pitch near -3). From the rest posture the
// arms rise sideways until shoulder roll and yaw sit at their limits, 25-35 mm
// short: a constrained local minimum no joint velocity gets out of.
TEST(Reconfiguration, ReachesOverheadTargetsAJointLimitMinimumHolds) {
  const auto& robot = asimo();
  runner::Episode ep;
  ep.name = "overhead";
  ep.duration = 6.0;
  ep.targets.push_back({0.0, 0, control::Vec3(-0.036769185455615375, 0.4604425292466346, 1.468179631721568)});
  ep.targets.push_back({0.0, 1, control::Vec3(-0.12531791794372804, -0.3039320891917772, 1.4557325934878538)});
  auto cfg = test::config("nullspace-task-interval");
  const auto with = runner::EpisodeRunner(robot, cfg).run(ep);
  cfg.params.reconfigure_after = 0.0;  // off
  const auto without = runner::EpisodeRunner(robot, cfg).run(ep);
  std::printf(
      "overhead: with reconfiguration %d/2 (error %.4f m), without "
      "%d/2 (error %.4f m)\n",
      with.targets_reached, with.final_error, without.targets_reached, without.final_error);
  EXPECT_GT(without.final_error, 0.005) << "the local minimum should hold the arms without reconfiguration";
  EXPECT_EQ(with.status, "reached");
  EXPECT_LT(with.final_error, 1e-3);
  EXPECT_FALSE(with.red_zone_entered);
  EXPECT_FALSE(with.walked) << "a reachable target must not make the robot walk";
  EXPECT_EQ(with.joint_limit_violations, 0);
  EXPECT_EQ(with.nan_count, 0);
}

TEST(Reconfiguration, CountsItsMovesAndResetsWithTheEpisode) {
  const auto& robot = asimo();
  control::ControllerParams P;
  control::NullspaceTaskIntervalController c(robot, P);
  SslCheck check(robot);
  auto be = collision::makeBackend("ssl", robot.collision);
  control::KinematicData data(robot.kin);
  collision::ProximityReport rep;
  rep.entries.reserve(8192);
  std::vector<control::Target> targets(2);
  targets[0] = {true, control::Vec3(-0.036769185455615375, 0.4604425292466346, 1.468179631721568)};
  targets[1] = {true, control::Vec3(-0.12531791794372804, -0.3039320891917772, 1.4557325934878538)};
  control::VecX q = robot.q_rest, qdot = control::VecX::Zero(robot.kin.nq);
  control::Diagnostics diag;
  control::StepInput in;
  in.model = &robot.kin;
  in.data = &data;
  in.q = &q;
  in.targets = &targets;
  in.report = &rep;
  in.posture_check = &check;
  c.reset(q);
  for (int k = 0; k < 1200; ++k) {
    control::forwardKinematics(robot.kin, q, data);
    be->update(data.X_WL);
    be->query({0.2, 0.1}, rep);
    c.step(in, qdot, diag);
    q += qdot * in.dt;
  }
  EXPECT_GE(c.reconfigurations(), 1);
  EXPECT_GT(check.calls, 0) << "the search must judge its postures through the caller's check";
  control::forwardKinematics(robot.kin, q, data);
  for (size_t e = 0; e < 2; ++e)
    EXPECT_LT((data.X_WL[static_cast<size_t>(robot.effector_links[e])].translation() - targets[e].x_W).norm(), 1e-3);
  c.reset(robot.q_rest);
  EXPECT_EQ(c.reconfigurations(), 0);
}

// `sca pairs` writes a rest posture clear of the yellow zone when the
// manifest has none (modeling::clearRestPosture). From an ASIMO rest posture
// with the left forearm pushed into the pelvis' yellow zone it finds one
// nearby; an independent query of the result checks the clearance.
TEST(ClearRestPosture, PushesAPairOutOfTheYellowZoneNearby) {
  control::RobotDescription robot = asimo();
  const double yz = control::ControllerParams{}.yellow_zone;
  robot.q_rest[robot.kin.qIndex("l_shoulder_roll")] = -0.25;
  robot.q_rest[robot.kin.qIndex("l_elbow_pitch")] = -0.1;
  std::vector<int> all;
  for (int i = 0; i < robot.kin.nq; ++i) all.push_back(i);
  ASSERT_LT(clearanceAt(robot, robot.q_rest, all), yz) << "the start posture should be inside the yellow zone";
  control::VecX q;
  std::string worst;
  ASSERT_TRUE(modeling::clearRestPosture(robot, yz, q, worst)) << worst;
  EXPECT_GE(clearanceAt(robot, q, all), yz) << worst;
  for (int i = 0; i < robot.kin.nq; ++i) {
    EXPECT_GE(q[i], robot.kin.q_lower[i]);
    EXPECT_LE(q[i], robot.kin.q_upper[i]);
  }
  EXPECT_LT((q - robot.q_rest).cwiseAbs().maxCoeff(), 0.8) << "the posture should stay near the given one";
  // Already clear: unchanged.
  control::VecX q2;
  ASSERT_TRUE(modeling::clearRestPosture(asimo(), yz, q2, worst));
  EXPECT_EQ(q2, asimo().q_rest);
}

// With a far aim (the warning zone, as `sca pairs` writes it) the pairs
// between limbs, here the left forearm against the pelvis, are pushed on
// towards it, while every pair still clears the yellow zone. A link belongs
// to an arm when a joint that moves that hand and no other moves it.
TEST(ClearRestPosture, PushesPairsBetweenLimbsOnTowardsTheFarAim) {
  control::RobotDescription robot = asimo();
  const control::ControllerParams P;
  robot.q_rest[robot.kin.qIndex("l_shoulder_roll")] = -0.25;
  robot.q_rest[robot.kin.qIndex("l_elbow_pitch")] = -0.1;
  std::vector<int> arm_of_link(robot.kin.link_names.size(), -1);
  for (int e = 0; e < static_cast<int>(robot.effector_links.size()); ++e)
    for (int i = 0; i < robot.kin.nq; ++i) {
      bool own = robot.kin.moves(i, robot.effector_links[static_cast<size_t>(e)]);
      for (int k = 0; k < static_cast<int>(robot.effector_links.size()); ++k)
        own = own && (k == e || !robot.kin.moves(i, robot.effector_links[static_cast<size_t>(k)]));
      for (size_t l = 0; own && l < arm_of_link.size(); ++l)
        if (robot.kin.moves(i, static_cast<int>(l))) arm_of_link[l] = e;
    }
  const auto between = [&](const control::VecX& q) {
    const collision::ProximityReport rep = reportAt(robot, q);
    double d = std::numeric_limits<double>::infinity();
    for (const auto& e : rep.entries) {
      const int a = arm_of_link[static_cast<size_t>(e.link_a)], b = arm_of_link[static_cast<size_t>(e.link_b)];
      if (e.layer == collision::Layer::Fine && !(a >= 0 && a == b)) d = std::min(d, e.distance);
    }
    return d;
  };
  std::vector<int> all;
  for (int i = 0; i < robot.kin.nq; ++i) all.push_back(i);
  control::VecX q_near, q_far;
  std::string worst;
  ASSERT_TRUE(modeling::clearRestPosture(robot, P.yellow_zone, q_near, worst));
  ASSERT_TRUE(modeling::clearRestPosture(robot, P.yellow_zone, q_far, worst, 3000, P.warning_zone)) << worst;
  EXPECT_GE(clearanceAt(robot, q_far, all), P.yellow_zone) << worst;
  EXPECT_GT(between(q_far), between(q_near) + 0.02) << between(q_near) << " -> " << between(q_far);
  std::printf("between limbs: %.4f m (yellow zone only) -> %.4f m (towards the warning zone)\n", between(q_near),
              between(q_far));
}
