// The bad-input catalogue: one malformed input per row, for every
// file type sca reads (robot.yaml, URDF, collision sidecar, SRDF, target file)
// and for command-line arguments, run through the real binary (SCA_BINARY).
// Each row must give exit code 2, exactly one line on stderr naming the file
// to blame (and its line, found independently by searching the broken text
// for the offending token) and the expected problem, nothing on stdout, and no
// output folder. Every row starts from a copy of the bundled ASIMO model that
// loads fine (checked by the Baseline test) and breaks one thing.
//
// Target-file cases that tests/cli/test_bad_input.cpp already covers (unknown
// keys, NaN/inf, wrong types, unknown effector/joint, out-of-order targets,
// absurd dt/duration, ...) are not repeated here; this table adds the other
// file types plus truncation, non-UTF-8 bytes, huge numbers, zero-length
// episodes and duplicate names.
#include "../cli/cli_test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

enum class Op { Replace, Whole, Truncate, Append, Remove };

struct BadFile {
  const char* name;
  const char* file;     ///< robot.yaml, asimo.urdf, asimo.collision.yaml, asimo.srdf (in model/) or target.yaml
  Op op;                ///< Replace a->b (first), Whole = b, Truncate in the middle of a, Append b, Remove the file
  const char* a;
  const char* b;
  const char* at;       ///< text in the broken file whose line the message must give ("": no line check)
  const char* problem;  ///< substring of the message
  const char* blamed;   ///< file the message must name when it is not `file` (relative to model/)
};

const BadFile kBadFiles[] = {
    {"manifest_truncated", "robot.yaml", Op::Truncate, "r_shoulder_pitch: -0.2", "", "", "end of map flow not found", ""},
    {"manifest_missing_urdf_key", "robot.yaml", Op::Replace, "urdf: asimo.urdf\n", "", "", "missing key 'urdf'", ""},
    {"manifest_unknown_effector", "robot.yaml", Op::Replace, "effectors: [l_hand, r_hand]", "effectors: [l_hand, l_paw]", "l_paw", "effector 'l_paw' is not a link", ""},
    {"manifest_duplicate_effector", "robot.yaml", Op::Replace, "effectors: [l_hand, r_hand]", "effectors: [l_hand, l_hand]", "effectors: [", "effector 'l_hand' listed twice", ""},
    {"manifest_duplicate_key", "robot.yaml", Op::Append, "", "name: asimo2\n", "name: asimo2", "duplicate key 'name'", ""},
    {"manifest_rest_nan", "robot.yaml", Op::Replace, "l_elbow_pitch: -0.6", "l_elbow_pitch: .nan", "l_elbow_pitch: .nan", "'.nan': not a finite number", ""},
    {"manifest_weight_huge", "robot.yaml", Op::Replace, "base_x: 10,", "base_x: 1e400,", "1e400", "'1e400': not a finite number", ""},
    {"manifest_weight_negative", "robot.yaml", Op::Replace, "base_x: 10,", "base_x: -10,", "base_x: -10", "weights.base_x must be > 0", ""},
    {"manifest_unknown_walking_joint", "robot.yaml", Op::Replace, "walking_joints: [base_x,", "walking_joints: [base_q,", "base_q", "'base_q' is not a joint of the URDF", ""},
    {"manifest_non_utf8", "robot.yaml", Op::Replace, "name: asimo", "name: asi\xff" "\xfe" "mo", "asi\xff", "invalid UTF-8 byte 0xff", ""},
    {"manifest_urdf_missing", "robot.yaml", Op::Replace, "urdf: asimo.urdf", "urdf: nowhere.urdf", "", "nowhere.urdf: cannot open file", "nowhere.urdf"},
    {"manifest_empty", "robot.yaml", Op::Whole, "", "", "", "robot.yaml must be a map of keys", ""},
    {"manifest_rest_outside_limits", "robot.yaml", Op::Replace, "l_elbow_pitch: -0.6", "l_elbow_pitch: 9", "l_elbow_pitch: 9", "outside the joint limits", ""},
    {"manifest_params_unknown", "robot.yaml", Op::Append, "", "params: {yelow_zone: 0.03}\n", "params: {yelow", "params: unknown parameter 'yelow_zone'", ""},
    {"manifest_params_zone_order", "robot.yaml", Op::Append, "", "params: {yellow_zone: 0.002}\n", "params: {yellow", "params: red_zone must be smaller than yellow_zone", ""},
    {"manifest_rest_in_red_zone", "robot.yaml", Op::Replace, "l_shoulder_roll: 0.35", "l_shoulder_roll: -0.6", "rest_posture:", "inside the red zone", ""},
    {"urdf_truncated", "asimo.urdf", Op::Truncate, "<joint name=\"l_elbow_pitch\"", "", "", "malformed XML", ""},
    {"urdf_cyclic", "asimo.urdf", Op::Replace, "<parent link=\"world\"/>", "<parent link=\"base_yaw_link\"/>", "<link name=\"base_x_link\"/>", "link 'base_x_link' is not connected to the root link 'world'", ""},
    {"urdf_two_roots", "asimo.urdf", Op::Replace, "<link name=\"world\"/>", "<link name=\"world\"/>\n  <link name=\"orphan\"/>", "<link name=\"orphan\"/>", "Two root links found", ""},
    {"urdf_duplicate_link", "asimo.urdf", Op::Replace, "<link name=\"world\"/>", "<link name=\"world\"/>\n  <link name=\"world\"/>", "", "link 'world' is not unique", ""},
    {"urdf_duplicate_joint", "asimo.urdf", Op::Replace, "<joint name=\"base_y\" type=\"prismatic\">", "<joint name=\"base_x\" type=\"prismatic\">", "", "joint 'base_x' is not unique", ""},
    {"urdf_unknown_child", "asimo.urdf", Op::Replace, "<child link=\"base_x_link\"/>", "<child link=\"no_such_link\"/>", "<joint name=\"base_x\"", "child link [no_such_link] of joint [base_x] not found", ""},
    {"urdf_limits_reversed", "asimo.urdf", Op::Replace, "<limit lower=\"-10\" upper=\"10\" effort=\"100\" velocity=\"0.3\"/>", "<limit lower=\"10\" upper=\"-10\" effort=\"100\" velocity=\"0.3\"/>", "<joint name=\"base_x\"", "lower limit 10 above upper limit -10", ""},
    {"urdf_floating_joint", "asimo.urdf", Op::Replace, "<joint name=\"base_x\" type=\"prismatic\">", "<joint name=\"base_x\" type=\"floating\">", "<joint name=\"base_x\"", "joint 'base_x' is floating: not supported", ""},
    {"urdf_mimic_joint", "asimo.urdf", Op::Replace, "<axis xyz=\"1 0 0\"/>", "<axis xyz=\"1 0 0\"/><mimic joint=\"no_such_joint\"/>", "<joint name=\"base_x\"", "mimics 'no_such_joint': no joint of that name", ""},
    {"urdf_non_utf8", "asimo.urdf", Op::Replace, "<robot name=\"asimo\">", "<robot name=\"as\xff" "\xfe" "imo\">", "<robot name=\"as", "invalid UTF-8 byte 0xff", ""},
    {"urdf_huge_origin", "asimo.urdf", Op::Replace, "<origin xyz=\"0 0 0.69\" rpy=\"0 0 0\"/>", "<origin xyz=\"0 0 1e400\" rpy=\"0 0 0\"/>", "1e400", "'1e400' is not a finite number", ""},
    {"urdf_nan_axis", "asimo.urdf", Op::Replace, "<axis xyz=\"1 0 0\"/>", "<axis xyz=\"nan 0 0\"/>", "<joint name=\"base_x\"", "'nan' is not a finite number", ""},
    {"urdf_zero_axis", "asimo.urdf", Op::Replace, "<axis xyz=\"1 0 0\"/>", "<axis xyz=\"0 0 0\"/>", "<joint name=\"base_x\"", "joint 'base_x': axis is zero", ""},
    {"urdf_empty", "asimo.urdf", Op::Whole, "", "", "", "not a URDF: no <robot> element", ""},
    {"urdf_not_xml", "asimo.urdf", Op::Whole, "", "this is not xml\n", "", "not a URDF: no <robot> element", ""},
    {"urdf_negative_velocity", "asimo.urdf", Op::Replace, "effort=\"100\" velocity=\"0.3\"/>", "effort=\"100\" velocity=\"-0.3\"/>", "<joint name=\"base_x\"", "velocity limit must be a finite number >= 0", ""},
    {"sidecar_truncated", "asimo.collision.yaml", Op::Truncate, "radius: 0.235", "", "", "YAML syntax error", ""},
    {"sidecar_negative_radius", "asimo.collision.yaml", Op::Replace, "radius: 0.235", "radius: -0.235", "-0.235", "torso.coarse.radius must be >= 0", ""},
    {"sidecar_nan_radius", "asimo.collision.yaml", Op::Replace, "radius: 0.235", "radius: .nan", "radius: .nan", "torso.coarse.radius must be finite", ""},
    {"sidecar_huge_radius", "asimo.collision.yaml", Op::Replace, "radius: 0.235", "radius: 1e400", "1e400", "got '1e400'", ""},
    {"sidecar_unknown_link", "asimo.collision.yaml", Op::Replace, "  pelvis:\n", "  pelvic:\n", "pelvic", "unknown link 'pelvic'", ""},
    {"sidecar_duplicate_link", "asimo.collision.yaml", Op::Replace, "  r_thigh:\n", "  l_thigh:\n", "  l_thigh:\n    coarse: {type: capsule, p0: [0, 0, -0.03], p1: [0, 0, -0.27], radius: 0.07}\n  l_shin", "duplicate link 'l_thigh'", ""},
    {"sidecar_point_two_numbers", "asimo.collision.yaml", Op::Replace, "p0: [-0.03, 0, 0.08]", "p0: [-0.03, 0]", "p0: [-0.03, 0]", "torso.coarse.p0 must be a list of 3 numbers", ""},
    {"sidecar_unknown_type", "asimo.collision.yaml", Op::Replace, "{type: sphere, center: [0.01, 0, 0.04], radius: 0.12}", "{type: box, center: [0.01, 0, 0.04], radius: 0.12}", "type: box", "unknown type 'box'", ""},
    {"sidecar_exclude_unknown_link", "asimo.collision.yaml", Op::Replace, "  - [torso, head]\n", "  - [torso, tail]\n", "tail", "unknown link 'tail'", ""},
    {"sidecar_non_utf8", "asimo.collision.yaml", Op::Replace, "  pelvis:\n", "  pel\xff" "\xfe" "vis:\n", "pel\xff", "invalid UTF-8 byte 0xff", ""},
    {"sidecar_empty_fine", "asimo.collision.yaml", Op::Replace, "    fine:\n      - {type: sphere, center: [0, 0, 0.045], radius: 0.10, name: helmet}\n      - {type: capsule, p0: [0.05, -0.04, 0.03], p1: [0.05, 0.04, 0.03], radius: 0.055, name: visor}\n", "    fine: []\n", "fine: []", "head.fine must be a non-empty list", ""},
    {"sidecar_missing", "asimo.collision.yaml", Op::Remove, "", "", "", "cannot open file", ""},
    {"srdf_truncated", "asimo.srdf", Op::Truncate, "reason=\"Never\"/>\n</robot>", "", "", "malformed XML", ""},
    {"srdf_wrong_root", "asimo.srdf", Op::Whole, "", "<?xml version=\"1.0\"?>\n<robat name=\"asimo\"/>\n", "<robat", "SRDF root element must be <robot>", ""},
    {"srdf_missing_link2", "asimo.srdf", Op::Replace, "link2=\"r_hand\"", "", "disable_collisions", "<disable_collisions> without link2", ""},
    {"srdf_unknown_link", "asimo.srdf", Op::Replace, "link2=\"r_hand\"", "link2=\"r_paw\"", "r_paw", "names unknown link 'r_paw'", ""},
    {"srdf_non_utf8", "asimo.srdf", Op::Replace, "link1=\"l_hand\"", "link1=\"l_h\xff" "\xfe" "and\"", "l_h\xff", "invalid UTF-8 byte 0xff", ""},
    {"target_truncated", "target.yaml", Op::Truncate, "0.2, 0.9]}", "", "", "YAML syntax error", ""},
    {"target_non_utf8", "target.yaml", Op::Replace, "name: a", "name: \xff" "\xfe", "\xff", "invalid UTF-8 byte 0xff", ""},
    {"target_dt_huge", "target.yaml", Op::Append, "", "dt: 1e400\n", "1e400", "dt: number out of range", ""},
    {"target_zero_length_episode", "target.yaml", Op::Replace, "  - name: a\n", "  - name: a\n    duration: 0\n", "duration: 0", "episodes[0].duration: must be > 0", ""},
    {"target_dt_tiny", "target.yaml", Op::Append, "", "dt: 1e-12\n", "", "duration / dt is absurd", ""},
    {"target_position_huge", "target.yaml", Op::Replace, "[0.3, 0.2, 0.9]", "[0.3, 1e308, 0.9]", "1e308", "1e308 m is absurd", ""},
    {"target_duplicate_episode_name", "target.yaml", Op::Append, "", "  - name: a\n    targets: []\n", "  - name: a\n    targets: []", "duplicate episode name 'a'", ""},
};

struct BadArgs {
  const char* name;
  std::vector<std::string> args;  ///< MODEL, TARGET, OUT and DIR/ are replaced
  const char* problem;
};

const BadArgs kBadArgs[] = {
    {"arg_random_too_many", {"batch", "--robot", "MODEL", "--random", "10000001", "--out", "OUT"}, "--random: must be in [1, 10000000]"},
    {"arg_random_text", {"batch", "--robot", "MODEL", "--random", "many", "--out", "OUT"}, "--random"},
    {"arg_clearance_huge", {"batch", "--robot", "MODEL", "--random", "2", "--clearance", "5", "--out", "OUT"}, "--clearance: must be in [0, 1] m"},
    {"arg_clearance_inf", {"batch", "--robot", "MODEL", "--random", "2", "--clearance", "inf", "--out", "OUT"}, "--clearance: must be in [0, 1] m"},
    {"arg_duration_negative", {"batch", "--robot", "MODEL", "--random", "2", "--duration", "-1", "--out", "OUT"}, "--duration: must be in (0, 3600] s"},
    {"arg_duration_huge", {"batch", "--robot", "MODEL", "--random", "2", "--duration", "1e9", "--out", "OUT"}, "--duration: must be in (0, 3600] s"},
    {"arg_threads_negative", {"batch", "--robot", "MODEL", "--random", "2", "--threads", "-1", "--out", "OUT"}, "--threads: must be in [0, 256]"},
    {"arg_seed_negative", {"batch", "--robot", "MODEL", "--random", "2", "--seed", "-1", "--out", "OUT"}, "--seed"},
    {"arg_episode_huge", {"run", "TARGET", "--episode", "99999999999999999999", "--out", "OUT"}, "--episode"},
    {"arg_model_non_utf8", {"model", "DIR/mo\xff" "del"}, "does not exist"},
    {"arg_param_unknown", {"batch", "TARGET", "--param", "guard=1", "--out", "OUT"}, "--param: unknown parameter 'guard'"},
    {"arg_param_text", {"run", "TARGET", "--param", "approach_guard=on", "--out", "OUT"}, "--param: approach_guard: expected a finite number, got 'on'"},
    {"arg_param_count_fraction", {"batch", "TARGET", "--param", "reconfigure_max_tries=1.5", "--out", "OUT"}, "--param: reconfigure_max_tries: must be a whole number"},
    {"arg_preset_unknown", {"batch", "TARGET", "--preset", "paper2007", "--out", "OUT"}, "--preset: unknown preset 'paper2007'"},
    {"arg_robot_is_a_urdf", {"batch", "--robot", "DIR/model/asimo.urdf", "--random", "2", "--out", "OUT"}, "cannot load robot"},
};

const char* kSrdf =
    "<?xml version=\"1.0\"?>\n<robot name=\"asimo\">\n"
    "  <disable_collisions link1=\"l_hand\" link2=\"r_hand\" reason=\"Never\"/>\n</robot>\n";
const char* kTarget =
    "robot: model\nduration: 1.0\nepisodes:\n  - name: a\n    targets:\n"
    "      - {t: 0.0, effector: l_hand, position: [0.3, 0.2, 0.9]}\n";

using sca::testing::readText;
using sca::testing::Result;
using sca::testing::writeText;

/// A scratch folder (tests/cli/cli_test_util.hpp) holding model/ (a copy of
/// models/asimo plus an SRDF named by robot.yaml) and target.yaml (one
/// episode on that model).
class Scratch : public sca::testing::Scratch {
 public:
  Scratch() {
    fs::create_directories(dir() / "model");
    const fs::path asimo = fs::path(SCA_SOURCE_DIR) / "models" / "asimo";
    for (const char* f : {"robot.yaml", "asimo.urdf", "asimo.collision.yaml"}) fs::copy_file(asimo / f, dir() / "model" / f);
    writeText(dir() / "model" / "robot.yaml", readText(dir() / "model" / "robot.yaml") + "srdf: asimo.srdf\n");
    writeText(dir() / "model" / "asimo.srdf", kSrdf);
    writeText(dir() / "target.yaml", kTarget);
  }
  std::string subst(std::string a) const {
    if (a == "MODEL") return (dir() / "model").string();
    if (a == "TARGET") return (dir() / "target.yaml").string();
    if (a == "OUT") return (dir() / "out").string();
    if (a.rfind("DIR/", 0) == 0) return (dir() / a.substr(4)).string();
    return a;
  }
};

int lineOf(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  if (at == std::string::npos) return -1;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

void expectBadInput(const Result& r, const fs::path& out) {
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "not one line: " << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(fs::exists(out)) << "output folder left behind";
}

TEST(BadInputCatalogue, BaselineModelAndTargetAreGood) {
  Scratch s;
  EXPECT_EQ(s.sca({"model", s.subst("MODEL")}).code, 0);
  const Result r = s.sca({"run", s.subst("TARGET"), "--out", s.subst("OUT")});
  EXPECT_TRUE(r.code == 0 || r.code == 1) << r.err;  // 1: a safety flag; here only "it ran" matters
  EXPECT_TRUE(fs::is_regular_file(s.dir() / "out" / "summary.json"));
}

TEST(BadInputCatalogue, HasAtLeastFortyRowsOverEveryFileType) {
  EXPECT_GE(sizeof(kBadFiles) / sizeof(kBadFiles[0]) + sizeof(kBadArgs) / sizeof(kBadArgs[0]), 40u);
  for (const char* f : {"robot.yaml", "asimo.urdf", "asimo.collision.yaml", "asimo.srdf", "target.yaml"}) {
    int n = 0;
    for (const BadFile& c : kBadFiles) n += std::string(c.file) == f;
    EXPECT_GE(n, 5) << f;
  }
}

class BadFileCase : public ::testing::TestWithParam<BadFile> {};

TEST_P(BadFileCase, ExitTwoOneLineNamingFileAndLineNoOutput) {
  const BadFile& c = GetParam();
  Scratch s;
  const bool target = std::string(c.file) == "target.yaml";
  const fs::path path = target ? s.dir() / c.file : s.dir() / "model" / c.file;
  std::string text = readText(path);
  const std::string a = c.a, b = c.b;
  switch (c.op) {
    case Op::Replace: {
      const auto at = text.find(a);
      ASSERT_NE(at, std::string::npos) << "row does not match the base file: " << a;
      text.replace(at, a.size(), b);
      break;
    }
    case Op::Whole: text = b; break;
    case Op::Truncate: {
      const auto at = text.find(a);
      ASSERT_NE(at, std::string::npos) << a;
      text.resize(at + a.size() / 2);
      break;
    }
    case Op::Append: text += b; break;
    case Op::Remove: break;
  }
  if (c.op == Op::Remove)
    fs::remove(path);
  else
    writeText(path, text);

  const std::string out = s.subst("OUT");
  const Result r = target ? s.sca({"run", path.string(), "--out", out})
                          : s.sca({"batch", "--robot", s.subst("MODEL"), "--random", "1", "--out", out});
  expectBadInput(r, out);
  EXPECT_NE(r.err.find(c.problem), std::string::npos) << "expected '" << c.problem << "' in: " << r.err;
  const fs::path blamed = *c.blamed ? s.dir() / "model" / c.blamed : path;
  if (*c.at) {
    const int line = lineOf(text, c.at);
    ASSERT_GT(line, 0) << "'at' not in the broken file";
    const std::string where = blamed.string() + ":" + std::to_string(line) + ":";
    EXPECT_NE(r.err.find(where), std::string::npos) << "expected " << where << " in: " << r.err;
  } else {
    EXPECT_NE(r.err.find(blamed.string()), std::string::npos) << "expected the file " << blamed << " in: " << r.err;
  }
}

INSTANTIATE_TEST_SUITE_P(Catalogue, BadFileCase, ::testing::ValuesIn(kBadFiles),
                         [](const ::testing::TestParamInfo<BadFile>& i) { return std::string(i.param.name); });

class BadArgsCase : public ::testing::TestWithParam<BadArgs> {};

TEST_P(BadArgsCase, ExitTwoOneLineNoOutput) {
  const BadArgs& c = GetParam();
  Scratch s;
  std::vector<std::string> args;
  for (const auto& a : c.args) args.push_back(s.subst(a));
  const Result r = s.sca(args);
  expectBadInput(r, s.subst("OUT"));
  EXPECT_NE(r.err.find(c.problem), std::string::npos) << "expected '" << c.problem << "' in: " << r.err;
}

INSTANTIATE_TEST_SUITE_P(Catalogue, BadArgsCase, ::testing::ValuesIn(kBadArgs),
                         [](const ::testing::TestParamInfo<BadArgs>& i) { return std::string(i.param.name); });

// ---- meshes, through `sca fit URDF -o FILE` (the mesh reader) ----

struct BadMesh {
  const char* name;
  const char* mesh;  ///< content of part.stl; nullptr: the file is missing
};

const BadMesh kBadMeshes[] = {
    {"mesh_missing", nullptr},
    {"mesh_empty", ""},
    {"mesh_corrupt", "solid part\n  facet normal 0 0 1\n    outer loop\n      vertex 0 0 nan\n"},
    {"mesh_binary_garbage", "\x01\x02\x03\x04\xff\xfe\x00\x00garbage"},
};

class BadMeshCase : public ::testing::TestWithParam<BadMesh> {};

TEST_P(BadMeshCase, FitExitsTwoNamingTheMeshAndWritesNothing) {
  const BadMesh& c = GetParam();
  Scratch s;
  const fs::path urdf = s.dir() / "two.urdf";
  writeText(urdf,
            "<robot name=\"two\">\n  <link name=\"base\"/>\n  <link name=\"arm\">\n"
            "    <collision><geometry><mesh filename=\"part.stl\"/></geometry></collision>\n  </link>\n"
            "  <joint name=\"j\" type=\"revolute\"><parent link=\"base\"/><child link=\"arm\"/><axis xyz=\"0 0 1\"/>\n"
            "    <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n</robot>\n");
  if (c.mesh != nullptr) writeText(s.dir() / "part.stl", std::string(c.mesh, std::char_traits<char>::length(c.mesh)));
  const fs::path out = s.dir() / "two.collision.yaml";
  const Result r = s.sca({"fit", urdf.string(), "-o", out.string()});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "not one line: " << r.err;
  EXPECT_NE(r.err.find("part.stl"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out)) << "output file left behind";
}

INSTANTIATE_TEST_SUITE_P(Catalogue, BadMeshCase, ::testing::ValuesIn(kBadMeshes),
                         [](const ::testing::TestParamInfo<BadMesh>& i) { return std::string(i.param.name); });

}  // namespace
