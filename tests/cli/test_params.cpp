// The parameters of the additions beyond the paper (controller.hpp,
// docs/method.md "Parameters of the additions"): every field of
// controllerParamFields() is read by the target-file reader, the defaults are
// the constants they replaced (an explicit params: block at the defaults gives
// the bundled batch byte for byte), every switch really switches, and the
// paper preset runs the paper's method alone.
#include "cli_test_util.hpp"

#include <sca/control/controller.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/target_file.hpp>
#include <sca/runner/text_io.hpp>

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>

namespace sca::testing {
namespace {

using control::ControllerParamField;
using control::ControllerParams;
using control::controllerParamFields;

const std::string kModels = std::string(SCA_SOURCE_DIR) + "/models";
const std::string kRandom100 = std::string(SCA_SOURCE_DIR) + "/models/asimo/random-100.yaml";

TEST(Params, TableNamesAreUniqueAndEveryDefaultIsValid) {
  std::set<std::string> names;
  const ControllerParams d;
  for (const auto& f : controllerParamFields()) {
    EXPECT_TRUE(names.insert(f.name).second) << f.name << " listed twice";
    EXPECT_EQ(control::controllerParamProblem(f, d.*f.member), nullptr) << f.name;
    if (f.addition != nullptr && !std::isnan(f.paper_value)) {
      EXPECT_EQ(control::controllerParamProblem(f, f.paper_value), nullptr) << f.name << " (paper preset)";
    }
  }
  // Every double of ControllerParams is in the table (the struct holds doubles only).
  EXPECT_EQ(names.size() * sizeof(double), sizeof(ControllerParams));
}

TEST(Params, EveryFieldRoundTripsThroughTheTargetFileReader) {
  // A distinct valid value per field, none of them the default.
  const ControllerParams d;
  std::string text = "robot: asimo\nepisodes: []\nquery_radius: 0.5\nparams:\n";
  std::vector<double> values;
  int i = 0;
  for (const auto& f : controllerParamFields()) {
    const std::string n = f.name;
    double v = 0.0;
    if (n == "warning_zone") v = 0.3;
    else if (n == "yellow_zone") v = 0.2;
    else if (n == "red_zone") v = 0.1;
    else if (f.kind == ControllerParamField::Switch) v = d.*f.member == 0.0 ? 1.0 : 0.0;
    else if (f.kind == ControllerParamField::Count) v = d.*f.member + 1 + i;
    else v = d.*f.member * 1.5 + 0.001 * (i + 1);
    values.push_back(v);
    text += "  " + n + ": " + runner::numberText(v) + "\n";
    ++i;
  }
  const runner::TargetFile tf = runner::parseTargetFile(text, "p.yaml", kModels);
  i = 0;
  for (const auto& f : controllerParamFields()) {
    EXPECT_EQ(tf.config.params.*f.member, values[static_cast<size_t>(i)]) << f.name;
    EXPECT_NE(tf.config.params.*f.member, d.*f.member) << f.name;
    ++i;
  }
}

TEST(Params, CountsAndSwitchesAreValidated) {
  auto problem = [](const std::string& params) {
    try {
      runner::parseTargetFile("robot: asimo\nepisodes: []\nparams: {" + params + "}\n", "p.yaml", kModels);
    } catch (const runner::InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(problem("approach_guard: 2").find("params.approach_guard: must be 0 (off) or 1 (on)"), std::string::npos);
  EXPECT_NE(problem("guard_sweeps: 2.5").find("params.guard_sweeps: must be a whole number"), std::string::npos);
  EXPECT_NE(problem("search_iterations: 0").find("params.search_iterations: must be > 0"), std::string::npos);
  EXPECT_NE(problem("hold_band: -0.1").find("must be >= 0"), std::string::npos);
  EXPECT_EQ(problem("hold_band: 0, approach_guard: 0, limit_passes: 0"), "");
}

TEST(Params, PaperPresetSwitchesEveryAdditionOffAndFullRestoresThem) {
  ControllerParams p;
  p.yellow_zone = 0.06;  // the paper's parameters are left alone
  control::applyControllerPreset("paper", p);
  EXPECT_EQ(p.yellow_zone, 0.06);
  EXPECT_EQ(p.approach_guard, 0.0);
  EXPECT_EQ(p.hold_band, 0.0);
  EXPECT_EQ(p.reconfigure_after, 0.0);
  EXPECT_EQ(p.prioritized_safety, 0.0);
  EXPECT_EQ(p.move_task_fade, 0.0);
  EXPECT_EQ(p.walk_stall_time, 0.0);
  EXPECT_EQ(p.walk_give_up_time, 0.0);
  EXPECT_EQ(p.limit_margin, 0.0);
  EXPECT_EQ(p.velocity_weight_ref, 0.0);
  EXPECT_EQ(p.limit_passes, 0.0);
  EXPECT_EQ(p.task_filter_ratio, 0.0);
  EXPECT_EQ(p.leak_correction, 0.0);
  EXPECT_EQ(p.step_damping_length, 0.0);
  // Every switch of the table is off in the paper preset.
  for (const auto& f : controllerParamFields())
    if (f.kind == ControllerParamField::Switch) {
      EXPECT_EQ(p.*f.member, 0.0) << f.name;
    }
  control::applyControllerPreset("full", p);
  const ControllerParams d;
  for (const auto& f : controllerParamFields())
    if (f.addition != nullptr) {
      EXPECT_EQ(p.*f.member, d.*f.member) << f.name;
    }
  EXPECT_EQ(p.yellow_zone, 0.06);
  EXPECT_THROW(control::applyControllerPreset("fancy", p), std::invalid_argument);
  // In a target file: the preset first, then params.
  const runner::TargetFile tf = runner::parseTargetFile(
      "robot: asimo\nepisodes: []\npreset: paper\nparams: {approach_guard: 1}\n", "p.yaml", kModels);
  EXPECT_EQ(tf.config.params.approach_guard, 1.0);
  EXPECT_EQ(tf.config.params.hold_band, 0.0);
}

YAML::Node batch(const Scratch& s, const std::string& name, std::vector<std::string> extra,
                 const std::string& file = kRandom100) {
  std::vector<std::string> args = {"batch", file, "--quiet", "--out", (s / name).string()};
  args.insert(args.end(), extra.begin(), extra.end());
  const Result r = s.sca(args);
  EXPECT_TRUE(r.code == 0 || r.code == 1) << name << ": " << r.err;
  return YAML::LoadFile((s / name / "summary.json").string());
}

/// Would catch a change of any default: the bundled 100-target batch with a
/// params: block listing every field at its documented default is byte for
/// byte the batch without it, and summary.json lists every field.
TEST(Params, ExplicitDefaultsGiveTheBundledBatchByteForByte) {
  Scratch s;
  const ControllerParams d;
  std::string text = "robot: " + asimoDir() +
                     "\ncontroller: nullspace-task-interval\nbackend: ssl\ndt: 0.005\nduration: 6.0\n"
                     "reach_tolerance: 0.001\nrandom: {n: 100, seed: 2007, clearance: 0.05}\nparams:\n";
  for (const auto& f : controllerParamFields()) text += "  " + std::string(f.name) + ": " + runner::numberText(d.*f.member) + "\n";
  writeText(s / "explicit.yaml", text);
  const YAML::Node ref = batch(s, "ref", {});
  const YAML::Node exp = batch(s, "explicit", {}, (s / "explicit.yaml").string());
  EXPECT_EQ(readText(s / "ref/episodes.csv"), readText(s / "explicit/episodes.csv"));
  for (const auto& f : controllerParamFields()) {
    ASSERT_TRUE(ref["params"][f.name]) << f.name << " missing in summary.json";
    EXPECT_EQ(ref["params"][f.name].as<double>(), d.*f.member) << f.name;
  }
  // --param at the default and --preset full change nothing either.
  batch(s, "cli", {"--preset", "full", "--param", "hold_band=0.2", "--param", "approach_guard=1"});
  EXPECT_EQ(readText(s / "ref/episodes.csv"), readText(s / "cli/episodes.csv"));
}

/// Each switch really switches (measured on the bundled set: with the guard
/// the minimum distance is 7.13 mm, above its 6 mm stop; without it 0.85 mm
/// and 5 red-zone episodes; without the hold band the peak jerk is 45,845
/// instead of 45,844 rad/s^3; without reconfiguration 180 of 200 targets;
/// without the step-stable damping three episodes chatter, peak jerk 2.0e5).
TEST(Params, EverySwitchSwitches) {
  Scratch s;
  const YAML::Node def = batch(s, "default", {});
  const std::string def_csv = readText(s / "default/episodes.csv");
  EXPECT_GE(def["min_distance_m"].as<double>(), 0.006);
  EXPECT_EQ(def["red_zone_violations"].as<long>(), 0);

  const YAML::Node guard = batch(s, "noguard", {"--param", "approach_guard=0"});
  EXPECT_LT(guard["min_distance_m"].as<double>(), 0.006);
  EXPECT_EQ(guard["params"]["approach_guard"].as<double>(), 0.0);

  const YAML::Node hold = batch(s, "nohold", {"--param", "hold_band=0"});
  EXPECT_NE(readText(s / "nohold/episodes.csv"), def_csv);
  EXPECT_NE(hold["mean_time_to_reach_s"].as<double>(), def["mean_time_to_reach_s"].as<double>());

  // The jerk-limited output stage: with it no step exceeds the robot's
  // acceleration or jerk limit; without it (the default) many do.
  EXPECT_GT(def["acceleration_limit_violations"].as<long>(), 100);
  EXPECT_GT(def["jerk_limit_violations"].as<long>(), 100);
  const YAML::Node shaped = batch(s, "shaping", {"--param", "command_shaping=1"});
  EXPECT_EQ(shaped["acceleration_limit_violations"].as<long>(), 0);
  EXPECT_EQ(shaped["jerk_limit_violations"].as<long>(), 0);
  EXPECT_EQ(shaped["red_zone_violations"].as<long>(), 0);
  EXPECT_GT(def["peak_acceleration_rad_s2"].as<double>(), 10.0 * shaped["peak_acceleration_rad_s2"].as<double>());

  const YAML::Node reconf = batch(s, "noreconf", {"--param", "reconfigure_after=0"});
  EXPECT_LT(reconf["targets_reached"].as<long>(), def["targets_reached"].as<long>());

  for (const char* p : {"prioritized_safety=0", "move_task_fade=0", "walk_stall_time=0", "limit_margin=0",
                        "task_filter_ratio=0", "leak_correction=0",
                        "step_damping_length=0"}) {
    const std::string name = std::string("off-") + p;
    batch(s, name, {"--param", p});
    EXPECT_NE(readText(s / name / "episodes.csv"), def_csv) << p << " changed nothing";
  }
}

TEST(Params, PaperPresetRunsAndReports) {
  Scratch s;
  const YAML::Node paper = batch(s, "paper", {"--preset", "paper"});
  EXPECT_EQ(paper["episodes"].as<long>(), 100);
  EXPECT_EQ(paper["targets_total"].as<long>(), 200);
  for (const auto& f : controllerParamFields())
    if (f.kind == ControllerParamField::Switch) {
      EXPECT_EQ(paper["params"][f.name].as<double>(), 0.0) << f.name;
    }
  EXPECT_EQ(paper["params"]["hold_band"].as<double>(), 0.0);
  EXPECT_EQ(paper["params"]["reconfigure_after"].as<double>(), 0.0);
  // The same through `sca run` and through a target file.
  const Result r = s.sca({"run", std::string(SCA_SOURCE_DIR) + "/models/asimo/fig6.yaml", "--preset", "paper",
                          "--out", (s / "fig6").string()});
  EXPECT_TRUE(r.code == 0 || r.code == 1) << r.err;
  EXPECT_EQ(YAML::LoadFile((s / "fig6/summary.json").string())["params"]["approach_guard"].as<double>(), 0.0);
  writeText(s / "paper.yaml", "robot: " + asimoDir() + "\npreset: paper\nrandom: {n: 100, seed: 2007, clearance: 0.05}\n");
  batch(s, "file", {}, (s / "paper.yaml").string());
  EXPECT_EQ(readText(s / "paper/episodes.csv"), readText(s / "file/episodes.csv"));
}

TEST(Params, MergeRefusesShardsWithDifferentAdditionParams) {
  Scratch s;
  batch(s, "a", {"--shard", "0/50"});
  batch(s, "b", {"--shard", "1/50", "--param", "hold_band=0.1"});
  const Result r = s.sca({"merge", (s / "a").string(), (s / "b").string(), "--out", (s / "m").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("different sweep"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace sca::testing
