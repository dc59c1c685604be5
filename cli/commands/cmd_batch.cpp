// sca batch (many episodes on all cores, optionally one shard of a sweep) and
// sca merge (shards -> the output of the unsharded run).
#include <sca/collision/utf8.hpp>
#include <sca/control/robot.hpp>
#include <sca/modeling/arm_chains.hpp>
#include <sca/runner/batch_plan.hpp>
#include <sca/runner/content_hash.hpp>
#include <sca/runner/commands.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/obstacle_file.hpp>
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
#include <iostream>
#include <map>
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
  if (n > kMaxShards) throw InputError("--shard: at most " + std::to_string(kMaxShards) + " shards, got '" + text + "'");
}

void parseRetargetEvery(const std::string& text, double& min, double& max) {
  const auto comma = text.find(',');
  const std::string a = text.substr(0, comma), b = comma == std::string::npos ? a : text.substr(comma + 1);
  if (!parseDouble(a, min) || !parseDouble(b, max) || !std::isfinite(min) || !std::isfinite(max) || !(min > 0.0) ||
      max < min || max > 3600.0)
    throw InputError("--retarget-every: expected MIN,MAX (or S) in seconds with 0 < MIN <= MAX <= 3600, got '" +
                     collision::printable(text) + "'");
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

void recordBatchInputs(RunInfo& info, const control::RobotDescription& robot, const std::string& chains,
                       const std::string& target_file) {
  auto joined = [](const std::vector<std::string>& names) {
    std::string s;
    for (const std::string& n : names) s += (s.empty() ? "" : ",") + n;
    return s;
  };
  info.effectors = joined(robot.effector_names);
  std::vector<std::string> moved = splitList(chains);
  if (moved.empty())
    for (const auto& c : robot.chains) moved.push_back(c.first);
  info.chains = joined(moved);
  std::vector<std::string> files = robot.files;
  if (!target_file.empty()) files.push_back(target_file);
  info.content_hash = contentHash(files);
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
    if (o.duration > 0.0 || o.clearance >= 0.0 || o.duration_given || o.clearance_given || !o.retarget_every.empty())
      throw InputError("--duration/--clearance/--retarget-every: only with --robot (set them in the target file)");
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
      recordBatchInputs(read.info, tf.robot, "", o.file);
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
    // Given on the command line, 0 and negative values are refused (unset, they mean "the default").
    if (!std::isfinite(o.clearance) || o.clearance > 1.0 || (o.clearance_given && !(o.clearance >= 0.0)))
      throw InputError("--clearance: must be in [0, 1] m");
    if (!std::isfinite(o.duration) || o.duration < 0.0 || o.duration > 3600.0 || (o.duration_given && !(o.duration > 0.0)))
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
      if (const std::string why = noPairsProblem(loaded); !why.empty())
        throw InputError(oneLine("--robot: '" + o.robot + "': " + why));
      robot = std::make_shared<const control::RobotDescription>(std::move(loaded));
      if (cache) cache->robots[robot_key] = robot;
    }
    plan.robot = robot;
    control::applyRobotParams(*robot, config.params);  // under --preset and --param
    config.query_radius = std::max(config.query_radius, config.params.warning_zone);
    if (o.duration > 0.0) config.duration = o.duration;
    info.robot = o.robot;
    info.random_n = o.random;
    info.seed = o.seed;
    info.clearance = o.clearance >= 0.0 ? o.clearance : config.params.yellow_zone;
    info.random_duration = o.duration > 0.0 ? o.duration : 0.0;
    if (!o.retarget_every.empty()) {
      parseRetargetEvery(o.retarget_every, info.retarget_min, info.retarget_max);
      checkRetarget(o.random, static_cast<int>(robot->effector_links.size()), info.retarget_min, config.duration,
                    config.dt);
    }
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
  if (o.threads < 0 || o.threads > kMaxThreads)
    throw InputError("--threads: must be in [0, " + std::to_string(kMaxThreads) + "] (0: all cores)");
  checkOutputDir(o.out);
  if (o.file.empty()) {
    const std::string set_key = o.robot + "\n" + o.effectors + "\n" + o.chains + "\n" + std::to_string(o.random) +
                                "\n" + std::to_string(info.seed) + "\n" + numberText(info.clearance) + "\n" +
                                numberText(info.random_duration) + "\n" + numberText(info.retarget_min) + "\n" +
                                numberText(info.retarget_max);
    if (cache) {
      auto it = cache->episode_sets.find(set_key);
      if (it != cache->episode_sets.end()) plan.episodes = it->second;
    }
    if (!plan.episodes) {
      try {
        const Retarget rt{info.retarget_min, info.retarget_max, config.duration};
        plan.episodes = std::make_shared<const std::vector<Episode>>(randomEpisodes(
            *plan.robot, static_cast<int>(o.random), o.seed, info.clearance, info.random_duration, rt));
      } catch (const std::exception& e) {
        throw InputError(oneLine(std::string("--random: ") + e.what()));
      }
      if (cache) cache->episode_sets[set_key] = plan.episodes;
    }
  }
  if (!o.obstacles.empty()) {
    const auto more = readObstacleFile(o.obstacles);
    auto with = std::make_shared<std::vector<Episode>>(*plan.episodes);
    for (Episode& ep : *with) ep.obstacles.insert(ep.obstacles.end(), more.begin(), more.end());
    plan.episodes = with;
  }
  { EpisodeRunner probe(*plan.robot, config); }  // constructor errors surface before DIR exists
  {
    std::vector<std::string> inputs = plan.robot->files;
    inputs.push_back(o.file);
    inputs.push_back(o.robot);
    if (!o.obstacles.empty()) inputs.push_back(o.obstacles);
    refuseInputAsOutputDir("--out", o.out, {"episodes.csv", "summary.json", kLockFile, kIncompleteMarker}, inputs);
  }

  if (o.file.empty()) recordBatchInputs(info, *plan.robot, o.chains, "");
  // Obstacles from the command line shape the results as much as the target file.
  if (!o.obstacles.empty()) {
    std::vector<std::string> files = plan.robot->files;
    if (!o.file.empty()) files.push_back(o.file);
    files.push_back(o.obstacles);
    info.content_hash = contentHash(files);
  }

  info.sweep_episodes = static_cast<long>(plan.episodes->size());
  if (info.sweep_episodes > kMaxEpisodes)
    throw InputError((o.file.empty() ? std::string("--random") : o.file) + ": " + std::to_string(info.sweep_episodes) +
                     " episodes, at most " + std::to_string(kMaxEpisodes));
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
  if (const std::string w = control::restPostureWarning(*plan.robot, plan.config.params.yellow_zone); !w.empty())
    std::cerr << w << "\n";
  return runBatchPlan(plan, o, out);
}

namespace {

/// One shard's episodes.csv, read a row at a time (merging keeps memory flat).
/// The rows were checked by checkShardEpisodes before.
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
      parseEpisodeRow(line, path, line_no, index, row);
      has = true;
      return;
    }
  }
};

}  // namespace

std::string batchInputDifference(const SummaryHeader& a, const SummaryHeader& b) {
  const RunConfig &x = a.config, &y = b.config;
  const RunInfo &p = a.info, &q = b.info;
  if (x.controller != y.controller) return "controller";
  if (x.backend != y.backend) return "backend";
  if (x.sim != y.sim) return "sim";
  if (!(x.dt == y.dt)) return "dt_s";
  if (!(x.duration == y.duration)) return "duration_s";
  if (!(x.reach_tolerance == y.reach_tolerance)) return "reach_tolerance_m";
  if (!(x.query_radius == y.query_radius)) return "query_radius_m";
  for (const auto& f : control::controllerParamFields())
    if (!(x.params.*f.member == y.params.*f.member)) return std::string("params.") + f.name;
  if (p.command != q.command) return "input.command";
  if (p.target_file != q.target_file) return "input.target_file";
  if (p.robot != q.robot) return "input.robot";
  if (p.srdf != q.srdf) return "input.srdf";
  if (p.random_n != q.random_n) return "input.random_n";
  if (p.seed != q.seed) return "input.seed";
  if (!(p.clearance == q.clearance)) return "input.clearance_m";
  if (!(p.random_duration == q.random_duration)) return "input.random_duration_s";
  if (!(p.retarget_min == q.retarget_min)) return "input.retarget_min_s";
  if (!(p.retarget_max == q.retarget_max)) return "input.retarget_max_s";
  if (p.effectors != q.effectors) return "input.effectors";
  if (p.chains != q.chains) return "input.chains";
  if (p.content_hash != q.content_hash) return "input.content_hash";
  if (p.shard_n != q.shard_n) return "shard";
  if (p.sweep_episodes != q.sweep_episodes) return "sweep_episodes";
  return "";
}

bool sameBatchInputs(const SummaryHeader& a, const SummaryHeader& b) { return batchInputDifference(a, b).empty(); }

void checkShardSummary(const SummaryHeader& h, const std::string& path) {
  auto at = [&](const char* key) { return path + ":" + std::to_string(h.lineOf(key)) + ":1: "; };
  if (h.info.command != "batch") throw InputError(at("input.command") + "not a batch summary");
  if (h.info.interrupted)
    throw InputError(at("interrupted") + "the shard was interrupted (its episodes.csv is incomplete); rerun it");
  if (h.wall_s < 0.0) throw InputError(at("wall_s") + "summary: wall_s cannot be negative");
  if (h.info.content_hash.empty())
    throw InputError(at("input") + "summary: no input.content_hash (written by an older sca); rerun the shard");
  if (h.info.sweep_episodes < 0 || h.info.sweep_episodes > kMaxEpisodes)
    throw InputError(at("sweep_episodes") + "summary: sweep_episodes must be in [0, " + std::to_string(kMaxEpisodes) +
                     "], got " + std::to_string(h.info.sweep_episodes));
  if (h.info.shard_n > kMaxShards)
    throw InputError(at("shard") + "summary: at most " + std::to_string(kMaxShards) + " shards, got " +
                     std::to_string(h.info.shard_n));
  const long expect = (h.info.sweep_episodes - h.info.shard_k + h.info.shard_n - 1) / h.info.shard_n;
  if (h.episodes != expect)
    throw InputError(at("episodes") + "summary: " + std::to_string(h.episodes) + " episodes, shard " +
                     std::to_string(h.info.shard_k) + "/" + std::to_string(h.info.shard_n) + " of " +
                     std::to_string(h.info.sweep_episodes) + " has " + std::to_string(expect));
}

int mergeCommand(const MergeOptions& o, std::ostream& out) {
  if (o.dirs.empty()) throw InputError("merge: give the shard folders");
  if (static_cast<long>(o.dirs.size()) > kMaxShards)
    throw InputError("merge: at most " + std::to_string(kMaxShards) + " shard folders, got " + std::to_string(o.dirs.size()));
  std::vector<SummaryHeader> heads;
  std::map<long, std::size_t> given;  // shard index -> folder
  for (std::size_t i = 0; i < o.dirs.size(); ++i) {
    const std::string& d = o.dirs[i];
    const std::string s = (fs::path(d) / "summary.json").string();
    const std::string e = (fs::path(d) / "episodes.csv").string();
    checkFolderComplete(d);
    if (!fs::exists(s) || !fs::exists(e))
      throw InputError(d + ": not a batch output folder (needs summary.json and episodes.csv)");
    heads.push_back(readSummaryHeader(s));
    const SummaryHeader& h = heads.back();
    checkShardSummary(h, s);
    const std::string differs = batchInputDifference(heads.front(), h);
    if (!differs.empty())
      throw InputError(s + ":" + std::to_string(h.lineOf(differs == "params." ? "params" : differs)) +
                       ":1: shard of a different sweep than " + o.dirs.front() + ": " + differs + " differs");
    if (!given.emplace(h.info.shard_k, i).second)
      throw InputError(d + ": shard " + std::to_string(h.info.shard_k) + "/" + std::to_string(h.info.shard_n) +
                       " given twice (also " + o.dirs[given[h.info.shard_k]] + ")");
  }
  const long n = heads.front().info.shard_n;
  long k_missing = 0;
  for (const auto& g : given) {  // in order of k
    if (g.first != k_missing) break;
    ++k_missing;
  }
  if (k_missing < n) throw InputError("merge: shard " + std::to_string(k_missing) + "/" + std::to_string(n) + " is missing");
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

  // Validate every row before creating anything: each shard holds exactly its
  // episodes k, k+n, ... of the sweep, once each and in order, every row one a run can write.
  double wall_s = 0.0;
  for (std::size_t i = 0; i < o.dirs.size(); ++i) {
    const std::string path = (fs::path(o.dirs[i]) / "episodes.csv").string();
    checkInput(path, collision::InputKind::episodes, path + ":1:1: cannot read episodes.csv");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot open file");
    checkShardEpisodes(in, path, heads[i].info.shard_k, heads[i].info.shard_n, heads[i].info.sweep_episodes);
    wall_s += heads[i].wall_s;  // total compute time over the shards
  }
  std::vector<std::unique_ptr<ShardReader>> readers;
  for (std::size_t i = 0; i < o.dirs.size(); ++i) {
    auto r = std::make_unique<ShardReader>();
    r->path = (fs::path(o.dirs[i]) / "episodes.csv").string();
    checkInput(r->path, collision::InputKind::episodes, r->path + ":1:1: cannot read episodes.csv");
    r->in.open(r->path);
    std::string header;
    if (!r->in || !std::getline(r->in, header)) throw InputError(r->path + ": cannot read file");
    r->advance();
    readers.push_back(std::move(r));
  }
  OutputFolder folder(o.out, {"summary.json", "episodes.csv"});
  AtomicFile csv((fs::path(o.out) / "episodes.csv").string());
  csv.stream() << episodesCsvHeader() << '\n';
  // The merged summary is computed from the rows, in episode order (shard i%n holds episode i).
  SummaryTotals totals;
  std::vector<ShardReader*> by_k(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < readers.size(); ++i) by_k[static_cast<std::size_t>(heads[i].info.shard_k)] = readers[i].get();
  for (long e = 0; e < heads.front().info.sweep_episodes; ++e) {
    ShardReader* r = by_k[static_cast<std::size_t>(e % n)];
    if (!r->has || r->index != e)
      throw InputError(r->path + ":" + std::to_string(r->line_no) + ":1: changed while merging");
    csv.stream() << episodeCsvRow(r->index, r->row);
    totals.add(r->row);
    r->advance();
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
