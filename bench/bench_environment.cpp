// The robot against its environment: the "ssl" hierarchy, FCL's broadphase
// ("fcl") and the oracle ("brute") on the bundled ASIMO against a table top of
// N spheres (radius 1.5 cm) under the hands, in postures near rest (every joint
// within +-0.4 rad), timing update() + query(); and 100 moving spheres and
// capsules within 30 cm of the body, alone (/0) and beside a static table of
// 10,000 (/10000): moveObstacle for all 100, then update() + query(), the
// refit every step.
//   build/bench/bench_environment --benchmark_min_time=0.2
// The exponent of the cost against N: `sca bench --robot models/asimo --obstacles 10000`.
#include <benchmark/benchmark.h>
#include <sca/collision/environment.hpp>
#include <sca/runner/obstacle_scenes.hpp>

#include <random>
#include <string>

#include "bench_common.hpp"

namespace sca::collision {
namespace {

constexpr int kPostures = 256;

void envQuery(benchmark::State& state, const char* backend) {
  const auto& robot = bench::asimo();
  const int n = static_cast<int>(state.range(0));
  auto env = makeEnvironmentBackend(backend, robot.collision);
  env->setObstacles(runner::tableTop(robot, n, 0.015));
  const auto postures = runner::nearRestPostures(robot, kPostures, 0.4, 1);
  EnvironmentReport report;
  const EnvironmentQueryOptions options;
  std::size_t i = 0;
  long entries = 0, pairs = 0;
  for (auto _ : state) {
    env->update(postures[i++ % kPostures]);
    env->query(options, report);
    entries += static_cast<long>(report.entries.size());
    pairs += report.primitive_pairs_checked;
    benchmark::DoNotOptimize(report.min.distance);
  }
  state.counters["entries"] = benchmark::Counter(static_cast<double>(entries), benchmark::Counter::kAvgIterations);
  state.counters["pairs"] = benchmark::Counter(static_cast<double>(pairs), benchmark::Counter::kAvgIterations);
}

void envMoving(benchmark::State& state, const char* backend) {
  const auto& robot = bench::asimo();
  auto env = makeEnvironmentBackend(backend, robot.collision);
  std::mt19937_64 rng(3);
  auto obs = runner::tableTop(robot, static_cast<int>(state.range(0)), 0.015, 0);
  const std::size_t first = obs.size();
  const auto balls = runner::randomObstacles(robot, 50, false, 1, 2, 0.3, rng);
  const auto arms = runner::randomObstacles(robot, 50, true, 3, 2, 0.3, rng);
  obs.insert(obs.end(), balls.begin(), balls.end());
  obs.insert(obs.end(), arms.begin(), arms.end());
  env->setObstacles(obs);
  std::vector<Vec3> v;
  for (int k = 0; k < 100; ++k)
    v.emplace_back(runner::uniformIn(rng, -0.5, 0.5), runner::uniformIn(rng, -0.5, 0.5), runner::uniformIn(rng, -0.5, 0.5));
  const auto postures = runner::nearRestPostures(robot, kPostures, 0.4, 1);
  EnvironmentReport report;
  const EnvironmentQueryOptions options;
  std::size_t i = 0;
  for (auto _ : state) {
    // 0.5 m/s at 200 Hz, back and forth over 256 steps
    const double t = 0.005 * static_cast<double>(i % kPostures < kPostures / 2 ? i % kPostures : kPostures - i % kPostures);
    for (int k = 0; k < 100; ++k) {
      const Obstacle& o = obs[first + static_cast<std::size_t>(k)];
      env->moveObstacle(static_cast<int>(first) + k, o.p0_W + t * v[static_cast<std::size_t>(k)],
                        o.p1_W + t * v[static_cast<std::size_t>(k)]);
    }
    env->update(postures[i++ % kPostures]);
    env->query(options, report);
    benchmark::DoNotOptimize(report.min.distance);
  }
}

void counts(benchmark::internal::Benchmark* b, long max_n) {
  for (long n : {100L, 300L, 1000L, 3000L, 10000L, 30000L, 100000L})
    if (n <= max_n) b->Arg(n);
  b->Unit(benchmark::kMicrosecond);
}

BENCHMARK_CAPTURE(envQuery, ssl, "ssl")->Apply([](auto* b) { counts(b, 100000); });
BENCHMARK_CAPTURE(envQuery, fcl, "fcl")->Apply([](auto* b) { counts(b, 100000); });
BENCHMARK_CAPTURE(envQuery, brute, "brute")->Apply([](auto* b) { counts(b, 10000); });
BENCHMARK_CAPTURE(envMoving, ssl, "ssl")->Arg(0)->Arg(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(envMoving, fcl, "fcl")->Arg(0)->Arg(10000)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace sca::collision

BENCHMARK_MAIN();
