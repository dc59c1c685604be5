// URDF loading: structure and limits read back, and every bad input rejected
// with a one-line "file[:line]: problem" message.
#include <sca/control/kinematic_model.hpp>

#include "urdf_fixtures.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace sca::control {
namespace {

using test::joint;
using test::limit;
using test::robot;

// A tree whose children are listed against alphabetical order, to prove the
// DFS follows the document (urdfdom's own child lists are name-sorted).
std::string branchyUrdf() {
  return robot(
      "  <link name=\"root\"/>\n  <link name=\"zeta\"/>\n  <link name=\"alpha\"/>\n"
      "  <link name=\"zeta_tip\"/>\n  <link name=\"alpha_tip\"/>\n  <link name=\"mount\"/>\n" +
      joint("z_joint", "revolute", "root", "zeta",
            "    <origin xyz=\"0 0.1 0\" rpy=\"0 0 0\"/>\n    <axis xyz=\"0 0 2\"/>\n" + limit(-1.5, 0.5, 2.0)) +
      joint("a_joint", "prismatic", "root", "alpha", "    <axis xyz=\"1 0 0\"/>\n" + limit(-0.25, 0.75, 0.3)) +
      joint("z_tip", "continuous", "zeta", "zeta_tip", "    <axis xyz=\"0 1 0\"/>\n") +
      joint("a_mount", "fixed", "alpha", "mount") +
      joint("a_tip", "continuous", "mount", "alpha_tip",
            "    <axis xyz=\"1 0 0\"/>\n    <limit effort=\"1\" velocity=\"4\"/>\n"));
}

TEST(UrdfLoad, LinkAndJointOrderFollowTheDocument) {
  const KinematicModel m = parseUrdf(branchyUrdf(), "branchy.urdf");
  EXPECT_EQ(m.name, "test");
  const std::vector<std::string> links{"root", "zeta", "zeta_tip", "alpha", "mount", "alpha_tip"};
  EXPECT_EQ(m.link_names, links);
  const std::vector<std::string> q{"z_joint", "z_tip", "a_joint", "a_tip"};
  EXPECT_EQ(m.q_names, q);
  ASSERT_EQ(m.nq, 4);
  EXPECT_EQ(m.root_link, 0);
  EXPECT_EQ(m.parent_link, (std::vector<int>{-1, 0, 1, 0, 3, 4}));
  for (std::size_t l = 1; l < m.link_names.size(); ++l) {
    EXPECT_LT(m.parent_link[l], static_cast<int>(l)) << "parents come first";
    const Joint& j = m.joints[static_cast<std::size_t>(m.parent_joint[l])];
    EXPECT_EQ(j.child_link, static_cast<int>(l));
    EXPECT_EQ(j.parent_link, m.parent_link[l]);
  }
  for (int i = 0; i < m.nq; ++i) EXPECT_EQ(m.joints[static_cast<std::size_t>(m.joint_of_q[static_cast<std::size_t>(i)])].q_index, i);
  EXPECT_EQ(m.qIndex("a_mount"), -1);
  EXPECT_EQ(m.qIndex("a_tip"), 3);
  EXPECT_EQ(m.linkIndex("mount"), 4);
  EXPECT_EQ(m.linkIndex("nope"), -1);
}

TEST(UrdfLoad, LimitsAxesAndTypesReadBack) {
  const KinematicModel m = parseUrdf(branchyUrdf(), "branchy.urdf");
  // z_joint: revolute [-1.5, 0.5], 2 rad/s, axis normalised from (0 0 2).
  EXPECT_DOUBLE_EQ(m.q_lower[0], -1.5);
  EXPECT_DOUBLE_EQ(m.q_upper[0], 0.5);
  EXPECT_DOUBLE_EQ(m.qdot_max[0], 2.0);
  const Joint& z = m.joints[static_cast<std::size_t>(m.joint_of_q[0])];
  EXPECT_EQ(z.type, JointType::Revolute);
  EXPECT_TRUE(z.axis_J.isApprox(Vec3::UnitZ()));
  EXPECT_TRUE(z.X_PJ.translation().isApprox(Vec3(0, 0.1, 0)));
  // z_tip: continuous without <limit>: +-inf position, unlimited velocity.
  EXPECT_TRUE(std::isinf(m.q_lower[1]) && m.q_lower[1] < 0);
  EXPECT_TRUE(std::isinf(m.q_upper[1]) && m.q_upper[1] > 0);
  EXPECT_TRUE(std::isinf(m.qdot_max[1]));
  // a_joint: prismatic.
  EXPECT_EQ(m.joints[static_cast<std::size_t>(m.joint_of_q[2])].type, JointType::Prismatic);
  EXPECT_DOUBLE_EQ(m.q_lower[2], -0.25);
  EXPECT_DOUBLE_EQ(m.q_upper[2], 0.75);
  EXPECT_DOUBLE_EQ(m.qdot_max[2], 0.3);
  // a_tip: continuous with a velocity limit only.
  EXPECT_EQ(m.joints[static_cast<std::size_t>(m.joint_of_q[3])].type, JointType::Continuous);
  EXPECT_TRUE(std::isinf(m.q_upper[3]));
  EXPECT_DOUBLE_EQ(m.qdot_max[3], 4.0);
}

TEST(UrdfLoad, SupportsIsThePathFromTheRoot) {
  const KinematicModel m = parseUrdf(branchyUrdf(), "branchy.urdf");
  const int alpha_tip = m.linkIndex("alpha_tip"), zeta_tip = m.linkIndex("zeta_tip");
  EXPECT_TRUE(m.moves(m.qIndex("a_joint"), alpha_tip));
  EXPECT_TRUE(m.moves(m.qIndex("a_tip"), alpha_tip));
  EXPECT_FALSE(m.moves(m.qIndex("z_joint"), alpha_tip));
  EXPECT_TRUE(m.moves(m.qIndex("z_joint"), zeta_tip));
  EXPECT_FALSE(m.moves(m.qIndex("a_tip"), m.linkIndex("mount")));
  EXPECT_FALSE(m.moves(0, m.root_link));
  EXPECT_FALSE(m.moves(-1, alpha_tip));
  EXPECT_FALSE(m.moves(0, 99));
}

TEST(UrdfLoad, FromFileNamesItself) {
  const std::string path = test::writeFile(test::tempPath("ok.urdf"), branchyUrdf());
  const KinematicModel m = loadUrdf(path);
  EXPECT_EQ(m.nq, 4);
}

// ---- bad input: one line, names the file, says the problem -------------------

void expectError(const std::string& xml, const std::string& needle, int line = 0) {
  const std::string path = test::writeFile(test::tempPath("bad.urdf"), xml);
  try {
    loadUrdf(path);
    FAIL() << "accepted, expected an error containing '" << needle << "'";
  } catch (const ModelError& e) {
    const std::string msg = e.what();
    std::cout << "  message: " << msg << "\n";
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    EXPECT_EQ(msg.rfind(path, 0), 0u) << "starts with the file: " << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << msg;
    if (line > 0) {
      EXPECT_NE(msg.find(path + ":" + std::to_string(line) + ":"), std::string::npos) << msg;
    }
  }
}

const std::string kTwoLinks = "  <link name=\"a\"/>\n  <link name=\"b\"/>\n";  // lines 3-4

TEST(UrdfBadInput, MissingFile) {
  const std::string path = test::tempPath("does_not_exist.urdf");
  try {
    loadUrdf(path);
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": cannot open file");
  }
}

TEST(UrdfBadInput, MalformedXml) {
  expectError(robot(kTwoLinks + "  <joint name=\"j\" type=\"fixed\">\n    <parent link=\"a\"/>\n"),
              "malformed XML", 5);
}

TEST(UrdfBadInput, EmptyFile) { expectError("", "not a URDF: no <robot> element"); }

TEST(UrdfBadInput, SeveralRoots) { expectError(robot(kTwoLinks), "root"); }

TEST(UrdfBadInput, UnknownJointType) {
  expectError(robot(kTwoLinks + joint("j", "hinge", "a", "b")), "no known type [hinge]", 5);
}

TEST(UrdfBadInput, FloatingJointRejected) {
  expectError(robot(kTwoLinks + joint("free", "floating", "a", "b")), "joint 'free' is floating", 5);
}

TEST(UrdfBadInput, PlanarJointRejected) {
  expectError(robot(kTwoLinks + joint("slide", "planar", "a", "b", limit(-1, 1, 1))),
              "joint 'slide' is planar", 5);
}

TEST(UrdfBadInput, ZeroAxis) {
  expectError(robot(kTwoLinks + joint("j", "revolute", "a", "b", "    <axis xyz=\"0 0 0\"/>\n" + limit(-1, 1, 1))),
              "axis is zero", 5);
}

TEST(UrdfBadInput, NaNInOrigin) {
  expectError(robot(kTwoLinks + joint("j", "revolute", "a", "b",
                                      "    <origin xyz=\"0 nan 0\"/>\n" + limit(-1, 1, 1))),
              "nan", 8);
}

TEST(UrdfBadInput, NotANumberInLimit) {
  expectError(robot(kTwoLinks + joint("j", "revolute", "a", "b",
                                      "    <limit lower=\"low\" upper=\"1\" effort=\"1\" velocity=\"1\"/>\n")),
              "(low)", 8);
}

TEST(UrdfBadInput, LowerAboveUpper) {
  expectError(robot(kTwoLinks + joint("j", "prismatic", "a", "b", limit(1, -1, 1))), "above upper limit", 5);
}

TEST(UrdfBadInput, RevoluteWithoutLimits) {
  expectError(robot(kTwoLinks + joint("j", "revolute", "a", "b")), "limits", 5);
}

TEST(UrdfBadInput, JointToUnknownLink) {
  expectError(robot(kTwoLinks + joint("j", "fixed", "a", "ghost")), "[ghost]", 5);
}

TEST(UrdfBadInput, NotAUrdf) { expectError("<html><body/></html>\n", "robot"); }

}  // namespace
}  // namespace sca::control
