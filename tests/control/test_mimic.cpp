// Mimic joints: followers are not DOFs, their value is multiplier * master +
// offset (chains of followers composed), the master's Jacobian column carries
// their motion, their limits narrow the master's range. Checked on a small
// hand-written URDF and on the public robots with mimic joints (pr2, baxter,
// dexmate_vega of ../shared/robots; skipped with a message when absent).
#include <sca/control/kinematics.hpp>
#include <sca/control/robot.hpp>

#include "urdf_fixtures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>

namespace sca::control {
namespace {

namespace fs = std::filesystem;
using test::joint;
using test::limit;
using test::robot;

std::string mimic(const std::string& master, double mult, double off) {
  std::ostringstream os;
  os.precision(17);
  os << "    <mimic joint=\"" << master << "\" multiplier=\"" << mult << "\" offset=\"" << off << "\"/>\n";
  return os.str();
}

std::string origin(const std::string& xyz, const std::string& rpy) {
  return "    <origin xyz=\"" + xyz + "\" rpy=\"" + rpy + "\"/>\n";
}

// root -j1(revolute z)-> a -f1(prismatic x, -0.5 j1 + 0.1)-> b -f2(revolute y,
// 2 f1 - 0.3, a follower of a follower)-> c -fixed-> tip, and c -f4(revolute
// about (1 1 0), 0.5 f2 + 0.05: a chain of three)-> g; a branch from root:
// f3 (revolute x, 1.5 j1 + 0.2, listed BEFORE its master) -> d -j2(revolute
// z)-> e. Expected: q = (j1, j2); f2 = 2 (-0.5 j1 + 0.1) - 0.3 = -j1 - 0.1,
// f4 = 0.5 (-j1 - 0.1) + 0.05 = -0.5 j1.
std::string handUrdf(bool with_mimic = true) {
  auto m = [&](const std::string& master, double mult, double off) {
    return with_mimic ? mimic(master, mult, off) : std::string();
  };
  return robot(
      "  <link name=\"root\"/>\n  <link name=\"a\"/>\n  <link name=\"b\"/>\n  <link name=\"c\"/>\n"
      "  <link name=\"tip\"/>\n  <link name=\"d\"/>\n  <link name=\"e\"/>\n  <link name=\"g\"/>\n" +
      joint("f3", "revolute", "root", "d",
            origin("0 0.2 0.1", "0.1 0 0") + "    <axis xyz=\"1 0 0\"/>\n" + limit(-3, 3, 4.5) + m("j1", 1.5, 0.2)) +
      joint("j1", "revolute", "root", "a", origin("0.1 0 0.3", "0 0.2 0") + "    <axis xyz=\"0 0 1\"/>\n" + limit(-1, 1, 2)) +
      joint("f1", "prismatic", "a", "b",
            origin("0.2 0.05 0", "0 0 0.3") + "    <axis xyz=\"1 0 0\"/>\n" + limit(-1, 1, 10) + m("j1", -0.5, 0.1)) +
      joint("f2", "revolute", "b", "c",
            origin("0 0 0.25", "0.2 0 0") + "    <axis xyz=\"0 1 0\"/>\n" + limit(-4, 4, 10) + m("f1", 2.0, -0.3)) +
      joint("tipj", "fixed", "c", "tip", origin("0.15 0.02 -0.05", "0 0 0")) +
      joint("f4", "revolute", "c", "g",
            origin("0.1 0 0.1", "0 0.3 0") + "    <axis xyz=\"1 1 0\"/>\n" + limit(-4, 4, 10) + m("f2", 0.5, 0.05)) +
      joint("j2", "revolute", "d", "e", origin("0 0.3 0", "0 0 0") + "    <axis xyz=\"0 0 1\"/>\n" + limit(-2, 2, 1)));
}

/// The values of every moving joint of `kin` (followers from their masters),
/// as a q of the same URDF without mimic tags (every joint a DOF).
VecX expandedQ(const KinematicModel& kin, const KinematicModel& full, const VecX& q) {
  VecX qf = VecX::Zero(full.nq);
  for (const Joint& j : kin.joints) {
    if (j.type == JointType::Fixed) continue;
    const int i = full.qIndex(j.name);
    EXPECT_GE(i, 0) << j.name;
    if (i >= 0) qf[i] = jointValue(j, q);
  }
  return qf;
}

/// Finite-difference check of the geometric and point Jacobians of every link.
void expectJacobiansMatchFiniteDifferences(const KinematicModel& kin, const VecX& q, double tol) {
  KinematicData d(kin), dp(kin), dm(kin);
  forwardKinematics(kin, q, d);
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, kin.nq);
  Eigen::Matrix<double, 3, Eigen::Dynamic> Jp(3, kin.nq);
  const double h = 1e-6;
  for (std::size_t l = 0; l < kin.link_names.size(); ++l) {
    const int link = static_cast<int>(l);
    geometricJacobian(kin, d, link, J);
    const Vec3 p = d.X_WL[l] * Vec3(0.03, -0.02, 0.05);  // a point on the link, off its origin
    pointJacobian(kin, d, link, p, Jp);
    for (int i = 0; i < kin.nq; ++i) {
      VecX qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      forwardKinematics(kin, qp, dp);
      forwardKinematics(kin, qm, dm);
      const Vec3 v = (dp.X_WL[l].translation() - dm.X_WL[l].translation()) / (2 * h);
      const Eigen::Matrix3d dR = (dp.X_WL[l].linear() - dm.X_WL[l].linear()) / (2 * h);
      const Eigen::Matrix3d W = dR * d.X_WL[l].linear().transpose();  // skew(omega)
      const Vec3 w(W(2, 1), W(0, 2), W(1, 0));
      const Vec3 pl = d.X_WL[l].inverse() * p;
      const Vec3 vp = (dp.X_WL[l] * pl - dm.X_WL[l] * pl) / (2 * h);
      ASSERT_LT((J.col(i).head<3>() - v).norm(), tol) << kin.link_names[l] << " / " << kin.q_names[static_cast<std::size_t>(i)];
      ASSERT_LT((J.col(i).tail<3>() - w).norm(), tol) << kin.link_names[l] << " / " << kin.q_names[static_cast<std::size_t>(i)];
      ASSERT_LT((Jp.col(i) - vp).norm(), tol) << kin.link_names[l] << " / " << kin.q_names[static_cast<std::size_t>(i)];
      ASSERT_EQ(kin.moves(i, link), J.col(i).norm() > 0 || kin.supports[l][static_cast<std::size_t>(i)] != 0);
    }
  }
}

VecX randomQ(const KinematicModel& kin, std::mt19937_64& rng) {
  VecX q(kin.nq);
  for (int i = 0; i < kin.nq; ++i) {
    const double lo = std::isfinite(kin.q_lower[i]) ? kin.q_lower[i] : -3.0;
    const double hi = std::isfinite(kin.q_upper[i]) ? kin.q_upper[i] : 3.0;
    q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

TEST(Mimic, FollowersAreNotDofsAndChainsCompose) {
  const KinematicModel kin = parseUrdf(handUrdf(), "hand.urdf");
  ASSERT_EQ(kin.nq, 2);
  // Depth first in document order: the f3 branch (d, e) comes first.
  EXPECT_EQ(kin.q_names, (std::vector<std::string>{"j2", "j1"}));
  const int j1 = kin.qIndex("j1"), j2 = kin.qIndex("j2");
  ASSERT_EQ(kin.followers.size(), 4u);
  EXPECT_EQ(kin.qIndex("f1"), -1);
  const Joint& f1 = kin.joints[static_cast<std::size_t>(kin.jointIndex("f1"))];
  const Joint& f2 = kin.joints[static_cast<std::size_t>(kin.jointIndex("f2"))];
  const Joint& f3 = kin.joints[static_cast<std::size_t>(kin.jointIndex("f3"))];
  EXPECT_EQ(f1.mimic_q, j1);
  EXPECT_DOUBLE_EQ(f1.mimic_multiplier, -0.5);
  EXPECT_DOUBLE_EQ(f1.mimic_offset, 0.1);
  EXPECT_EQ(f2.mimic_q, j1) << "a follower of a follower resolves to the independent joint";
  EXPECT_EQ(f2.mimic_master, "f1");
  EXPECT_DOUBLE_EQ(f2.mimic_multiplier, -1.0);
  EXPECT_NEAR(f2.mimic_offset, -0.1, 1e-15);
  EXPECT_EQ(f3.mimic_q, j1) << "a follower listed before its master";
  EXPECT_DOUBLE_EQ(f3.mimic_multiplier, 1.5);
  const Joint& f4 = kin.joints[static_cast<std::size_t>(kin.jointIndex("f4"))];
  EXPECT_EQ(f4.mimic_q, j1) << "a chain of three followers";
  EXPECT_DOUBLE_EQ(f4.mimic_multiplier, -0.5);
  EXPECT_NEAR(f4.mimic_offset, 0.0, 1e-15);
  VecX q(2);
  q[j1] = 0.4;
  q[j2] = -0.7;
  EXPECT_DOUBLE_EQ(jointValue(f2, q), -0.5);
  EXPECT_DOUBLE_EQ(jointValue(f3, q), 0.8);
  // j1 moves every link below a follower of it; j2 only e.
  EXPECT_TRUE(kin.moves(j1, kin.linkIndex("d")));
  EXPECT_TRUE(kin.moves(j1, kin.linkIndex("tip")));
  EXPECT_FALSE(kin.moves(j2, kin.linkIndex("tip")));
  EXPECT_TRUE(kin.moves(j2, kin.linkIndex("e")));
  EXPECT_FALSE(kin.moves(j2, kin.linkIndex("d")));
}

TEST(Mimic, PosesEqualTheModelWithEveryJointIndependent) {
  const KinematicModel kin = parseUrdf(handUrdf(), "hand.urdf");
  const KinematicModel full = parseUrdf(handUrdf(false), "hand_full.urdf");
  ASSERT_EQ(full.nq, 6);
  std::mt19937_64 rng(5);
  KinematicData d(kin), df(full);
  for (int trial = 0; trial < 50; ++trial) {
    const VecX q = randomQ(kin, rng);
    forwardKinematics(kin, q, d);
    forwardKinematics(full, expandedQ(kin, full, q), df);
    for (std::size_t l = 0; l < kin.link_names.size(); ++l)
      ASSERT_TRUE(d.X_WL[l].isApprox(df.X_WL[l], 1e-12)) << kin.link_names[l];
  }
}

TEST(Mimic, JacobiansMatchFiniteDifferences) {
  const KinematicModel kin = parseUrdf(handUrdf(), "hand.urdf");
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 20; ++trial) expectJacobiansMatchFiniteDifferences(kin, randomQ(kin, rng), 1e-7);
}

TEST(Mimic, FollowerLimitsNarrowTheMastersRange) {
  // j1 in [-1, 1]; f1 = -0.5 j1 + 0.1 in [-1, 1]: no narrowing; f2 = -j1 - 0.1
  // in [-4, 4]: none; f3 = 1.5 j1 + 0.2 in [-3, 3]: none. Tighten f1 to
  // [-0.2, 0.3] (negative multiplier: j1 in [(0.3 - 0.1) / -0.5, (-0.2 - 0.1) / -0.5]
  // = [-0.4, 0.6]) and f3 to [-1, 2.9] (j1 in [-0.8, 1.8]); velocities: f1 0.5 -> j1 1.
  std::string xml = handUrdf();
  xml = std::regex_replace(xml, std::regex("(<joint name=\"f1\"[^]*?<limit )lower=\"[^\"]*\" upper=\"[^\"]*\"([^/]*)velocity=\"[^\"]*\""),
                           "$1lower=\"-0.2\" upper=\"0.3\"$2velocity=\"0.5\"");
  xml = std::regex_replace(xml, std::regex("(<joint name=\"f3\"[^]*?<limit )lower=\"[^\"]*\""), "$1lower=\"-1\"");
  xml = std::regex_replace(xml, std::regex("(<joint name=\"f3\"[^]*?<limit lower=\"-1\" )upper=\"[^\"]*\""), "$1upper=\"2.9\"");
  const KinematicModel kin = parseUrdf(xml, "hand.urdf");
  const int j1 = kin.qIndex("j1");
  EXPECT_NEAR(kin.q_lower[j1], -0.4, 1e-12);
  EXPECT_NEAR(kin.q_upper[j1], 0.6, 1e-12);
  EXPECT_NEAR(kin.qdot_max[j1], 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(kin.q_lower[kin.qIndex("j2")], -2.0);  // j2 untouched
  EXPECT_TRUE(kin.notes.empty());
  // A follower limit that contradicts the mimic (no master value keeps it
  // inside except a single point) is ignored, with a note naming it.
  std::string bad = std::regex_replace(handUrdf(), std::regex("(<joint name=\"f1\"[^]*?<limit )lower=\"[^\"]*\""),
                                       "$1lower=\"0.6\"");  // f1 in [0.6, 1] needs j1 <= -1: one point
  const KinematicModel k2 = parseUrdf(bad, "bad.urdf");
  EXPECT_DOUBLE_EQ(k2.q_lower[k2.qIndex("j1")], -1.0);
  EXPECT_DOUBLE_EQ(k2.q_upper[k2.qIndex("j1")], 1.0);
  ASSERT_EQ(k2.notes.size(), 1u);
  EXPECT_NE(k2.notes[0].find("bad.urdf:"), std::string::npos) << k2.notes[0];
  EXPECT_NE(k2.notes[0].find("'f1'"), std::string::npos) << k2.notes[0];
  EXPECT_NE(k2.notes[0].find("ignored"), std::string::npos) << k2.notes[0];
}

void expectError(const std::string& xml, const std::string& what, int line) {
  try {
    parseUrdf(xml, "m.urdf");
    FAIL() << "accepted; expected: " << what;
  } catch (const ModelError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
    EXPECT_EQ(msg.rfind("m.urdf:" + std::to_string(line) + ": ", 0), 0u) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

const std::string kThree = "  <link name=\"a\"/>\n  <link name=\"b\"/>\n  <link name=\"c\"/>\n";

TEST(MimicBadInput, UnknownMaster) {
  expectError(robot(kThree + joint("j1", "revolute", "a", "b", limit(-1, 1, 1)) +
                    joint("j2", "revolute", "b", "c", limit(-1, 1, 1) + "    <mimic joint=\"nope\"/>\n")),
              "joint 'j2' mimics 'nope': no joint of that name", 11);
}

TEST(MimicBadInput, FixedMaster) {
  expectError(robot(kThree + joint("j1", "fixed", "a", "b") +
                    joint("j2", "revolute", "b", "c", limit(-1, 1, 1) + "    <mimic joint=\"j1\"/>\n")),
              "joint 'j2' mimics 'j1': a fixed joint", 10);
}

TEST(MimicBadInput, Cycle) {
  expectError(robot(kThree + joint("j1", "revolute", "a", "b", limit(-1, 1, 1) + "    <mimic joint=\"j2\"/>\n") +
                    joint("j2", "revolute", "b", "c", limit(-1, 1, 1) + "    <mimic joint=\"j1\"/>\n")),
              "form a cycle", 6);
}

TEST(MimicBadInput, ItselfAndNonFiniteMultiplier) {
  expectError(robot(kThree + joint("j1", "revolute", "a", "b", limit(-1, 1, 1)) +
                    joint("j2", "revolute", "b", "c", limit(-1, 1, 1) + "    <mimic joint=\"j2\"/>\n")),
              "joint 'j2' mimics itself", 11);
  expectError(robot(kThree + joint("j1", "revolute", "a", "b", limit(-1, 1, 1)) +
                    joint("j2", "revolute", "b", "c", limit(-1, 1, 1) + "    <mimic joint=\"j1\" multiplier=\"inf\"/>\n")),
              "multiplier value (inf) is not a valid float", 15);  // urdfdom's own check
}

TEST(Mimic, ManifestNamingAFollowerIsAnError) {
  const std::string dir = test::tempPath("mimic_model");
  fs::create_directories(dir);
  test::writeFile(dir + "/m.urdf", handUrdf());
  test::writeFile(dir + "/m.collision.yaml",
                  "links:\n  tip: {coarse: {type: sphere, center: [0, 0, 0], radius: 0.01}}\n"
                  "  e: {coarse: {type: sphere, center: [0, 0, 0], radius: 0.01}}\n");
  test::writeFile(dir + "/robot.yaml", "urdf: m.urdf\ncollision: m.collision.yaml\neffectors: [tip]\n"
                                       "rest_posture: {j1: 0.1,\n  f2: 0.2}\n");
  try {
    loadRobot(dir);
    FAIL() << "accepted a follower in rest_posture";
  } catch (const ModelError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("robot.yaml:5: "), std::string::npos) << msg;
    EXPECT_NE(msg.find("'f2' is a mimic joint: it follows 'j1'"), std::string::npos) << msg;
  }
}

// ---- the public robots with mimic joints ----

struct MimicRobot {
  const char* folder;
  const char* urdf;
  int nq;          // independent DOFs
  int followers;   // mimic joints
  int notes;       // follower limits ignored (they contradict their mimic)
};

class MimicRealRobot : public ::testing::TestWithParam<MimicRobot> {};

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST_P(MimicRealRobot, FollowersPosesAndJacobians) {
  const fs::path urdf = fs::path(SCA_SHARED_DIR) / "robots" / GetParam().folder / GetParam().urdf;
  if (!fs::exists(urdf)) GTEST_SKIP() << "robot not available: " << urdf << " is absent (../shared/robots)";
  const KinematicModel kin = loadUrdf(urdf.string());
  EXPECT_EQ(kin.nq, GetParam().nq);
  EXPECT_EQ(static_cast<int>(kin.followers.size()), GetParam().followers);
  EXPECT_EQ(static_cast<int>(kin.notes.size()), GetParam().notes) << (kin.notes.empty() ? "" : kin.notes[0]);
  for (int f : kin.followers) {
    const Joint& j = kin.joints[static_cast<std::size_t>(f)];
    ASSERT_GE(j.mimic_q, 0) << j.name;
    EXPECT_EQ(kin.qIndex(j.name), -1) << j.name;
    EXPECT_FALSE(j.mimic_master.empty());
  }
  for (int i = 0; i < kin.nq; ++i) EXPECT_LE(kin.q_lower[i], kin.q_upper[i]) << kin.q_names[static_cast<std::size_t>(i)];
  // The same file with the <mimic> tags removed (every joint a DOF): the same
  // poses when the followers take their mimic values.
  const std::string full_xml = std::regex_replace(readText(urdf), std::regex("<mimic[^>]*/>"), "");
  const KinematicModel full = parseUrdf(full_xml, urdf.string());
  EXPECT_EQ(full.nq, GetParam().nq + GetParam().followers);
  std::mt19937_64 rng(3);
  KinematicData d(kin), df(full);
  for (int trial = 0; trial < 5; ++trial) {
    const VecX q = randomQ(kin, rng);
    forwardKinematics(kin, q, d);
    forwardKinematics(full, expandedQ(kin, full, q), df);
    for (std::size_t l = 0; l < kin.link_names.size(); ++l)
      ASSERT_TRUE(d.X_WL[l].isApprox(df.X_WL[l], 1e-12)) << kin.link_names[l];
    expectJacobiansMatchFiniteDifferences(kin, q, 2e-6);
  }
}

INSTANTIATE_TEST_SUITE_P(
    SharedRobots, MimicRealRobot,
    ::testing::Values(MimicRobot{"pr2", "example-robot-data/robots/pr2_description/urdf/pr2.urdf", 20, 10, 2},
                      MimicRobot{"baxter", "example-robot-data/robots/baxter_description/urdf/baxter.urdf", 17, 2, 0},
                      MimicRobot{"dexmate_vega", "dexmate-urdf/robots/humanoid/vega_1/vega.urdf", 38, 10, 0}),
    [](const auto& info) { return std::string(info.param.folder); });

TEST(MimicRealRobot, DexmateDistalFingerLimitNarrowsItsMaster) {
  const fs::path urdf = fs::path(SCA_SHARED_DIR) / "robots/dexmate_vega/dexmate-urdf/robots/humanoid/vega_1/vega.urdf";
  if (!fs::exists(urdf)) GTEST_SKIP() << "robot not available: " << urdf << " is absent (../shared/robots)";
  const KinematicModel kin = loadUrdf(urdf.string());
  // L_ff_j2 = 1.13028 L_ff_j1 - 0.00053 within [-1.2101, 0.3681]: L_ff_j1 >= (-1.2101 + 0.00053) / 1.13028.
  const int i = kin.qIndex("L_ff_j1");
  ASSERT_GE(i, 0);
  EXPECT_NEAR(kin.q_lower[i], (-1.2101 + 0.00053) / 1.13028, 1e-12);
  EXPECT_DOUBLE_EQ(kin.q_upper[i], 0.2891);  // its own limit: the follower allows more
  const Joint& f = kin.joints[static_cast<std::size_t>(kin.jointIndex("L_th_j2"))];
  EXPECT_EQ(kin.q_names[static_cast<std::size_t>(f.mimic_q)], "L_th_j1");
  EXPECT_DOUBLE_EQ(f.mimic_multiplier, 1.35316);
  EXPECT_DOUBLE_EQ(f.mimic_offset, 0.00765);
}

}  // namespace
}  // namespace sca::control
