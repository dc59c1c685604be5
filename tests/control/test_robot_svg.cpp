// modelSvg: one stadium path per primitive and view, well-formed enough for a
// browser, and the projection puts the robot's left hand on the front view's right.
#include <sca/modeling/model_svg.hpp>

#include "urdf_fixtures.hpp"

#include <gtest/gtest.h>

namespace sca::control {
namespace {

using modeling::modelSvg;

int count(const std::string& text, const std::string& needle) {
  int n = 0;
  for (std::size_t p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1)) ++n;
  return n;
}

TEST(ModelSvg, OnePathPerPrimitiveAndView) {
  const RobotDescription robot = loadRobot(std::string(SCA_SOURCE_DIR) + "/models/asimo");
  const std::string svg = modelSvg(robot, robot.q_rest, "rest <posture> & more");
  const int primitives = static_cast<int>(robot.collision.coarse.size() + robot.collision.fine.size());
  EXPECT_EQ(count(svg, "<path "), 2 * primitives);
  EXPECT_EQ(count(svg, "<path "), count(svg, "</path>"));
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_NE(svg.find("rest &lt;posture&gt; &amp; more"), std::string::npos);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  test::writeFile(test::tempPath("asimo.svg"), svg);
}

TEST(ModelSvg, FrontViewShowsTheLeftHandOnTheRight) {
  const RobotDescription robot = loadRobot(std::string(SCA_SOURCE_DIR) + "/models/asimo");
  const std::string svg = modelSvg(robot, robot.q_rest, "t");
  const std::string front = svg.substr(svg.find("<g id=\"view0\">"), svg.find("<g id=\"view1\">") - svg.find("<g id=\"view0\">"));
  // First x coordinate of each hand's coarse path in the front view.
  auto x_of = [&](const std::string& label) {
    const std::size_t t = front.find("<title>" + label + " (coarse)</title>");
    EXPECT_NE(t, std::string::npos) << label;
    const std::size_t m = front.rfind("d=\"M", t);
    return std::stod(front.substr(m + 4));
  };
  EXPECT_GT(x_of("l_hand"), x_of("r_hand") + 100.0);
}

TEST(ModelSvg, WrongConfigurationSizeThrows) {
  const RobotDescription robot = loadRobot(std::string(SCA_SOURCE_DIR) + "/models/asimo");
  EXPECT_THROW(modelSvg(robot, VecX::Zero(3), "t"), std::invalid_argument);
}

}  // namespace
}  // namespace sca::control
