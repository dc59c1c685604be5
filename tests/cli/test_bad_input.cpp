// Bad input through the real binary: exit code 2, one line on stderr naming
// file:line:col and the problem, and no output folder created. The expected
// line:col is found independently by searching the file text for the
// offending token.
#include "cli_test_util.hpp"

#include <yaml-cpp/yaml.h>

#include <regex>

namespace sca::testing {
namespace {

struct BadFile {
  const char* name;
  const char* text;     ///< ROBOT is replaced by the ASIMO model folder
  const char* needle;   ///< where the error must point ("" only checks the file:line:col form)
  const char* problem;  ///< substring of the message
};

// Every case starts from a valid file and breaks one thing.
const BadFile kBadFiles[] = {
    {"unknown_top_key", "robot: ROBOT\ndtt: 0.005\nepisodes: []\n", "dtt", "unknown key 'dtt'"},
    {"wrong_type_dt", "robot: ROBOT\ndt: fast\nepisodes: []\n", "fast", "expected a number"},
    {"dt_is_a_list", "robot: ROBOT\ndt: [0.005]\nepisodes: []\n", "[0.005]", "expected a number"},
    {"nan_dt", "robot: ROBOT\ndt: .nan\nepisodes: []\n", ".nan", "finite"},
    {"inf_position",
     "robot: ROBOT\nepisodes:\n  - targets:\n      - {t: 0.0, effector: l_hand, position: [0.3, .inf, 0.9]}\n", ".inf",
     "finite"},
    {"unknown_effector",
     "robot: ROBOT\nepisodes:\n  - targets:\n      - {t: 0.0, effector: l_foot, position: [0.3, 0.2, 0.9]}\n",
     "l_foot", "unknown effector 'l_foot'"},
    {"unknown_joint",
     "robot: ROBOT\nepisodes:\n  - name: a\n    start: {l_knee_twist: 0.1}\n    targets: []\n", "l_knee_twist",
     "unknown joint 'l_knee_twist'"},
    {"start_outside_limits",
     "robot: ROBOT\nepisodes:\n  - name: a\n    start: {l_elbow_pitch: 1.5}\n", "1.5", "outside the joint limits"},
    {"negative_time",
     "robot: ROBOT\nepisodes:\n  - targets:\n      - {t: -0.5, effector: l_hand, position: [0.3, 0.2, 0.9]}\n", "-0.5",
     "negative time"},
    {"targets_out_of_order",
     "robot: ROBOT\nduration: 3\nepisodes:\n  - targets:\n"
     "      - {t: 1.0, effector: l_hand, position: [0.3, 0.2, 0.9]}\n"
     "      - {t: 0.5, effector: r_hand, position: [0.3, -0.2, 0.9]}\n",
     "0.5, effector", "out of order"},
    {"target_after_end",
     "robot: ROBOT\nduration: 2\nepisodes:\n  - targets:\n      - {t: 9, effector: l_hand, position: [0.3, 0.2, 0.9]}\n",
     "9, effector", "not before the end"},
    {"dt_zero", "robot: ROBOT\ndt: 0\nepisodes: []\n", "0\n", "must be > 0"},
    {"dt_negative", "robot: ROBOT\ndt: -0.001\nepisodes: []\n", "-0.001", "must be > 0"},
    {"dt_absurd", "robot: ROBOT\ndt: 5\nepisodes: []\n", "5\n", "absurd"},
    {"duration_absurd", "robot: ROBOT\nduration: 1e9\nepisodes: []\n", "1e9", "absurd"},
    {"duration_quoted", "robot: ROBOT\nduration: \"6.0\"\nepisodes: []\n", "\"6.0\"", "quoted string"},
    {"missing_robot", "dt: 0.005\nepisodes: []\n", "dt", "missing key 'robot'"},
    {"robot_not_found", "robot: /nonexistent/sca-model\nepisodes: []\n", "/nonexistent", "does not exist"},
    {"srdf_not_found", "robot: ROBOT\nsrdf: missing.srdf\nepisodes: []\n", "missing.srdf", "not a file"},
    {"unknown_controller", "robot: ROBOT\ncontroller: magic\nepisodes: []\n", "magic", "unknown controller 'magic'"},
    {"unknown_backend", "robot: ROBOT\nbackend: bullet\nepisodes: []\n", "bullet", "unknown backend 'bullet'"},
    {"bad_yaml_syntax", "robot: ROBOT\nepisodes: [ {t: 0.0\n", "", "YAML syntax error"},
    {"tab_indentation", "robot: ROBOT\nepisodes:\n\t- name: a\n", "", "YAML syntax error"},
    {"position_too_short",
     "robot: ROBOT\nepisodes:\n  - targets:\n      - {t: 0.0, effector: l_hand, position: [0.3, 0.2]}\n", "[0.3, 0.2]",
     "expected [x, y, z]"},
    {"target_missing_effector", "robot: ROBOT\nepisodes:\n  - targets:\n      - {t: 0.0, position: [0.3, 0.2, 0.9]}\n",
     "{t: 0.0", "missing key 'effector'"},
    {"target_is_a_list", "robot: ROBOT\nepisodes:\n  - targets:\n      - [0.0, l_hand]\n", "[0.0, l_hand]",
     "expected a map"},
    {"unknown_episode_key", "robot: ROBOT\nepisodes:\n  - name: a\n    tragets: []\n", "tragets", "unknown key 'tragets'"},
    {"episodes_not_a_list", "robot: ROBOT\nepisodes: 5\n", "5\n", "expected a list"},
    {"unknown_param", "robot: ROBOT\nparams: {yelow_zone: 0.05}\nepisodes: []\n", "yelow_zone", "unknown key 'yelow_zone'"},
    {"param_nan", "robot: ROBOT\nparams: {k: .NaN}\nepisodes: []\n", ".NaN", "finite"},
    {"unknown_preset", "robot: ROBOT\npreset: fancy\nepisodes: []\n", "fancy", "unknown preset 'fancy'"},
    {"param_switch_not_0_or_1", "robot: ROBOT\nparams: {approach_guard: 2}\nepisodes: []\n", "2}", "must be 0 (off) or 1 (on)"},
    {"param_count_fraction", "robot: ROBOT\nparams: {guard_sweeps: 2.5}\nepisodes: []\n", "2.5", "must be a whole number"},
    {"zones_out_of_order", "robot: ROBOT\nparams: {red_zone: 0.06}\nepisodes: []\n", "{red_zone", "red_zone must be smaller"},
    {"duplicate_key", "robot: ROBOT\ndt: 0.005\ndt: 0.01\nepisodes: []\n", "dt: 0.01", "duplicate key 'dt'"},
    {"random_n_zero", "robot: ROBOT\nrandom: {n: 0, seed: 1}\n", "0, seed", "random.n"},
    {"random_n_not_integer", "robot: ROBOT\nrandom: {n: 2.5}\n", "2.5", "expected an integer"},
    {"no_episodes", "robot: ROBOT\ndt: 0.005\n", "robot", "needs 'episodes', 'random' or both"},
    {"empty_file", "", "", "empty target file"},
};

std::pair<int, int> lineCol(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  if (at == std::string::npos) return {-1, -1};
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
  const auto nl = text.rfind('\n', at == 0 ? 0 : at - 1);
  const int col = static_cast<int>(at == 0 || nl == std::string::npos ? at + 1 : at - nl);
  return {line, col};
}

void expectOneLine(const Result& r) {
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.back(), '\n');
}

class BadTargetFile : public ::testing::TestWithParam<BadFile> {};

TEST_P(BadTargetFile, ExitsTwoWithFileLineColAndCreatesNothing) {
  const BadFile& c = GetParam();
  Scratch s;
  std::string text = c.text;
  for (auto p = text.find("ROBOT"); p != std::string::npos; p = text.find("ROBOT")) text.replace(p, 5, asimoDir());
  const std::string file = (s / (std::string(c.name) + ".yaml")).string();
  writeText(file, text);
  for (const char* cmd : {"run", "batch"}) {
    SCOPED_TRACE(cmd);
    const std::string out = (s / "out").string();
    const Result r = s.sca({cmd, file, "--out", out});
    EXPECT_EQ(r.code, 2) << r.err;
    expectOneLine(r);
    EXPECT_NE(r.err.find(c.problem), std::string::npos) << "message: " << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    if (*c.needle) {
      const auto [line, col] = lineCol(text, c.needle);
      ASSERT_GT(line, 0) << "needle not in the test text";
      const std::string where = file + ":" + std::to_string(line) + ":" + std::to_string(col) + ": ";
      EXPECT_EQ(r.err.rfind(where, 0), 0u) << "expected to start with " << where << "\ngot " << r.err;
    } else {
      EXPECT_TRUE(std::regex_search(r.err, std::regex("^" + std::regex_replace(file, std::regex(R"([.^$|()\[\]{}*+?\\])"),
                                                                                 R"(\$&)") +
                                                        R"(:[0-9]+:[0-9]+: )")))
          << r.err;
    }
    EXPECT_FALSE(fs::exists(out)) << "output folder created for bad input";
  }
}

INSTANTIATE_TEST_SUITE_P(Table, BadTargetFile, ::testing::ValuesIn(kBadFiles),
                         [](const ::testing::TestParamInfo<BadFile>& i) { return std::string(i.param.name); });

TEST(BadTargetFileTable, HasAtLeastFifteenCases) { EXPECT_GE(sizeof(kBadFiles) / sizeof(kBadFiles[0]), 15u); }

// ---- bad flags and arguments ----

struct BadArgs {
  const char* name;
  std::vector<std::string> args;  ///< GOOD is the valid target file, OUT the output folder, DIR the scratch folder
  const char* problem;
};

const char* kGoodFile =
    "robot: ROBOT\nduration: 1.0\nepisodes:\n  - name: a\n    targets:\n"
    "      - {t: 0.0, effector: l_hand, position: [0.3, 0.2, 0.9]}\n";

class BadArguments : public ::testing::TestWithParam<BadArgs> {};

TEST_P(BadArguments, ExitTwoOneLineNoOutput) {
  const BadArgs& c = GetParam();
  Scratch s;
  std::string text = kGoodFile;
  text.replace(text.find("ROBOT"), 5, asimoDir());
  const std::string good = (s / "good.yaml").string(), out = (s / "out").string();
  writeText(good, text);
  writeText(s / "a-file", "x");
  std::vector<std::string> args;
  for (std::string a : c.args) {
    if (a == "GOOD") a = good;
    if (a == "OUT") a = out;
    if (a == "MODEL" || a == "ROBOT") a = asimoDir();
    if (a.rfind("DIR/", 0) == 0) a = (s / a.substr(4)).string();
    args.push_back(a);
  }
  const Result r = s.sca(args);
  EXPECT_EQ(r.code, 2) << r.err;
  expectOneLine(r);
  EXPECT_NE(r.err.find(c.problem), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(fs::is_regular_file(s / "a-file"));
}

const BadArgs kBadArgs[] = {
    {"episode_out_of_range", {"run", "GOOD", "--episode", "7", "--out", "OUT"}, "--episode"},
    {"episode_negative", {"run", "GOOD", "--episode", "-1", "--out", "OUT"}, "--episode"},
    {"controller_override", {"run", "GOOD", "--controller", "magic", "--out", "OUT"}, "unknown controller 'magic'"},
    {"backend_override", {"run", "GOOD", "--backend", "bullet", "--out", "OUT"}, "unknown backend 'bullet'"},
    {"backend_level_unknown", {"batch", "GOOD", "--backend", "ssl-neon", "--out", "OUT"}, "unknown backend 'ssl-neon'"},
    {"sim_override", {"run", "GOOD", "--sim", "foo", "--out", "OUT"}, "--sim: unknown simulation 'foo'"},
    {"batch_sim_override", {"batch", "GOOD", "--sim", "foo", "--out", "OUT"}, "--sim: unknown simulation 'foo'"},
    {"param_unknown_name", {"run", "GOOD", "--param", "approach_gaurd=0", "--out", "OUT"}, "--param: unknown parameter 'approach_gaurd'"},
    {"batch_param_unknown_name", {"batch", "GOOD", "--param", "nope=1", "--out", "OUT"}, "--param: unknown parameter 'nope'"},
    {"param_not_a_number", {"run", "GOOD", "--param", "hold_band=wide", "--out", "OUT"}, "--param: hold_band: expected a finite number, got 'wide'"},
    {"batch_param_nan", {"batch", "GOOD", "--param", "k=nan", "--out", "OUT"}, "--param: k: expected a finite number"},
    {"param_no_value", {"batch", "GOOD", "--param", "hold_band", "--out", "OUT"}, "--param: expected NAME=VALUE"},
    {"param_negative", {"run", "GOOD", "--param", "hold_band=-1", "--out", "OUT"}, "--param: hold_band: must be >= 0"},
    {"param_switch_two", {"batch", "GOOD", "--param", "approach_guard=2", "--out", "OUT"}, "--param: approach_guard: must be 0 (off) or 1 (on)"},
    {"param_zones_out_of_order", {"run", "GOOD", "--param", "red_zone=0.06", "--out", "OUT"}, "--param: red_zone must be smaller than yellow_zone"},
    {"preset_unknown", {"run", "GOOD", "--preset", "fancy", "--out", "OUT"}, "--preset: unknown preset 'fancy' (known: paper, full)"},
    {"batch_preset_unknown", {"batch", "GOOD", "--preset", "fancy", "--out", "OUT"}, "--preset: unknown preset 'fancy'"},
    {"missing_file", {"run", "DIR/nope.yaml", "--out", "OUT"}, "nope.yaml:1:1:"},
    {"missing_out", {"run", "GOOD"}, "--out"},
    {"unknown_flag", {"run", "GOOD", "--frobnicate", "--out", "OUT"}, "frobnicate"},
    {"out_is_a_file", {"run", "GOOD", "--out", "DIR/a-file"}, "not a folder"},
    {"no_subcommand", {}, "subcommand"},
    {"shard_bad", {"batch", "GOOD", "--shard", "2/2", "--out", "OUT"}, "--shard"},
    {"shard_text", {"batch", "GOOD", "--shard", "half", "--out", "OUT"}, "--shard"},
    {"batch_file_and_robot", {"batch", "GOOD", "--robot", "ROBOT", "--random", "3", "--out", "OUT"}, "either"},
    {"batch_file_with_seed", {"batch", "GOOD", "--seed", "3", "--out", "OUT"}, "--seed"},
    {"batch_duration_nan", {"batch", "--robot", "MODEL", "--random", "2", "--duration", "nan", "--out", "OUT"}, "--duration"},
    {"batch_random_zero", {"batch", "--robot", "MODEL", "--random", "0", "--out", "OUT"}, "--random"},
    {"batch_effectors_unknown", {"batch", "--robot", "MODEL", "--random", "2", "--effectors", "l_hand,nope", "--out", "OUT"}, "unknown link 'nope'"},
    {"batch_effectors_twice", {"batch", "--robot", "MODEL", "--random", "2", "--effectors", "l_hand,l_hand", "--out", "OUT"}, "listed twice"},
    {"batch_chains_unknown", {"batch", "--robot", "MODEL", "--random", "2", "--chains", "legs", "--out", "OUT"}, "no chain 'legs'"},
    {"batch_chains_with_file", {"batch", "GOOD", "--chains", "torso", "--out", "OUT"}, "only with --robot"},
    {"batch_threads_text", {"batch", "GOOD", "--threads", "many", "--out", "OUT"}, "threads"},
    {"batch_robot_missing", {"batch", "--robot", "DIR/no-model", "--random", "3", "--out", "OUT"}, "does not exist"},
    {"compare_robot_missing", {"compare-distance", "--robot", "DIR/no-model", "--samples", "3"}, "does not exist"},
    {"compare_json_folder_missing", {"compare-distance", "--robot", "MODEL", "--json", "DIR/x/y.json"}, "--json"},
    {"plot_not_a_run", {"plot", "DIR/"}, "not a run folder"},
    {"merge_not_batch", {"merge", "DIR/", "--out", "OUT"}, "not a batch output folder"},
    {"model_missing", {"model", "DIR/no-model"}, "does not exist"},
};

INSTANTIATE_TEST_SUITE_P(Table, BadArguments, ::testing::ValuesIn(kBadArgs),
                         [](const ::testing::TestParamInfo<BadArgs>& i) { return std::string(i.param.name); });

/// The bundled model's three files in a folder of their own (to edit robot.yaml).
fs::path copyAsimoModel(const fs::path& model) {
  fs::create_directories(model);
  for (const char* f : {"asimo.urdf", "asimo.collision.yaml", "robot.yaml"})
    fs::copy_file(fs::path(asimoDir()) / f, model / f);
  return model;
}

// A rest posture with a checked pair inside the yellow zone (the left arm
// rolled in towards the torso) runs, with one warning line naming the pair;
// the bundled rest posture clears the yellow zone and gets none.
TEST(RestPosture, InsideTheYellowZoneRunsWithOneWarning) {
  Scratch s;
  const fs::path model = copyAsimoModel(s / "model");
  const std::string manifest = readText(model / "robot.yaml");
  ASSERT_NE(manifest.find("l_shoulder_roll: 0.35"), std::string::npos);
  std::string rolled = manifest;
  rolled.replace(rolled.find("l_shoulder_roll: 0.35"), 21, "l_shoulder_roll: 0.0");
  writeText(model / "robot.yaml", rolled);
  const Result r = s.sca({"batch", "--robot", model.string(), "--random", "4", "--quiet", "--out", (s / "out").string()});
  ASSERT_TRUE(r.code == 0 || r.code == 1) << r.err;
  const auto err = lines(r.err);
  ASSERT_EQ(err.size(), 1u) << r.err;
  EXPECT_NE(err[0].find("warning: "), std::string::npos);
  EXPECT_NE(err[0].find("torso and l_forearm"), std::string::npos) << err[0];
  EXPECT_NE(err[0].find("inside the yellow zone (50.0 mm)"), std::string::npos) << err[0];
  EXPECT_TRUE(fs::exists(s / "out" / "summary.json"));
  const Result ok = s.sca({"batch", "--robot", asimoDir(), "--random", "4", "--quiet", "--out", (s / "bundled").string()});
  ASSERT_TRUE(ok.code == 0 || ok.code == 1) << ok.err;
  EXPECT_EQ(ok.err, "");
}

// robot.yaml `params`: over the defaults, under the target file's params
// and the command line's --param (read back from summary.json).
TEST(RobotParams, LieUnderTheTargetFileAndTheCommandLine) {
  Scratch s;
  const fs::path model = copyAsimoModel(s / "model");
  writeText(model / "robot.yaml",
            readText(model / "robot.yaml") + "params: {yellow_zone: 0.03, warning_zone: 0.08, k: 12}\n");
  const auto params = [&](const std::vector<std::string>& args, const std::string& out) {
    std::vector<std::string> a = args;
    a.insert(a.end(), {"--quiet", "--out", (s / out).string()});
    const Result r = s.sca(a);
    EXPECT_TRUE(r.code == 0 || r.code == 1) << r.err;
    return YAML::LoadFile((s / out / "summary.json").string())["params"];
  };
  YAML::Node p = params({"batch", "--robot", model.string(), "--random", "2"}, "robot");
  EXPECT_EQ(p["yellow_zone"].as<double>(), 0.03);
  EXPECT_EQ(p["warning_zone"].as<double>(), 0.08);
  EXPECT_EQ(p["k"].as<double>(), 12.0);
  writeText(s / "t.yaml", "robot: " + model.string() + "\nduration: 1.0\nparams: {yellow_zone: 0.04}\nrandom: {n: 2}\n");
  p = params({"batch", (s / "t.yaml").string()}, "file");
  EXPECT_EQ(p["yellow_zone"].as<double>(), 0.04);
  EXPECT_EQ(p["warning_zone"].as<double>(), 0.08);
  p = params({"batch", (s / "t.yaml").string(), "--param", "yellow_zone=0.045", "--param", "k=15"}, "cli");
  EXPECT_EQ(p["yellow_zone"].as<double>(), 0.045);
  EXPECT_EQ(p["k"].as<double>(), 15.0);
  // The zone order is judged over the robot's zones: a warning zone of
  // 0.04 m lies under the paper's yellow zone but above this robot's 0.03 m.
  writeText(s / "w.yaml", "robot: " + model.string() + "\nduration: 1.0\nparams: {warning_zone: 0.04}\nrandom: {n: 2}\n");
  p = params({"batch", (s / "w.yaml").string()}, "warning");
  EXPECT_EQ(p["yellow_zone"].as<double>(), 0.03);
  EXPECT_EQ(p["warning_zone"].as<double>(), 0.04);
  // ... and still refused where the order breaks: over the bundled robot's
  // own yellow zone of 0.05 m, naming the file and its line.
  writeText(s / "b.yaml", "robot: " + asimoDir() + "\nduration: 1.0\nparams: {warning_zone: 0.04}\nrandom: {n: 2}\n");
  const Result bad = s.sca({"batch", (s / "b.yaml").string(), "--quiet", "--out", (s / "bad").string()});
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(lines(bad.err).size(), 1u) << bad.err;
  EXPECT_NE(bad.err.find("b.yaml:3"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("params: "), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(s / "bad"));
  // Without robot params the defaults hold.
  p = params({"batch", "--robot", asimoDir(), "--random", "2"}, "bundled");
  EXPECT_EQ(p["yellow_zone"].as<double>(), 0.05);
}

}  // namespace
}  // namespace sca::testing
