// Sidecar (YAML) and SRDF readers: a good file, and every bad case naming file:line.
#include <gtest/gtest.h>
#include <sca/collision/sidecar.hpp>

#include <fstream>
#include <string>

namespace sca::collision {
namespace {

const std::vector<std::string> kLinks = {"pelvis", "torso", "head", "l_thigh", "r_thigh"};

std::string writeFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "sca_" + name;
  std::ofstream(path) << text;
  return path;
}

const char* kGood = R"(links:
  torso:
    coarse: {type: capsule, p0: [0, 0, 0.05], p1: [0, 0, 0.35], radius: 0.15}
    fine:
      - {type: capsule, p0: [0, 0, 0.1], p1: [0, 0, 0.3], radius: 0.1, name: chest}
      - {type: sphere, center: [0, 0, 0.2], radius: 0.12}
  head:
    coarse: {type: sphere, center: [0, 0, 0.1], radius: 0.11}
  l_thigh:
    coarse: {type: capsule, p0: [0, 0, 0], p1: [0, 0, -0.4], radius: 0.07}
  r_thigh:
    coarse: {type: capsule, p0: [0, 0, 0], p1: [0, 0, -0.4], radius: 7e-2}
exclude_pairs:
  - [l_thigh, r_thigh]
  - [head, torso]
)";

TEST(Sidecar, ReadsAGoodFile) {
  PairExclusions ex;
  CollisionModel m = readSidecar(writeFile("good.yaml", kGood), kLinks, ex);
  EXPECT_EQ(m.link_names, kLinks);
  ASSERT_EQ(m.coarse.size(), 4u);
  EXPECT_EQ(m.coarse[0].link, 1);
  EXPECT_EQ(m.coarse[0].p1_L, Vec3(0, 0, 0.35));
  EXPECT_EQ(m.coarse[0].radius, 0.15);
  EXPECT_TRUE(m.coarse[1].isSphere());
  EXPECT_EQ(m.coarse[3].radius, 0.07);
  // torso: 2 fine; head, thighs: the coarse copy
  ASSERT_EQ(m.fine.size(), 5u);
  EXPECT_EQ(m.fine[0].name, "chest");
  EXPECT_EQ(m.fine[0].layer, Layer::Fine);
  EXPECT_TRUE(m.fine[1].isSphere());
  EXPECT_EQ(m.fine[2].link, 2);
  EXPECT_EQ(m.fine[2].radius, 0.11);
  EXPECT_EQ(m.fine[2].layer, Layer::Fine);
  ASSERT_EQ(ex.named.size(), 2u);
  EXPECT_EQ(ex.named[0], std::make_pair(std::string("l_thigh"), std::string("r_thigh")));
  finalizeModel(m, {-1, 0, 1, 0, 0}, ex);
  for (const auto& p : m.allowed_pairs) {
    EXPECT_FALSE(p == std::make_pair(3, 4));
    EXPECT_FALSE(p == std::make_pair(1, 2));
  }
}

struct BadCase {
  const char* name;
  std::string text;
  int line;
  const char* words;  ///< expected in the message
};

class SidecarBad : public ::testing::TestWithParam<BadCase> {};

TEST_P(SidecarBad, MessageNamesFileLineAndProblem) {
  const BadCase& c = GetParam();
  const std::string path = writeFile(std::string(c.name) + ".yaml", c.text);
  PairExclusions ex;
  try {
    readSidecar(path, kLinks, ex);
    FAIL() << "expected LoadError for " << c.name;
  } catch (const LoadError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(path + ":" + std::to_string(c.line) + ": ", 0), 0u) << msg;
    EXPECT_NE(msg.find(c.words), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

const std::string kHead = "links:\n  torso:\n";
INSTANTIATE_TEST_SUITE_P(
    Cases, SidecarBad,
    ::testing::Values(
        BadCase{"unknown_link", "links:\n  torso:\n    coarse: {type: sphere, center: [0,0,0], radius: 0.1}\n  tail:\n    coarse: {type: sphere, center: [0,0,0], radius: 0.1}\n", 4, "unknown link 'tail'"},
        BadCase{"negative_radius", kHead + "    coarse: {type: sphere, center: [0,0,0], radius: -0.1}\n", 3, "radius must be >= 0"},
        BadCase{"nan_radius", kHead + "    coarse: {type: sphere, center: [0,0,0], radius: .nan}\n", 3, "finite"},
        BadCase{"inf_coordinate", kHead + "    coarse:\n      type: capsule\n      p0: [0, 0, .inf]\n      p1: [0, 0, 1]\n      radius: 0.1\n", 5, "finite"},
        BadCase{"text_radius", kHead + "    coarse: {type: sphere, center: [0,0,0], radius: big}\n", 3, "must be a number"},
        BadCase{"short_point", kHead + "    coarse: {type: capsule, p0: [0, 0], p1: [0, 0, 1], radius: 0.1}\n", 3, "3 numbers"},
        BadCase{"unknown_type", kHead + "    coarse: {type: box, center: [0,0,0], radius: 0.1}\n", 3, "unknown type 'box'"},
        BadCase{"unknown_key", kHead + "    coarse: {type: sphere, center: [0,0,0], radius: 0.1, colour: red}\n", 3, "unknown key 'colour'"},
        BadCase{"unknown_link_key", kHead + "    coarse: {type: sphere, center: [0,0,0], radius: 0.1}\n    medium: []\n", 4, "unknown key 'medium'"},
        BadCase{"unknown_top_key", "robots: {}\n", 1, "unknown key 'robots'"},
        BadCase{"missing_radius", kHead + "    coarse: {type: sphere, center: [0,0,0]}\n", 3, "missing key 'radius'"},
        BadCase{"missing_coarse", kHead + "    fine:\n      - {type: sphere, center: [0,0,0], radius: 0.1}\n", 3, "missing key 'coarse'"},
        BadCase{"missing_links", "exclude_pairs: []\n", 1, "missing key 'links'"},
        BadCase{"duplicate_link", "links:\n  torso:\n    coarse: {type: sphere, center: [0,0,0], radius: 0.1}\n  torso:\n    coarse: {type: sphere, center: [0,0,0], radius: 0.1}\n", 4, "duplicate"},
        BadCase{"fine_not_list", kHead + "    coarse: {type: sphere, center: [0,0,0], radius: 0.1}\n    fine: {type: sphere}\n", 4, "non-empty list"},
        BadCase{"bad_exclusion", kHead + "    coarse: {type: sphere, center: [0,0,0], radius: 0.1}\nexclude_pairs:\n  - [torso, tail]\n", 5, "unknown link 'tail'"},
        BadCase{"exclusion_triple", kHead + "    coarse: {type: sphere, center: [0,0,0], radius: 0.1}\nexclude_pairs:\n  - [torso, head, pelvis]\n", 5, "pair"},
        BadCase{"syntax", "links:\n  torso: {coarse: [\n", 3, "YAML syntax error"},
        BadCase{"links_not_map", "links: [1, 2]\n", 1, "must be a map"}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return std::string(info.param.name); });

TEST(Sidecar, MissingFileNamesTheFile) {
  PairExclusions ex;
  try {
    readSidecar("/nonexistent/robot.collision.yaml", kLinks, ex);
    FAIL();
  } catch (const LoadError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/robot.collision.yaml"), std::string::npos);
  }
}

TEST(Srdf, ReadsDisableCollisions) {
  const std::string path = writeFile("good.srdf", R"(<?xml version="1.0"?>
<robot name="r">
  <group name="arm"><chain base_link="torso" tip_link="head"/></group>
  <disable_collisions link1="torso" link2="head" reason="Adjacent"/>
  <disable_collisions link1="l_thigh" link2="r_thigh" reason="Never"/>
</robot>
)");
  PairExclusions ex;
  ex.named.emplace_back("a", "b");
  readSrdfExclusions(path, ex);
  ASSERT_EQ(ex.named.size(), 3u);
  EXPECT_EQ(ex.named[1], std::make_pair(std::string("torso"), std::string("head")));
  EXPECT_EQ(ex.named[2], std::make_pair(std::string("l_thigh"), std::string("r_thigh")));
}

void expectSrdfError(const std::string& name, const std::string& text, int line, const std::string& words) {
  const std::string path = writeFile(name, text);
  PairExclusions ex;
  try {
    readSrdfExclusions(path, ex);
    ADD_FAILURE() << "expected LoadError for " << name;
  } catch (const LoadError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(path + ":" + std::to_string(line) + ": ", 0), 0u) << msg;
    EXPECT_NE(msg.find(words), std::string::npos) << msg;
  }
  EXPECT_TRUE(ex.named.empty());
}

TEST(Srdf, BadFilesNameFileAndLine) {
  expectSrdfError("unclosed.srdf", "<robot name=\"r\">\n  <disable_collisions link1=\"a\" link2=\"b\">\n</robot>\n", 2, "malformed XML");  // tinyxml2 names the unclosed element
  expectSrdfError("no_link2.srdf", "<robot name=\"r\">\n\n  <disable_collisions link1=\"a\"/>\n</robot>\n", 3, "without link2");
  expectSrdfError("wrong_root.srdf", "<?xml version=\"1.0\"?>\n<model/>\n", 2, "root element");
  PairExclusions ex;
  EXPECT_THROW(readSrdfExclusions("/nonexistent/x.srdf", ex), LoadError);
}

}  // namespace
}  // namespace sca::collision
