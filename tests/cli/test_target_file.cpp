// The target-file reader and the writers' text helpers, through the library.
#include <sca/runner/input_error.hpp>
#include <sca/runner/json_writer.hpp>
#include <sca/runner/target_file.hpp>
#include <sca/runner/text_io.hpp>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstring>
#include <random>

namespace sca::runner {
namespace {

const std::string kModels = std::string(SCA_SOURCE_DIR) + "/models";

TEST(TargetFile, ReadsEveryFieldAndResolvesTheRobotAgainstTheFile) {
  const std::string text =
      "description: all fields\n"
      "robot: asimo\n"
      "controller: none\n"
      "backend: fcl\n"
      "dt: 0.004\n"
      "duration: 2.5\n"
      "reach_tolerance: 0.002\n"
      "query_radius: 0.3\n"
      "episodes:\n"
      "  - name: first\n"
      "    duration: 1.5\n"
      "    start: {l_shoulder_pitch: 0.3, r_elbow_pitch: -1.0}\n"
      "    targets:\n"
      "      - {t: 0.0, effector: l_hand, position: [0.3, 0.2, 0.9]}\n"
      "      - {t: 0.5, effector: r_hand, position: [0.25, -0.2, 0.8]}\n"
      "  - targets: []\n";
  const TargetFile tf = parseTargetFile(text, "inline.yaml", kModels);
  EXPECT_EQ(tf.description, "all fields");
  EXPECT_EQ(tf.robot_path, kModels + "/asimo");
  EXPECT_EQ(tf.robot.name, "asimo");
  EXPECT_EQ(tf.config.controller, "none");
  EXPECT_EQ(tf.config.backend, "fcl");
  EXPECT_EQ(tf.config.dt, 0.004);
  EXPECT_EQ(tf.config.duration, 2.5);
  EXPECT_EQ(tf.config.reach_tolerance, 0.002);
  EXPECT_EQ(tf.config.query_radius, 0.3);
  ASSERT_EQ(tf.episodes.size(), 2u);
  EXPECT_EQ(tf.listed_episodes, 2);
  const Episode& e = tf.episodes[0];
  EXPECT_EQ(e.name, "first");
  EXPECT_EQ(e.duration, 1.5);
  // Start posture: the rest posture of an independent load, two joints replaced.
  const control::RobotDescription robot = control::loadRobot(kModels + "/asimo");
  ASSERT_EQ(e.q_start.size(), robot.kin.nq);
  for (int i = 0; i < robot.kin.nq; ++i) {
    const std::string& n = robot.kin.q_names[i];
    const double expect = n == "l_shoulder_pitch" ? 0.3 : n == "r_elbow_pitch" ? -1.0 : robot.q_rest[i];
    EXPECT_EQ(e.q_start[i], expect) << n;
  }
  ASSERT_EQ(e.targets.size(), 2u);
  EXPECT_EQ(robot.effector_names[e.targets[0].effector], "l_hand");
  EXPECT_EQ(robot.effector_names[e.targets[1].effector], "r_hand");
  EXPECT_EQ(e.targets[1].t, 0.5);
  EXPECT_EQ(e.targets[1].x_W, Vec3(0.25, -0.2, 0.8));
  EXPECT_EQ(tf.episodes[1].name, "episode-1");
  EXPECT_EQ(tf.episodes[1].q_start.size(), 0);  // rest posture
  EXPECT_EQ(tf.episodes[1].duration, 0.0);
}

TEST(TargetFile, ControllerParamsRoundTripEveryField) {
  const char* names[] = {"warning_zone", "yellow_zone", "red_zone", "k", "compliance", "alpha", "nullspace_gain",
                         "tau_task", "tau_interval", "tau_centre", "max_task_speed", "walking_threshold",
                         "walking_speed", "walking_yaw_rate", "damping", "repulsive_gain"};
  // Distinct values; the zones descend so that red < yellow <= warning holds.
  const double values[] = {0.3, 0.2, 0.1, 1.5, 2.5, 0.75, 0.6, 0.11, 0.22, 0.33, 0.44, 0.07, 0.35, 0.45, 0.02, 3.5};
  std::string text = "robot: asimo\nepisodes: []\nquery_radius: 0.5\nparams:\n";
  for (std::size_t i = 0; i < std::size(names); ++i) text += "  " + std::string(names[i]) + ": " + numberText(values[i]) + "\n";
  const TargetFile tf = parseTargetFile(text, "p.yaml", kModels);
  const control::ControllerParams& p = tf.config.params;
  const double got[] = {p.warning_zone, p.yellow_zone, p.red_zone, p.k, p.compliance, p.alpha, p.nullspace_gain,
                        p.tau_task, p.tau_interval, p.tau_centre, p.max_task_speed, p.walking_threshold,
                        p.walking_speed, p.walking_yaw_rate, p.damping, p.repulsive_gain};
  for (std::size_t i = 0; i < std::size(names); ++i) EXPECT_EQ(got[i], values[i]) << names[i];
}

TEST(TargetFile, RandomEpisodesAreThoseOfRandomEpisodesAfterTheListedOnes) {
  const std::string text =
      "robot: asimo\nduration: 1.0\nrandom: {n: 3, seed: 42, clearance: 0.06, duration: 0.5}\n"
      "episodes:\n  - name: listed\n";
  const TargetFile tf = parseTargetFile(text, "r.yaml", kModels);
  ASSERT_EQ(tf.episodes.size(), 4u);
  EXPECT_EQ(tf.listed_episodes, 1);
  EXPECT_EQ(tf.random.seed, 42u);
  EXPECT_EQ(tf.random.clearance, 0.06);
  const auto direct = randomEpisodes(tf.robot, 3, 42, 0.06, 0.5);
  for (int i = 0; i < 3; ++i) {
    const Episode& a = tf.episodes[1 + i];
    const Episode& b = direct[i];
    EXPECT_EQ(a.name, b.name);
    ASSERT_EQ(a.targets.size(), b.targets.size());
    for (std::size_t k = 0; k < a.targets.size(); ++k) EXPECT_EQ(a.targets[k].x_W, b.targets[k].x_W);
  }
}

TEST(TargetFile, DefaultsAreTheRunConfigDefaults) {
  const TargetFile tf = parseTargetFile("robot: asimo\nepisodes: []\n", "d.yaml", kModels);
  const RunConfig d;
  EXPECT_EQ(tf.config.controller, d.controller);
  EXPECT_EQ(tf.config.backend, d.backend);
  EXPECT_EQ(tf.config.dt, d.dt);
  EXPECT_EQ(tf.config.duration, d.duration);
  EXPECT_EQ(tf.config.params.yellow_zone, d.params.yellow_zone);
  EXPECT_TRUE(tf.episodes.empty());
}

TEST(TargetFile, ErrorIsOneLineWithOneBasedPosition) {
  try {
    parseTargetFile("robot: asimo\nepisodes:\n  - name: a\n    bogus: 1\n", "x.yaml", kModels);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("x.yaml:4:5: ", 0), 0u) << e.what();
    EXPECT_EQ(std::strchr(e.what(), '\n'), nullptr);
  }
}

TEST(TextIo, NumbersRoundTripBitExactly) {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 20000; ++i) {
    const std::uint64_t bits = rng();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    if (std::isnan(v)) continue;
    double back = 0.0;
    ASSERT_TRUE(parseDouble(numberText(v), back)) << numberText(v);
    EXPECT_EQ(std::memcmp(&v, &back, sizeof v), 0) << numberText(v);
  }
  double inf = 0.0;
  ASSERT_TRUE(parseDouble(numberText(-INFINITY), inf));
  EXPECT_EQ(inf, -INFINITY);
}

TEST(TextIo, CsvFieldsRoundTripThroughQuoting) {
  const std::vector<std::string> fields = {"plain", "with,comma", "with \"quotes\"", "", "\"", ",,", "a\"b,c"};
  std::string line;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i) line += ',';
    appendCsvField(line, fields[i]);
  }
  EXPECT_EQ(splitCsvLine(line), fields);
}

TEST(TextIo, StrictNumberParsing) {
  double v;
  long l;
  EXPECT_FALSE(parseDouble("", v));
  EXPECT_FALSE(parseDouble("1.5x", v));
  EXPECT_FALSE(parseDouble(" ", v));
  EXPECT_TRUE(parseDouble("-2.5e-3", v));
  EXPECT_EQ(v, -2.5e-3);
  EXPECT_FALSE(parseLong("2.5", l));
  EXPECT_FALSE(parseLong("12a", l));
  EXPECT_TRUE(parseLong("-12", l));
  EXPECT_EQ(l, -12);
}

TEST(JsonWriter, OutputParsesBackToTheSameValues) {
  JsonWriter j;
  j.beginObject();
  j.value("a", 0.1);
  j.value("b", 42L);
  j.value("s", std::string("quote \" backslash \\ newline \n tab \t"));
  j.value("t", true);
  j.value("nan", NAN);
  j.beginArray("list");
  j.value("", 1.0);
  j.value("", 2.5);
  j.endArray();
  j.beginObject("empty");
  j.endObject();
  j.endObject();
  const YAML::Node n = YAML::Load(j.str());
  EXPECT_EQ(n["a"].as<double>(), 0.1);
  EXPECT_EQ(n["b"].as<long>(), 42);
  EXPECT_EQ(n["s"].as<std::string>(), "quote \" backslash \\ newline \n tab \t");
  EXPECT_TRUE(n["t"].as<bool>());
  EXPECT_TRUE(n["nan"].IsNull());
  ASSERT_EQ(n["list"].size(), 2u);
  EXPECT_EQ(n["list"][1].as<double>(), 2.5);
  EXPECT_TRUE(n["empty"].IsMap());
}

TEST(TextIo, OneLineCollapsesNewlines) { EXPECT_EQ(oneLine("a\nb\r\nc\n"), "a b c"); }

}  // namespace
}  // namespace sca::runner
