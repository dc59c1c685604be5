// loadRobot: the manifest robot.yaml, resolved paths, and every bad input
// rejected with one line "file:line: problem".
#include <sca/collision/sidecar.hpp>
#include <sca/control/kinematics.hpp>
#include <sca/control/robot.hpp>

#include "urdf_fixtures.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <sys/stat.h>

namespace sca::control {
namespace {

const std::string kAsimo = std::string(SCA_SOURCE_DIR) + "/models/asimo";

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << "fixture text not found: " << from;
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

/// A copy of models/asimo in a fresh folder; `edit` changes one of its files.
struct ModelCopy {
  std::string folder = test::tempPath("model");
  std::string manifest = readFile(kAsimo + "/robot.yaml");
  std::string sidecar = readFile(kAsimo + "/asimo.collision.yaml");
  std::string urdf = readFile(kAsimo + "/asimo.urdf");
  std::string write() const {
    ::mkdir(folder.c_str(), 0755);
    test::writeFile(folder + "/robot.yaml", manifest);
    test::writeFile(folder + "/asimo.collision.yaml", sidecar);
    test::writeFile(folder + "/asimo.urdf", urdf);
    return folder;
  }
};

/// Line (1-based) of the first line of `text` containing `needle`.
int lineOf(const std::string& text, const std::string& needle) {
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n)
    if (line.find(needle) != std::string::npos) return n;
  return 0;
}

void expectLoadError(const ModelCopy& copy, const std::string& file, int line, const std::string& needle) {
  const std::string folder = copy.write();
  try {
    loadRobot(folder);
    FAIL() << "accepted, expected " << needle;
  } catch (const std::exception& e) {  // ModelError or collision::LoadError
    const std::string msg = e.what();
    std::cout << "  message: " << msg << "\n";
    EXPECT_EQ(msg.find('\n'), std::string::npos);
    const std::string where = folder + "/" + file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ":";
    EXPECT_EQ(msg.rfind(where, 0), 0u) << "expected to start with " << where << ", got " << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << msg;
  }
}

TEST(LoadRobot, AsimoFromFolderAndFromManifest) {
  const RobotDescription a = loadRobot(kAsimo);
  const RobotDescription b = loadRobot(kAsimo + "/robot.yaml");
  EXPECT_EQ(a.name, "asimo");
  EXPECT_EQ(a.folder, kAsimo);
  EXPECT_EQ(a.kin.q_names, b.kin.q_names);
  ASSERT_EQ(a.effector_links.size(), 2u);
  EXPECT_EQ(a.kin.link_names[static_cast<std::size_t>(a.effector_links[0])], "l_hand");
  EXPECT_EQ(a.kin.link_names[static_cast<std::size_t>(a.effector_links[1])], "r_hand");
  ASSERT_EQ(a.walking_q.size(), 3u);
  EXPECT_EQ(a.kin.q_names[static_cast<std::size_t>(a.walking_q[2])], "base_yaw");
  EXPECT_EQ(a.upper_body_q.size(), 13u);
  EXPECT_DOUBLE_EQ(a.q_rest[a.kin.qIndex("l_elbow_pitch")], -0.6);
  EXPECT_DOUBLE_EQ(a.q_rest[a.kin.qIndex("neck_yaw")], 0.0);
  EXPECT_DOUBLE_EQ(a.w_diag[a.kin.qIndex("base_x")], 10.0);
  EXPECT_DOUBLE_EQ(a.w_diag[a.kin.qIndex("l_wrist_yaw")], 1.0);
  EXPECT_EQ(a.collision.link_names, a.kin.link_names);
  EXPECT_FALSE(a.collision.allowed_pairs.empty());
}

// Link pairs that no movable joint moves relative to each other keep a
// constant distance and are not checked. On ASIMO the knee and ankle are
// fixed: thigh and foot are one rigid body. Locking joints makes more pairs
// rigid: with the hips locked, the two legs and the pelvis are one body.
TEST(LoadRobot, RigidlyJoinedPairsAreDropped) {
  RobotDescription a = loadRobot(kAsimo);
  const int thigh = a.kin.linkIndex("l_thigh"), foot = a.kin.linkIndex("l_foot"), r_thigh = a.kin.linkIndex("r_thigh");
  const int hand = a.kin.linkIndex("l_hand");
  ASSERT_GE(thigh, 0);
  ASSERT_GE(foot, 0);
  EXPECT_TRUE(rigidlyJoined(a, thigh, foot));
  EXPECT_FALSE(rigidlyJoined(a, thigh, r_thigh));  // the hip pitches move them apart
  EXPECT_FALSE(rigidlyJoined(a, thigh, hand));
  auto has = [&a](int x, int y) {
    for (const auto& p : a.collision.allowed_pairs)
      if ((p.first == x && p.second == y) || (p.first == y && p.second == x)) return true;
    return false;
  };
  EXPECT_FALSE(has(thigh, foot));
  for (const auto& p : a.collision.allowed_pairs) EXPECT_FALSE(rigidlyJoined(a, p.first, p.second));
  EXPECT_TRUE(has(thigh, hand));
  a.locked_q = {a.kin.qIndex("l_hip_pitch"), a.kin.qIndex("r_hip_pitch")};
  EXPECT_TRUE(rigidlyJoined(a, thigh, r_thigh));
  EXPECT_FALSE(rigidlyJoined(a, thigh, hand));
}

TEST(LoadRobot, MissingManifest) {
  const std::string folder = test::tempPath("empty");
  ::mkdir(folder.c_str(), 0755);
  try {
    loadRobot(folder);
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_EQ(std::string(e.what()), folder + "/robot.yaml: cannot open file");
  }
}

TEST(LoadRobotBadInput, UnknownKey) {
  ModelCopy c;
  c.manifest += "colour: blue\n";
  expectLoadError(c, "robot.yaml", lineOf(c.manifest, "colour"), "unknown key 'colour'");
}

TEST(LoadRobotBadInput, DuplicateKey) {
  ModelCopy c;
  c.manifest += "name: asimo2\n";
  expectLoadError(c, "robot.yaml", lineOf(c.manifest, "asimo2"), "duplicate key 'name'");
}

TEST(LoadRobotBadInput, MissingKey) {
  ModelCopy c;
  c.manifest = replaced(c.manifest, "collision: asimo.collision.yaml\n", "");
  expectLoadError(c, "robot.yaml", 0, "missing key 'collision'");
}

TEST(LoadRobotBadInput, YamlSyntaxError) {
  ModelCopy c;
  c.manifest = replaced(c.manifest, "effectors: [l_hand, r_hand]", "effectors: [l_hand, r_hand");
  expectLoadError(c, "robot.yaml", 0, "");
}

TEST(LoadRobotBadInput, UnknownLinkInEffectors) {
  ModelCopy c;
  c.manifest = replaced(c.manifest, "effectors: [l_hand, r_hand]", "effectors: [l_hand, r_paw]");
  expectLoadError(c, "robot.yaml", lineOf(c.manifest, "r_paw"), "effector 'r_paw' is not a link");
}

// An effector may be a point on a link (H1's forearm has no hand link): a
// fixed frame on that link, which moves and has the Jacobian of that point.
TEST(LoadRobot, EffectorPointIsAFixedFrameOnItsLink) {
  ModelCopy c;
  c.manifest = replaced(c.manifest, "effectors: [l_hand, r_hand]",
                        "effectors:\n  - {name: l_tip, link: l_hand, xyz: [0.01, -0.02, -0.12]}\n  - r_hand");
  const RobotDescription a = loadRobot(c.write());
  const RobotDescription ref = loadRobot(kAsimo);
  ASSERT_EQ(a.effector_names, (std::vector<std::string>{"l_tip", "r_hand"}));
  const int tip = a.effector_links[0], hand = a.kin.linkIndex("l_hand");
  EXPECT_EQ(a.kin.link_names[static_cast<std::size_t>(tip)], "l_tip");
  EXPECT_EQ(a.kin.parent_link[static_cast<std::size_t>(tip)], hand);
  EXPECT_EQ(a.kin.nq, ref.kin.nq);
  EXPECT_EQ(a.collision.coarse_of_link[static_cast<std::size_t>(tip)], -1);  // a frame has no geometry
  EXPECT_EQ(a.collision.allowed_pairs.size(), ref.collision.allowed_pairs.size());
  for (int i = 0; i < a.kin.nq; ++i) EXPECT_EQ(a.kin.moves(i, tip), a.kin.moves(i, hand)) << a.kin.q_names[i];
  KinematicData data(a.kin);
  VecX q = a.q_rest;
  for (int i = 0; i < a.kin.nq; ++i) q[i] += 0.1 * std::sin(1.0 + i);
  forwardKinematics(a.kin, q, data);
  const Vec3 expected = data.X_WL[static_cast<std::size_t>(hand)] * Vec3(0.01, -0.02, -0.12);
  EXPECT_LT((data.X_WL[static_cast<std::size_t>(tip)].translation() - expected).norm(), 1e-12);
  Eigen::Matrix<double, 3, Eigen::Dynamic> J_tip(3, a.kin.nq), J_hand(3, a.kin.nq);
  pointJacobian(a.kin, data, tip, expected, J_tip);
  pointJacobian(a.kin, data, hand, expected, J_hand);
  EXPECT_LT((J_tip - J_hand).norm(), 1e-12);
  EXPECT_GT(J_tip.col(a.kin.qIndex("l_wrist_yaw")).norm(), 0.01);  // off its axis: the wrist yaw moves the point
}

// Bad effector points: each row replaces the effectors line; the error names
// the line holding `at` and contains `message`.
TEST(LoadRobotBadInput, EffectorPoints) {
  struct Row {
    const char* effectors;
    const char* at;
    const char* message;
  };
  const Row rows[] = {
      {"effectors: [r_hand, {name: tip, link: l_paw, xyz: [0, 0, -0.1]}]", "l_paw",
       "link 'l_paw' is not a link of the URDF"},
      {"effectors: [r_hand, {name: l_forearm, link: l_hand, xyz: [0, 0, -0.1]}]", "name: l_forearm",
       "a link of that name exists"},
      {"effectors: [r_hand, {name: tip, link: l_hand, xyz: [0, -0.1]}]", "name: tip", "xyz must be [x, y, z]"},
      {"effectors: [r_hand, {name: tip, link: l_hand, xyz: [0, .nan, 0]}]", "name: tip", "not a finite number"},
      {"effectors: [r_hand, {name: tip, link: l_hand, xyz: [0, 0, 1e3]}]", "name: tip", "xyz beyond 100 m"},
      {"effectors: [r_hand, {name: tip, link: l_hand}]", "name: tip", "missing key 'xyz'"},
      {"effectors: [r_hand, {name: tip, link: l_hand, xyz: [0, 0, 0], rpy: [0, 0, 0]}]", "name: tip",
       "unknown key 'rpy'"},
  };
  for (const Row& r : rows) {
    SCOPED_TRACE(r.effectors);
    ModelCopy c;
    c.manifest = replaced(c.manifest, "effectors: [l_hand, r_hand]", r.effectors);
    expectLoadError(c, "robot.yaml", lineOf(c.manifest, r.at), r.message);
  }
}

TEST(LoadRobotBadInput, UnknownJointInWalkingJoints) {
  ModelCopy c;
  c.manifest = replaced(c.manifest, "[base_x, base_y, base_yaw]", "[base_x, base_y, base_spin]");
  expectLoadError(c, "robot.yaml", lineOf(c.manifest, "base_spin"), "'base_spin' is not a joint");
}

TEST(LoadRobotBadInput, NaNInRestPosture) {
  ModelCopy c;
  c.manifest = replaced(c.manifest, "l_elbow_pitch: -0.6", "l_elbow_pitch: .nan");
  expectLoadError(c, "robot.yaml", lineOf(c.manifest, ".nan"), "not a finite number");
}

TEST(LoadRobotBadInput, TextInRestPosture) {
  ModelCopy c;
  c.manifest = replaced(c.manifest, "l_elbow_pitch: -0.6", "l_elbow_pitch: bent");
  expectLoadError(c, "robot.yaml", lineOf(c.manifest, "pitch: bent"), "not a number");
}

TEST(LoadRobotBadInput, RestPostureOutsideLimits) {
  ModelCopy c;
  c.manifest = replaced(c.manifest, "l_elbow_pitch: -0.6", "l_elbow_pitch: 0.6");
  expectLoadError(c, "robot.yaml", lineOf(c.manifest, "l_elbow_pitch: 0.6"), "outside the joint limits");
}

// The left arm rolled into the torso: a pair inside the red zone at rest
// would stop every run on its first step.
TEST(LoadRobotBadInput, RestPostureInsideTheRedZone) {
  ModelCopy c;
  c.manifest = replaced(c.manifest, "l_shoulder_roll: 0.35", "l_shoulder_roll: -0.6");
  expectLoadError(c, "robot.yaml", lineOf(c.manifest, "rest_posture:"), "inside the red zone");
}

TEST(LoadRobotBadInput, NonPositiveWeight) {
  ModelCopy c;
  c.manifest = replaced(c.manifest, "waist_yaw: 2}", "waist_yaw: 0}");
  expectLoadError(c, "robot.yaml", lineOf(c.manifest, "waist_yaw: 0}"), "must be > 0");
}

TEST(LoadRobotBadInput, SidecarNamesAnUnknownLink) {
  ModelCopy c;
  c.sidecar = replaced(c.sidecar, "  l_thigh:\n", "  l_tail:\n");
  expectLoadError(c, "asimo.collision.yaml", lineOf(c.sidecar, "l_tail"), "unknown link 'l_tail'");
}

TEST(LoadRobotBadInput, NegativeRadius) {
  ModelCopy c;
  c.sidecar = replaced(c.sidecar, "radius: 0.12}", "radius: -0.12}");
  expectLoadError(c, "asimo.collision.yaml", lineOf(c.sidecar, "-0.12"), "radius");
}

TEST(LoadRobotBadInput, NaNInSidecar) {
  ModelCopy c;
  c.sidecar = replaced(c.sidecar, "center: [0, 0, 0.045]", "center: [0, .nan, 0.045]");
  expectLoadError(c, "asimo.collision.yaml", lineOf(c.sidecar, ".nan"), "finite");
}

TEST(LoadRobotBadInput, BrokenUrdf) {
  ModelCopy c;
  c.urdf = replaced(c.urdf, "type=\"prismatic\"", "type=\"telescopic\"");
  expectLoadError(c, "asimo.urdf", lineOf(c.urdf, "telescopic"), "no known type [telescopic]");
}

TEST(LoadRobotBadInput, MissingSrdf) {
  ModelCopy c;
  c.manifest += "srdf: nowhere.srdf\n";
  expectLoadError(c, "nowhere.srdf", 0, "cannot open");
}

}  // namespace
}  // namespace sca::control
