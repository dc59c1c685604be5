// Runtime faults, on the bundled ASIMO model with the paper's
// controller: a start posture inside the red zone freezes and is reported; a
// singular (stretched-arm) configuration keeps qdot bounded; a target outside
// the workspace ends `unreachable` with a bounded, settled error; SIGINT
// during `sca batch` keeps the finished episodes' rows and says so.
#include <sca/control/kinematics.hpp>
#include <sca/runner/episode.hpp>

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
using sca::control::Vec3;
using sca::control::VecX;

const sca::control::RobotDescription& asimo() {
  static const auto robot = sca::control::loadRobot(std::string(SCA_SOURCE_DIR) + "/models/asimo");
  return robot;
}

/// Records what the tests below look at, every step.
struct Recorder : sca::runner::TraceSink {
  std::vector<double> t, error, min_distance, qdot_inf;
  std::vector<VecX> q, qdot;
  void onStep(const sca::runner::StepView& s) override {
    t.push_back(s.t);
    q.push_back(*s.q);
    qdot.push_back(*s.qdot);
    qdot_inf.push_back(s.qdot->lpNorm<Eigen::Infinity>());
    error.push_back(((*s.x_effector)[0] - (*s.targets)[0].x_W).norm());
    min_distance.push_back(s.report && s.report->has_min ? s.report->min.distance : 1e9);
  }
};

int qi(const std::string& joint) {
  const int i = asimo().kin.qIndex(joint);
  EXPECT_GE(i, 0) << joint;
  return i;
}

sca::runner::Episode leftHandEpisode(const VecX& q_start, const Vec3& target, double duration) {
  sca::runner::Episode e;
  e.name = "fault";
  e.q_start = q_start;
  e.duration = duration;
  e.targets.push_back({0.0, 0, target});  // effector 0 = l_hand
  return e;
}

TEST(RuntimeFaults, StartInsideRedZoneFreezesUpperBodyAndReportsIt) {
  const auto& robot = asimo();
  sca::runner::RunConfig config;
  config.duration = 0.5;
  sca::runner::EpisodeRunner runner(robot, config);
  // Find a left-arm posture whose hand or forearm is inside the red zone of
  // the body, by random search; the first control step's report is the oracle.
  std::mt19937_64 rng(7);
  const std::vector<int> arm{qi("l_shoulder_pitch"), qi("l_shoulder_roll"), qi("l_shoulder_yaw"), qi("l_elbow_pitch")};
  VecX q_start;
  for (int attempt = 0; attempt < 5000 && q_start.size() == 0; ++attempt) {
    VecX q = robot.q_rest;
    for (int i : arm) q[i] = std::uniform_real_distribution<double>(robot.kin.q_lower[i], robot.kin.q_upper[i])(rng);
    Recorder probe;
    runner.run(leftHandEpisode(q, Vec3(0.3, 0.3, 1.0), config.dt), &probe);
    if (!probe.min_distance.empty() && probe.min_distance[0] < config.params.red_zone) q_start = q;
  }
  ASSERT_GT(q_start.size(), 0) << "no red-zone start posture found";

  Recorder rec;
  const auto r = runner.run(leftHandEpisode(q_start, Vec3(0.35, 0.3, 1.0), 0.5), &rec);
  EXPECT_TRUE(r.red_zone_entered);
  EXPECT_TRUE(r.emergency_stop);
  EXPECT_EQ(r.status, "emergency_stop");
  EXPECT_EQ(r.nan_count, 0);
  double moved = 0.0;
  for (const VecX& q : rec.q)
    for (int i : robot.upper_body_q) moved = std::max(moved, std::abs(q[i] - q_start[i]));
  EXPECT_EQ(moved, 0.0) << "the upper body must stay frozen inside the red zone";
}

TEST(RuntimeFaults, SingularStretchedArmKeepsQdotBounded) {
  const auto& robot = asimo();
  sca::runner::RunConfig config;
  config.duration = 2.0;
  sca::runner::EpisodeRunner runner(robot, config);
  // Elbow straight (its upper limit, 0): the arm Jacobian loses rank along the
  // arm. Targets along that singular direction: one beyond reach (stretch),
  // one a little closer to the shoulder (needs the elbow to leave the singularity).
  VecX q0 = robot.q_rest;
  q0[qi("l_elbow_pitch")] = 0.0;
  q0[qi("l_shoulder_pitch")] = -1.2;
  sca::control::KinematicData data(robot.kin);
  sca::control::forwardKinematics(robot.kin, q0, data);
  const Vec3 hand = data.X_WL[static_cast<std::size_t>(robot.effector_links[0])].translation();
  const Vec3 elbow_to_hand = hand - data.X_WL[static_cast<std::size_t>(robot.kin.linkIndex("l_forearm"))].translation();
  const Vec3 along = elbow_to_hand.normalized();
  for (double s : {0.3, -0.05}) {
    SCOPED_TRACE(s);
    Recorder rec;
    const auto r = runner.run(leftHandEpisode(q0, hand + s * along, config.duration), &rec);
    EXPECT_EQ(r.nan_count, 0);
    EXPECT_EQ(r.joint_limit_violations, 0);
    for (const VecX& qd : rec.qdot)
      for (int i = 0; i < robot.kin.nq; ++i)
        ASSERT_LE(std::abs(qd[i]), robot.kin.qdot_max[i] * (1.0 + 1e-9)) << robot.kin.q_names[static_cast<std::size_t>(i)];
    EXPECT_LT(r.peak_qdot_jump, 3.0);  // [rad/s] per step: no spike at the singularity
  }
}

// A target beyond any posture: the episode ends unreachable, close to the
// best sampled posture, and settled. On the unshaped stream within 6 s; with
// the jerk-limited stage (command_shaping = 1) within 7 s: the robot walks towards
// the target and gives up, and the base's stop at its acceleration and jerk
// limits (1 m/s^2, 10 m/s^3) and the trunk's return after it take longer
// (measured: the waist still turns at 0.021 rad/s at 5.0 s, 0.0015 rad/s at
// 5.9 s).
TEST(RuntimeFaults, TargetOutsideWorkspaceEndsUnreachableSettledAndClose) {
  const auto& robot = asimo();
  const Vec3 target(0.1, 0.25, 2.6);  // 1.3 m above a 1.30 m robot: beyond any posture
  // Oracle: the best error over 20000 random postures within the limits (FK only).
  std::mt19937_64 rng(11);
  sca::control::KinematicData data(robot.kin);
  double best = 1e9;
  for (int n = 0; n < 20000; ++n) {
    VecX q = robot.q_rest;
    for (int i = 0; i < robot.kin.nq; ++i) {
      const double lo = std::max(robot.kin.q_lower[i], -3.2), hi = std::min(robot.kin.q_upper[i], 3.2);
      q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
    }
    sca::control::forwardKinematics(robot.kin, q, data);
    best = std::min(best, (data.X_WL[static_cast<std::size_t>(robot.effector_links[0])].translation() - target).norm());
  }
  for (const bool shaped : {false, true}) {
    SCOPED_TRACE(shaped ? "jerk-limited stream" : "unshaped stream");
    sca::runner::RunConfig config;
    config.params.command_shaping = shaped ? 1.0 : 0.0;
    config.duration = shaped ? 7.0 : 6.0;
    sca::runner::EpisodeRunner runner(robot, config);
    Recorder rec;
    const auto r = runner.run(leftHandEpisode(VecX(), target, config.duration), &rec);
    EXPECT_EQ(r.status, "unreachable");
    EXPECT_EQ(r.nan_count, 0);
    EXPECT_FALSE(r.red_zone_entered);
    // Bound: within 10 cm of the best sampled posture (the controller keeps the
    // yellow-zone clearance and a joint-centre pull, so it need not be the best).
    EXPECT_LT(r.final_error, best + 0.10) << "sampled best " << best;
    EXPECT_GT(r.final_error, 0.5);
    // No oscillation: over the last second the error stays within 1 mm and the joints are at rest.
    const std::size_t n = rec.t.size();
    ASSERT_GT(n, 400u);
    const std::size_t last_s = n - static_cast<std::size_t>(1.0 / config.dt);
    double lo = 1e9, hi = -1e9, qd = 0.0;
    for (std::size_t k = last_s; k < n; ++k) {
      lo = std::min(lo, rec.error[k]);
      hi = std::max(hi, rec.error[k]);
      qd = std::max(qd, rec.qdot_inf[k]);
    }
    EXPECT_LT(hi - lo, 1e-3) << "error still changing at the end";
    EXPECT_LT(qd, 0.02) << "joints still moving at the end [rad/s]";
  }
}

// ---- SIGINT during sca batch ----

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(RuntimeFaults, SigintDuringBatchKeepsFinishedRowsAndMarksSummaryInterrupted) {
  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() / ("sca-sigint-" + std::to_string(rd()));
  fs::create_directories(dir);
  const fs::path out = dir / "out";
  const std::string model = std::string(SCA_SOURCE_DIR) + "/models/asimo";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string log = (dir / "stderr").string();
    freopen(log.c_str(), "w", stderr);
    freopen("/dev/null", "w", stdout);
    execl(SCA_BINARY, SCA_BINARY, "batch", "--robot", model.c_str(), "--random", "100000", "--seed", "3",
          "--duration", "1.0", "--threads", "2", "--out", out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait until rows are being written (the temporary CSV, .episodes.csv.XXXXXX, has grown), then interrupt.
  auto temporary = [&]() {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(out, ec))
      if (e.path().filename().string().rfind(".episodes.csv.", 0) == 0) return e.path();
    return fs::path();
  };
  const auto t0 = std::chrono::steady_clock::now();
  std::error_code ec;
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(240)) {
    const fs::path tmp = temporary();
    if (!tmp.empty() && fs::file_size(tmp, ec) > 4096) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ(kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130) << readText(dir / "stderr");

  const std::string summary = readText(out / "summary.json");
  EXPECT_NE(summary.find("\"interrupted\": true"), std::string::npos) << summary;
  std::istringstream csv(readText(out / "episodes.csv"));
  std::string header, line;
  ASSERT_TRUE(std::getline(csv, header));
  const auto fields = std::count(header.begin(), header.end(), ',');
  long rows = 0;
  while (std::getline(csv, line)) {
    ASSERT_EQ(std::count(line.begin(), line.end(), ','), fields) << "incomplete row: " << line;
    EXPECT_EQ(line.substr(0, line.find(',')), std::to_string(rows)) << "rows must be episodes 0..n-1 in order";
    ++rows;
  }
  EXPECT_GT(rows, 0);
  EXPECT_LT(rows, 100000);
  EXPECT_NE(summary.find("\"episodes\": " + std::to_string(rows) + ","), std::string::npos)
      << "summary must count exactly the rows written (" << rows << ")\n" << summary;
  EXPECT_TRUE(temporary().empty()) << "temporary file left behind";
  fs::remove_all(dir, ec);
}

// Determinism: two runs with the same input and thread count write
// byte-identical episodes.csv (tests/cli covers 1 vs 2 threads).
TEST(RuntimeFaults, TwoIdenticalBatchRunsWriteIdenticalRows) {
  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() / ("sca-determinism-" + std::to_string(rd()));
  fs::create_directories(dir);
  const std::string model = std::string(SCA_SOURCE_DIR) + "/models/asimo";
  std::string csv[2];
  for (int run = 0; run < 2; ++run) {
    const fs::path out = dir / ("run" + std::to_string(run));
    const std::string cmd = std::string("'") + SCA_BINARY + "' batch --robot '" + model +
                            "' --random 4 --seed 9 --duration 1.0 --threads 2 --quiet --out '" + out.string() +
                            "' > /dev/null 2>&1";
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status) && (WEXITSTATUS(status) == 0 || WEXITSTATUS(status) == 1)) << cmd;
    csv[run] = readText(out / "episodes.csv");
  }
  EXPECT_GT(csv[0].size(), 100u);
  EXPECT_EQ(csv[0], csv[1]);
  std::error_code ec;
  fs::remove_all(dir, ec);
}

}  // namespace
