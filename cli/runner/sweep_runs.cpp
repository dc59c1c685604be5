// sca sweep on this machine: the runs checked as `sca batch` checks them,
// the state of run and shard folders, the runs in one process on all cores
// (resumable), and the study table with the missing runs named.
#include <sca/runner/batch_plan.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/output_folder.hpp>
#include <sca/runner/parallel_runner.hpp>
#include <sca/runner/summary.hpp>
#include <sca/runner/sweep.hpp>
#include <sca/runner/text_io.hpp>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

namespace sca::runner {

namespace fs = std::filesystem;

FolderState batchFolderState(const std::string& dir, const BatchPlan& plan, long shard_k, long shard_n,
                             std::string* why) {
  auto say = [&](FolderState s, const std::string& text) {
    if (why) *why = text;
    return s;
  };
  const fs::path summary = fs::path(dir) / "summary.json";
  std::error_code ec;
  if (folderIncomplete(dir)) return say(FolderState::Incomplete, std::string("incomplete (") + kIncompleteMarker + ")");
  if (!fs::is_regular_file(summary, ec))
    return fs::exists(dir, ec) ? say(FolderState::Incomplete, "started, no summary.json")
                               : say(FolderState::Absent, "not started");
  SummaryHeader h;
  try {
    h = readSummaryHeader(summary.string());
  } catch (const InputError& e) {
    return say(FolderState::Incomplete, e.what());
  }
  if (h.info.interrupted) return say(FolderState::Incomplete, "interrupted");
  SummaryHeader want;
  want.config = plan.config;
  want.info = plan.info;
  want.info.shard_k = shard_k;
  want.info.shard_n = shard_n;
  if (h.info.command != "batch") return say(FolderState::Incomplete, "summary.json is not of a batch");
  if (const std::string d = batchInputDifference(h, want); !d.empty())
    return say(FolderState::Incomplete, "summary.json is of other inputs (" + d + " differs)");
  if (h.info.shard_k != shard_k) return say(FolderState::Incomplete, "summary.json is of another shard");
  const long expect = (plan.info.sweep_episodes - shard_k + shard_n - 1) / shard_n;
  if (h.episodes != expect)
    return say(FolderState::Incomplete, std::to_string(h.episodes) + " of " + std::to_string(expect) + " episodes");
  // The same checks as `sca merge`: a complete folder holds every row of its shard, each one a run can write.
  const fs::path csv = fs::path(dir) / "episodes.csv";
  if (!fs::is_regular_file(csv, ec)) return say(FolderState::Incomplete, "no episodes.csv");
  try {
    checkShardSummary(h, summary.string());
    std::ifstream in(csv, std::ios::binary);
    checkShardEpisodes(in, csv.string(), shard_k, shard_n, plan.info.sweep_episodes);
  } catch (const InputError& e) {
    return say(FolderState::Incomplete, e.what());
  }
  return say(FolderState::Complete, "complete");
}

std::string sweepRunDir(const std::string& out, const SweepRun& r) { return (fs::path(out) / "runs" / r.id).string(); }
std::string sweepShardDir(const std::string& out, const SweepRun& r, long k) {
  return (fs::path(out) / "shards" / r.id / std::to_string(k)).string();
}

namespace {
fs::path runDir(const std::string& out, const SweepRun& r) { return sweepRunDir(out, r); }
fs::path shardDir(const std::string& out, const SweepRun& r, long k) { return sweepShardDir(out, r, k); }
}  // namespace

namespace {

/// A folder-name-safe run id from its inputs.
std::string runId(const SweepSpec& spec, const SweepRun& r) {
  std::string id = r.robot + "-" + r.controller + "-" + r.set;
  if (!r.seed.empty()) id += "-s" + r.seed;
  for (std::size_t a = 0; a < spec.grid.size(); ++a) id += "-" + spec.grid[a] + "=" + numberText(r.values[a]);
  for (char& c : id)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-' || c == '=')) c = '_';
  return id;
}

}  // namespace

/// Every run checked as `sca batch` checks it (robots loaded and sets
/// generated once), the robots of target-file sets named, the ids set.
SweepStudy planSweep(const SweepOptions& o) {
  SweepStudy st{readSweepSpec(o.spec), {}};
  BatchCache cache;
  st.plans.reserve(st.spec.runs.size());
  // The study's memory: every distinct episode set once, every plan's index
  // list. The index lists of random sets are known before any set is drawn.
  auto planBytes = [](long episodes) {
    return static_cast<double>(sizeof(BatchPlan)) + static_cast<double>(sizeof(long)) * static_cast<double>(episodes);
  };
  // A target file's episode count is known once its first run is planned.
  std::map<std::string, long> file_episodes;
  auto checkPredicted = [&](const std::string& where) {
    double predicted = 0.0;
    for (const SweepRun& run : st.spec.runs) {
      long episodes = run.batch.random;
      if (!run.batch.file.empty()) {
        const auto it = file_episodes.find(run.batch.file);
        episodes = it == file_episodes.end() ? 0 : it->second;
      }
      predicted += planBytes(episodes);
    }
    if (predicted > kMemoryBudgetBytes)
      throw InputError(where + ": the plans of the study's " + std::to_string(st.spec.runs.size()) + " runs need " +
                       memoryText(predicted) + " (fewer runs or smaller sets)");
  };
  checkPredicted(st.spec.path + ":1:1");
  double bytes = 0.0;
  std::set<const void*> sets;
  for (SweepRun& run : st.spec.runs) {
    try {
      BatchOptions b = run.batch;
      b.out = o.out;  // checked here as the parent of the run folders
      st.plans.push_back(planBatch(b, &cache));
    } catch (const InputError& e) {
      throw InputError(oneLine(run.where + ": " + e.what()));
    }
    const BatchPlan& planned = st.plans.back();
    if (!run.batch.file.empty() && file_episodes.emplace(run.batch.file, planned.info.sweep_episodes).second)
      checkPredicted(run.where);
    bytes += planBytes(static_cast<long>(planned.indices.size()));
    if (sets.insert(planned.episodes.get()).second)
      bytes += episodeSetBytes(static_cast<long>(planned.episodes->size()), planned.robot->effector_links.size());
    if (bytes > kMemoryBudgetBytes)
      throw InputError(oneLine(run.where + ": the study's runs up to this one need " + memoryText(bytes) +
                               " (fewer runs or smaller sets)"));
    if (run.robot.empty()) {  // a target file: the study's name of its robot, else its folder name
      const std::string& model = st.plans.back().info.robot;
      for (const SweepRobot& r : st.spec.robots) {
        std::error_code ec;
        if (fs::equivalent(r.model, model, ec)) {
          run.robot = r.name;  // the first robot of the study in that folder
          break;
        }
      }
      if (run.robot.empty()) {
        fs::path p(model);
        if (p.filename().empty()) p = p.parent_path();  // "models/asimo/"
    if (p.filename() == "robot.yaml") p = p.parent_path();
        run.robot = p.filename().string();
      }
    }
  }
  std::map<std::string, std::size_t> seen;
  for (std::size_t i = 0; i < st.spec.runs.size(); ++i) {
    SweepRun& run = st.spec.runs[i];
    run.id = runId(st.spec, run);
    const auto [it, fresh] = seen.emplace(run.id, i);
    if (!fresh) throw InputError(oneLine(run.where + ": two runs named '" + run.id + "' (give the robots or sets names)"));
  }
  return st;
}

/// A run's shards, when some shard count has all of them complete, merged into its run folder.
bool mergeSweepShards(const std::string& out, const SweepRun& run, const BatchPlan& plan, std::string* why) {
  const fs::path base = fs::path(out) / "shards" / run.id;
  std::error_code ec;
  if (!fs::is_directory(base, ec)) return false;
  std::map<long, std::vector<long>> complete;  // shard count -> complete shard indices
  for (const auto& e : fs::directory_iterator(base, ec)) {
    long k = 0;
    if (!e.is_directory() || !parseLong(e.path().filename().string(), k)) continue;
    try {
      const SummaryHeader h = readSummaryHeader((e.path() / "summary.json").string());
      if (h.info.shard_k == k && batchFolderState(e.path().string(), plan, k, h.info.shard_n, nullptr) == FolderState::Complete)
        complete[h.info.shard_n].push_back(k);
    } catch (const InputError&) {
    }
  }
  for (const auto& [n, ks] : complete) {
    if (static_cast<long>(ks.size()) != n) continue;
    MergeOptions m;
    for (long k = 0; k < n; ++k) m.dirs.push_back(shardDir(out, run, k).string());
    m.out = runDir(out, run).string();
    std::ostringstream sink;
    try {
      mergeCommand(m, sink);
      return true;
    } catch (const InputError& e) {
      if (why) *why = std::string("merge failed: ") + e.what();
      return false;
    }
  }
  return false;
}

namespace {

std::string readFile(const fs::path& p) {
  std::string text;
  collision::readInputFile(p.string(), collision::InputKind::text, text);  // empty when refused
  return text;
}

/// What the Slurm logs say about the tasks of a run that is not complete.
std::string taskReport(const std::string& out, long task) {
  const fs::path logs = fs::path(out) / "slurm" / "logs";
  const fs::path starts = logs / ("task-" + std::to_string(task) + ".starts");
  std::error_code ec;
  if (!fs::exists(starts, ec)) return "array task " + std::to_string(task) + " never started";
  const std::string text = readFile(starts);
  const long n = static_cast<long>(std::count(text.begin(), text.end(), '\n'));
  std::string r = "array task " + std::to_string(task) + " started " + std::to_string(n) + (n == 1 ? " time" : " times");
  if (n > 1 || text.find("restart 0") == std::string::npos) r += " (requeued)";
  r += ", did not finish; log " + (logs / ("task-" + std::to_string(task) + ".out")).string();
  return r;
}

}  // namespace

/// Writes the table, timings and plots; names the missing runs on `err`. Returns the exit code.
int writeStudy(const SweepStudy& st, const SweepOptions& o, std::ostream& out, std::ostream& err, bool merge,
            double study_wall_s, long ran) {
  const SweepSpec& spec = st.spec;
  std::vector<bool> complete(spec.runs.size(), false);
  std::vector<std::string> why(spec.runs.size());
  std::map<std::size_t, std::vector<long>> tasks_of_run;  // from slurm/tasks.tsv, when the study went through Slurm
  {
    std::string tasks;
    collision::readInputFile((fs::path(o.out) / "slurm" / "tasks.tsv").string(), collision::InputKind::text, tasks);
    std::istringstream in(tasks);
    std::string line;
    std::map<std::string, std::size_t> index;
    for (std::size_t i = 0; i < spec.runs.size(); ++i) index[spec.runs[i].id] = i;
    while (std::getline(in, line)) {
      std::istringstream f(line);
      long id = 0;
      std::string run;
      if (f >> id >> run && index.count(run)) tasks_of_run[index[run]].push_back(id);
    }
  }
  long missing = 0;
  for (std::size_t i = 0; i < spec.runs.size(); ++i) {
    const SweepRun& run = spec.runs[i];
    FolderState s = batchFolderState(runDir(o.out, run).string(), st.plans[i], 0, 1, &why[i]);
    if (s != FolderState::Complete && merge && mergeSweepShards(o.out, run, st.plans[i], &why[i]))
      s = batchFolderState(runDir(o.out, run).string(), st.plans[i], 0, 1, &why[i]);
    complete[i] = s == FolderState::Complete;
    if (complete[i]) continue;
    ++missing;
    err << "sca sweep: run " << run.id << " missing: " << why[i] << "\n";
    for (long t : tasks_of_run[i]) {
      // Only the tasks whose shard (or run) is not complete.
      const long shards = static_cast<long>(tasks_of_run[i].size());
      const long k = t % shards;
      const std::string dir = shards == 1 ? runDir(o.out, run).string() : shardDir(o.out, run, k).string();
      if (batchFolderState(dir, st.plans[i], shards == 1 ? 0 : k, shards, nullptr) == FolderState::Complete) continue;
      err << "  shard " << k << "/" << shards << ": " << taskReport(o.out, t) << "\n";
    }
  }
  const std::string table = studyCsv(spec, complete, o.out);
  double wall_sum = 0.0;
  const std::string timings = timingsCsv(spec, complete, o.out, &wall_sum);
  createOutputDir(o.out);
  writeFileAtomic((fs::path(o.out) / "study.csv").string(), table);
  writeFileAtomic((fs::path(o.out) / "timings.csv").string(), timings);
  const auto plots = studyPlots(spec, table);
  if (!plots.empty()) createOutputDir((fs::path(o.out) / "plots").string());
  for (const auto& [name, text] : plots) writeFileAtomic((fs::path(o.out) / "plots" / name).string(), text);
  if (!o.quiet) {
    out << "study: " << spec.runs.size() << " runs, " << (spec.runs.size() - static_cast<std::size_t>(missing))
        << " complete, " << missing << " missing";
    if (ran >= 0) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "; %ld run now in %.3f s, batch wall times of all runs %.3f s", ran, study_wall_s,
                    wall_sum);
      out << buf;
    }
    out << "\nwrote " << (fs::path(o.out) / "study.csv").string();
    for (const auto& p : plots) out << ", " << (fs::path(o.out) / "plots" / p.first).string();
    out << "\n";
  }
  if (missing > 0)
    err << "sca sweep: " << missing << " of " << spec.runs.size() << " runs missing from " << (fs::path(o.out) / "study.csv").string()
        << " (status missing); run the same command again to complete them\n";
  return missing > 0 ? 1 : 0;
}

int runSweepLocal(const SweepStudy& st, const SweepOptions& o, std::ostream& out) {
  const SweepSpec& spec = st.spec;
  const auto t0 = std::chrono::steady_clock::now();
  createOutputDir(o.out);
  // Runs whose shards finished elsewhere are merged, not rerun.
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < spec.runs.size(); ++i) {
    const std::string dir = runDir(o.out, spec.runs[i]).string();
    if (batchFolderState(dir, st.plans[i], 0, 1, nullptr) == FolderState::Complete) continue;
    if (mergeSweepShards(o.out, spec.runs[i], st.plans[i], nullptr) &&
        batchFolderState(dir, st.plans[i], 0, 1, nullptr) == FolderState::Complete)
      continue;
    todo.push_back(i);
  }
  int cores = o.threads > 0 ? o.threads : static_cast<int>(std::thread::hardware_concurrency());
  cores = std::max(1, cores);
  // Many runs: one core each (no waiting at the end of a batch); few runs: the cores split among them.
  const int lanes = static_cast<int>(std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(cores), todo.size())));
  const int per_run = std::max(1, cores / lanes);
  if (!o.quiet)
    out << "sca sweep: " << spec.runs.size() << " runs, " << (spec.runs.size() - todo.size()) << " finished before, "
        << todo.size() << " to run (" << lanes << " at a time, " << per_run << " thread" << (per_run > 1 ? "s" : "")
        << " each)\n";
  createOutputDir((fs::path(o.out) / "runs").string());
  std::atomic<std::size_t> next{0};
  std::atomic<long> done{0};
  std::mutex io;
  std::exception_ptr error;
  clearStopRequest();
  {
    StopOnSigint on_sigint;
    auto lane = [&] {
      for (;;) {
        if (stopRequested()) return;
        const std::size_t k = next.fetch_add(1);
        if (k >= todo.size()) return;
        const std::size_t i = todo[k];
        const SweepRun& run = spec.runs[i];
        BatchOptions b = run.batch;
        b.out = runDir(o.out, run).string();
        b.threads = per_run;
        b.quiet = true;
        std::error_code ec;
        fs::remove(fs::path(b.out) / "summary.json", ec);  // a stale summary never outlives its rerun
        std::ostringstream sink;
        try {
          const int code = runBatchPlan(st.plans[i], b, sink, BatchRunControl{false});
          const long d = ++done;
          if (!o.quiet && code < 128) {  // 128 + signal: interrupted
            std::lock_guard<std::mutex> lock(io);
            out << "[" << d << "/" << todo.size() << "] " << run.id << "\n";
          }
        } catch (...) {
          std::lock_guard<std::mutex> lock(io);
          if (!error) error = std::current_exception();
          requestStop();
          return;
        }
      }
    };
    std::vector<std::thread> pool;
    for (int l = 0; l < lanes; ++l) pool.emplace_back(lane);
    for (auto& t : pool) t.join();
  }
  if (error) std::rethrow_exception(error);
  const bool interrupted = stopRequested();
  const int signal_number = stopSignal();
  clearStopRequest();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::ostringstream err;
  const int code = writeStudy(st, o, out, err, false, wall, static_cast<long>(todo.size()));
  std::fputs(err.str().c_str(), stderr);
  if (interrupted) {
    std::fprintf(stderr, "sca sweep: interrupted; the finished runs are kept, the same command continues\n");
    return 128 + (signal_number > 0 ? signal_number : 2);  // 130 SIGINT, 143 SIGTERM
  }
  return code;
}

}  // namespace sca::runner
