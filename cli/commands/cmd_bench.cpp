// sca bench: per-call timings of the distance query and the control step on
// one robot (see bench_command.hpp). The Google Benchmark programs in bench/
// give the averages; this command gives the tail a real-time loop sees.
#include <sca/collision/backend.hpp>
#include <sca/collision/environment.hpp>
#include <sca/control/controller.hpp>
#include <sca/control/kinematics.hpp>
#include <sca/runner/bench_command.hpp>
#include <sca/loop/loop.hpp>
#include <sca/runner/episode.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/text_io.hpp>
#include <sca/runner/json_writer.hpp>
#include <sca/runner/obstacle_scenes.hpp>
#include <sca/runner/output_folder.hpp>
#include <sca/runner/target_file.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <vector>

namespace sca::runner {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

struct Percentiles {
  double median = 0, p99 = 0, p999 = 0, mean = 0;
};

/// Nearest-rank percentiles of per-call times [us].
Percentiles percentiles(std::vector<double> us) {
  Percentiles p;
  if (us.empty()) return p;
  std::sort(us.begin(), us.end());
  const auto rank = [&](double q) {
    const auto n = static_cast<double>(us.size());
    const auto i = static_cast<std::size_t>(std::max(0.0, std::ceil(q * n) - 1.0));
    return us[std::min(i, us.size() - 1)];
  };
  p.median = rank(0.5);
  p.p99 = rank(0.99);
  p.p999 = rank(0.999);
  double s = 0;
  for (double v : us) s += v;
  p.mean = s / static_cast<double>(us.size());
  return p;
}

double micros(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
}

/// update() + query() over `n` random in-limit postures (walking DOFs at rest).
Percentiles timeQuery(const control::RobotDescription& robot, const std::string& backend_name, long n,
                      std::uint64_t seed) {
  const auto& kin = robot.kin;
  auto backend = collision::makeBackend(backend_name, robot.collision);
  control::KinematicData data(kin);
  collision::ProximityReport report;
  const collision::QueryOptions options;
  std::mt19937_64 rng(seed);
  std::vector<double> us;
  us.reserve(static_cast<std::size_t>(n));
  control::VecX q = robot.q_rest;
  for (long k = -100; k < n; ++k) {  // 100 untimed warm-up calls
    for (int i = 0; i < kin.nq; ++i) {
      if (std::find(robot.walking_q.begin(), robot.walking_q.end(), i) != robot.walking_q.end()) continue;
      const double lo = std::isfinite(kin.q_lower[i]) ? kin.q_lower[i] : -M_PI;
      const double hi = std::isfinite(kin.q_upper[i]) ? kin.q_upper[i] : M_PI;
      q[i] = uniform(rng, lo, hi);
    }
    control::forwardKinematics(kin, q, data);
    const auto t0 = Clock::now();
    backend->update(data.X_WL);
    backend->query(options, report);
    const auto t1 = Clock::now();
    if (k >= 0) us.push_back(micros(t0, t1));
  }
  return percentiles(std::move(us));
}

/// Full control steps in a closed loop towards the paper's random targets
/// (new targets every 2 s of simulated time).
Percentiles timeControl(const control::RobotDescription& robot, const std::string& controller_name,
                        const std::string& backend_name, const control::ControllerParams& params, long n,
                        std::uint64_t seed) {
  loop::LoopConfig config;
  config.controller = controller_name;
  config.backend = backend_name;
  config.params = params;
  loop::Loop loop(robot, config);
  const auto episodes = randomEpisodes(robot, 8, seed, config.params.yellow_zone, 2.0);
  std::vector<double> us;
  us.reserve(static_cast<std::size_t>(n));
  std::size_t episode = 0;
  for (long k = -100; k < n; ++k) {
    if ((k + 100) % 400 == 0)
      for (const auto& t : episodes[episode++ % episodes.size()].targets) loop.setTarget(t.effector, t.x_W);
    const auto t0 = Clock::now();
    loop.step();
    const auto t1 = Clock::now();
    if (k >= 0) us.push_back(micros(t0, t1));
  }
  return percentiles(std::move(us));
}

void writeStats(JsonWriter& j, const std::string& key, const Percentiles& p) {
  j.beginObject(key).value("median", p.median).value("p99", p.p99).value("p999", p.p999).value("mean", p.mean).endObject();
}

constexpr int kObstaclePostures = 256;  // postures near rest, cycled
constexpr double kObstacleSpread = 0.4;  // [rad] around q_rest

constexpr double kRowBudgetUs = 3e6;  // a row stops after about 3 s of calls (at least 20 calls)

/// update() + query() of environment backend `name` on `obstacles`, at most
/// `n` calls over the postures (fewer when a row would take longer than
/// kRowBudgetUs, at least 20); with `moving` > 0 the last `moving` obstacles
/// move (0.5 m/s, back and forth) before every call. `calls` gets the count.
Percentiles timeEnvironment(const control::RobotDescription& robot, const std::string& name,
                            const std::vector<collision::Obstacle>& obstacles, long moving,
                            const std::vector<std::vector<collision::Pose>>& postures, long n, std::uint64_t seed,
                            long* calls = nullptr) {
  auto env = collision::makeEnvironmentBackend(name, robot.collision);
  env->setObstacles(obstacles);
  std::mt19937_64 rng(seed);
  std::vector<collision::Vec3> v;
  for (long k = 0; k < moving; ++k) v.emplace_back(uniform(rng, -0.5, 0.5), uniform(rng, -0.5, 0.5), uniform(rng, -0.5, 0.5));
  const auto first = static_cast<long>(obstacles.size()) - moving;
  collision::EnvironmentReport report;
  const collision::EnvironmentQueryOptions options;
  const auto np = static_cast<long>(postures.size());
  long step = 0;
  auto call = [&] {
    const long i = step++ % np;
    const double t = 0.005 * static_cast<double>(i < np / 2 ? i : np - i);
    const auto t0 = Clock::now();
    for (long m = 0; m < moving; ++m) {
      const collision::Obstacle& o = obstacles[static_cast<std::size_t>(first + m)];
      const collision::Vec3 d = t * v[static_cast<std::size_t>(m)];
      env->moveObstacle(static_cast<int>(first + m), o.p0_W + d, o.p1_W + d);
    }
    env->update(postures[static_cast<std::size_t>(i)]);
    env->query(options, report);
    return micros(t0, Clock::now());
  };
  // untimed warm-up: 20 calls or 1 s, whichever comes first; its mean sizes the row
  double warm = 0.0;
  long warm_calls = 0;
  while (warm_calls < 20 && warm < 1e6) warm += call(), ++warm_calls;
  const long budget = static_cast<long>(kRowBudgetUs / std::max(1e-3, warm / static_cast<double>(warm_calls)));
  const long count = std::min(n, std::max(20L, budget));
  std::vector<double> us;
  us.reserve(static_cast<std::size_t>(count));
  for (long k = 0; k < count; ++k) us.push_back(call());
  if (calls) *calls = count;
  return percentiles(std::move(us));
}

/// Least-squares slope of log(y) against log(x).
double logLogSlope(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const auto n = static_cast<double>(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
  }
  const double den = n * sxx - sx * sx;
  return den > 0 ? (n * sxy - sx * sy) / den : 0.0;
}

int obstacleBench(const BenchOptions& o, const control::RobotDescription& robot, std::ostream& out) {
  const long samples = o.samples_given ? o.samples : 2000;
  const auto postures = nearRestPostures(robot, kObstaclePostures, kObstacleSpread, o.seed);
  const int n = static_cast<int>(o.obstacles);
  const auto table = tableTop(robot, n, o.obstacle_radius);
  const char* const names[] = {"ssl", "fcl", "brute"};
  Percentiles query[3];
  long calls[3] = {0, 0, 0};
  for (int b = 0; b < 3; ++b) query[b] = timeEnvironment(robot, names[b], table, 0, postures, samples, o.seed, &calls[b]);

  std::vector<double> counts, scaling[2];
  if (!o.no_scaling)
    for (long c : {100L, 300L, 1000L, 3000L, 10000L, 30000L, 100000L}) {
      const auto t = tableTop(robot, static_cast<int>(c), o.obstacle_radius);
      counts.push_back(static_cast<double>(t.size()));
      for (int b = 0; b < 2; ++b) scaling[b].push_back(timeEnvironment(robot, names[b], t, 0, postures, samples, o.seed).median);
    }
  Percentiles moving[2];
  std::vector<collision::Obstacle> with_moving = table;
  if (o.moving > 0) {
    std::mt19937_64 rng(o.seed);
    const long balls = (o.moving + 1) / 2;
    const auto b1 = randomObstacles(robot, static_cast<int>(balls), false, 1, 2, 0.3, rng);
    const auto b2 = randomObstacles(robot, static_cast<int>(o.moving - balls), true, 3, 2, 0.3, rng);
    with_moving.insert(with_moving.end(), b1.begin(), b1.end());
    with_moving.insert(with_moving.end(), b2.begin(), b2.end());
    for (int b = 0; b < 2; ++b) moving[b] = timeEnvironment(robot, names[b], with_moving, o.moving, postures, samples, o.seed);
  }

  char line[256];
  out << "sca bench: " << robot.name << " (" << robot.collision.coarse.size() << " coarse + "
      << robot.collision.fine.size() << " fine primitives) against a table top of " << table.size()
      << " spheres (radius " << o.obstacle_radius << " m) under the hands; postures near rest (+-" << kObstacleSpread
      << " rad); update + query per call, " << samples << " calls per row (fewer where a row would pass ~3 s; here ssl "
      << calls[0] << ", fcl " << calls[1] << ", brute " << calls[2] << ")\n";
  std::snprintf(line, sizeof line, "%-36s %10s %10s %10s %10s %10s %8s\n", "[us]", "ssl med", "ssl p99", "fcl med",
                "fcl p99", "brute med", "fcl/ssl");
  out << line;
  std::snprintf(line, sizeof line, "%-36s %10.3f %10.3f %10.3f %10.3f %10.3f %8.1f\n",
                ("environment query / " + std::to_string(table.size())).c_str(), query[0].median, query[0].p99,
                query[1].median, query[1].p99, query[2].median, query[1].median / query[0].median);
  out << line;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    std::snprintf(line, sizeof line, "%-36s %10.3f %10s %10.3f %10s %10s %8.1f\n",
                  ("  scaling / " + std::to_string(static_cast<long>(counts[i]))).c_str(), scaling[0][i], "",
                  scaling[1][i], "", "", scaling[1][i] / scaling[0][i]);
    out << line;
  }
  double exponent[2] = {0, 0};
  if (!counts.empty()) {
    for (int b = 0; b < 2; ++b) exponent[b] = logLogSlope(counts, scaling[b]);
    std::snprintf(line, sizeof line, "%-36s %10.3f %10s %10.3f\n", "  exponent (log-log slope of median)", exponent[0],
                  "", exponent[1]);
    out << line;
  }
  if (o.moving > 0) {
    std::snprintf(line, sizeof line, "%-36s %10.3f %10.3f %10.3f %10.3f %10s %8.1f\n",
                  ("moving / " + std::to_string(o.moving) + " + " + std::to_string(table.size()) + " static").c_str(),
                  moving[0].median, moving[0].p99, moving[1].median, moving[1].p99, "",
                  moving[1].median / moving[0].median);
    out << line;
  }

  if (!o.json.empty()) {
    JsonWriter j;
    j.beginObject();
    j.value("robot", robot.name).value("samples", samples);
    j.beginObject("obstacles");
    j.value("count", static_cast<long>(table.size())).value("radius", o.obstacle_radius);
    j.beginObject("calls").value("ssl", calls[0]).value("fcl", calls[1]).value("brute", calls[2]).endObject();
    j.beginObject("query_us");
    for (int b = 0; b < 3; ++b) writeStats(j, names[b], query[b]);
    j.endObject();
    j.value("ratio_fcl_ssl", query[1].median / query[0].median);
    if (!counts.empty()) {
      j.beginArray("scaling");
      for (std::size_t i = 0; i < counts.size(); ++i)
        j.beginObject().value("count", static_cast<long>(counts[i])).value("ssl", scaling[0][i]).value("fcl", scaling[1][i]).endObject();
      j.endArray();
      j.beginObject("exponent").value("ssl", exponent[0]).value("fcl", exponent[1]).endObject();
    }
    if (o.moving > 0) {
      j.beginObject("moving_us").value("moving", o.moving);
      for (int b = 0; b < 2; ++b) writeStats(j, names[b], moving[b]);
      j.endObject();
    }
    j.endObject();
    j.endObject();
    writeFileAtomic(o.json, j.str());
  }
  return 0;
}

}  // namespace

int benchCommand(const BenchOptions& o, std::ostream& out) {
  // Two copies of the timings per row (8 bytes a call): 1e7 calls stay near 160 MB.
  if (o.samples < 1 || o.samples > 10'000'000) throw InputError("--samples: must be in [1, 1e7]");
  if (o.obstacles < 0 || o.obstacles > 1'000'000) throw InputError("--obstacles: must be in [0, 1e6]");
  if (!(o.obstacle_radius >= 0.0 && o.obstacle_radius <= 1.0)) throw InputError("--obstacle-radius: must be in [0, 1] m");
  if (o.moving < 0 || o.moving > 100'000) throw InputError("--moving: must be in [0, 1e5]");
  if (o.obstacles == 0 && (o.moving != 100 || o.no_scaling || o.obstacle_radius != 0.015))
    throw InputError("--moving, --obstacle-radius, --no-scaling: only with --obstacles N");
  if (!o.json.empty()) {
    const fs::path parent = fs::absolute(o.json).parent_path();
    if (!fs::is_directory(parent)) throw InputError("--json: folder '" + parent.string() + "' does not exist");
  }
  const control::RobotDescription robot = loadRobotOrThrow(o.robot, "--robot");
  if (!o.json.empty()) {
    std::vector<std::string> inputs = robot.files;
    inputs.push_back(o.robot);
    refuseInputAsOutput("--json", o.json, inputs);
  }
  if (o.obstacles > 0) return obstacleBench(o, robot, out);
  if (const std::string why = noPairsProblem(robot); !why.empty())
    throw InputError(oneLine("--robot: '" + o.robot + "': " + why));
  // The two backends proper: the first two of collision::backendNames(), ssl
  // (at the widest SIMD level) and fcl; the other names are ssl at a forced width.
  const std::vector<std::string> backend_names = collision::backendNames();
  const char* const backends[] = {backend_names[0].c_str(), backend_names[1].c_str()};
  const std::vector<std::string> controllers = control::controllerNames();
  const std::string paper = "nullspace-task-interval";

  Percentiles query[2];
  std::vector<std::vector<Percentiles>> step(2, std::vector<Percentiles>(controllers.size()));
  // The steps run with the robot's parameters (robot.yaml `params`), then --param.
  RunConfig run;
  control::applyRobotParams(robot, run.params);
  applyParamOverrides("", o.params, run);
  checkRunConfig(run, "--param");
  for (int b = 0; b < 2; ++b) {
    query[b] = timeQuery(robot, backends[b], o.samples, o.seed);
    for (std::size_t c = 0; c < controllers.size(); ++c)
      step[static_cast<std::size_t>(b)][c] =
          timeControl(robot, controllers[c], backends[b], run.params, o.samples, o.seed);
  }

  char line[256];
  out << "sca bench: " << robot.name << " (" << robot.kin.nq << " DOF, " << robot.collision.coarse.size()
      << " coarse + " << robot.collision.fine.size() << " fine primitives, " << robot.collision.allowed_pairs.size()
      << " pairs), " << o.samples << " samples per row; ssl's exact pass at SIMD level "
      << collision::simdLevelName(collision::bestSimdLevel()) << "\n";
  std::snprintf(line, sizeof line, "%-44s %10s %10s %10s\n", "[us]", "median", "p99", "p99.9");
  out << line;
  for (int b = 0; b < 2; ++b) {
    std::snprintf(line, sizeof line, "%-44s %10.3f %10.3f %10.3f\n", (std::string("distance query / ") + backends[b]).c_str(),
                  query[b].median, query[b].p99, query[b].p999);
    out << line;
  }
  for (std::size_t c = 0; c < controllers.size(); ++c)
    for (int b = 0; b < 2; ++b) {
      const Percentiles& p = step[static_cast<std::size_t>(b)][c];
      std::snprintf(line, sizeof line, "%-44s %10.3f %10.3f %10.3f\n",
                    ("control step / " + controllers[c] + " / " + backends[b]).c_str(), p.median, p.p99, p.p999);
      out << line;
    }

  if (!o.json.empty()) {
    JsonWriter j;
    j.beginObject();
    j.value("robot", robot.name).value("dof", robot.kin.nq).value("samples", o.samples);
    j.value("ssl_simd", collision::simdLevelName(collision::bestSimdLevel()));
    j.value("coarse_primitives", static_cast<long>(robot.collision.coarse.size()))
        .value("fine_primitives", static_cast<long>(robot.collision.fine.size()))
        .value("pairs", static_cast<long>(robot.collision.allowed_pairs.size()));
    j.beginObject("distance_query_us");
    for (int b = 0; b < 2; ++b) writeStats(j, backends[b], query[b]);
    j.endObject();
    // The control steps' parameters that differ from the defaults (robot.yaml, --param).
    j.beginObject("params");
    const control::ControllerParams defaults;
    for (const auto& f : control::controllerParamFields())
      if (run.params.*f.member != defaults.*f.member) j.value(f.name, run.params.*f.member);
    j.endObject();
    j.beginObject("control_step_us");
    for (int b = 0; b < 2; ++b) {
      const auto& row = step[static_cast<std::size_t>(b)];
      const auto it = std::find(controllers.begin(), controllers.end(), paper);
      const Percentiles& main = row[static_cast<std::size_t>(it == controllers.end() ? 0 : it - controllers.begin())];
      j.beginObject(backends[b]);
      j.value("controller", it == controllers.end() ? controllers.front() : paper);
      j.value("median", main.median).value("p99", main.p99).value("p999", main.p999).value("mean", main.mean);
      j.beginObject("controllers");
      for (std::size_t c = 0; c < controllers.size(); ++c) writeStats(j, controllers[c], row[c]);
      j.endObject();
      j.endObject();
    }
    j.endObject();
    j.endObject();
    writeFileAtomic(o.json, j.str());
  }
  return 0;
}

}  // namespace sca::runner
