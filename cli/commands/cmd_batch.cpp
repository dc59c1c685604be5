// sca batch (many episodes on all cores, optionally one shard of a sweep) and
// sca merge (shards -> the output of the unsharded run).
#include <sca/collision/utf8.hpp>
#include <sca/control/robot.hpp>
#include <sca/modeling/arm_chains.hpp>
#include <sca/runner/batch_plan.hpp>
#include <sca/runner/commands.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/output_folder.hpp>
#include <sca/runner/parallel_runner.hpp>
#include <sca/runner/summary.hpp>
#include <sca/runner/target_file.hpp>
#include <sca/runner/text_io.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <thread>

namespace sca::runner {

namespace fs = std::filesystem;

void parseShard(const std::string& text, long& k, long& n) {
  const auto slash = text.find('/');
  if (slash == std::string::npos || !parseLong(text.substr(0, slash), k) || !parseLong(text.substr(slash + 1), n) ||
      n < 1 || k < 0 || k >= n)
    throw InputError("--shard: expected K/N with 0 <= K < N, got '" + text + "'");
}

static std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> v;
  std::string cur;
  for (char c : text + ",") {
    if (c == ',') {
      if (!cur.empty()) v.push_back(cur);
      cur.clear();
    } else if (c != ' ') {
      cur += c;
    }
  }
  return v;
}

/// The command line may choose the effector links and the chains
/// the controller moves; returns the line that says what the run uses.
static std::string selectEffectorsAndChains(control::RobotDescription& robot, const std::string& effectors,
                                            const std::string& chains) {
  const control::KinematicModel& kin = robot.kin;
  if (!effectors.empty()) {
    const std::vector<std::string> names = splitList(effectors);
    if (names.empty()) throw InputError("--effectors: empty list");
    std::vector<int> links;
    for (const std::string& n : names) {
      const int l = kin.linkIndex(n);
      if (l < 0) throw InputError("--effectors: unknown link '" + collision::printable(n) + "' in " + robot.name);
      if (std::find(links.begin(), links.end(), l) != links.end())
        throw InputError("--effectors: link '" + collision::printable(n) + "' listed twice");
      links.push_back(l);
    }
    robot.effector_names = names;
    robot.effector_links = links;
    if (chains.empty()) {
      // The chains follow the effectors: the joints from the root to each
      // effector move (fingers and other branches hold their rest value).
      const modeling::EffectorChains ec = modeling::chainsToEffectors(kin, links, robot.walking_q);
      robot.chains.clear();
      if (names.size() == 1) {
        std::vector<int> all = ec.torso_q;  // one effector: one chain, root -> effector
        all.insert(all.end(), ec.effector_q[0].begin(), ec.effector_q[0].end());
        robot.chains.emplace_back(names[0], all);
      } else {
        if (!ec.torso_q.empty()) robot.chains.emplace_back("torso", ec.torso_q);
        for (std::size_t e = 0; e < names.size(); ++e) robot.chains.emplace_back(names[e], ec.effector_q[e]);
      }
      std::vector<char> movable(static_cast<std::size_t>(kin.nq), 0);
      for (const auto& c : robot.chains)
        for (int i : c.second) movable[static_cast<std::size_t>(i)] = 1;
      for (int i : robot.walking_q) movable[static_cast<std::size_t>(i)] = 1;
      robot.locked_q.clear();
      for (int i = 0; i < kin.nq; ++i)
        if (!movable[static_cast<std::size_t>(i)]) robot.locked_q.push_back(i);
      robot.collision.allowed_pairs = robot.pairs_before_locking;  // joints the manifest locked may move now
      control::dropRigidPairs(robot);
    }
  }
  if (!chains.empty()) {
    const std::vector<std::string> names = splitList(chains);
    if (names.empty()) throw InputError("--chains: empty list");
    std::vector<char> movable(static_cast<std::size_t>(kin.nq), 0);
    for (const std::string& n : names) {
      auto it = std::find_if(robot.chains.begin(), robot.chains.end(), [&n](const auto& c) { return c.first == n; });
      if (it == robot.chains.end()) {
        std::string known;
        for (const auto& c : robot.chains) known += (known.empty() ? "" : ", ") + c.first;
        throw InputError("--chains: no chain '" + collision::printable(n) + "' in " + robot.name + "'s manifest (known: " +
                         (known.empty() ? "none" : known) + ")");
      }
      for (int i : it->second) movable[static_cast<std::size_t>(i)] = 1;
    }
    for (int i : robot.walking_q) movable[static_cast<std::size_t>(i)] = 1;
    robot.locked_q.clear();
    for (int i = 0; i < kin.nq; ++i)
      if (!movable[static_cast<std::size_t>(i)]) robot.locked_q.push_back(i);
    control::dropRigidPairs(robot);  // pairs made rigid by the extra locked joints
  }
  std::ostringstream out;
  out << "effectors:";
  for (const std::string& n : robot.effector_names) out << " " << n;
  out << (effectors.empty() ? " (the manifest's)" : " (--effectors)") << "; movable joints: "
      << (kin.nq - static_cast<int>(robot.locked_q.size())) << " of " << kin.nq;
  if (!robot.chains.empty()) {
    const std::vector<std::string> chosen = splitList(chains);
    out << ", chains:";
    for (const auto& c : robot.chains)
      if (chosen.empty() || std::find(chosen.begin(), chosen.end(), c.first) != chosen.end()) out << " " << c.first;
  }
  out << "\n";
  return out.str();
}

BatchPlan planBatch(const BatchOptions& o, BatchCache* cache) {
  if (o.file.empty() == o.robot.empty())
    throw InputError("batch: give either a target FILE or --robot MODEL --random N (not both)");
  BatchPlan plan;
  RunInfo& info = plan.info;
  info.command = "batch";
  RunConfig& config = plan.config;
  if (!o.file.empty()) {
    if (o.random > 0 || o.seed_given)
      throw InputError("--random/--seed: only with --robot (a target file has its own 'random' key)");
    if (o.duration > 0.0 || o.clearance >= 0.0)
      throw InputError("--duration/--clearance: only with --robot (set them in the target file)");
    if (!o.effectors.empty() || !o.chains.empty())
      throw InputError("--effectors/--chains: only with --robot (the target file's robot.yaml names them)");
    const BatchCache::File* cached = nullptr;
    BatchCache::File read;
    if (cache) {
      auto it = cache->target_files.find(o.file);
      if (it != cache->target_files.end()) cached = &it->second;
    }
    if (!cached) {
      TargetFile tf = readTargetFile(o.file);
      read.config = tf.config;
      read.info.command = "batch";
      recordTargetFile(read.info, tf, o.file);
      read.robot = std::make_shared<const control::RobotDescription>(std::move(tf.robot));
      read.episodes = std::make_shared<const std::vector<Episode>>(std::move(tf.episodes));
      cached = cache ? &(cache->target_files[o.file] = std::move(read)) : &read;
    }
    config = cached->config;
    info = cached->info;
    plan.robot = cached->robot;
    plan.episodes = cached->episodes;
  } else {
    if (o.random < 1 || o.random > 10'000'000) throw InputError("--random: must be in [1, 10000000]");
    if (!std::isfinite(o.clearance) || o.clearance > 1.0) throw InputError("--clearance: must be in [0, 1] m");
    if (!std::isfinite(o.duration) || o.duration < 0.0 || o.duration > 3600.0)
      throw InputError("--duration: must be in (0, 3600] s");
    const std::string robot_key = o.robot + "\n" + o.effectors + "\n" + o.chains;
    std::shared_ptr<const control::RobotDescription> robot;
    if (cache) {
      auto it = cache->robots.find(robot_key);
      if (it != cache->robots.end()) robot = it->second;
    }
    if (!robot) {
      control::RobotDescription loaded = loadRobotOrThrow(o.robot, "--robot");
      plan.chosen = selectEffectorsAndChains(loaded, o.effectors, o.chains);
      robot = std::make_shared<const control::RobotDescription>(std::move(loaded));
      if (cache) cache->robots[robot_key] = robot;
    }
    plan.robot = robot;
    if (o.duration > 0.0) config.duration = o.duration;
    info.robot = o.robot;
    info.random_n = o.random;
    info.seed = o.seed;
    info.clearance = o.clearance >= 0.0 ? o.clearance : config.params.yellow_zone;
    info.random_duration = o.duration > 0.0 ? o.duration : 0.0;
  }
  if (!o.controller.empty()) {
    checkControllerName(o.controller, "--controller");
    config.controller = o.controller;
  }
  if (!o.backend.empty()) {
    checkBackendName(o.backend, "--backend");
    config.backend = o.backend;
  }
  if (!o.sim.empty()) {
    checkSimName(o.sim, "--sim");
    config.sim = o.sim;
  }
  applyParamOverrides(o.preset, o.params, config);
  if (!o.shard.empty()) parseShard(o.shard, info.shard_k, info.shard_n);
  if (o.threads < 0 || o.threads > 4096) throw InputError("--threads: must be in [0, 4096] (0: all cores)");
  checkOutputDir(o.out);
  if (o.file.empty()) {
    const std::string set_key = o.robot + "\n" + o.effectors + "\n" + o.chains + "\n" + std::to_string(o.random) +
                                "\n" + std::to_string(info.seed) + "\n" + numberText(info.clearance) + "\n" +
                                numberText(info.random_duration);
    if (cache) {
      auto it = cache->episode_sets.find(set_key);
      if (it != cache->episode_sets.end()) plan.episodes = it->second;
    }
    if (!plan.episodes) {
      try {
        plan.episodes = std::make_shared<const std::vector<Episode>>(randomEpisodes(
            *plan.robot, static_cast<int>(o.random), o.seed, info.clearance, info.random_duration));
      } catch (const std::exception& e) {
        throw InputError(oneLine(std::string("--random: ") + e.what()));
      }
      if (cache) cache->episode_sets[set_key] = plan.episodes;
    }
  }
  { EpisodeRunner probe(*plan.robot, config); }  // constructor errors surface before DIR exists
  {
    std::vector<std::string> inputs = plan.robot->files;
    inputs.push_back(o.file);
    inputs.push_back(o.robot);
    refuseInputAsOutputDir("--out", o.out, {"episodes.csv", "summary.json", kLockFile, kIncompleteMarker}, inputs);
  }

  info.sweep_episodes = static_cast<long>(plan.episodes->size());
  for (long i = info.shard_k; i < info.sweep_episodes; i += info.shard_n) plan.indices.push_back(i);
  return plan;
}

int runBatchPlan(const BatchPlan& plan, const BatchOptions& o, std::ostream& out, const BatchRunControl& control) {
  const control::RobotDescription& robot = *plan.robot;
  const RunConfig& config = plan.config;
  const std::vector<Episode>& episodes = *plan.episodes;
  const std::vector<long>& indices = plan.indices;
  RunInfo info = plan.info;
  int threads = o.threads > 0 ? o.threads : static_cast<int>(std::thread::hardware_concurrency());
  if (threads < 1) threads = 1;

  OutputFolder folder(o.out, {"summary.json", "episodes.csv"});
  const auto t0 = std::chrono::steady_clock::now();
  AtomicFile csv((fs::path(o.out) / "episodes.csv").string());
  csv.stream() << episodesCsvHeader() << '\n';
  SummaryTotals totals;
  ProgressBar bar(static_cast<long>(indices.size()), !o.quiet);
  {
    // SIGINT, SIGTERM: finish the episodes under way, keep their rows, say so in the summary.
    std::unique_ptr<StopOnSigint> on_sigint;
    if (control.handle_sigint) {
      clearStopRequest();
      on_sigint = std::make_unique<StopOnSigint>();
    }
    info.interrupted = runEpisodesOrdered(robot, config, episodes, indices, threads, [&](long k, const EpisodeResult& r) {
      csv.stream() << episodeCsvRow(indices[static_cast<std::size_t>(k)], r);
      totals.add(r);
      bar.update(k + 1);
    });
  }
  bar.finish();
  csv.commit();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  writeFileAtomic((fs::path(o.out) / "summary.json").string(), summaryJson(totals, config, info, wall_s));
  folder.finish();
  if (info.interrupted)
    std::fprintf(stderr, "sca batch: interrupted after %ld of %zu episodes; %s holds their rows\n", totals.episodes,
                 indices.size(), (fs::path(o.out) / "episodes.csv").string().c_str());
  if (!o.quiet) {
    out << summaryTable(totals, config, wall_s);
    out << "wrote " << (fs::path(o.out) / "episodes.csv").string() << ", "
        << (fs::path(o.out) / "summary.json").string() << " (" << threads << " threads)\n";
  }
  if (info.interrupted) return 128 + (stopSignal() > 0 ? stopSignal() : 2);  // the shell's convention: 130 SIGINT, 143 SIGTERM
  return totals.safetyFailure() ? 1 : 0;
}

int batchCommand(const BatchOptions& o, std::ostream& out) {
  const BatchPlan plan = planBatch(o);
  if (!o.quiet) out << plan.chosen;
  return runBatchPlan(plan, o, out);
}

namespace {

/// One shard's episodes.csv, read a row at a time (merging keeps memory flat).
struct ShardReader {
  std::string path;
  std::ifstream in;
  long line_no = 1;
  bool has = false;
  long index = -1;
  EpisodeResult row;
  void advance() {
    std::string line;
    has = false;
    while (std::getline(in, line)) {
      ++line_no;
      if (line.empty()) continue;
      const long prev = index;
      parseEpisodeRow(line, path, line_no, index, row);
      if (index <= prev) throw InputError(path + ":" + std::to_string(line_no) + ":1: episode indices not increasing");
      has = true;
      return;
    }
  }
};

/// Every field of controllerParamFields(), the paper's and the additions'.
bool sameParams(const control::ControllerParams& x, const control::ControllerParams& y) {
  for (const auto& f : control::controllerParamFields())
    if (!(x.*f.member == y.*f.member)) return false;
  return true;
}

}  // namespace

bool sameBatchInputs(const SummaryHeader& a, const SummaryHeader& b) {
  const RunConfig &x = a.config, &y = b.config;
  const RunInfo &p = a.info, &q = b.info;
  return x.controller == y.controller && x.backend == y.backend && x.sim == y.sim && x.dt == y.dt && x.duration == y.duration &&
         x.reach_tolerance == y.reach_tolerance && x.query_radius == y.query_radius &&
         sameParams(x.params, y.params) && p.command == q.command &&
         p.target_file == q.target_file && p.robot == q.robot && p.srdf == q.srdf && p.random_n == q.random_n &&
         p.seed == q.seed && p.clearance == q.clearance && p.random_duration == q.random_duration &&
         p.shard_n == q.shard_n && p.sweep_episodes == q.sweep_episodes;
}

int mergeCommand(const MergeOptions& o, std::ostream& out) {
  if (o.dirs.empty()) throw InputError("merge: give the shard folders");
  std::vector<SummaryHeader> heads;
  for (const auto& d : o.dirs) {
    const std::string s = (fs::path(d) / "summary.json").string();
    const std::string e = (fs::path(d) / "episodes.csv").string();
    checkFolderComplete(d);
    if (!fs::exists(s) || !fs::exists(e))
      throw InputError(d + ": not a batch output folder (needs summary.json and episodes.csv)");
    heads.push_back(readSummaryHeader(s));
    if (heads.back().info.command != "batch") throw InputError(s + ":1:1: not a batch summary");
    if (!sameBatchInputs(heads.front(), heads.back()))
      throw InputError(s + ":1:1: shard of a different sweep than " + o.dirs.front());
  }
  const long n = heads.front().info.shard_n;
  std::vector<int> seen(static_cast<std::size_t>(n), 0);
  for (std::size_t i = 0; i < heads.size(); ++i)
    if (seen[static_cast<std::size_t>(heads[i].info.shard_k)]++)
      throw InputError(o.dirs[i] + ": shard " + std::to_string(heads[i].info.shard_k) + "/" + std::to_string(n) +
                       " given twice");
  for (long k = 0; k < n; ++k)
    if (!seen[static_cast<std::size_t>(k)])
      throw InputError("merge: shard " + std::to_string(k) + "/" + std::to_string(n) + " is missing");
  for (const auto& d : o.dirs)
    if (fs::exists(o.out) && fs::equivalent(d, o.out)) throw InputError("--out: must differ from the shard folders");
  checkOutputDir(o.out);
  {
    std::vector<std::string> inputs;
    for (const auto& d : o.dirs) {
      inputs.push_back((fs::path(d) / "summary.json").string());
      inputs.push_back((fs::path(d) / "episodes.csv").string());
    }
    refuseInputAsOutputDir("--out", o.out, {"episodes.csv", "summary.json", kLockFile, kIncompleteMarker}, inputs);
  }

  std::vector<std::unique_ptr<ShardReader>> readers;
  double wall_s = 0.0;
  for (std::size_t i = 0; i < o.dirs.size(); ++i) {
    auto r = std::make_unique<ShardReader>();
    r->path = (fs::path(o.dirs[i]) / "episodes.csv").string();
    checkInput(r->path, collision::InputKind::episodes, r->path + ":1:1: cannot read episodes.csv");
    r->in.open(r->path);
    std::string header;
    if (!std::getline(r->in, header) || header != episodesCsvHeader())
      throw InputError(r->path + ":1:1: not an episodes.csv header");
    r->advance();
    readers.push_back(std::move(r));
    wall_s += heads[i].wall_s;  // total compute time over the shards
  }
  // Validate the whole merge before creating anything: the rows must be a
  // partition of 0..sweep-1 (one read pass; a second pass writes).
  {
    long expect = 0;
    for (;;) {
      ShardReader* best = nullptr;
      for (auto& r : readers)
        if (r->has && (!best || r->index < best->index)) best = r.get();
      if (!best) break;
      if (best->index != expect)
        throw InputError(best->path + ":" + std::to_string(best->line_no) + ":1: episode " +
                         std::to_string(best->index) + " where " + std::to_string(expect) + " was expected");
      ++expect;
      best->advance();
    }
    if (expect != heads.front().info.sweep_episodes)
      throw InputError("merge: " + std::to_string(expect) + " episodes, the sweep has " +
                       std::to_string(heads.front().info.sweep_episodes));
  }
  for (auto& r : readers) {
    r->in.clear();
    r->in.seekg(0);
    std::string header;
    std::getline(r->in, header);
    r->line_no = 1;
    r->index = -1;
    r->advance();
  }
  OutputFolder folder(o.out, {"summary.json", "episodes.csv"});
  AtomicFile csv((fs::path(o.out) / "episodes.csv").string());
  csv.stream() << episodesCsvHeader() << '\n';
  SummaryTotals totals;
  for (;;) {
    ShardReader* best = nullptr;
    for (auto& r : readers)
      if (r->has && (!best || r->index < best->index)) best = r.get();
    if (!best) break;
    csv.stream() << episodeCsvRow(best->index, best->row);
    totals.add(best->row);
    best->advance();
  }
  csv.commit();
  RunInfo info = heads.front().info;
  info.shard_k = 0;
  info.shard_n = 1;
  const RunConfig& config = heads.front().config;
  writeFileAtomic((fs::path(o.out) / "summary.json").string(), summaryJson(totals, config, info, wall_s));
  folder.finish();
  out << summaryTable(totals, config, wall_s) << "merged " << o.dirs.size() << " shards into " << o.out << "\n";
  return totals.safetyFailure() ? 1 : 0;
}

}  // namespace sca::runner
