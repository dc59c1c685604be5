// Distance query timings: ssl vs fcl per primitive pair, per whole-robot query
// (coarse + fine), and how each backend grows with the number of capsules.
//   build-*/bench/bench_collision --benchmark_min_time=0.2
#include <benchmark/benchmark.h>
#include <sca/collision/backend.hpp>
#include <sca/collision/capsule_batch.hpp>
#include <sca/collision/segment_distance.hpp>

#include <fcl/geometry/shape/capsule.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <filesystem>
#include <cstdio>
#include <memory>
#include <random>

#include "bench_common.hpp"
#include "synthetic_humanoid.hpp"

namespace sca::collision {
namespace {


constexpr int kPairs = 1024;

struct Cap {
  Vec3 p0, p1;
  double r;
};

enum class Kind { CapsuleCapsule, SphereCapsule, SphereSphere };

/// Random humanoid-scale capsule pairs (segments 5-30 cm, radius 3-10 cm,
/// centres within 40 cm); `kind` makes the first one / both spheres.
std::vector<std::pair<Cap, Cap>> randomPairs(Kind kind, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1), len(0.05, 0.3), rad(0.03, 0.1);
  auto cap = [&](bool sphere) {
    const Vec3 c(0.2 * u(rng), 0.2 * u(rng), 0.2 * u(rng));
    const Vec3 d = Vec3(u(rng), u(rng), u(rng)).normalized() * (sphere ? 0.0 : len(rng));
    return Cap{c - 0.5 * d, c + 0.5 * d, rad(rng)};
  };
  std::vector<std::pair<Cap, Cap>> v;
  for (int i = 0; i < kPairs; ++i) {
    const Cap a = cap(kind != Kind::CapsuleCapsule);
    v.emplace_back(a, cap(kind == Kind::SphereSphere));
  }
  return v;
}

void sslPair(benchmark::State& state, Kind sphere) {
  const auto pairs = randomPairs(sphere, 1);
  std::size_t i = 0;
  Vec3 pa, pb, n;
  for (auto _ : state) {
    const auto& [a, b] = pairs[i++ & (kPairs - 1)];
    benchmark::DoNotOptimize(capsuleDistance(a.p0, a.p1, a.r, b.p0, b.p1, b.r, pa, pb, n));
    benchmark::DoNotOptimize(pa);
    benchmark::DoNotOptimize(pb);
  }
}

/// The same pairs in the backend's posed form (direction, squared length and
/// its reciprocal computed once per primitive in update()).
void sslPairPosed(benchmark::State& state, Kind kind) {
  const auto pairs = randomPairs(kind, 1);
  std::vector<std::pair<Segment, Segment>> segs;
  for (const auto& [a, b] : pairs) segs.emplace_back(makeSegment(a.p0, a.p1), makeSegment(b.p0, b.p1));
  std::size_t i = 0;
  Vec3 pa, pb, n;
  for (auto _ : state) {
    const std::size_t k = i++ & (kPairs - 1);
    benchmark::DoNotOptimize(capsuleDistance(segs[k].first, pairs[k].first.r, segs[k].second, pairs[k].second.r, pa, pb, n));
    benchmark::DoNotOptimize(pa);
    benchmark::DoNotOptimize(pb);
  }
}

/// The same pairs through capsuleBatch (the backend's exact pass), all 1024
/// per iteration at one SIMD level: time per iteration / 1024 = per pair.
void sslPairBatch(benchmark::State& state, Kind kind) {
  const auto level = static_cast<SimdLevel>(state.range(0));
  if (!simdLevelAvailable(level)) {
    state.SkipWithError("SIMD level not available on this processor");
    return;
  }
  const auto pairs = randomPairs(kind, 1);
  std::vector<Segment> segs;
  std::vector<double> radius;
  std::vector<std::int32_t> ia, ib;
  for (const auto& [a, b] : pairs) {
    ia.push_back(static_cast<std::int32_t>(segs.size()));
    segs.push_back(makeSegment(a.p0, a.p1));
    radius.push_back(a.r);
    ib.push_back(static_cast<std::int32_t>(segs.size()));
    segs.push_back(makeSegment(b.p0, b.p1));
    radius.push_back(b.r);
  }
  CapsuleBatchBuffer out(kPairs);
  const auto* seg = reinterpret_cast<const double*>(segs.data());
  for (auto _ : state) {
    capsuleBatch(level, seg, radius.data(), ia.data(), ib.data(), kPairs, out.out());
    benchmark::DoNotOptimize(out.out().dist[kPairs - 1]);
    benchmark::ClobberMemory();
  }
  state.SetLabel(simdLevelName(level));
  state.counters["ns_per_pair"] = benchmark::Counter(static_cast<double>(kPairs) * static_cast<double>(state.iterations()),
                                                     benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

std::unique_ptr<fcl::CollisionObjectd> fclCapsule(const Cap& c) {
  const Vec3 d = c.p1 - c.p0;
  const double len = d.norm();
  fcl::Transform3d X = fcl::Transform3d::Identity();
  X.translation() = 0.5 * (c.p0 + c.p1);
  if (len > 0) X.linear() = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), d / len).toRotationMatrix();
  return std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Capsuled>(c.r, len), X);
}

void fclPair(benchmark::State& state, Kind sphere) {
  const auto pairs = randomPairs(sphere, 1);
  std::vector<std::pair<std::unique_ptr<fcl::CollisionObjectd>, std::unique_ptr<fcl::CollisionObjectd>>> objs;
  for (const auto& [a, b] : pairs) objs.emplace_back(fclCapsule(a), fclCapsule(b));
  fcl::DistanceRequestd req;
  req.enable_nearest_points = true;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& [a, b] = objs[i++ & (kPairs - 1)];
    fcl::DistanceResultd res;
    fcl::distance(a.get(), b.get(), req, res);
    benchmark::DoNotOptimize(res.min_distance);
    benchmark::DoNotOptimize(res.nearest_points);
  }
}

void BM_CapsuleCapsule_ssl(benchmark::State& s) { sslPair(s, Kind::CapsuleCapsule); }
void BM_CapsuleCapsule_fcl(benchmark::State& s) { fclPair(s, Kind::CapsuleCapsule); }
void BM_SphereCapsule_ssl(benchmark::State& s) { sslPair(s, Kind::SphereCapsule); }
void BM_SphereCapsule_fcl(benchmark::State& s) { fclPair(s, Kind::SphereCapsule); }
void BM_SphereSphere_ssl(benchmark::State& s) { sslPair(s, Kind::SphereSphere); }
void BM_CapsuleCapsule_sslPosed(benchmark::State& s) { sslPairPosed(s, Kind::CapsuleCapsule); }
void BM_SphereCapsule_sslPosed(benchmark::State& s) { sslPairPosed(s, Kind::SphereCapsule); }
void BM_SphereSphere_sslPosed(benchmark::State& s) { sslPairPosed(s, Kind::SphereSphere); }
BENCHMARK(BM_CapsuleCapsule_sslPosed);
void BM_CapsuleCapsule_sslBatch(benchmark::State& s) { sslPairBatch(s, Kind::CapsuleCapsule); }
void BM_SphereCapsule_sslBatch(benchmark::State& s) { sslPairBatch(s, Kind::SphereCapsule); }
void BM_SphereSphere_sslBatch(benchmark::State& s) { sslPairBatch(s, Kind::SphereSphere); }
BENCHMARK(BM_CapsuleCapsule_sslBatch)->DenseRange(0, 2);
BENCHMARK(BM_SphereCapsule_sslBatch)->DenseRange(0, 2);
BENCHMARK(BM_SphereSphere_sslBatch)->DenseRange(0, 2);
BENCHMARK(BM_SphereCapsule_sslPosed);
BENCHMARK(BM_SphereSphere_sslPosed);
void BM_SphereSphere_fcl(benchmark::State& s) { fclPair(s, Kind::SphereSphere); }
BENCHMARK(BM_CapsuleCapsule_ssl);
BENCHMARK(BM_CapsuleCapsule_fcl);
BENCHMARK(BM_SphereCapsule_ssl);
BENCHMARK(BM_SphereCapsule_fcl);
BENCHMARK(BM_SphereSphere_ssl);
BENCHMARK(BM_SphereSphere_fcl);

const char* const kBackends[] = {"ssl", "fcl-broadphase", "fcl-allpairs"};

/// update() + query() of one backend over 64 precomputed random configurations.
void wholeQuery(benchmark::State& state, const CollisionModel& model, const test::SyntheticRobot* posture = nullptr) {
  auto backend = makeBackend(kBackends[state.range(0)], model);
  std::mt19937 rng(11);
  std::vector<std::vector<Pose>> configs;
  for (int i = 0; i < 64; ++i)
    configs.push_back(posture ? test::humanoidPoses(*posture, rng) : test::randomLinkPoses(model.numLinks(), rng));
  ProximityReport report;
  const QueryOptions opt;
  std::size_t i = 0;
  double entries = 0, fine = 0;
  for (auto _ : state) {
    backend->update(configs[i++ & 63]);
    backend->query(opt, report);
    entries += static_cast<double>(report.entries.size());
    fine += report.fine_pairs_checked;
    benchmark::DoNotOptimize(report.min.distance);
  }
  state.SetLabel(backend->name());
  state.counters["pairs"] = static_cast<double>(model.allowed_pairs.size());
  state.counters["entries"] = benchmark::Counter(entries, benchmark::Counter::kAvgIterations);
  state.counters["fine_checked"] = benchmark::Counter(fine, benchmark::Counter::kAvgIterations);
}

void BM_WholeQuery_Synthetic(benchmark::State& state) {
  static const CollisionModel model = [] {
    auto rb = test::syntheticHumanoid();
    finalizeModel(rb.model, rb.parent, {});
    return rb.model;
  }();
  wholeQuery(state, model);
}
BENCHMARK(BM_WholeQuery_Synthetic)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

/// The synthetic humanoid in plausible postures (forward kinematics with random joints).
void BM_WholeQuery_SyntheticPosture(benchmark::State& state) {
  static const test::SyntheticRobot rb = [] {
    auto r = test::syntheticHumanoid();
    finalizeModel(r.model, r.parent, {});
    return r;
  }();
  wholeQuery(state, rb.model, &rb);
}
BENCHMARK(BM_WholeQuery_SyntheticPosture)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

/// update() + query() on a robot model over 256 random in-limit postures
/// (forward kinematics done up front), as a control loop sees them.
void robotQuery(benchmark::State& state, const control::RobotDescription& robot,
                std::unique_ptr<DistanceBackend> backend) {
  const auto configs = bench::randomLinkPoses(robot, 256, 7);
  ProximityReport report;
  const QueryOptions opt;
  std::size_t i = 0;
  double entries = 0, coarse = 0, fine = 0;
  for (auto _ : state) {
    backend->update(configs[i++ & 255]);
    backend->query(opt, report);
    entries += static_cast<double>(report.entries.size());
    coarse += report.coarse_pairs_checked;
    fine += report.fine_pairs_checked;
    benchmark::DoNotOptimize(report.min.distance);
  }
  state.SetLabel(backend->name());
  state.counters["pairs"] = static_cast<double>(robot.collision.allowed_pairs.size());
  state.counters["entries"] = benchmark::Counter(entries, benchmark::Counter::kAvgIterations);
  state.counters["coarse_checked"] = benchmark::Counter(coarse, benchmark::Counter::kAvgIterations);
  state.counters["fine_checked"] = benchmark::Counter(fine, benchmark::Counter::kAvgIterations);
}

void BM_WholeQuery_Asimo(benchmark::State& state) {
  robotQuery(state, bench::asimo(), makeBackend(kBackends[state.range(0)], bench::asimo().collision));
}
BENCHMARK(BM_WholeQuery_Asimo)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

/// ssl on ASIMO at each SIMD level of its exact pass (the same report at each).
void BM_WholeQuery_AsimoSimd(benchmark::State& state) {
  const auto level = static_cast<SimdLevel>(state.range(0));
  if (!simdLevelAvailable(level)) {
    state.SkipWithError("SIMD level not available on this processor");
    return;
  }
  robotQuery(state, bench::asimo(), makeSslBackend(bench::asimo().collision, level));
  state.SetLabel(simdLevelName(level));
}
BENCHMARK(BM_WholeQuery_AsimoSimd)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

void BM_Scaling(benchmark::State& state) {
  const int n = static_cast<int>(state.range(1));
  auto rb = test::scatteredCapsules(n, 5);
  finalizeModel(rb.model, rb.parent, {});
  wholeQuery(state, rb.model);
}
BENCHMARK(BM_Scaling)
    ->ArgsProduct({{0, 1, 2}, {20, 50, 100, 200, 500}})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace sca::collision

int main(int argc, char** argv) {
  // Whole-robot queries on the public robots whose collision model exists.
  std::vector<std::string> skipped;
  for (const auto& m : sca::bench::fittedPublicRobots(&skipped)) {
    auto* robot = new sca::control::RobotDescription(sca::control::loadRobot(m.path));  // lives until exit
    benchmark::RegisterBenchmark(("BM_WholeQuery_" + m.name).c_str(),
                                 [robot](benchmark::State& s) {
                                   sca::collision::robotQuery(
                                       s, *robot, sca::collision::makeBackend(sca::collision::kBackends[s.range(0)], robot->collision));
                                 })
        ->DenseRange(0, 2)
        ->Unit(benchmark::kMicrosecond);
  }
  for (const auto& s : skipped) std::fprintf(stderr, "bench_collision: skipping %s\n", s.c_str());
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
