// Hands and chains of the automatic manifest: on a hand-written humanoid with
// five-joint hands in a T-pose (its palms sit higher than its torso link and
// branch into fingers of three joints: the palm must not pass for a torso,
// nor a finger for a hand), and on every robot of ../shared/robots, whose
// chosen hand links are asserted by name (skipped with a message when absent).
#include <sca/control/controller.hpp>
#include <sca/control/kinematics.hpp>
#include <sca/control/robot.hpp>
#include <sca/control/urdf_options.hpp>
#include <sca/modeling/arm_chains.hpp>
#include <sca/runner/episode.hpp>

#include "../cli/cli_test_util.hpp"
#include "../control/urdf_fixtures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <regex>
#include <sstream>

using namespace sca::control;
using namespace sca::modeling;
namespace fs = std::filesystem;

namespace {

using sca::testing::Scratch;
using sca::test::joint;
using sca::test::robot;

std::string lim(double lo, double hi) {
  std::ostringstream os;
  os << "    <limit lower=\"" << lo << "\" upper=\"" << hi << "\" effort=\"1\" velocity=\"2\"/>\n";
  return os.str();
}
std::string at(const std::string& xyz, const std::string& axis) {
  return "    <origin xyz=\"" + xyz + "\" rpy=\"0 0 0\"/>\n    <axis xyz=\"" + axis + "\"/>\n";
}

/// One hand under `palm`: an index finger and a thumb of three independent
/// joints each, a middle finger of one joint and its mimic follower.
std::string hand(const std::string& s, double y) {
  const std::string p = s + "_palm";
  std::string links, joints;
  auto finger = [&](const std::string& f, int n, bool mimic_last, const std::string& first_xyz) {
    std::string parent = p;
    for (int k = 1; k <= n; ++k) {
      const std::string link = s + "_" + f + std::to_string(k);
      links += "  <link name=\"" + link + "\"/>\n";
      const std::string jname = s + "_" + f + "_j" + std::to_string(k);
      std::string extra = at(k == 1 ? first_xyz : "0.03 0 0", "0 1 0") + lim(0, 1.5);
      if (mimic_last && k == n) extra += "    <mimic joint=\"" + s + "_" + f + "_j" + std::to_string(k - 1) + "\" multiplier=\"0.8\"/>\n";
      joints += joint(jname, "revolute", parent, link, extra);
      parent = link;
    }
  };
  const std::string sy = std::to_string(y > 0 ? 0.02 : -0.02);
  finger("index", 3, false, "0.06 " + sy + " 0");
  finger("middle", 2, true, "0.06 0 0");
  finger("thumb", 3, false, "0.02 " + sy + " -0.02");
  return links + joints;
}

/// A humanoid in a T-pose: base -waist_yaw-> torso (z 0.9); arms along +-y
/// at z 1.3 (shoulder pitch, roll, elbow, wrist: 4 joints), wrist -fixed->
/// palm with fingers; a 2-joint head. With `right_fingers` false the right
/// palm has none.
std::string fingerBot(bool right_fingers = true) {
  std::string body = "  <link name=\"base\"/>\n  <link name=\"torso\"/>\n  <link name=\"neck\"/>\n  <link name=\"head\"/>\n";
  body += joint("waist_yaw", "revolute", "base", "torso", at("0 0 0.9", "0 0 1") + lim(-1, 1));
  body += joint("neck_yaw", "revolute", "torso", "neck", at("0 0 0.45", "0 0 1") + lim(-1, 1));
  body += joint("neck_pitch", "revolute", "neck", "head", at("0 0 0.05", "0 1 0") + lim(-1, 1));
  for (const std::string s : {"l", "r"}) {
    const double y = s == "l" ? 1.0 : -1.0;
    const std::vector<std::string> links{s + "_shoulder", s + "_upper_arm", s + "_forearm", s + "_wrist", s + "_palm"};
    for (const auto& l : links) body += "  <link name=\"" + l + "\"/>\n";
    auto y_of = [&](double d) {
      std::ostringstream os;
      os << "0 " << y * d << " ";
      return os.str();
    };
    body += joint(s + "_shoulder_pitch", "revolute", "torso", s + "_shoulder", at(y_of(0.2) + "0.4", "0 1 0") + lim(-2, 2));
    body += joint(s + "_shoulder_roll", "revolute", s + "_shoulder", s + "_upper_arm", at(y_of(0.05) + "0", "1 0 0") + lim(-2, 2));
    body += joint(s + "_elbow", "revolute", s + "_upper_arm", s + "_forearm", at(y_of(0.3) + "0", "0 0 1") + lim(-2, 0.1));
    body += joint(s + "_wrist_roll", "revolute", s + "_forearm", s + "_wrist", at(y_of(0.25) + "0", "0 1 0") + lim(-2, 2));
    body += joint(s + "_palm_fixed", "fixed", s + "_wrist", s + "_palm", "    <origin xyz=\"" + y_of(0.04) + "0\"/>\n");
    if (s == "l" || right_fingers) body += hand(s, y);
  }
  return robot(body);
}

std::vector<std::string> names(const KinematicModel& kin, const std::vector<int>& q) {
  std::vector<std::string> out;
  for (int i : q) out.push_back(kin.q_names[static_cast<std::size_t>(i)]);
  return out;
}

TEST(Hands, PalmsAreHandsNotTorsosAndFingersStayOutOfTheArms) {
  const KinematicModel kin = parseUrdf(fingerBot(), "fingerbot.urdf");
  ASSERT_EQ(kin.followers.size(), 2u);
  const ArmGuess g = guessArms(kin);
  EXPECT_EQ(kin.link_names[static_cast<std::size_t>(g.torso_link)], "torso");
  EXPECT_EQ(kin.link_names[static_cast<std::size_t>(g.hand_link[0])], "l_palm");
  EXPECT_EQ(kin.link_names[static_cast<std::size_t>(g.hand_link[1])], "r_palm");
  EXPECT_EQ(names(kin, g.torso_q), (std::vector<std::string>{"waist_yaw"}));
  EXPECT_EQ(names(kin, g.arm_q[0]),
            (std::vector<std::string>{"l_shoulder_pitch", "l_shoulder_roll", "l_elbow", "l_wrist_roll"}));
  EXPECT_EQ(names(kin, g.arm_q[1]),
            (std::vector<std::string>{"r_shoulder_pitch", "r_shoulder_roll", "r_elbow", "r_wrist_roll"}));
  EXPECT_TRUE(g.warning.empty()) << g.warning;
}

TEST(Hands, AGuessInDoubtWarnsAndNamesTheCandidates) {
  const KinematicModel kin = parseUrdf(fingerBot(false), "fingerbot.urdf");
  const ArmGuess g = guessArms(kin);
  EXPECT_EQ(kin.link_names[static_cast<std::size_t>(g.hand_link[0])], "l_palm");
  EXPECT_EQ(kin.link_names[static_cast<std::size_t>(g.hand_link[1])], "r_palm");
  EXPECT_NE(g.warning.find("only one arm ends in fingers"), std::string::npos) << g.warning;
  EXPECT_NE(g.warning.find("candidates: "), std::string::npos) << g.warning;
  EXPECT_NE(g.warning.find("l_palm"), std::string::npos) << g.warning;
  EXPECT_NE(g.warning.find("--hands"), std::string::npos) << g.warning;
  EXPECT_EQ(g.warning.find('\n'), std::string::npos);
}

TEST(Hands, GivenHandsMakeTheChains) {
  const KinematicModel kin = parseUrdf(fingerBot(), "fingerbot.urdf");
  const ArmGuess g = armsFromHands(kin, "l_wrist", "r_index3");
  EXPECT_EQ(kin.link_names[static_cast<std::size_t>(g.torso_link)], "torso");
  EXPECT_EQ(names(kin, g.arm_q[0]),
            (std::vector<std::string>{"l_shoulder_pitch", "l_shoulder_roll", "l_elbow", "l_wrist_roll"}));
  EXPECT_EQ(names(kin, g.arm_q[1]), (std::vector<std::string>{"r_shoulder_pitch", "r_shoulder_roll", "r_elbow",
                                                              "r_wrist_roll", "r_index_j1", "r_index_j2", "r_index_j3"}));
  auto error = [&](const std::string& l, const std::string& r) {
    try {
      armsFromHands(kin, l, r);
    } catch (const ModelError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(error("l_palm", "nope").find("'nope' is not a link"), std::string::npos);
  EXPECT_NE(error("l_palm", "l_palm").find("given for both hands"), std::string::npos);
  EXPECT_NE(error("l_forearm", "l_palm").find("lies on the chain of 'l_palm'"), std::string::npos);
}

TEST(Hands, EffectorChainsAreThePathsFromTheCommonAncestor) {
  const KinematicModel kin = parseUrdf(fingerBot(), "fingerbot.urdf");
  const EffectorChains ec = chainsToEffectors(kin, {kin.linkIndex("l_palm"), kin.linkIndex("l_middle2")}, {});
  EXPECT_EQ(names(kin, ec.torso_q),
            (std::vector<std::string>{"waist_yaw", "l_shoulder_pitch", "l_shoulder_roll", "l_elbow", "l_wrist_roll"}));
  ASSERT_EQ(ec.effector_q.size(), 2u);
  EXPECT_TRUE(ec.effector_q[0].empty());
  EXPECT_EQ(names(kin, ec.effector_q[1]), (std::vector<std::string>{"l_middle_j1"}));  // its follower is no DOF
  const EffectorChains ex = chainsToEffectors(kin, {kin.linkIndex("l_palm"), kin.linkIndex("r_palm")}, {0});
  EXPECT_TRUE(ex.torso_q.empty()) << "waist_yaw excluded";
  EXPECT_EQ(ex.effector_q[1].size(), 4u);
}

/// Records the largest departure of the locked joints from the rest posture
/// and the largest motion of the others.
struct LockedJointWatch : sca::runner::TraceSink {
  const RobotDescription* robot = nullptr;
  double locked_moved = 0.0, free_moved = 0.0;
  void onStep(const sca::runner::StepView& v) override {
    for (int i = 0; i < robot->kin.nq; ++i) {
      const double d = std::abs((*v.q)[i] - robot->q_rest[i]);
      const bool locked = std::find(robot->locked_q.begin(), robot->locked_q.end(), i) != robot->locked_q.end();
      (locked ? locked_moved : free_moved) = std::max(locked ? locked_moved : free_moved, d);
    }
  }
};

/// The finger bot as a model folder: URDF, capsules, the automatic manifest.
std::string writeFingerBotModel(const std::string& dir) {
  fs::create_directories(dir);
  sca::test::writeFile(dir + "/f.urdf", fingerBot());
  // Capsules on the arms and palms, spheres on the finger links.
  std::string side = "links:\n  torso: {coarse: {type: capsule, p0: [0, 0, 0], p1: [0, 0, 0.4], radius: 0.12}}\n";
  for (const std::string s : {"l", "r"}) {
    const double y = s == "l" ? 1 : -1;
    auto seg = [&](const std::string& link, double len, double r) {
      std::ostringstream os;
      os << "  " << link << ": {coarse: {type: capsule, p0: [0, 0, 0], p1: [0, " << y * len << ", 0], radius: " << r << "}}\n";
      return os.str();
    };
    side += seg(s + "_upper_arm", 0.28, 0.04) + seg(s + "_forearm", 0.2, 0.035) + seg(s + "_palm", 0.05, 0.03);
    for (const std::string f : {"index1", "index2", "index3", "middle1", "middle2", "thumb1", "thumb2", "thumb3"})
      side += "  " + s + "_" + f + ": {coarse: {type: sphere, center: [0.015, 0, 0], radius: 0.005}}\n";
  }
  sca::test::writeFile(dir + "/f.collision.yaml", side);
  const KinematicModel kin = parseUrdf(fingerBot(), "f.urdf");
  writeManifest(dir + "/robot.yaml", "fingerbot", "f.urdf", "f.collision.yaml", kin, guessArms(kin), false);
  return dir;
}

TEST(Hands, FingerJointsAreOutsideTheChainsAndHoldTheirRestValue) {
  const RobotDescription robot = loadRobot(writeFingerBotModel(sca::test::tempPath("fingerbot")));
  // Every finger joint is locked (outside the chains), no arm joint is.
  int fingers = 0;
  for (int i = 0; i < robot.kin.nq; ++i) {
    const std::string& n = robot.kin.q_names[static_cast<std::size_t>(i)];
    const bool finger = n.find("index") != std::string::npos || n.find("middle") != std::string::npos ||
                        n.find("thumb") != std::string::npos;
    const bool locked = std::find(robot.locked_q.begin(), robot.locked_q.end(), i) != robot.locked_q.end();
    EXPECT_EQ(locked, finger || n.rfind("neck", 0) == 0) << n;
    fingers += finger ? 1 : 0;
  }
  EXPECT_EQ(fingers, 14);  // 2 x (3 + 1 + 3); the middle fingers' second joints follow
  const auto episodes = sca::runner::randomEpisodes(robot, 3, 7, 0.0, 1.5);
  for (const std::string& name : controllerNames()) {
    sca::runner::RunConfig cfg;
    cfg.controller = name;
    sca::runner::EpisodeRunner run(robot, cfg);
    LockedJointWatch watch;
    watch.robot = &robot;
    for (const auto& ep : episodes) run.run(ep, &watch);
    EXPECT_EQ(watch.locked_moved, 0.0) << name;
    EXPECT_GT(watch.free_moved, 0.05) << name << ": the arms move";
  }
}

TEST(Hands, BatchEffectorsRederiveTheChains) {
  Scratch s;
  const std::string model = writeFingerBotModel((s / "model").string());
  auto r = s.sca({"batch", "--robot", model, "--random", "2", "--duration", "0.2", "--out", (s / "a").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("movable joints: 9 of 25, chains: torso left_arm right_arm"), std::string::npos) << r.out;
  r = s.sca({"batch", "--robot", model, "--random", "2", "--duration", "0.2", "--effectors", "l_palm,r_index3",
             "--clearance", "0", "--out", (s / "b").string()});  // the fingers are always close to each other
  ASSERT_EQ(r.code, 0) << r.err;
  // waist, 4 + 4 arm joints and the index finger's 3 joints under r_index3.
  EXPECT_NE(r.out.find("movable joints: 12 of 25, chains: torso l_palm r_index3"), std::string::npos) << r.out;
  r = s.sca({"batch", "--robot", model, "--random", "2", "--duration", "0.2", "--effectors", "r_palm", "--out",
             (s / "c").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("movable joints: 5 of 25, chains: r_palm"), std::string::npos) << r.out;
}

TEST(Hands, FitHandsOptionChoosesTheHands) {
  Scratch s;
  const std::string model = (s / "model").string();
  fs::create_directories(model);
  // A small sphere on every link: the manifest is what is checked here.
  sca::test::writeFile(model + "/f.urdf",
                       std::regex_replace(fingerBot(), std::regex("<link name=\"([^\"]*)\"/>"),
                                          "<link name=\"$1\"><collision><geometry><sphere radius=\"0.02\"/></geometry></collision></link>"));
  auto r = s.sca({"fit", model + "/f.urdf", "-o", model + "/f.collision.yaml", "--manifest", "--hands", "l_wrist,r_wrist"});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string yaml = sca::testing::readText(fs::path(model) / "robot.yaml");
  EXPECT_NE(yaml.find("  - l_wrist\n  - r_wrist\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("left_arm: [l_shoulder_pitch, l_shoulder_roll, l_elbow, l_wrist_roll]"), std::string::npos) << yaml;
  r = s.sca({"fit", model + "/f.urdf", "-o", (s / "x.collision.yaml").string(), "--manifest", "--hands", "l_wrist,nope"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("'nope' is not a link"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(s / "x.collision.yaml")) << "nothing written on bad input";
  r = s.sca({"fit", model + "/f.urdf", "-o", (s / "x.collision.yaml").string(), "--manifest", "--hands", "l_wrist"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--hands: expected LEFT,RIGHT"), std::string::npos) << r.err;
}

struct HandCase {
  const char* folder;
  const char* urdf;
  const char* left;
  const char* right;
  const char* torso;
  std::size_t arm_joints;
};

class SharedRobotHands : public ::testing::TestWithParam<HandCase> {};

TEST_P(SharedRobotHands, TheHandLinksAreChosenByName) {
  const fs::path urdf = fs::path(SCA_SHARED_DIR) / "robots" / GetParam().folder / GetParam().urdf;
  if (!fs::exists(urdf)) GTEST_SKIP() << "robot not available: " << urdf << " is absent (../shared/robots)";
  UrdfOptions uo;
  uo.floating_root_as_fixed = true;
  const KinematicModel kin = loadUrdf(urdf.string(), uo);
  const ArmGuess g = guessArms(kin);
  EXPECT_EQ(kin.link_names[static_cast<std::size_t>(g.hand_link[0])], GetParam().left) << g.explanation;
  EXPECT_EQ(kin.link_names[static_cast<std::size_t>(g.hand_link[1])], GetParam().right) << g.explanation;
  EXPECT_EQ(kin.link_names[static_cast<std::size_t>(g.torso_link)], GetParam().torso) << g.explanation;
  EXPECT_TRUE(g.warning.empty()) << g.warning;
  for (int side = 0; side < 2; ++side) {
    EXPECT_EQ(g.arm_q[side].size(), GetParam().arm_joints) << g.explanation;
    // No arm joint lies below the hand (fingers, gripper jaws), none is a follower.
    for (int i : g.arm_q[side]) EXPECT_TRUE(kin.moves(i, g.hand_link[side])) << kin.q_names[static_cast<std::size_t>(i)];
  }
}

INSTANTIATE_TEST_SUITE_P(
    SharedRobots, SharedRobotHands,
    ::testing::Values(
        HandCase{"unitree_g1", "g1_description/g1_29dof_rev_1_0.urdf", "left_rubber_hand", "right_rubber_hand", "torso_link", 7},
        HandCase{"unitree_h1", "h1_description/urdf/h1.urdf", "left_elbow_link", "right_elbow_link", "torso_link", 4},
        HandCase{"icub", "example-robot-data/robots/icub_description/robots/icub.urdf", "l_hand", "r_hand", "chest", 7},
        HandCase{"pr2", "example-robot-data/robots/pr2_description/urdf/pr2.urdf", "l_gripper_palm_link",
                 "r_gripper_palm_link", "torso_lift_link", 7},
        HandCase{"baxter", "example-robot-data/robots/baxter_description/urdf/baxter.urdf", "left_hand_link",
                 "right_hand_link", "torso", 7},
        HandCase{"dexmate_vega", "dexmate-urdf/robots/humanoid/vega_1/vega.urdf", "L_arm_l8", "R_arm_l8", "torso_l3", 7}),
    [](const auto& info) { return std::string(info.param.folder); });

// Zones sized to the robot: ASIMO (the paper's robot) is the reference, so
// its zones stay the paper's; an arm of 0.8 times ASIMO's gets 0.8 times the
// yellow and warning zones, written into robot.yaml and read back as the
// robot's params; the scale stops at 0.5 and never exceeds 1.
TEST(ZoneScale, AsimoIsTheReferenceAndShorterArmsShrinkTheZones) {
  const KinematicModel asimo = loadUrdf(std::string(SCA_SOURCE_DIR) + "/models/asimo/asimo.urdf");
  const double length = armLength(asimo, guessArms(asimo));
  EXPECT_NEAR(length, kReferenceArmLength, 1e-9);
  EXPECT_EQ(zoneScale(length), 1.0);
  EXPECT_EQ(zoneScale(2.0 * length), 1.0);
  EXPECT_NEAR(zoneScale(0.8 * length), 0.8, 1e-12);
  EXPECT_EQ(zoneScale(0.1 * length), 0.5);
  EXPECT_EQ(zoneScale(0.0), 1.0);

  const std::string dir = writeFingerBotModel(sca::test::tempPath("fingerbot-zones"));
  EXPECT_TRUE(loadRobot(dir).params.empty());  // written at scale 1: the paper's zones
  const KinematicModel kin = parseUrdf(fingerBot(), "f.urdf");
  const ArmGuess g = guessArms(kin);
  EXPECT_GT(armLength(kin, g), 0.0);
  writeManifest(dir + "/robot.yaml", "fingerbot", "f.urdf", "f.collision.yaml", kin, g, false, 0.8);
  const RobotDescription robot = loadRobot(dir);
  ControllerParams p;
  applyRobotParams(robot, p);
  EXPECT_NEAR(p.yellow_zone, 0.04, 1e-12);
  EXPECT_NEAR(p.warning_zone, 0.08, 1e-12);
  EXPECT_EQ(p.red_zone, ControllerParams{}.red_zone);
  EXPECT_EQ(p.max_task_speed, ControllerParams{}.max_task_speed);
}

// The effector speed cap sized to the robot: ASIMO and shorter arms keep the
// paper's 0.5 m/s; an arm 1.5 times ASIMO's gets 1.5 times the cap, written
// into robot.yaml and read back, with the zones the paper's; the scale stops
// at kMaxSpeedScale.
TEST(SpeedScale, LongerArmsMoveTheHandAtAsimosAngularRates) {
  const KinematicModel asimo = loadUrdf(std::string(SCA_SOURCE_DIR) + "/models/asimo/asimo.urdf");
  const double length = armLength(asimo, guessArms(asimo));
  EXPECT_EQ(speedScale(length), 1.0);
  EXPECT_EQ(speedScale(0.5 * length), 1.0);
  EXPECT_NEAR(speedScale(1.5 * length), 1.5, 1e-12);
  EXPECT_EQ(speedScale(10.0 * length), kMaxSpeedScale);
  EXPECT_EQ(speedScale(0.0), 1.0);
  const std::string dir = writeFingerBotModel(sca::test::tempPath("fingerbot-speed"));
  const KinematicModel kin = parseUrdf(fingerBot(), "f.urdf");
  const ArmGuess g = guessArms(kin);
  writeManifest(dir + "/robot.yaml", "fingerbot", "f.urdf", "f.collision.yaml", kin, g, false, 1.0, 1.5);
  ControllerParams p;
  applyRobotParams(loadRobot(dir), p);
  EXPECT_NEAR(p.max_task_speed, 1.5 * ControllerParams{}.max_task_speed, 1e-12);
  EXPECT_EQ(p.yellow_zone, ControllerParams{}.yellow_zone);
  EXPECT_EQ(p.warning_zone, ControllerParams{}.warning_zone);
}

}  // namespace
