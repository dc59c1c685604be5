// The controller in a physics simulation (MuJoCo). The generated
// model loads and its geometry agrees with ours (MuJoCo's distances as an
// oracle of the ssl backend), and the paper's 100-target test holds with
// servos, inertia, gravity and torque limits: no red zone, no MuJoCo
// self-contact, and 99 % of the targets reached within 5 mm; `none` does
// collide.
#include "../cli/cli_test_util.hpp"

#include <sca/collision/backend.hpp>
#include <sca/control/kinematics.hpp>
#include <sca/runner/episode.hpp>
#include <sca/runner/parallel_runner.hpp>
#include <sca/runner/sim_mujoco.hpp>

#include <mujoco/mujoco.h>
#include <yaml-cpp/yaml.h>

#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <limits>
#include <random>
#include <string>
#include <vector>

using namespace sca;

namespace {

const control::RobotDescription& asimo() {
  static const control::RobotDescription robot = control::loadRobot(SCA_SOURCE_DIR "/models/asimo");
  return robot;
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + what.size())) ++n;
  return n;
}

/// The allowed fine pairs of the model (what the MJCF must hold as <pair>s).
std::size_t allowedFinePairs(const collision::CollisionModel& c) {
  std::size_t n = 0;
  for (const auto& [a, b] : c.allowed_pairs) {
    const auto ra = c.fine_range_of_link[static_cast<std::size_t>(a)];
    const auto rb = c.fine_range_of_link[static_cast<std::size_t>(b)];
    n += static_cast<std::size_t>((ra.second - ra.first) * (rb.second - rb.first));
  }
  return n;
}

struct Totals {
  int episodes = 0, targets = 0, reached = 0, red = 0, estop = 0, nan = 0, limits = 0, contact_episodes = 0;
  long contacts = 0, unmatched = 0;
  double min_distance = std::numeric_limits<double>::infinity(), tracking = 0.0, hand_tracking = 0.0,
         penetration = 0.0, distance_diff = 0.0, wall_s = 0.0;
};

Totals runSet(const std::string& controller, const std::string& sim, int n, double tolerance) {
  const auto& robot = asimo();
  // models/asimo/random-100.yaml: random {n: 100, seed: 2007, clearance: 0.05}, 6 s.
  const auto episodes = runner::randomEpisodes(robot, n, 2007, 0.05, 6.0);
  runner::RunConfig config;
  config.controller = controller;
  config.sim = sim;
  config.reach_tolerance = tolerance;
  std::vector<long> indices(episodes.size());
  for (std::size_t i = 0; i < indices.size(); ++i) indices[i] = static_cast<long>(i);
  Totals t;
  const auto t0 = std::chrono::steady_clock::now();
  runner::runEpisodesOrdered(robot, config, episodes, indices, 2, [&](long, const runner::EpisodeResult& r) {
    ++t.episodes;
    t.targets += r.targets_total;
    t.reached += r.targets_reached;
    t.red += r.red_zone_entered ? 1 : 0;
    t.estop += r.emergency_stop ? 1 : 0;
    t.nan += static_cast<int>(r.nan_count);
    t.limits += static_cast<int>(r.joint_limit_violations);
    t.contacts += r.sim_contacts;
    t.contact_episodes += r.sim_contacts > 0 ? 1 : 0;
    t.unmatched += r.sim_distance_unmatched;
    t.min_distance = std::min(t.min_distance, r.min_distance);
    t.tracking = std::max(t.tracking, r.tracking_error_max);
    t.hand_tracking = std::max(t.hand_tracking, r.effector_tracking_max);
    t.penetration = std::max(t.penetration, r.sim_max_penetration);
    t.distance_diff = std::max(t.distance_diff, r.sim_distance_max_diff);
  });
  t.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s/%s, %d episodes: reached %d/%d within %.0f mm, red %d, estop %d, MuJoCo contacts %ld in %d episodes "
              "(deepest %.4f m), min distance %.4f m, tracking max %.4f rad, hand %.4f m, |d_mujoco - d_ssl| <= %.2e "
              "(%ld unmatched), %.1f s\n",
              controller.c_str(), sim.c_str(), t.episodes, t.reached, t.targets, tolerance * 1000.0, t.red, t.estop,
              t.contacts, t.contact_episodes, t.penetration, t.min_distance, t.tracking, t.hand_tracking,
              t.distance_diff, t.unmatched, t.wall_s);
  return t;
}

}  // namespace

TEST(MujocoHandlers, WarningsAndErrorsNeverReachTheCurrentFolder) {
  // MuJoCo's default handlers print and append to MUJOCO_LOG.TXT in the
  // current folder (an error also exits); a simulation installs ours.
  const runner::MujocoSim sim(asimo());
  namespace fs = std::filesystem;
  const fs::path here = fs::current_path();
  const fs::path dir = fs::temp_directory_path() / ("sca-mujoco-cwd-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::current_path(dir);
  mju_warning("a warning from the test");
  std::string error;
  try {
    mju_error("an error from the test");
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  fs::current_path(here);
  EXPECT_TRUE(fs::is_empty(dir)) << "MuJoCo wrote into the current folder";
  fs::remove_all(dir);
  EXPECT_EQ(error, "mujoco: the simulation failed (an internal MuJoCo error)");
}

TEST(MujocoModel, LoadsWithTheFineLayerAsGeomsAndOnePairPerAllowedFinePair) {
  const auto& robot = asimo();
  runner::MujocoSim sim(robot);
  const std::string& xml = sim.mjcf();
  EXPECT_EQ(count(xml, "<geom name="), static_cast<int>(robot.collision.fine.size()));
  EXPECT_EQ(count(xml, "<pair "), static_cast<int>(allowedFinePairs(robot.collision)));
  EXPECT_EQ(count(xml, "<joint name="), robot.kin.nq);
  EXPECT_EQ(count(xml, "<motor "), robot.kin.nq);
  EXPECT_EQ(count(xml, "contype=\"0\" conaffinity=\"0\""), 1);  // the default class: only explicit pairs collide
  // Mass from the fine geoms at 1000 kg/m^3 (the URDF has no <inertial>): an
  // ASIMO-sized body (the real one: 54 kg; overlapping capsules count twice).
  EXPECT_GT(sim.totalMass(), 40.0);
  EXPECT_LT(sim.totalMass(), 120.0);
  // The six virtual base DOFs carry no torque limit; every arm joint keeps the URDF's.
  EXPECT_EQ(sim.notes().size(), 6u);
  for (const char* j : {"base_x", "base_y", "base_yaw", "base_z", "base_pitch", "base_roll"})
    EXPECT_FALSE(std::isfinite(sim.torqueLimit()[robot.kin.qIndex(j)])) << j;
  EXPECT_DOUBLE_EQ(sim.torqueLimit()[robot.kin.qIndex("l_elbow_pitch")], 100.0);
  for (int i = 0; i < robot.kin.nq; ++i) EXPECT_GT(sim.kp()[i], 0.0) << robot.kin.q_names[static_cast<std::size_t>(i)];
  std::printf("MJCF: %zu geoms, %zu pairs, mass %.1f kg, kp shoulder pitch %.0f, elbow %.0f, wrist %.0f\n",
              robot.collision.fine.size(), allowedFinePairs(robot.collision), sim.totalMass(),
              sim.kp()[robot.kin.qIndex("l_shoulder_pitch")], sim.kp()[robot.kin.qIndex("l_elbow_pitch")],
              sim.kp()[robot.kin.qIndex("l_wrist_yaw")]);
}

TEST(UrdfDynamics, InertialsEffortsAndDampingReadBack) {
  // What the MuJoCo model takes from a URDF beyond kinematics.
  const std::string urdf =
      "<robot name=\"r\">\n"
      "  <link name=\"base\"/>\n"
      "  <link name=\"arm\">\n"
      "    <inertial><origin xyz=\"0 0 -0.1\" rpy=\"0 0 0\"/><mass value=\"2.5\"/>\n"
      "      <inertia ixx=\"0.02\" ixy=\"0.001\" ixz=\"0\" iyy=\"0.03\" iyz=\"0\" izz=\"0.01\"/></inertial>\n"
      "  </link>\n"
      "  <link name=\"tip\"/>\n"
      "  <joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/><child link=\"arm\"/><axis xyz=\"0 1 0\"/>\n"
      "    <limit lower=\"-1\" upper=\"1\" effort=\"40\" velocity=\"2\"/><dynamics damping=\"0.5\"/></joint>\n"
      "  <joint name=\"j2\" type=\"revolute\"><parent link=\"arm\"/><child link=\"tip\"/><axis xyz=\"1 0 0\"/>\n"
      "    <limit lower=\"-1\" upper=\"1\" effort=\"0\" velocity=\"2\"/></joint>\n"
      "</robot>\n";
  const control::KinematicModel m = control::parseUrdf(urdf, "dyn.urdf");
  ASSERT_EQ(m.link_inertial.size(), 3u);
  EXPECT_FALSE(m.link_inertial[0].given);
  const control::LinkInertial& arm = m.link_inertial[static_cast<std::size_t>(m.linkIndex("arm"))];
  EXPECT_TRUE(arm.given);
  EXPECT_DOUBLE_EQ(arm.mass, 2.5);
  EXPECT_TRUE(arm.X_LI.translation().isApprox(control::Vec3(0, 0, -0.1)));
  EXPECT_DOUBLE_EQ(arm.I_I(0, 1), 0.001);
  EXPECT_DOUBLE_EQ(arm.I_I(1, 0), 0.001);
  EXPECT_DOUBLE_EQ(arm.I_I(1, 1), 0.03);
  EXPECT_DOUBLE_EQ(m.effort_max[0], 40.0);
  EXPECT_TRUE(std::isinf(m.effort_max[1]));  // effort="0": not given
  EXPECT_DOUBLE_EQ(m.damping[0], 0.5);
  EXPECT_DOUBLE_EQ(m.damping[1], 0.0);
  // A negative mass is rejected with the file and line.
  std::string bad = urdf;
  bad.replace(bad.find("2.5"), 3, "-1.0");
  try {
    control::parseUrdf(bad, "dyn.urdf");
    ADD_FAILURE() << "negative mass accepted";
  } catch (const control::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("dyn.urdf:3: link 'arm': inertial mass is negative"), std::string::npos)
        << e.what();
  }
}

TEST(MujocoModel, UsesTheUrdfInertialWhereGiven) {
  // A link with an <inertial> takes its mass from it, not from its geoms.
  control::RobotDescription robot = asimo();
  const runner::MujocoSim plain(robot);
  const auto forearm = static_cast<std::size_t>(robot.kin.linkIndex("l_forearm"));
  control::LinkInertial& li = robot.kin.link_inertial[forearm];
  li.given = true;
  li.mass = 10.0;
  li.X_LI.translation() = control::Vec3(0, 0, -0.1);
  li.X_LI.linear() = Eigen::AngleAxisd(0.3, control::Vec3::UnitX()).toRotationMatrix();  // a rotated inertial frame
  li.I_I = control::Vec3(0.05, 0.04, 0.02).asDiagonal();
  const runner::MujocoSim heavy(robot);
  EXPECT_EQ(count(heavy.mjcf(), "<inertial "), 1);
  // The forearm's geoms at 1000 kg/m^3 weigh ~2 kg: the total grows by 10 kg minus that.
  const double grown = heavy.totalMass() - plain.totalMass();
  EXPECT_GT(grown, 7.0);
  EXPECT_LT(grown, 9.5);
}

TEST(MujocoModel, RestPostureHoldsStillUnderGravity) {
  // The servos hold the rest posture against gravity: after 1 s nothing has moved.
  const auto& robot = asimo();
  runner::MujocoSim sim(robot);
  sim.reset(robot.q_rest);
  control::VecX q(robot.kin.nq), qvel(robot.kin.nq), zero = control::VecX::Zero(robot.kin.nq);
  for (int k = 0; k < 200; ++k) sim.advance(zero, 0.005, nullptr, q, qvel);
  EXPECT_LT((q - robot.q_rest).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT(qvel.cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_EQ(sim.stats().contacts, 0);
  EXPECT_EQ(sim.stats().warnings, 0);
}

TEST(MujocoOracle, GeomPairDistancesAgreeWithTheSslBackend) {
  // Postures: rest, and random arm, waist and head configurations within the
  // limits (many in contact). MuJoCo reports a pair below the margin (0.1 m)
  // with contact.dist; ssl with a warning zone covering everything gives
  // every fine pair. Each pair one side sees below margin - 1 mm must be
  // seen by the other, and the distances agree within 1e-9 m (both are exact
  // segment-segment geometry in double precision; measured ~1e-15).
  const auto& robot = asimo();
  const auto& kin = robot.kin;
  runner::MujocoSim sim(robot);
  const double margin = sim.options().contact_margin, tol = 1e-9;
  auto backend = collision::makeBackend("ssl", robot.collision);
  control::KinematicData data(kin);
  collision::ProximityReport report;
  const collision::QueryOptions all{10.0, 10.0};
  std::mt19937_64 rng(10);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<runner::SimPairDistance> mj;
  const std::size_t nf = robot.collision.fine.size();
  long compared = 0, negative = 0;
  double worst = 0.0;
  for (int sample = 0; sample < 300; ++sample) {
    control::VecX q = robot.q_rest;
    if (sample > 0)
      for (int i = 0; i < kin.nq; ++i) {
        if (std::find(robot.upper_body_q.begin(), robot.upper_body_q.end(), i) == robot.upper_body_q.end()) continue;
        q[i] = kin.q_lower[i] + (kin.q_upper[i] - kin.q_lower[i]) * u(rng);
      }
    sim.pairDistances(q, mj);
    control::forwardKinematics(kin, q, data);
    backend->update(data.X_WL);
    backend->query(all, report);
    std::vector<double> ours(nf * nf, std::numeric_limits<double>::infinity());
    for (const auto& e : report.entries)
      if (e.layer == collision::Layer::Fine)
        ours[static_cast<std::size_t>(e.prim_a) * nf + static_cast<std::size_t>(e.prim_b)] = e.distance;
    for (const auto& p : mj) {
      const double d_ours = ours[static_cast<std::size_t>(p.prim_a) * nf + static_cast<std::size_t>(p.prim_b)];
      ASSERT_TRUE(std::isfinite(d_ours)) << "pair " << p.prim_a << "-" << p.prim_b << " missing from our report";
      if (d_ours < margin - 1e-3) {
        ASSERT_TRUE(std::isfinite(p.distance)) << "MuJoCo misses pair " << p.prim_a << "-" << p.prim_b << " at "
                                               << d_ours << " m, sample " << sample;
      }
      if (!std::isfinite(p.distance)) continue;
      EXPECT_NEAR(p.distance, d_ours, tol) << "pair " << p.prim_a << "-" << p.prim_b << ", sample " << sample;
      worst = std::max(worst, std::abs(p.distance - d_ours));
      ++compared;
      negative += p.distance < 0.0 ? 1 : 0;
    }
  }
  EXPECT_GT(compared, 1000);
  EXPECT_GT(negative, 50);  // penetration depths agree too
  std::printf("oracle: %ld pair distances below %.2f m compared (%ld penetrating), max |d_mujoco - d_ssl| = %.2e m\n",
              compared, margin, negative, worst);
}

// The test: the 100-target set on ASIMO with the paper's controller in
// MuJoCo: no red zone, no MuJoCo self-contact (and no other safety failure).
TEST(MujocoRandom100, PaperControllerNoRedZoneNoContact) {
  const Totals t = runSet("nullspace-task-interval", "mujoco", 100, 0.005);
  ASSERT_EQ(t.episodes, 100);
  EXPECT_EQ(t.red, 0);
  EXPECT_EQ(t.contacts, 0);
  EXPECT_EQ(t.estop, 0);
  EXPECT_EQ(t.nan, 0);
  EXPECT_EQ(t.limits, 0);
  EXPECT_GT(t.min_distance, control::ControllerParams{}.red_zone);
  EXPECT_EQ(t.unmatched, 0);
  EXPECT_LT(t.distance_diff, 1e-9);
  EXPECT_LT(t.hand_tracking, 0.01);  // servo lag of the hands, at most 1 cm
}

// The reach floor: 99 % of the targets within 5 mm in MuJoCo (servo
// tracking included). Measured: 199/200 in MuJoCo, 199/200 in the kinematic
// loop on the same set (scripts/dynamics-table.sh).
TEST(MujocoRandom100, PaperControllerReaches99PercentWithin5mm) {
  const Totals t = runSet("nullspace-task-interval", "mujoco", 100, 0.005);
  ASSERT_EQ(t.episodes, 100);
  EXPECT_GE(t.reached, (99 * t.targets + 99) / 100) << "floor: 99% of the targets within 5 mm in MuJoCo";
}

TEST(MujocoRandom100, NoneMakesMujocoReportSelfContacts) {
  const Totals t = runSet("none", "mujoco", 100, 0.005);
  ASSERT_EQ(t.episodes, 100);
  EXPECT_GT(t.contact_episodes, 0);
  EXPECT_GT(t.contacts, 0);
  EXPECT_GT(t.penetration, 0.0);
  EXPECT_GT(t.red, 0);
  EXPECT_EQ(t.unmatched, 0);
  EXPECT_LT(t.distance_diff, 1e-9);
}

TEST(MujocoRandom10, SameOutcomeAsKinematicAndDeterministic) {
  // The faster check: ten targets, kinematic and MuJoCo, and MuJoCo twice.
  const Totals k = runSet("nullspace-task-interval", "kinematic", 10, 0.005);
  const Totals m = runSet("nullspace-task-interval", "mujoco", 10, 0.005);
  const Totals m2 = runSet("nullspace-task-interval", "mujoco", 10, 0.005);
  EXPECT_EQ(m.red, 0);
  EXPECT_EQ(m.contacts, 0);
  EXPECT_GE(m.reached, k.reached - 1);
  EXPECT_GT(m.tracking, 0.0);  // the servos lag: not the kinematic loop in disguise
  EXPECT_EQ(k.tracking, 0.0);
  EXPECT_EQ(m.reached, m2.reached);
  EXPECT_EQ(m.min_distance, m2.min_distance);
  EXPECT_EQ(m.tracking, m2.tracking);
}

TEST(MujocoCli, BatchWritesTheSummaryWithSimulationKeys) {
  sca::testing::Scratch s;
  const std::string file = SCA_SOURCE_DIR "/models/asimo/random-100.yaml";
  // --shard 0/50: two episodes only, to keep the suite fast.
  const sca::testing::Result r =
      s.sca({"batch", file, "--sim", "mujoco", "--shard", "0/50", "--quiet", "--out", (s / "b").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const YAML::Node sum = YAML::LoadFile((s / "b/summary.json").string());
  EXPECT_EQ(sum["sim"].as<std::string>(), "mujoco");
  EXPECT_EQ(sum["episodes"].as<long>(), 2);
  EXPECT_EQ(sum["sim_contacts"].as<long>(), 0);
  EXPECT_GT(sum["tracking_error_max"].as<double>(), 0.0);
  EXPECT_LT(sum["sim_distance_max_diff_m"].as<double>(), 1e-9);
  for (const char* key : {"red_zone_violations", "targets_reached", "min_distance_m", "tracking_error_rms",
                          "effector_tracking_max_m", "sim_max_penetration_m", "sim_contact_episodes"})
    EXPECT_TRUE(sum[key].IsDefined()) << key;
  const auto rows = sca::testing::readText(s / "b/episodes.csv");
  EXPECT_NE(rows.find("sim_contacts"), std::string::npos);
  // `sca run` takes --sim too.
  const sca::testing::Result one =
      s.sca({"run", file, "--episode", "1", "--sim", "mujoco", "--out", (s / "r").string()});
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_EQ(YAML::LoadFile((s / "r/summary.json").string())["sim"].as<std::string>(), "mujoco");
  // The same run kinematic: "sim": "kinematic" and no simulation keys.
  const sca::testing::Result k = s.sca({"batch", file, "--shard", "0/50", "--quiet", "--out", (s / "k").string()});
  ASSERT_EQ(k.code, 0) << k.err;
  const YAML::Node ks = YAML::LoadFile((s / "k/summary.json").string());
  EXPECT_EQ(ks["sim"].as<std::string>(), "kinematic");
  EXPECT_FALSE(ks["sim_contacts"].IsDefined());
}
