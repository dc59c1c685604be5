// sca bench: per-call timings of the distance query and the control step on
// one robot (see bench_command.hpp). The Google Benchmark programs in bench/
// give the averages; this command gives the tail a real-time loop sees.
#include <sca/collision/backend.hpp>
#include <sca/control/controller.hpp>
#include <sca/control/kinematics.hpp>
#include <sca/runner/bench_command.hpp>
#include <sca/loop/loop.hpp>
#include <sca/runner/episode.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/text_io.hpp>
#include <sca/runner/json_writer.hpp>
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
                        const std::string& backend_name, long n, std::uint64_t seed) {
  loop::LoopConfig config;
  config.controller = controller_name;
  config.backend = backend_name;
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

}  // namespace

int benchCommand(const BenchOptions& o, std::ostream& out) {
  if (o.samples < 1 || o.samples > 100'000'000) throw InputError("--samples: must be in [1, 1e8]");
  if (!o.json.empty()) {
    const fs::path parent = fs::absolute(o.json).parent_path();
    if (!fs::is_directory(parent)) throw InputError("--json: folder '" + parent.string() + "' does not exist");
  }
  const control::RobotDescription robot = loadRobotOrThrow(o.robot, "--robot");
  // The two backends proper: the first two of collision::backendNames(), ssl
  // (at the widest SIMD level) and fcl; the other names are ssl at a forced width.
  const std::vector<std::string> backend_names = collision::backendNames();
  const char* const backends[] = {backend_names[0].c_str(), backend_names[1].c_str()};
  const std::vector<std::string> controllers = control::controllerNames();
  const std::string paper = "nullspace-task-interval";

  Percentiles query[2];
  std::vector<std::vector<Percentiles>> step(2, std::vector<Percentiles>(controllers.size()));
  for (int b = 0; b < 2; ++b) {
    query[b] = timeQuery(robot, backends[b], o.samples, o.seed);
    for (std::size_t c = 0; c < controllers.size(); ++c)
      step[static_cast<std::size_t>(b)][c] = timeControl(robot, controllers[c], backends[b], o.samples, o.seed);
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
