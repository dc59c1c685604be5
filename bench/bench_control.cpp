// Control-step timings: one full step (forward kinematics, distance query,
// Jacobians at the closest points inside the controller, controller) per
// controller and backend on ASIMO; batch throughput of the 100-target set;
// the control step against the number of DOF on synthetic trees (21..60).
//   build-*/bench/bench_control --benchmark_min_time=0.2
#include <benchmark/benchmark.h>
#include <sca/loop/loop.hpp>
#include <sca/collision/backend.hpp>
#include <sca/control/controller.hpp>
#include <sca/control/kinematics.hpp>
#include <sca/control/posture_search.hpp>
#include <sca/control/robot.hpp>
#include <sca/runner/episode.hpp>
#include <sca/runner/obstacle_file.hpp>
#include <sca/runner/target_file.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "bench_common.hpp"

namespace sca::bench {
namespace {

const char* const kBackends[] = {"ssl", "fcl"};

/// A closed control loop on `robot`: every 400 steps (2 s) new targets from
/// the paper's random test, so postures, zones and fine passes are those of
/// a real run. Each benchmark iteration is one full control step.
void controlLoop(benchmark::State& state, const control::RobotDescription& robot, const std::string& controller_name,
                 const std::string& backend_name, bool shaped = false) {
  loop::LoopConfig config;
  config.controller = controller_name;
  config.backend = backend_name;
  config.params.command_shaping = shaped ? 1.0 : 0.0;
  loop::Loop loop(robot, config);
  const auto episodes = runner::randomEpisodes(robot, 16, 2007, config.params.yellow_zone, 2.0);
  long k = 0;
  std::size_t episode = 0;
  auto step = [&] {
    if (k % 400 == 0)
      for (const auto& t : episodes[episode++ % episodes.size()].targets) loop.setTarget(t.effector, t.x_W);
    ++k;
    loop.step();
  };
  for (int w = 0; w < 50; ++w) step();  // warm-up: first-touch allocations
  for (auto _ : state) {
    step();
    benchmark::DoNotOptimize(loop.qdot().data());
  }
  state.SetLabel(controller_name + "/" + backend_name + (shaped ? "/shaped" : ""));
  state.counters["dof"] = robot.kin.nq;
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

/// The 100-target set through runner::EpisodeRunner on one thread: control
/// steps per second per core (the batch command runs one runner per core).
void BM_BatchThroughput(benchmark::State& state) {
  static const runner::TargetFile file = runner::readTargetFile(sourceDir() + "/models/asimo/random-100.yaml");
  runner::RunConfig config = file.config;
  config.backend = kBackends[state.range(0)];
  runner::EpisodeRunner run(file.robot, config);
  long steps = 0;
  std::size_t e = 0;
  for (auto _ : state) {
    const runner::EpisodeResult r = run.run(file.episodes[e++ % file.episodes.size()]);
    steps += r.steps;
  }
  state.SetLabel(config.backend);
  state.counters["episodes"] = static_cast<double>(file.episodes.size());
  state.counters["steps_per_s_per_core"] = benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BatchThroughput)->DenseRange(0, 1)->Unit(benchmark::kMillisecond)->UseRealTime();

/// One control step's share of a posture search (search_iterations IK
/// iterations with the self-distance check), on ASIMO: the extra cost of a
/// step while a stalled arm is being reconfigured. Targets from the paper's
/// random test; a search that ends is started again on the next target.
void BM_PostureSearchStep(benchmark::State& state) {
  const control::RobotDescription& robot = asimo();
  const control::ControllerParams params;
  control::PostureSearch search(robot, params);
  loop::BackendPostureCheck check("ssl", robot.collision, loop::LoopConfig{}.queryOptions());
  const auto episodes = runner::randomEpisodes(robot, 16, 2007, params.yellow_zone, 2.0);
  std::size_t n = 0;
  const auto iterations = static_cast<int>(state.range(0));
  for (auto _ : state) {
    if (search.state() != control::PostureSearch::State::Running) {
      const auto& t = episodes[n % episodes.size()].targets[n % 2];
      search.start(t.effector, robot.q_rest, t.x_W);
      ++n;
    }
    benchmark::DoNotOptimize(search.iterate(iterations, &check, params.yellow_zone));
  }
  state.counters["searches"] = static_cast<double>(n);
}
BENCHMARK(BM_PostureSearchStep)->Arg(6)->Arg(12)->Arg(24)->Unit(benchmark::kMicrosecond);

// ---- synthetic trees for the DOF sweep ----

/// A humanoid-like tree with `dof` revolute joints: a pelvis, a torso with a
/// head, two arms and two legs; the DOF are spread over the four limbs (and
/// the waist), every link carries one capsule (coarse and fine). Written as a
/// model folder (URDF, sidecar, robot.yaml) and loaded like a real robot.
std::string syntheticTree(int dof) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("sca-bench-tree-" + std::to_string(dof));
  fs::create_directories(dir);
  std::ostringstream urdf, side, exclude;
  urdf << "<?xml version=\"1.0\"?>\n<robot name=\"tree" << dof << "\">\n  <link name=\"pelvis\"/>\n";
  side << "links:\n  pelvis:\n    coarse: {type: capsule, p0: [0, -0.05, 0], p1: [0, 0.05, 0], radius: 0.1}\n";
  int joints = 0;
  auto link = [&](const std::string& name, const std::string& parent, const std::string& xyz, const char* axis,
                  double len, double radius) {
    urdf << "  <link name=\"" << name << "\"/>\n  <joint name=\"" << name << "_j\" type=\"revolute\">\n"
         << "    <parent link=\"" << parent << "\"/><child link=\"" << name << "\"/>\n"
         << "    <origin xyz=\"" << xyz << "\"/><axis xyz=\"" << axis << "\"/>\n"
         << "    <limit lower=\"-0.6\" upper=\"0.6\" effort=\"10\" velocity=\"3\"/>\n  </joint>\n";
    side << "  " << name << ":\n    coarse: {type: capsule, p0: [0, 0, -0.01], p1: [0, 0, " << -len
         << "], radius: " << radius << "}\n";
    ++joints;
  };
  link("torso", "pelvis", "0 0 0.2", "0 0 1", -0.3, 0.14);  // torso points up
  const int limbs = dof - 1, per = limbs / 4, extra = limbs % 4;
  const char* axes[] = {"0 1 0", "1 0 0", "0 0 1"};
  const char* names[] = {"l_arm", "r_arm", "l_leg", "r_leg"};
  for (int l = 0; l < 4; ++l) {
    const int n = per + (l < extra ? 1 : 0);
    const bool arm = l < 2;
    const double y = (l % 2 == 0 ? 1 : -1) * (arm ? 0.27 : 0.12);
    const double seg = (arm ? 0.5 : 0.7) / n;
    std::string parent = arm ? "torso" : "pelvis";
    for (int i = 0; i < n; ++i) {
      const std::string name = std::string(names[l]) + std::to_string(i);
      std::ostringstream xyz;
      if (i == 0) xyz << "0 " << y << " " << (arm ? 0.3 : -0.12);
      else xyz << "0 0 " << -seg;
      link(name, parent, xyz.str(), axes[i % 3], seg, std::min(arm ? 0.04 : 0.06, 0.3 * seg));
      // links two apart in one limb overlap at short segment lengths: excluded, as an SRDF would
      if (i >= 2) exclude << "  - [" << names[l] << i - 2 << ", " << name << "]\n";
      parent = name;
    }
  }
  urdf << "</robot>\n";
  side << "exclude_pairs:\n" << exclude.str();
  std::ofstream(dir / "tree.urdf") << urdf.str();
  std::ofstream(dir / "tree.collision.yaml") << side.str();
  std::ofstream(dir / "robot.yaml") << "name: tree" << dof << "\nurdf: tree.urdf\ncollision: tree.collision.yaml\n"
                                    << "effectors: [l_arm" << per + (0 < extra) - 1 << ", r_arm" << per + (1 < extra) - 1
                                    << "]\n";
  (void)joints;
  return dir.string();
}

const control::RobotDescription& tree(int dof) {
  static std::map<int, control::RobotDescription> cache;
  auto it = cache.find(dof);
  if (it == cache.end()) it = cache.emplace(dof, control::loadRobot(syntheticTree(dof))).first;
  return it->second;
}

/// The control step among `range(0)` moving obstacles (the generated set of
/// obstacle_file.hpp: spheres and capsules crossing in front of the robot at
/// up to 0.5 m/s), every 400 steps a new random target and a new crossing.
/// Label: the environment backend.
void controlLoopObstacles(benchmark::State& state, const std::string& environment_backend) {
  const control::RobotDescription& robot = asimo();
  loop::LoopConfig config;
  config.environment_backend = environment_backend;
  loop::Loop loop(robot, config);
  const auto episodes = runner::randomEpisodes(robot, 16, 2007, config.params.yellow_zone, 2.0);
  runner::RandomObstacleSpec spec;
  spec.enabled = true;
  spec.n_per_episode = static_cast<int>(state.range(0));
  spec.kind = "mixed";
  spec.speed_max = 0.5;
  loop.setObstacles(runner::randomObstacles(robot, spec, 0, 2.0));
  long k = 0;
  std::size_t episode = 0;
  auto step = [&] {
    if (k % 400 == 0) {
      loop.reset(robot.q_rest);
      for (const auto& t : episodes[episode++ % episodes.size()].targets) loop.setTarget(t.effector, t.x_W);
    }
    ++k;
    loop.step();
  };
  for (int w = 0; w < 50; ++w) step();
  double pairs = 0, entries = 0, calls = 0;
  for (auto _ : state) {
    step();
    benchmark::DoNotOptimize(loop.qdot().data());
    pairs += static_cast<double>(loop.environmentReport().primitive_pairs_checked);
    entries += static_cast<double>(loop.environmentReport().entries.size());
    ++calls;
  }
  state.counters["pairs"] = pairs / calls;
  state.counters["entries"] = entries / calls;
  state.SetLabel("nullspace-task-interval/ssl/env " + environment_backend);
  state.counters["obstacles"] = static_cast<double>(state.range(0));
}

void BM_ControlStepDof(benchmark::State& state) {
  controlLoop(state, tree(static_cast<int>(state.range(0))), "nullspace-task-interval", "ssl");
}
BENCHMARK(BM_ControlStepDof)->Arg(21)->Arg(30)->Arg(40)->Arg(50)->Arg(60)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace sca::bench

int main(int argc, char** argv) {
  for (const auto& c : sca::control::controllerNames())
    for (const char* b : sca::bench::kBackends)
      benchmark::RegisterBenchmark(("BM_ControlStep_Asimo/" + c + "/" + b).c_str(),
                                   [c, b](benchmark::State& s) { sca::bench::controlLoop(s, sca::bench::asimo(), c, b); })
          ->Unit(benchmark::kMicrosecond);
  // The same loop with the jerk-limited output stage (command_shaping=1).
  benchmark::RegisterBenchmark("BM_ControlStep_Asimo_Shaped/nullspace-task-interval/ssl", [](benchmark::State& s) {
    sca::bench::controlLoop(s, sca::bench::asimo(), "nullspace-task-interval", "ssl", true);
  })->Unit(benchmark::kMicrosecond);
  for (const auto& e : sca::collision::environmentBackendNames())
    benchmark::RegisterBenchmark(("BM_ControlStep_Obstacles/" + e).c_str(),
                                 [e](benchmark::State& s) { sca::bench::controlLoopObstacles(s, e); })
        ->Arg(0)->Arg(10)->Arg(100)->Unit(benchmark::kMicrosecond);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
