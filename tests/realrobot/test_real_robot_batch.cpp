// The two-command path on the public robots of ../shared/robots, through the
// real binary: `sca fit URDF --pairs` (capsules, manifest, pair exclusions
// and a rest posture clear of the yellow zone), then a seeded batch of 1,000
// random targets for both hands with the paper's controller. Skips with a
// message when a robot folder is absent.
//
// The reach floor is a rate: H1 reaches 99.6 % of these 2,000 targets (99.1 %
// when a whole-body move leaves the other hand's task on, move_carry_error
// 0). A sample of 200 targets (a standard deviation of 0.65 %) cannot tell
// a rate above the floor from one below it; 2,000 targets (0.2 %) can.
#include "../cli/cli_test_util.hpp"
#include "../control/reach_bound_check.hpp"

#include <sca/collision/backend.hpp>
#include <sca/control/kinematics.hpp>
#include <sca/control/posture_search.hpp>
#include <sca/control/robot.hpp>
#include <sca/loop/loop.hpp>
#include <sca/modeling/collision_pairs.hpp>
#include <sca/runner/episode.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <regex>
#include <utility>

using sca::testing::Scratch;
namespace fs = std::filesystem;

namespace {

struct BatchCase {
  const char* folder;
  const char* urdf;          // inside the folder
  const char* package_root;  // inside the folder
  double reach_guard;        // at least this fraction reached within 1 mm
};

class RealRobotBatch : public ::testing::TestWithParam<BatchCase> {};

double number(const std::string& json, const std::string& key) {
  const std::regex re("\"" + key + "\": *([-0-9.eE+]+)");
  std::smatch m;
  if (!std::regex_search(json, m, re)) return std::nan("");
  return std::stod(m[1]);
}

/// The rest posture `sca fit --pairs` wrote bends every arm off the
/// straight-arm singularity (modeling::kRestSigmaMin), at the wrist and at
/// the hand.
void expectArmsOffTheSingularity(const std::string& model) {
  const sca::control::RobotDescription robot = sca::control::loadRobot(model);
  ASSERT_EQ(robot.effector_links.size(), 2u);
  for (int e = 0; e < 2; ++e) {
    const double sigma = sca::modeling::restArmSigma(robot, robot.q_rest, e);
    const double at_hand = sca::modeling::restArmSigma(robot, robot.q_rest, e, true);
    std::printf("  %s: sigma_min / reach %.4f at the wrist, %.4f at the hand, at rest\n",
                robot.effector_names[static_cast<std::size_t>(e)].c_str(), sigma, at_hand);
    EXPECT_GE(sigma, sca::modeling::kRestSigmaMin - 1e-9) << robot.effector_names[static_cast<std::size_t>(e)];
    EXPECT_GE(at_hand, sca::modeling::kRestSigmaMin - 1e-9) << robot.effector_names[static_cast<std::size_t>(e)];
  }
}

}  // namespace

TEST_P(RealRobotBatch, FitPairsThenThousandTargetsWithoutRedZone) {
  const fs::path folder = fs::path(SCA_SHARED_DIR) / "robots" / GetParam().folder;
  const fs::path urdf = folder / GetParam().urdf;
  if (!fs::exists(urdf)) GTEST_SKIP() << "robot not available: " << urdf << " is absent (../shared/robots)";
  Scratch s;
  const std::string model = (s / "model").string();
  fs::create_directories(model);
  // One command: fit, manifest and pairs (`sca fit --pairs`).
  auto r = s.sca({"fit", urdf.string(), "--package-path", (folder / GetParam().package_root).string(), "-o",
                  model + "/m.collision.yaml", "--pairs"});
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(model + "/m.srdf"));
  std::printf("%s", r.out.c_str());
  EXPECT_EQ(r.out.find("warning"), std::string::npos) << "the rest posture should clear the yellow zone";
  expectArmsOffTheSingularity(model);
  r = s.sca({"batch", "--robot", model, "--random", "1000", "--seed", "1", "--quiet", "--out", (s / "b").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string json = sca::testing::readText(s / "b" / "summary.json");
  const double reached = number(json, "targets_reached"), total = number(json, "targets_total");
  std::printf("[%s] 1000 episodes: %g/%g reached within 1 mm, red-zone episodes %g, min distance %g m, max error %g m\n",
              GetParam().folder, reached, total, number(json, "red_zone_violations"), number(json, "min_distance_m"),
              number(json, "max_final_error_m"));
  EXPECT_EQ(total, 2000);
  EXPECT_EQ(number(json, "red_zone_violations"), 0);
  EXPECT_EQ(number(json, "emergency_stops"), 0);
  EXPECT_EQ(number(json, "nan_count"), 0);
  EXPECT_EQ(number(json, "joint_limit_violations"), 0);
  EXPECT_GE(reached / total, GetParam().reach_guard);
}

INSTANTIATE_TEST_SUITE_P(
    SharedRobots, RealRobotBatch,
    ::testing::Values(BatchCase{"unitree_h1", "h1_description/urdf/h1.urdf", ".", 0.995},
                      BatchCase{"icub", "example-robot-data/robots/icub_description/robots/icub.urdf",
                                "example-robot-data/robots", 0.995},
                      BatchCase{"unitree_g1", "g1_description/g1_29dof_rev_1_0.urdf", ".", 0.995}),
    [](const auto& info) { return std::string(info.param.folder); });

// The robots with mimic joints, grippers and five-finger hands (pr2, baxter,
// dexmate_vega): the same two commands, 200 targets. The floors are the rates
// measured with the rest posture `sca pairs` writes (the URDF's zero with
// every joint 10 % of its range inside its limits, moved until the checked
// pairs clear the yellow zone, the arms bent off the straight-arm
// singularity, pairs between limbs pushed towards the warning zone): PR2 99.75 %, Baxter
// 99 %, Vega 100 % (seed 1). PR2 reaches 99.25 % when the posture search
// holds the wrists where they are (search_seed_wrists 0). Vega reaches 93.5 % when the straight-arm
// bound is measured at the hand point (its wrist pitches 0.44 rad and the
// elbow stays 5 degrees off straight). PR2 reaches 79.75 % when the posture search
// moves its slow torso lift as freely as the arm joints, and 96.75 % with its
// shoulder fitted as one capsule; Baxter 95.25 % when the search's check
// judges the pedestal by its coarse capsule.
// With the URDF's zero itself (straight arms, PR2's elbow and wrist flex
// joints at their upper limit 0) they were 48 %, 59 % and 82 %.
class MimicRobotBatch : public ::testing::TestWithParam<BatchCase> {};

TEST_P(MimicRobotBatch, FitPairsThenTwoHundredTargetsWithoutRedZone) {
  const fs::path folder = fs::path(SCA_SHARED_DIR) / "robots" / GetParam().folder;
  const fs::path urdf = folder / GetParam().urdf;
  if (!fs::exists(urdf)) GTEST_SKIP() << "robot not available: " << urdf << " is absent (../shared/robots)";
  Scratch s;
  const std::string model = (s / "model").string();
  fs::create_directories(model);
  auto r = s.sca({"fit", urdf.string(), "--package-path", (folder / GetParam().package_root).string(), "-o",
                  model + "/m.collision.yaml", "--pairs"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;  // the hands are not in doubt
  expectArmsOffTheSingularity(model);
  r = s.sca({"batch", "--robot", model, "--random", "200", "--seed", "1", "--quiet", "--out", (s / "b").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string json = sca::testing::readText(s / "b" / "summary.json");
  const double reached = number(json, "targets_reached"), total = number(json, "targets_total");
  std::printf("[%s] 200 episodes: %g/%g reached within 1 mm, red-zone episodes %g, min distance %g m\n", GetParam().folder,
              reached, total, number(json, "red_zone_violations"), number(json, "min_distance_m"));
  EXPECT_EQ(total, 400);
  EXPECT_EQ(number(json, "red_zone_violations"), 0);
  EXPECT_EQ(number(json, "emergency_stops"), 0);
  EXPECT_EQ(number(json, "nan_count"), 0);
  EXPECT_EQ(number(json, "joint_limit_violations"), 0);
  EXPECT_GE(reached / total, GetParam().reach_guard);
}

INSTANTIATE_TEST_SUITE_P(
    SharedRobots, MimicRobotBatch,
    ::testing::Values(BatchCase{"pr2", "example-robot-data/robots/pr2_description/urdf/pr2.urdf", "example-robot-data", 0.995},
                      BatchCase{"baxter", "example-robot-data/robots/baxter_description/urdf/baxter.urdf",
                                "example-robot-data", 0.99},
                      BatchCase{"dexmate_vega", "dexmate-urdf/robots/humanoid/vega_1/vega.urdf", "dexmate-urdf", 0.99}),
    [](const auto& info) { return std::string(info.param.folder); });

/// `sca fit --pairs` of a shared robot into s / "model"; empty when the robot is absent.
std::string fitShared(const Scratch& s, const char* robot, const char* urdf_path, const char* package_root) {
  const fs::path folder = fs::path(SCA_SHARED_DIR) / "robots" / robot;
  const fs::path urdf = folder / urdf_path;
  if (!fs::exists(urdf)) return "";
  const std::string model = (s / "model").string();
  fs::create_directories(model);
  const auto r = s.sca({"fit", urdf.string(), "--package-path", (folder / package_root).string(), "-o",
                        model + "/m.collision.yaml", "--pairs"});
  EXPECT_EQ(r.code, 0) << r.err;
  return model;
}

std::string fitVega(const Scratch& s) {
  return fitShared(s, "dexmate_vega", "dexmate-urdf/robots/humanoid/vega_1/vega.urdf", "dexmate-urdf");
}

/// The oracle of the posture-search tests: the smallest fine-layer distance,
/// queried here through a backend of its own, over the pairs that touch a
/// link one of `joints` moves.
class FineClearance {
 public:
  FineClearance(const sca::control::RobotDescription& robot, std::vector<int> joints)
      : robot_(robot), joints_(std::move(joints)), backend_(sca::collision::makeBackend("ssl", robot.collision)),
        data_(robot.kin) {
    rep_.entries.reserve(sca::collision::maxReportEntries(robot.collision));
  }
  double operator()(const sca::control::VecX& q) {
    sca::control::forwardKinematics(robot_.kin, q, data_);
    backend_->update(data_.X_WL);
    backend_->query({0.3, 0.3}, rep_);
    double d = std::numeric_limits<double>::infinity();
    for (const auto& e : rep_.entries) {
      bool moved = false;
      for (int i : joints_) moved = moved || robot_.kin.moves(i, e.link_a) || robot_.kin.moves(i, e.link_b);
      if (moved && e.layer == sca::collision::Layer::Fine) d = std::min(d, e.distance);
    }
    return d;
  }

 private:
  const sca::control::RobotDescription& robot_;
  std::vector<int> joints_;
  std::unique_ptr<sca::collision::DistanceBackend> backend_;
  sca::collision::ProximityReport rep_;
  sca::control::KinematicData data_;
};

// The straight-arm bound is measured at the wrist, so the rest posture bends
// the elbow: dexmate_vega's hand point lies 0.12 m beyond its wrist, off the
// forearm's line, and at the hand point a wrist pitched 0.44 rad passes the
// bound with the elbow 5 degrees off straight. Its elbow's upper margin lies
// on the far side of straight, where the gradient of sigma points into the
// limit: the rest posture gets there by the one-joint scan.
TEST(RestPosture, BendsTheElbowOfAnArmWithAnOffsetHandNotItsWrist) {
  Scratch s;
  const std::string model = fitVega(s);
  if (model.empty()) GTEST_SKIP() << "robot not available: ../shared/robots/dexmate_vega is absent";
  const sca::control::RobotDescription robot = sca::control::loadRobot(model);
  ASSERT_EQ(robot.effector_names.size(), 2u);
  const char* elbow[2] = {"L_arm_j4", "R_arm_j4"};
  const char* wrist[2] = {"L_arm_j6", "R_arm_j6"};
  for (int e = 0; e < 2; ++e) {
    const int ie = robot.kin.qIndex(elbow[e]), iw = robot.kin.qIndex(wrist[e]);
    ASSERT_GE(ie, 0);
    ASSERT_GE(iw, 0);
    std::printf("  %s %.3f, %s %.3f at rest\n", elbow[e], robot.q_rest[ie], wrist[e], robot.q_rest[iw]);
    EXPECT_LT(robot.q_rest[ie], -0.5);               // bent: straight is about -0.09 rad past the margin
    EXPECT_LT(std::abs(robot.q_rest[iw]), 0.05);     // the wrist left where it was
    // Near-straight elbow (its margin) with the wrist pitched: below the bound.
    sca::control::VecX q = robot.q_rest;
    q[ie] = robot.kin.q_upper[ie] - sca::modeling::kRestLimitMargin * (robot.kin.q_upper[ie] - robot.kin.q_lower[ie]);
    q[iw] = e == 0 ? 0.44 : -0.44;
    EXPECT_LT(sca::modeling::restArmSigma(robot, q, e), sca::modeling::kRestSigmaMin) << robot.effector_names[static_cast<std::size_t>(e)];
  }
}

// A found posture is one the move can get to: the straight joint path from
// the start to it (which the move follows, avoidance aside) does not sink a
// pair deeper than search_path_penetration into each other. On dexmate_vega,
// whose moves turn ten joints by up to 5 rad, the straight path to a found
// posture often passes an arm through the other or the torso; such a move is
// blocked by avoidance and releases the hand far from its target (1,000
// episodes, seed 1: 1,966 of 2,000 targets reached without the check, 1,992
// with it). Oracle: the fine distance along the path at 0.01 rad steps from
// a query made here; the search samples every search_path_step, so between
// its samples a pair may sink up to half a step's travel deeper (0.1 rad at
// a 1 m lever: 5 cm). The same searches without the check find postures
// whose paths pass through the body.
TEST(PostureSearchPath, AcceptsOnlyPosturesTheStraightPathReachesWithoutPassingThroughTheBody) {
  Scratch s;
  const std::string model = fitVega(s);
  if (model.empty()) GTEST_SKIP() << "robot not available: ../shared/robots/dexmate_vega is absent";
  using namespace sca::control;
  const RobotDescription robot = loadRobot(model);
  ControllerParams on, off;
  off.search_path_step = 0.0;
  ASSERT_GT(on.search_path_step, 0.0);
  // The random seeds only: a near seed finds a posture next to the start,
  // whose straight path passes through nothing either way.
  on.search_near_seeds = off.search_near_seeds = 0.0;
  const double allowed = on.search_path_penetration + 1.0 * on.search_path_step / 2.0;
  PostureSearch s_on(robot, on), s_off(robot, off);
  sca::loop::BackendPostureCheck check("ssl", robot.collision, sca::loop::LoopConfig{}.queryOptions());
  KinematicData data(robot.kin);
  const std::vector<int>& body = s_on.bodyJoints();
  FineClearance clearance(robot, body);  // fine layer, pairs touching a link the body moves
  const auto deepest = [&](const VecX& qa, const VecX& qb) {
    double span = 0.0;
    for (int i : body) span = std::max(span, std::abs(qb[i] - qa[i]));
    const int n = std::max(1, static_cast<int>(std::ceil(span / 0.01)));
    double d = std::numeric_limits<double>::infinity();
    VecX q = qa;
    for (int k = 0; k <= n; ++k) {
      for (int i : body) q[i] = qa[i] + (qb[i] - qa[i]) * static_cast<double>(k) / n;
      d = std::min(d, clearance(q));
    }
    return d;
  };
  // Random clear postures of the left arm (the rest elsewhere): the start of
  // one search and, by its hand, the target of the next.
  std::mt19937 rng(5);
  const std::vector<int>& arm = s_on.armJoints(0);
  const auto randomClear = [&] {
    VecX q = robot.q_rest;
    do {
      for (int i : arm) q[i] = std::uniform_real_distribution<double>(robot.kin.q_lower[i], robot.kin.q_upper[i])(rng);
    } while (clearance(q) <= on.yellow_zone);
    return q;
  };
  const auto run = [&](PostureSearch& ps, const VecX& q0, const Vec3& x) {
    ps.start(0, q0, x);
    for (int it = 0; it < 100000 && ps.state() == PostureSearch::State::Running; ++it)
      ps.iterate(1, &check, on.yellow_zone);
    return ps.state() == PostureSearch::State::Found;
  };
  int found_on = 0, found_off = 0, through_off = 0;
  const int n = 30;
  for (int t = 0; t < n; ++t) {
    const VecX q0 = randomClear();
    forwardKinematics(robot.kin, randomClear(), data);
    const Vec3 x = data.X_WL[static_cast<std::size_t>(robot.effector_links[0])].translation();
    if (run(s_on, q0, x)) {
      ++found_on;
      EXPECT_GE(deepest(q0, s_on.result()), -allowed) << "search " << t;
    }
    if (run(s_off, q0, x)) {
      ++found_off;
      through_off += deepest(q0, s_off.result()) < -allowed ? 1 : 0;
    }
  }
  std::printf("found %d of %d with the path check, %d without it (%d of them through the body)\n", found_on, n,
              found_off, through_off);
  EXPECT_GE(found_on, n / 2);
  EXPECT_GE(through_off, 1);
}

// The seeds turn the stalled arm's wrist as well (search_seed_wrists).
// PR2's hand point is its palm, about which the wrist roll turns the
// gripper. Held at the start's roll, the wrist is turned by the clearance
// step alone, which pushes the closest pair only: around the head or the
// other shoulder it swaps one finger's contact for the other's, and the seed
// ends on its target 2-3 cm inside the yellow zone (1,000 episodes, seed 1:
// 14 of the 17 episodes with a missed target ended so, every seed of their
// searches on the target and short of the clearance). The targets here are
// the palm positions of random clear postures of the right arm, wrist
// included, each a witness that its target can be held clear of the yellow
// zone, kept when the same arm with the wrist at rest is 2.5 cm inside the
// yellow zone; the searches start at the rest posture. Oracle: the fine
// distance of the found posture, queried here.
TEST(PostureSearchWrists, FindsTargetsThatNeedTheGripperTurnedClear) {
  Scratch s;
  const std::string model =
      fitShared(s, "pr2", "example-robot-data/robots/pr2_description/urdf/pr2.urdf", "example-robot-data");
  if (model.empty()) GTEST_SKIP() << "robot not available: ../shared/robots/pr2 is absent";
  using namespace sca::control;
  const RobotDescription robot = loadRobot(model);
  ControllerParams on, off;
  off.search_seed_wrists = 0.0;
  ASSERT_NE(on.search_seed_wrists, 0.0);
  // With the fixed damping of the search's step, as when the case was found:
  // with search_polish the seeds that end 0.2-1 mm off converge as well, and
  // the search without the wrists finds 37 of the 40 (40 with them).
  on.search_polish = off.search_polish = 0.0;
  PostureSearch s_on(robot, on), s_off(robot, off);
  sca::loop::BackendPostureCheck check("ssl", robot.collision, sca::loop::LoopConfig{}.queryOptions());
  FineClearance clearance(robot, s_on.bodyJoints());
  KinematicData data(robot.kin);
  const int e = 1;
  const int link = robot.effector_links[static_cast<std::size_t>(e)];
  ASSERT_NE(robot.kin.link_names[static_cast<std::size_t>(link)].find("r_"), std::string::npos);
  const auto has = [](const std::vector<int>& v, int i) { return std::find(v.begin(), v.end(), i) != v.end(); };
  std::vector<int> hand;  // every joint that moves the right hand, the trunk aside
  for (int i = 0; i < robot.kin.nq; ++i)
    if (robot.kin.moves(i, link) && !has(s_on.trunkJoints(), i) && !has(robot.locked_q, i) && !has(robot.walking_q, i))
      hand.push_back(i);
  ASSERT_GT(hand.size(), s_on.armJoints(e).size()) << "the arm has a wrist that turns the hand about its point";
  std::mt19937 rng(3);
  const int n = 40;
  int found_on = 0, found_off = 0;
  for (int t = 0; t < n; ++t) {
    VecX q = robot.q_rest, q_wrist_held = robot.q_rest;
    do {
      for (int i : hand) {  // continuous joints (forearm and wrist roll) over one turn
        const bool bounded = std::isfinite(robot.kin.q_lower[i]) && std::isfinite(robot.kin.q_upper[i]);
        q[i] = std::uniform_real_distribution<double>(bounded ? robot.kin.q_lower[i] : -M_PI,
                                                      bounded ? robot.kin.q_upper[i] : M_PI)(rng);
      }
      for (int i : hand) q_wrist_held[i] = s_on.armJoints(e).end() != std::find(s_on.armJoints(e).begin(), s_on.armJoints(e).end(), i) ? q[i] : robot.q_rest[i];
    } while (clearance(q) <= on.yellow_zone || clearance(q_wrist_held) > on.yellow_zone - 0.025);
    forwardKinematics(robot.kin, q, data);
    const Vec3 x = data.X_WL[static_cast<std::size_t>(link)].translation();
    for (PostureSearch* ps : {&s_on, &s_off}) {
      ps->start(e, robot.q_rest, x);
      for (int it = 0; it < 100000 && ps->state() == PostureSearch::State::Running; ++it)
        ps->iterate(1, &check, on.yellow_zone);
      if (ps->state() != PostureSearch::State::Found) continue;
      ++(ps == &s_on ? found_on : found_off);
      forwardKinematics(robot.kin, ps->result(), data);
      EXPECT_LT((data.X_WL[static_cast<std::size_t>(link)].translation() - x).norm(), 1e-3) << "target " << t;
      EXPECT_GT(clearance(ps->result()), on.yellow_zone - 1e-9) << "target " << t;
    }
  }
  std::printf("found %d of %d targets with the wrists seeded, %d without\n", found_on, n, found_off);
  EXPECT_GE(found_on, n * 9 / 10);
  EXPECT_GE(found_on, found_off + n / 10);
}

// The reach bound of the posture search on a robot with a prismatic trunk
// joint (PR2's torso lift) and one with mimic followers (dexmate_vega's
// hands): every random posture's hand lies within it, and only targets
// beyond it are refused.
TEST(PostureSearchReach, BoundHoldsWithAPrismaticTrunkAndMimicFollowers) {
  struct Case {
    const char* name;
    const char* urdf;
    bool prismatic;
  };
  const Case robots[] = {{"pr2", "example-robot-data/robots/pr2_description/urdf/pr2.urdf", true},
                         {"dexmate_vega", "dexmate-urdf/robots/humanoid/vega_1/vega.urdf", false}};
  int tried = 0;
  for (const Case& c : robots) {
    Scratch s;
    const std::string urdf = c.urdf;
    const std::string model = fitShared(s, c.name, c.urdf, urdf.substr(0, urdf.find('/')).c_str());
    if (model.empty()) continue;
    ++tried;
    const sca::control::RobotDescription robot = sca::control::loadRobot(model);
    bool prismatic = false;
    for (const auto& J : robot.kin.joints) prismatic = prismatic || J.type == sca::control::JointType::Prismatic;
    EXPECT_EQ(prismatic, c.prismatic) << c.name;
    EXPECT_FALSE(robot.kin.followers.empty()) << c.name;
    for (int e = 0; e < 2; ++e) {
      const double tight = sca::test::expectReachBoundHolds(robot, e, 20000, 3 + static_cast<unsigned>(e));
      std::printf("  %s effector %d: farthest sample %.3f of the bound\n", c.name, e, tight);
      EXPECT_GT(tight, 0.75) << c.name;
    }
  }
  if (tried == 0) GTEST_SKIP() << "robots not available: ../shared/robots/pr2 and dexmate_vega are absent";
}

/// `sca run` of one episode of a fitted model's `random: {n: 1000, seed: 1}`
/// set (6 s), with extra arguments; returns its summary.json.
std::string runEpisode(const Scratch& s, const std::string& model, int episode, const std::string& out,
                       const std::vector<std::string>& extra, int seed = 1) {
  sca::testing::writeText(s / "e.yaml", "robot: " + fs::absolute(model).string() + "\nrandom: {n: 1000, seed: " +
                                            std::to_string(seed) + "}\nduration: 6.0\n");
  std::vector<std::string> args{"run", (s / "e.yaml").string(), "--episode", std::to_string(episode), "--out",
                                (s / out).string()};
  args.insert(args.end(), extra.begin(), extra.end());
  const auto r = s.sca(args);
  EXPECT_EQ(r.code, 0) << r.err;
  return sca::testing::readText(s / out / "summary.json");
}

// The oracle of the switch tests, from each run's summary: with the switch
// both hands end on their targets, without it a hand ends more than `far_off`
// off.
void expectOnlyTheSwitchReaches(const std::string& with, const std::string& without, double far_off = 0.2) {
  EXPECT_EQ(number(with, "targets_reached"), 2);
  EXPECT_LT(number(with, "max_final_error_m"), 1e-3);
  EXPECT_EQ(number(with, "red_zone_violations"), 0);
  EXPECT_LT(number(without, "targets_reached"), 2);
  EXPECT_GT(number(without, "max_final_error_m"), far_off);
}

// The same on the jerk-limited stream: the run with the switch also keeps the
// acceleration and jerk limits and the approach guard's stop (6 mm, less its
// 0.2 mm tolerance).
void expectOnlyTheShapedSwitchReaches(const std::string& with, const std::string& without, double far_off) {
  expectOnlyTheSwitchReaches(with, without, far_off);
  EXPECT_EQ(number(with, "acceleration_limit_violations"), 0);
  EXPECT_EQ(number(with, "jerk_limit_violations"), 0);
  EXPECT_GE(number(with, "min_distance_m"), 0.006 - 2e-4);
}

// Far from its target a hand must also make progress in proportion to its
// error (stall_far_ratio): dexmate_vega, 1,000 targets, seed 1, episode
// random-304. The right hand creeps along a pair of its own arm
// (R_arm_l4-R_arm_l7, 48 mm) at 0.5 mm per 0.3 s, 0.28 m off; a fixed
// progress of 0.2 mm per 0.5 s counts that as progress, no search starts and
// the episode ends with the hand 0.28 m off. The hand's speed cap is the
// paper's 0.5 m/s, as when the case was found (the fit sizes it to the arm,
// 0.83 m/s, and then the hand passes that pair on another path). Oracle: the
// binary's own summary of each run.
TEST(StallTest, AHandCreepingFarOffIsReconfigured) {
  Scratch s;
  const std::string model = fitVega(s);
  if (model.empty()) GTEST_SKIP() << "robot not available: ../shared/robots/dexmate_vega is absent";
  const std::string with = runEpisode(s, model, 304, "with", {"--param", "max_task_speed=0.5"}),
                    without = runEpisode(s, model, 304, "without",
                                         {"--param", "max_task_speed=0.5", "--param", "stall_far_ratio=0"});
  EXPECT_EQ(number(with, "targets_reached"), 2);
  EXPECT_LT(number(with, "max_final_error_m"), 1e-3);
  EXPECT_EQ(number(with, "red_zone_violations"), 0);
  EXPECT_EQ(number(without, "targets_reached"), 1);
  EXPECT_GT(number(without, "max_final_error_m"), 0.2);
}

// The near seeds of the posture search (search_near_seeds): dexmate_vega,
// 1,000 targets, seed 1, episode random-540. With them both hands end on
// their targets; with the random seeds alone the search sends the arm to a
// posture on another branch and the episode ends with a hand half a metre
// off. With the paper's speed cap, 0.5 m/s, as when the case was found (at
// the fitted 0.83 m/s the hands are on their way back, 0.2 m off, at the
// end), and with the tasks first in the search's step
// (search_clearance_first=0), as then: restoring the pair first, the random
// seeds alone reach both targets too. Oracle: the binary's own summary of
// each run.
TEST(PostureSearchNear, ReachesWhereTheRandomSeedsAloneSendTheArmAway) {
  Scratch s;
  const std::string model = fitVega(s);
  if (model.empty()) GTEST_SKIP() << "robot not available: ../shared/robots/dexmate_vega is absent";
  const std::string with = runEpisode(s, model, 540, "with",
                                      {"--param", "max_task_speed=0.5", "--param", "search_clearance_first=0"}),
                    without = runEpisode(s, model, 540, "without",
                                         {"--param", "max_task_speed=0.5", "--param", "search_clearance_first=0",
                                          "--param", "search_near_seeds=0"});
  expectOnlyTheSwitchReaches(with, without);
}

// Near seeds on a later search too while the hand is close (search_near_band):
// Baxter, jerk-limited stream, 1,000 targets, seed 1, episode random-477. The
// left hand ends its first move 4 mm off and stalls; with near seeds the
// second search finds a short move and both hands end on their targets. With
// the random seeds alone it sends the arm to another branch, and the episode
// ends with the hand almost a metre off. With the tasks first in the search's
// step (search_clearance_first=0) and every link held to braking_reach
// (braking_clearance=0) and each moved joint pulled at its own speed
// (move_sync=0), as when the case was found: restoring the pair first, with
// the faster moves each pair's own room allows, or along the straight path,
// the random seeds alone reach both targets too. Oracle: the binary's own summary of
// each run.
TEST(PostureSearchNear, ALaterSearchOfAHandCloseByAlsoStartsNearby) {
  Scratch s;
  const std::string model =
      fitShared(s, "baxter", "example-robot-data/robots/baxter_description/urdf/baxter.urdf", "example-robot-data");
  if (model.empty()) GTEST_SKIP() << "robot not available: ../shared/robots/baxter is absent";
  const std::vector<std::string> as_then{"--param", "command_shaping=1", "--param", "search_clearance_first=0",
                                         "--param", "braking_clearance=0", "--param", "move_sync=0"};
  std::vector<std::string> without = as_then;
  without.insert(without.end(), {"--param", "search_near_band=0"});
  const std::string with = runEpisode(s, model, 477, "with", as_then),
                    without_run = runEpisode(s, model, 477, "without", without);
  expectOnlyTheSwitchReaches(with, without_run);
}

// A pair inside the clearance comes first in the search's step
// (search_clearance_first): Baxter, 1,000 targets, seed 1, episode random-9.
// The left target puts the elbow beside the head; with the tasks first every
// seed ends on the target with the elbow inside the head's spheres (the
// tasks' directions take most of the clearance push), the search fails and
// the hand ends 0.8 m off. Restored first, the elbow goes round the head and
// both hands end on their targets. Oracle: the binary's own summary of each
// run.
TEST(PostureSearchClearance, APairTheTargetsPullInsideIsRestoredFirst) {
  Scratch s;
  const std::string model =
      fitShared(s, "baxter", "example-robot-data/robots/baxter_description/urdf/baxter.urdf", "example-robot-data");
  if (model.empty()) GTEST_SKIP() << "robot not available: ../shared/robots/baxter is absent";
  const std::string with = runEpisode(s, model, 9, "with", {}),
                    without = runEpisode(s, model, 9, "without", {"--param", "search_clearance_first=0"});
  expectOnlyTheSwitchReaches(with, without);
}

// A found posture must be one the body can get to before move_timeout
// (search_max_move_time): PR2, 1,000 targets, seed 7, episode random-717.
// The left hand's first found posture asks the torso lift (0.013 m/s) for
// several centimetres; the move, scaled as a whole to that joint, times out
// after 3 s 2.1 rad short, and the episode ends with the hand 8 cm off. With
// the bound that posture is passed over, another seed's move takes 1.2 s and
// both hands end on their targets. On the unshaped stream (command_shaping=0),
// where the case was found. Oracle: the binary's own summary of each run.
TEST(PostureSearchMoveTime, APostureTheSlowestJointCannotReachInTimeIsPassedOver) {
  Scratch s;
  const std::string model =
      fitShared(s, "pr2", "example-robot-data/robots/pr2_description/urdf/pr2.urdf", "example-robot-data");
  if (model.empty()) GTEST_SKIP() << "robot not available: ../shared/robots/pr2 is absent";
  const std::string with = runEpisode(s, model, 717, "with", {"--param", "command_shaping=0"}, 7),
                    without = runEpisode(s, model, 717, "without",
                                         {"--param", "command_shaping=0", "--param", "search_max_move_time=0"}, 7);
  expectOnlyTheSwitchReaches(with, without, 0.05);
}

// A move held up ends (move_stall_time): unitree_h1, 1,000 targets, seed 1,
// episode random-520. The left arm's move runs its elbow against the head
// camera, where the approach guard holds it at 6 mm, 0.85 rad short of the
// found posture. Held until move_timeout, the arm's second search comes at
// 5.6 s and the episode ends during its move with the hand 0.3 m off; ended
// after 0.5 s without progress, the second search comes at 3.7 s and both
// hands end on their targets. On the unshaped stream (command_shaping=0),
// where the case was found. Oracle: the binary's own summary of each run.
TEST(MoveStall, AMoveHeldUpEndsAndTheArmTriesAgainInTime) {
  Scratch s;
  const std::string model = fitShared(s, "unitree_h1", "h1_description/urdf/h1.urdf", ".");
  if (model.empty()) GTEST_SKIP() << "robot not available: ../shared/robots/unitree_h1 is absent";
  const std::string with = runEpisode(s, model, 520, "with", {"--param", "command_shaping=0"}),
                    without = runEpisode(s, model, 520, "without",
                                         {"--param", "command_shaping=0", "--param", "move_stall_time=0"});
  expectOnlyTheSwitchReaches(with, without);
}

// With the jerk-limited stream a pair may brake over its own coarse distance
// (braking_clearance): unitree_h1, 1,000 targets, seed 1, episode
// random-161. The left hand stalls 1.5 mm short and its search sends the arm
// on a 2.8 rad swing through free space. Held to braking_reach, every link
// stops within 0.19 m, which caps the swing at 1.5 rad/s; the hand is still
// coming back when the episode ends, 1.8 mm off. With the room each pair
// leaves the swing runs at 2.4-2.9 rad/s and both hands end on their targets,
// within the acceleration and jerk limits and above the guard's stop. The
// pull is the linear one (move_brake_gain=0), as when the case was found: on
// the stage's braking curve the held swing also ends in time. Oracle: the
// binary's own summary of each run.
TEST(BrakingClearance, AnArmSwingingThroughFreeSpaceKeepsItsSpeed) {
  Scratch s;
  const std::string model = fitShared(s, "unitree_h1", "h1_description/urdf/h1.urdf", ".");
  if (model.empty()) GTEST_SKIP() << "robot not available: ../shared/robots/unitree_h1 is absent";
  const std::string with = runEpisode(s, model, 161, "with",
                                      {"--param", "command_shaping=1", "--param", "move_brake_gain=0"}),
                    without = runEpisode(s, model, 161, "without",
                                         {"--param", "command_shaping=1", "--param", "move_brake_gain=0", "--param",
                                          "braking_clearance=0"});
  expectOnlyTheShapedSwitchReaches(with, without, 1e-3);
}

// A pair over its room may still brake where braking would leave it clear
// (braking_stop_check): unitree_h1, jerk-limited stream, 1,000 targets, seed
// 1, episode random-90. Held to its pairs' coarse distances, the left arm's
// approach is slow (0.23 m off at 2 s) and so, after it stalls 6 cm short,
// is its reconfiguration swing (at most 3.4 rad/s, starting at 4.2 s): the
// episode ends during the move with the hand 0.42 m off. Checked also where a stop
// now would end, the arm moving past or away keeps its room: 0.12 m off at
// 2 s, the swing at up to 4 rad/s from 3.5 s, and both hands end on their
// targets, within the acceleration and jerk limits and above the guard's
// stop. Each moved joint is pulled at its own speed (move_sync=0), as when
// the case was found: along the straight path the swing reaches both targets
// without the check too. Oracle: the binary's own summary of each run.
TEST(BrakingStopCheck, AnArmSwingingAwayFromAPairKeepsItsSpeed) {
  Scratch s;
  const std::string model = fitShared(s, "unitree_h1", "h1_description/urdf/h1.urdf", ".");
  if (model.empty()) GTEST_SKIP() << "robot not available: ../shared/robots/unitree_h1 is absent";
  const std::string with = runEpisode(s, model, 90, "with", {"--param", "command_shaping=1", "--param", "move_sync=0"}),
                    without = runEpisode(s, model, 90, "without",
                                         {"--param", "command_shaping=1", "--param", "move_sync=0", "--param",
                                          "braking_stop_check=0"});
  expectOnlyTheShapedSwitchReaches(with, without, 0.2);
}

// A coarse pair whose guard rows hold for every command in the shaper's box
// is left out (guard_skip_slack): the solution is the same. unitree_h1,
// jerk-limited stream, seed 1, three episodes in which the coarse rows beyond
// the warning zone bind (left out altogether, they change the command of
// each), through the loop with and without it: every command bit for bit
// equal, pairs were left out, and the solve had fewer rows.
TEST(GuardSkipSlack, LeavesOutOnlyRowsThatCannotBind) {
  Scratch s;
  const std::string model = fitShared(s, "unitree_h1", "h1_description/urdf/h1.urdf", ".");
  if (model.empty()) GTEST_SKIP() << "robot not available: ../shared/robots/unitree_h1 is absent";
  const sca::control::RobotDescription robot = sca::control::loadRobot(model);
  sca::loop::LoopConfig on, off;
  on.params.command_shaping = off.params.command_shaping = 1.0;
  off.params.guard_skip_slack = 0.0;
  sca::loop::Loop a(robot, on), b(robot, off);
  long skipped = 0, rows_a = 0, rows_b = 0, steps = 0;
  const auto episodes = sca::runner::randomEpisodes(robot, 331, 1, on.params.yellow_zone, 6.0);
  for (const int e : {178, 321, 330}) {
    const auto& ep = episodes[static_cast<std::size_t>(e)];
    a.reset(robot.q_rest);
    b.reset(robot.q_rest);
    for (const auto& t : ep.targets) {
      a.setTarget(t.effector, t.x_W);
      b.setTarget(t.effector, t.x_W);
    }
    for (int k = 0; k < 1200; ++k, ++steps) {
      a.step();
      b.step();
      skipped += a.diagnostics().guard_pairs_skipped;
      EXPECT_EQ(b.diagnostics().guard_pairs_skipped, 0);
      rows_a += a.diagnostics().guard_rows;
      rows_b += b.diagnostics().guard_rows;
      for (int i = 0; i < robot.kin.nq; ++i)
        ASSERT_EQ(a.qdot()[i], b.qdot()[i]) << ep.name << " step " << k << " joint " << i;
    }
  }
  std::printf("  %ld steps: %ld pairs left out, guard rows %ld with, %ld without\n", steps, skipped, rows_a, rows_b);
  EXPECT_GT(skipped, 0);
  EXPECT_LT(rows_a, rows_b);
}

// With the jerk-limited stream a move's pull follows the stage's braking
// curve (move_brake_gain): unitree_h1, 1,000 targets, seed 1, episode
// random-32. The left hand stalls 3.4 mm short and its search sends the arm
// on a 5.4 rad swing. The linear pull, 6 (q - q_found) capped at 3 rad/s,
// asks the arm to slow down faster than the stage may near the posture: the
// arm overshoots, the hand passes its target by 1.6 cm and creeps back, and
// the episode ends with the hand 1.8 mm off. On the braking curve the arm
// slows down in time, stops on the posture, and both hands
// end on their targets. Each moved joint is pulled at its own speed
// (move_sync=0), as when the case was found: along the straight path the
// linear pull ends in time too. Oracle: the binary's own summary of each run.
TEST(MoveBrakeGain, AMoveOnTheBrakingCurveEndsInTime) {
  Scratch s;
  const std::string model = fitShared(s, "unitree_h1", "h1_description/urdf/h1.urdf", ".");
  if (model.empty()) GTEST_SKIP() << "robot not available: ../shared/robots/unitree_h1 is absent";
  const std::string with = runEpisode(s, model, 32, "with", {"--param", "command_shaping=1", "--param", "move_sync=0"}),
                    without = runEpisode(s, model, 32, "without",
                                         {"--param", "command_shaping=1", "--param", "move_sync=0", "--param",
                                          "move_brake_gain=0"});
  expectOnlyTheShapedSwitchReaches(with, without, 1e-3);
}

// With the jerk-limited stream the moved joints are pulled in proportion
// (move_sync): Baxter, 1,000 targets, seed 1, episode random-351. The left
// target lies 1.4 m from the hand; the arm stalls 0.8 m off and its search
// sends it on a whole-arm swing past the right arm. Pulled joint by joint,
// each at its own speed, the arm leaves the straight path the search checked,
// its gripper runs into the right forearm, both arms end held at the guard's
// 6 mm and the hands 1.13 m and 0.33 m off. Pulled along the straight path,
// the arm passes the right arm and both hands end on their targets. Oracle:
// the binary's own summary of each run.
TEST(MoveSync, AMoveAlongTheCheckedPathPassesTheOtherArm) {
  Scratch s;
  const std::string model =
      fitShared(s, "baxter", "example-robot-data/robots/baxter_description/urdf/baxter.urdf", "example-robot-data");
  if (model.empty()) GTEST_SKIP() << "robot not available: ../shared/robots/baxter is absent";
  const std::string with = runEpisode(s, model, 351, "with", {"--param", "command_shaping=1"}),
                    without = runEpisode(s, model, 351, "without",
                                         {"--param", "command_shaping=1", "--param", "move_sync=0"});
  expectOnlyTheShapedSwitchReaches(with, without, 0.5);
}

// A whole-body move releases a hand on its target whose arm it takes far
// (move_carry_joint): unitree_h1, 1,000 targets, seed 7, episode random-706.
// The left hand's found posture puts the right arm, whose hand is on its
// target, 2.4 rad away on another branch of its inverse kinematics. Held by
// its task, the right arm cannot get there, the move is held up 2.4 rad
// short, and the episode ends with the left hand 9 cm off. Released, the
// right arm goes to its posture, its hand comes back to its target, and
// both hands end on their targets. On the unshaped stream (command_shaping=0),
// where the case was found: with the stage the first move of this episode
// comes 1.1 s later and neither run ends on its targets.
// Oracle: the binary's own summary of each run.
TEST(MoveCarry, AHandWhoseArmTheMoveTakesFarIsReleased) {
  Scratch s;
  const std::string model = fitShared(s, "unitree_h1", "h1_description/urdf/h1.urdf", ".");
  if (model.empty()) GTEST_SKIP() << "robot not available: ../shared/robots/unitree_h1 is absent";
  const std::string with = runEpisode(s, model, 706, "with", {"--param", "command_shaping=0"}, 7),
                    without = runEpisode(s, model, 706, "without",
                                         {"--param", "command_shaping=0", "--param", "move_carry_joint=0"}, 7);
  expectOnlyTheSwitchReaches(with, without, 0.05);
}

// A fitted folder is portable: `sca fit --pairs` writes the URDF's path
// absolute when the URDF lies outside the folder and relative when it lies
// inside, so the folder still runs after it is moved to another place and
// depth (a relative chain of "../" would point elsewhere then).
TEST(FittedFolder, RunsAfterItIsMovedWithTheUrdfOutsideOrInside) {
  const fs::path folder = fs::path(SCA_SHARED_DIR) / "robots" / "unitree_g1" / "g1_description";
  const fs::path urdf = folder / "g1_29dof_rev_1_0.urdf";
  if (!fs::exists(urdf)) GTEST_SKIP() << "robot not available: " << urdf << " is absent (../shared/robots)";
  Scratch s;
  auto urdfLine = [](const fs::path& model) {
    const std::string y = sca::testing::readText(model / "robot.yaml");
    const std::size_t a = y.find("\nurdf: ");
    return a == std::string::npos ? std::string() : y.substr(a + 7, y.find('\n', a + 1) - a - 7);
  };
  auto runs = [&](const fs::path& model, const std::string& out) {
    const auto r = s.sca({"batch", "--robot", model.string(), "--random", "2", "--duration", "1", "--quiet", "--out",
                          (s / out).string()});
    EXPECT_TRUE(r.code == 0 || r.code == 1) << r.err;
    EXPECT_TRUE(fs::exists(s / out / "summary.json")) << r.err;
  };
  // The URDF outside the folder: an absolute path.
  fs::create_directories(s / "a" / "model");
  auto r = s.sca({"fit", urdf.string(), "-o", (s / "a" / "model" / "g.collision.yaml").string(), "--pairs"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(fs::path(urdfLine(s / "a" / "model")), fs::weakly_canonical(urdf));
  fs::create_directories(s / "b" / "c");
  fs::rename(s / "a" / "model", s / "b" / "c" / "moved");
  runs(s / "b" / "c" / "moved", "out1");
  // The URDF inside the folder (its meshes beside it): a relative path.
  fs::create_directories(s / "p" / "model");
  fs::copy_file(urdf, s / "p" / "model" / "g1.urdf");
  fs::create_directory_symlink(folder / "meshes", s / "p" / "model" / "meshes");
  r = s.sca({"fit", (s / "p" / "model" / "g1.urdf").string(), "-o", (s / "p" / "model" / "g.collision.yaml").string(),
             "--pairs"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(urdfLine(s / "p" / "model"), "g1.urdf");
  fs::rename(s / "p" / "model", s / "moved-too");
  runs(s / "moved-too", "out2");
}
