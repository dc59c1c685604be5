// sca compare-distance: the same postures through the "ssl" and "fcl"
// backends; FCL is the independent oracle of the hand-rolled SSL distances.
#include <sca/collision/backend.hpp>
#include <sca/control/kinematics.hpp>
#include <sca/runner/commands.hpp>
#include <sca/runner/episode.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/output_folder.hpp>
#include <sca/runner/json_writer.hpp>
#include <sca/runner/target_file.hpp>
#include <sca/runner/text_io.hpp>
#include <sca/runner/trace_csv.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

namespace sca::runner {

namespace fs = std::filesystem;

namespace {

constexpr double kTie = 1e-9;  // [m] minimum pairs this close count as a tie

/// Distance of a link pair from the finest layer the report computed for it.
double finestDistance(const collision::ProximityReport& r, int a, int b) {
  double coarse = INFINITY, fine = INFINITY;
  for (const auto& e : r.entries) {
    if (e.link_a != a || e.link_b != b) continue;
    if (e.layer == collision::Layer::Fine)
      fine = std::min(fine, e.distance);
    else
      coarse = std::min(coarse, e.distance);
  }
  return std::isfinite(fine) ? fine : coarse;
}

double uniform(std::mt19937_64& rng, double lo, double hi) {
  const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;  // [0, 1), platform independent
  return lo + (hi - lo) * u;
}

void checkOptions(const CompareOptions& o) {
  if (o.samples < 0 || o.samples > 10'000'000) throw InputError("--samples: must be in [0, 1e7]");
  if (!(o.query_radius > 0.0) || !std::isfinite(o.query_radius)) throw InputError("--radius: must be > 0");
  if (!(o.warning_zone > 0.0) || o.warning_zone > o.query_radius)
    throw InputError("--warning-zone: must be in (0, --radius]");
  if (!o.json.empty()) {
    const fs::path parent = fs::absolute(o.json).parent_path();
    if (!fs::is_directory(parent)) throw InputError("--json: folder '" + parent.string() + "' does not exist");
  }
}

/// The postures of the trace file, row by row.
std::vector<control::VecX> tracePostures(const std::string& trace, const control::KinematicModel& kin) {
  std::vector<control::VecX> postures;
  const TraceTable t = readTrace(trace);
  std::vector<int> col(static_cast<std::size_t>(kin.nq));
  for (int i = 0; i < kin.nq; ++i) {
    col[static_cast<std::size_t>(i)] = t.column("q_" + kin.q_names[i]);
    if (col[static_cast<std::size_t>(i)] < 0)
      throw InputError(trace + ":1:1: no column q_" + kin.q_names[i] + " (trace of another robot?)");
  }
  for (std::size_t r = 0; r < t.rows(); ++r) {
    control::VecX q(kin.nq);
    for (int i = 0; i < kin.nq; ++i) q[i] = t.numbers[static_cast<std::size_t>(col[static_cast<std::size_t>(i)])][r];
    if (!q.allFinite()) throw InputError(trace + ":" + std::to_string(r + 2) + ":1: posture is not finite");
    postures.push_back(q);
  }
  return postures;
}

/// Appends `samples` random postures within the joint limits ([-pi, pi] where unlimited).
void addRandomPostures(const control::RobotDescription& robot, long samples, std::uint64_t seed,
                       std::vector<control::VecX>& postures) {
  const control::KinematicModel& kin = robot.kin;
  std::mt19937_64 rng(seed);
  for (long s = 0; s < samples; ++s) {
    control::VecX q = robot.q_rest;
    for (int i = 0; i < kin.nq; ++i) {
      const double lo = std::isfinite(kin.q_lower[i]) ? kin.q_lower[i] : -M_PI;
      const double hi = std::isfinite(kin.q_upper[i]) ? kin.q_upper[i] : M_PI;
      q[i] = uniform(rng, lo, hi);
    }
    postures.push_back(q);
  }
}

/// What the comparison found, over all postures.
struct Comparison {
  double max_diff_min = 0.0, max_diff_all = 0.0, t_ssl = 0.0, t_fcl = 0.0;
  long pairs_compared = 0, pair_disagree = 0, presence_disagree = 0;
};

/// One posture's reports compared: the minimum, then every pair both computed.
void compareReports(const collision::ProximityReport& rs, const collision::ProximityReport& rf, Comparison& c) {
  if (rs.has_min != rf.has_min) {
    ++c.presence_disagree;
  } else if (rs.has_min) {
    c.max_diff_min = std::max(c.max_diff_min, std::abs(rs.min.distance - rf.min.distance));
    const bool same = rs.min.link_a == rf.min.link_a && rs.min.link_b == rf.min.link_b;
    if (!same) {
      // A tie (another pair within 1e-9 of the minimum) is no disagreement.
      const double ssl_other = finestDistance(rs, rf.min.link_a, rf.min.link_b);
      const double fcl_other = finestDistance(rf, rs.min.link_a, rs.min.link_b);
      const bool tie = std::abs(ssl_other - rs.min.distance) <= kTie || std::abs(fcl_other - rf.min.distance) <= kTie;
      if (!tie) ++c.pair_disagree;
    }
  }
  for (const auto& e : rs.entries)
    for (const auto& f : rf.entries)
      if (e.link_a == f.link_a && e.link_b == f.link_b && e.layer == f.layer && e.prim_a == f.prim_a &&
          e.prim_b == f.prim_b) {
        c.max_diff_all = std::max(c.max_diff_all, std::abs(e.distance - f.distance));
        ++c.pairs_compared;
        break;
      }
}

/// Every posture through both backends, timed.
Comparison compareBackends(const CompareOptions& o, const control::RobotDescription& robot,
                           const std::vector<control::VecX>& postures) {
  const control::KinematicModel& kin = robot.kin;
  auto ssl = collision::makeBackend("ssl", robot.collision);
  auto fcl = collision::makeBackend("fcl", robot.collision);
  collision::QueryOptions opt;
  opt.query_radius = o.query_radius;
  opt.warning_zone = o.warning_zone;
  collision::ProximityReport rs, rf;
  const std::size_t cap = 4 * robot.collision.allowed_pairs.size() + 64;
  rs.entries.reserve(cap);
  rf.entries.reserve(cap);
  control::KinematicData data(kin);

  Comparison c;
  using clock = std::chrono::steady_clock;
  // Warm-up so that first-touch costs do not enter the timing.
  control::forwardKinematics(kin, postures.front(), data);
  for (int w = 0; w < 10; ++w) {
    ssl->update(data.X_WL);
    ssl->query(opt, rs);
    fcl->update(data.X_WL);
    fcl->query(opt, rf);
  }
  for (const auto& q : postures) {
    control::forwardKinematics(kin, q, data);
    const auto a0 = clock::now();
    ssl->update(data.X_WL);
    ssl->query(opt, rs);
    const auto a1 = clock::now();
    fcl->update(data.X_WL);
    fcl->query(opt, rf);
    const auto a2 = clock::now();
    c.t_ssl += std::chrono::duration<double>(a1 - a0).count();
    c.t_fcl += std::chrono::duration<double>(a2 - a1).count();
    compareReports(rs, rf, c);
  }
  return c;
}

/// The figures reported, per query.
struct Timing {
  double ssl_us, fcl_us, speedup;
};

void printSummary(std::ostream& out, const CompareOptions& o, const control::RobotDescription& robot,
                  std::size_t postures, long trace_postures, const Comparison& c, const Timing& tm) {
  char buf[200];
  auto row = [&](const char* k, const std::string& v) {
    std::snprintf(buf, sizeof buf, "  %-34s %s\n", k, v.c_str());
    out << buf;
  };
  auto fmt = [&](const char* f, double v) {
    std::snprintf(buf, sizeof buf, f, v);
    return std::string(buf);
  };
  out << "compare-distance: " << robot.name << ", " << postures << " postures (" << trace_postures
      << " from the trace), seed " << o.seed << "\n";
  row("samples", std::to_string(postures));
  row("max |d_fcl - d_ssl| minimum [m]", fmt("%.3g", c.max_diff_min));
  row("max |d_fcl - d_ssl| all pairs [m]", fmt("%.3g", c.max_diff_all) + " over " + std::to_string(c.pairs_compared) + " pairs");
  row("min-pair disagreements", std::to_string(c.pair_disagree) + " (ties within 1e-9 m not counted)");
  row("has-minimum disagreements", std::to_string(c.presence_disagree));
  row("ssl [us/query]", fmt("%.2f", tm.ssl_us));
  row("fcl [us/query]", fmt("%.2f", tm.fcl_us));
  row("speedup (fcl / ssl)", fmt("%.2f", tm.speedup));
}

void writeJsonSummary(const CompareOptions& o, const control::RobotDescription& robot, std::size_t postures,
                      long trace_postures, const Comparison& c, const Timing& tm) {
  JsonWriter j;
  j.beginObject();
  j.value("samples", static_cast<long>(postures));
  j.value("max_abs_diff_m", c.max_diff_min);
  j.value("min_pair_disagreements", c.pair_disagree);
  j.value("ssl_us_per_query", tm.ssl_us);
  j.value("fcl_us_per_query", tm.fcl_us);
  j.value("speedup", tm.speedup);
  j.value("max_abs_diff_all_pairs_m", c.max_diff_all);
  j.value("pairs_compared", c.pairs_compared);
  j.value("has_min_disagreements", c.presence_disagree);
  j.value("trace_postures", trace_postures);
  j.value("random_samples", o.samples);
  j.value("seed", std::to_string(o.seed));
  j.value("robot", robot.name);
  j.value("query_radius_m", o.query_radius);
  j.value("warning_zone_m", o.warning_zone);
  j.endObject();
  writeFileAtomic(o.json, j.str());
}

}  // namespace

int compareDistanceCommand(const CompareOptions& o, std::ostream& out) {
  checkOptions(o);
  const control::RobotDescription robot = loadRobotOrThrow(o.robot, "--robot");
  const double posture_bytes =
      static_cast<double>(sizeof(control::VecX)) + 16.0 + 8.0 * static_cast<double>(robot.kin.nq);
  if (const double bytes = static_cast<double>(o.samples) * posture_bytes; bytes > kMemoryBudgetBytes)
    throw InputError("--samples: " + std::to_string(o.samples) + " postures of " + robot.name + " need " +
                     memoryText(bytes));
  if (const std::string why = noPairsProblem(robot); !why.empty())
    throw InputError(oneLine("--robot: '" + o.robot + "': " + why));
  {
    std::vector<std::string> inputs = robot.files;
    inputs.insert(inputs.end(), {o.robot, o.trace});
    refuseInputAsOutput("--json", o.json, inputs);
  }

  // Postures: the trace's, then random ones within limits.
  std::vector<control::VecX> postures;
  if (!o.trace.empty()) postures = tracePostures(o.trace, robot.kin);
  const long trace_postures = static_cast<long>(postures.size());
  addRandomPostures(robot, o.samples, o.seed, postures);
  if (postures.empty()) throw InputError("--samples: nothing to compare (0 samples and no --trace)");

  const Comparison c = compareBackends(o, robot, postures);
  const double n = static_cast<double>(postures.size());
  const double ssl_us = 1e6 * c.t_ssl / n, fcl_us = 1e6 * c.t_fcl / n;
  const double speedup = ssl_us > 0.0 ? fcl_us / ssl_us : 0.0;
  const Timing tm{ssl_us, fcl_us, speedup};

  printSummary(out, o, robot, postures.size(), trace_postures, c, tm);
  if (!o.json.empty()) writeJsonSummary(o, robot, postures.size(), trace_postures, c, tm);
  return 0;
}

}  // namespace sca::runner
