// sca sweep: a parameter study as many batches, on this machine (in one
// process, on all cores, resumable) or as a Slurm job array with a dependent
// job that merges the shards and writes the study table.
#include <sca/runner/batch_plan.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/parallel_runner.hpp>
#include <sca/runner/summary.hpp>
#include <sca/runner/sweep.hpp>
#include <sca/runner/text_io.hpp>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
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
  if (h.info.command != "batch" || !sameBatchInputs(h, want) || h.info.shard_k != shard_k)
    return say(FolderState::Incomplete, "summary.json is of other inputs");
  const long expect = (plan.info.sweep_episodes - shard_k + shard_n - 1) / shard_n;
  if (h.episodes != expect)
    return say(FolderState::Incomplete, std::to_string(h.episodes) + " of " + std::to_string(expect) + " episodes");
  if (!fs::is_regular_file(fs::path(dir) / "episodes.csv", ec)) return say(FolderState::Incomplete, "no episodes.csv");
  return say(FolderState::Complete, "complete");
}

namespace {

std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string selfExecutable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("sca") : p.string();
}

/// A folder-name-safe run id from its inputs.
std::string runId(const SweepSpec& spec, const SweepRun& r) {
  std::string id = r.robot + "-" + r.controller + "-" + r.set;
  if (!r.seed.empty()) id += "-s" + r.seed;
  for (std::size_t a = 0; a < spec.grid.size(); ++a) id += "-" + spec.grid[a] + "=" + numberText(r.values[a]);
  for (char& c : id)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-' || c == '=')) c = '_';
  return id;
}

struct Study {
  SweepSpec spec;
  std::vector<BatchPlan> plans;  ///< plans[i]: spec.runs[i], unsharded
};

/// Every run checked as `sca batch` checks it (robots loaded and sets
/// generated once), the robots of target-file sets named, the ids set.
Study planStudy(const SweepOptions& o) {
  Study st{readSweepSpec(o.spec), {}};
  BatchCache cache;
  st.plans.reserve(st.spec.runs.size());
  for (SweepRun& run : st.spec.runs) {
    try {
      BatchOptions b = run.batch;
      b.out = o.out;  // checked here as the parent of the run folders
      st.plans.push_back(planBatch(b, &cache));
    } catch (const InputError& e) {
      throw InputError(oneLine(run.where + ": " + e.what()));
    }
    if (run.robot.empty()) {  // a target file: the study's name of its robot, else its folder name
      const std::string& model = st.plans.back().info.robot;
      for (const SweepRobot& r : st.spec.robots) {
        std::error_code ec;
        if (fs::equivalent(r.model, model, ec)) run.robot = r.name;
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

fs::path runDir(const std::string& out, const SweepRun& r) { return fs::path(out) / "runs" / r.id; }
fs::path shardDir(const std::string& out, const SweepRun& r, long k) {
  return fs::path(out) / "shards" / r.id / std::to_string(k);
}

/// A run's shards, when some shard count has all of them complete, merged into its run folder.
bool mergeShards(const std::string& out, const SweepRun& run, const BatchPlan& plan, std::string* why) {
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

/// The Slurm tasks of a study: task id = run index * shards + shard.
struct Task {
  long id;
  std::size_t run;
  long shard;
};

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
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

/// Writes the table, timings and plots; names the missing runs on `err`. Returns the exit code.
int collect(const Study& st, const SweepOptions& o, std::ostream& out, std::ostream& err, bool merge,
            double study_wall_s, long ran) {
  const SweepSpec& spec = st.spec;
  std::vector<bool> complete(spec.runs.size(), false);
  std::vector<std::string> why(spec.runs.size());
  std::map<std::size_t, std::vector<long>> tasks_of_run;  // from slurm/tasks.tsv, when the study went through Slurm
  {
    std::ifstream in(fs::path(o.out) / "slurm" / "tasks.tsv");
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
    if (s != FolderState::Complete && merge && mergeShards(o.out, run, st.plans[i], &why[i]))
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

int runLocal(const Study& st, const SweepOptions& o, std::ostream& out) {
  const SweepSpec& spec = st.spec;
  const auto t0 = std::chrono::steady_clock::now();
  createOutputDir(o.out);
  // Runs whose shards finished elsewhere are merged, not rerun.
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < spec.runs.size(); ++i) {
    const std::string dir = runDir(o.out, spec.runs[i]).string();
    if (batchFolderState(dir, st.plans[i], 0, 1, nullptr) == FolderState::Complete) continue;
    if (mergeShards(o.out, spec.runs[i], st.plans[i], nullptr) &&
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
          if (!o.quiet && code != 130) {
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
  clearStopRequest();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::ostringstream err;
  const int code = collect(st, o, out, err, false, wall, static_cast<long>(todo.size()));
  std::fputs(err.str().c_str(), stderr);
  if (interrupted) {
    std::fprintf(stderr, "sca sweep: interrupted; the finished runs are kept, the same command continues\n");
    return 130;
  }
  return code;
}

std::string arrayList(const std::vector<Task>& tasks) {
  std::string s;
  for (std::size_t i = 0; i < tasks.size();) {
    std::size_t j = i;
    while (j + 1 < tasks.size() && tasks[j + 1].id == tasks[j].id + 1) ++j;
    s += (s.empty() ? "" : ",") + std::to_string(tasks[i].id);
    if (j > i) s += "-" + std::to_string(tasks[j].id);
    i = j + 1;
  }
  return s;
}

std::string sbatchHeader(const SweepOptions& o, const std::string& name, const std::string& output, int cpus) {
  std::string s = "#!/bin/bash\n";
  s += "#SBATCH --job-name=" + name + "\n";
  s += "#SBATCH --output=" + output + "\n";
  s += "#SBATCH --cpus-per-task=" + std::to_string(cpus) + "\n";
  if (!o.partition.empty()) s += "#SBATCH --partition=" + o.partition + "\n";
  if (!o.time.empty()) s += "#SBATCH --time=" + o.time + "\n";
  return s;
}

/// Runs `command`, returns its stdout; throws std::runtime_error when it fails.
std::string runProgram(const std::string& command) {
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) throw std::runtime_error("cannot run " + command);
  std::string text;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) text += buf;
  const int status = pclose(p);
  if (status != 0) throw std::runtime_error(oneLine(command + " failed: " + text));
  return text;
}

std::string jobId(const std::string& sbatch_output) {
  std::string id;
  for (char c : sbatch_output) {
    if (c >= '0' && c <= '9')
      id += c;
    else if (!id.empty())
      break;
  }
  if (id.empty()) throw std::runtime_error("sbatch printed no job id: " + oneLine(sbatch_output));
  return id;
}

/// The `sca batch` command line of one task.
std::string taskCommand(const SweepRun& run, const Task& t, long n, int cpus, const std::string& out_abs) {
  const BatchOptions& b = run.batch;
  std::string cmd = "batch";
  if (!b.file.empty()) cmd += " " + shellQuote(b.file);
  if (!b.robot.empty()) {
    cmd += " --robot " + shellQuote(b.robot) + " --random " + std::to_string(b.random) + " --seed " + std::to_string(b.seed);
    if (b.duration > 0.0) cmd += " --duration " + numberText(b.duration);
    if (b.clearance >= 0.0) cmd += " --clearance " + numberText(b.clearance);
    if (!b.effectors.empty()) cmd += " --effectors " + shellQuote(b.effectors);
    if (!b.chains.empty()) cmd += " --chains " + shellQuote(b.chains);
  }
  cmd += " --controller " + shellQuote(b.controller);
  if (!b.backend.empty()) cmd += " --backend " + shellQuote(b.backend);
  if (!b.sim.empty()) cmd += " --sim " + shellQuote(b.sim);
  if (!b.preset.empty()) cmd += " --preset " + shellQuote(b.preset);
  for (const std::string& p : b.params) cmd += " --param " + shellQuote(p);
  if (n > 1) cmd += " --shard " + std::to_string(t.shard) + "/" + std::to_string(n);
  cmd += " --threads " + std::to_string(cpus) + " --quiet --out " +
         shellQuote(n > 1 ? shardDir(out_abs, run, t.shard).string() : runDir(out_abs, run).string());
  return cmd;
}

// Slurm's default MaxArraySize is 1001: array indices 0..1000. Larger studies
// go out as several array jobs of at most this many tasks, all before the collect job.
constexpr std::size_t kArrayChunk = 1000;

int runSlurm(const Study& st, const SweepOptions& o, std::ostream& out) {
  const SweepSpec& spec = st.spec;
  const long n = o.shards_per_run;
  const std::string out_abs = fs::absolute(o.out).lexically_normal().string();
  const std::string sca = o.sca_binary.empty() ? selfExecutable() : o.sca_binary;
  const int cpus = o.threads > 0 ? o.threads : 1;
  std::vector<Task> all, pending;
  for (std::size_t i = 0; i < spec.runs.size(); ++i) {
    const SweepRun& run = spec.runs[i];
    const bool run_done =
        batchFolderState(runDir(out_abs, run).string(), st.plans[i], 0, 1, nullptr) == FolderState::Complete;
    for (long k = 0; k < n; ++k) {
      const Task t{static_cast<long>(i) * n + k, i, k};
      all.push_back(t);
      if (run_done) continue;
      if (n > 1 && batchFolderState(shardDir(out_abs, run, k).string(), st.plans[i], k, n, nullptr) == FolderState::Complete)
        continue;
      pending.push_back(t);
    }
  }
  const fs::path slurm = fs::path(out_abs) / "slurm";
  const std::string logs = (slurm / "logs").string();
  std::string tasks_tsv;
  for (const Task& t : all)
    tasks_tsv += std::to_string(t.id) + "\t" + spec.runs[t.run].id + "\t" + std::to_string(t.shard) + "/" + std::to_string(n) + "\n";

  // The array scripts: array index -> task (id, command); each task logs to logs/task-ID.out.
  std::vector<std::pair<std::string, std::string>> arrays;  // (path, script)
  for (std::size_t c0 = 0; c0 < pending.size(); c0 += kArrayChunk) {
    const std::size_t c1 = std::min(pending.size(), c0 + kArrayChunk);
    std::string a = sbatchHeader(o, "sca-sweep", logs + "/array-%A_%a.out", cpus);
    a += "#SBATCH --array=0-" + std::to_string(c1 - c0 - 1) + "\n";
    a += "# sca sweep " + spec.path + ": one array task per run";
    a += n > 1 ? " shard (`sca batch --shard K/N`; the collect job merges them).\n" : ".\n";
    a += "set -euo pipefail\n";
    a += "case \"${SLURM_ARRAY_TASK_ID}\" in\n";
    for (std::size_t k = c0; k < c1; ++k) {
      const Task& t = pending[k];
      const SweepRun& run = spec.runs[t.run];
      a += "  " + std::to_string(k - c0) + ") task=" + std::to_string(t.id) + "  # " + run.id +
           (n > 1 ? " shard " + std::to_string(t.shard) + "/" + std::to_string(n) : "") + "\n";
      a += "    set -- " + taskCommand(run, t, n, cpus, out_abs) + " ;;\n";
    }
    a += "  *) echo \"sca sweep: no array task ${SLURM_ARRAY_TASK_ID} in this script\" >&2; exit 2 ;;\nesac\n";
    a += "logs=" + shellQuote(logs) + "\n";
    a += "echo \"task $task: array task ${SLURM_ARRAY_JOB_ID:-?}_${SLURM_ARRAY_TASK_ID}, restart ${SLURM_RESTART_COUNT:-0}, "
         "on $(hostname)\" >> \"$logs/task-$task.starts\"\n";
    a += "exec >> \"$logs/task-$task.out\" 2>&1\n";
    a += "# exit code 1 of sca batch: the batch finished with safety failures, a result of the study\n";
    a += shellQuote(sca) + " \"$@\" || { rc=$?; [ \"$rc\" -eq 1 ] || exit \"$rc\"; }\n";
    arrays.emplace_back((slurm / ("array-" + std::to_string(arrays.size()) + ".sh")).string(), a);
  }

  std::string collect_sh = sbatchHeader(o, "sca-sweep-collect", logs + "/collect.out", 1);
  collect_sh += "# sca sweep: merges the shards and writes the study table once every array task succeeded.\n";
  collect_sh += "exec " + shellQuote(sca) + " sweep " + shellQuote(spec.path) + " --out " + shellQuote(out_abs) + " --collect\n";

  auto submitArray = [&](const std::string& path) { return o.sbatch + " --parsable " + shellQuote(path); };
  auto submitCollect = [&](const std::string& after) {
    return o.sbatch + " --parsable --dependency=afterok:" + after + " --kill-on-invalid-dep=yes " +
           shellQuote((slurm / "collect.sh").string());
  };
  if (o.dry_run) {
    out << "# " << pending.size() << " of " << all.size() << " array tasks to run\n";
    for (const auto& [path, text] : arrays) out << "# ---- " << path << "\n" << text;
    out << "# ---- " << (slurm / "collect.sh").string() << "\n" << collect_sh;
    out << "# ---- submit\n";
    std::string after;
    for (std::size_t i = 0; i < arrays.size(); ++i) {
      out << submitArray(arrays[i].first) << "\n";
      after += (after.empty() ? "" : ":") + std::string("JOBID") + (arrays.size() > 1 ? std::to_string(i) : "");
    }
    if (!arrays.empty()) out << submitCollect(after) << "\n";
    return 0;
  }
  if (pending.empty()) {
    if (!o.quiet) out << "sca sweep: every run finished; writing the study table\n";
    std::ostringstream err;
    const int code = collect(st, o, out, err, true, 0.0, -1);
    std::fputs(err.str().c_str(), stderr);
    return code;
  }
  createOutputDir(logs);
  writeFileAtomic((slurm / "tasks.tsv").string(), tasks_tsv);
  for (const auto& [path, text] : arrays) writeFileAtomic(path, text);
  writeFileAtomic((slurm / "collect.sh").string(), collect_sh);
  std::string array_ids, collect_id;
  try {
    for (const auto& a : arrays) array_ids += (array_ids.empty() ? "" : ":") + jobId(runProgram(submitArray(a.first)));
    collect_id = jobId(runProgram(submitCollect(array_ids)));
  } catch (const std::runtime_error& e) {
    throw InputError(oneLine(std::string("--slurm: ") + e.what()));
  }
  std::string shown = array_ids;
  std::replace(shown.begin(), shown.end(), ':', ' ');
  out << "submitted array job" << (arrays.size() > 1 ? "s " : " ") << shown << " (" << pending.size()
      << " tasks: " << arrayList(pending) << ") and collect job " << collect_id
      << " (after it); study table: " << (fs::path(out_abs) / "study.csv").string() << "\n";
  out << "if a task fails the collect job does not start: `sca sweep " << spec.path << " --out " << out_abs
      << " --collect` writes the table of the finished runs, the same --slurm command resubmits the rest\n";
  return 0;
}

}  // namespace

int sweepCommand(const SweepOptions& o, std::ostream& out) {
  if (o.spec.empty()) throw InputError("sweep: give the study file");
  if (o.out.empty()) throw InputError("--out: required");
  if (o.threads < 0 || o.threads > 4096) throw InputError("--threads: must be in [0, 4096] (0: all cores)");
  if (o.shards_per_run < 1 || o.shards_per_run > 100000) throw InputError("--shards-per-run: must be in [1, 100000]");
  if (!o.slurm && (o.dry_run || !o.partition.empty() || !o.time.empty() || o.shards_per_run != 1))
    throw InputError("--dry-run/--partition/--time/--shards-per-run: only with --slurm");
  if (o.slurm && o.collect) throw InputError("--collect: not with --slurm (the collect job runs it)");
  for (const std::string* s : {&o.partition, &o.time})
    for (char c : *s)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':' || c == ',' || c == '.'))
        throw InputError(oneLine("--partition/--time: unexpected character in '" + *s + "'"));
  const Study st = planStudy(o);
  checkOutputDir(o.out);
  if (o.collect) {
    std::ostringstream err;
    const int code = collect(st, o, out, err, true, 0.0, -1);
    std::fputs(err.str().c_str(), stderr);
    return code;
  }
  if (o.slurm) return runSlurm(st, o, out);
  return runLocal(st, o, out);
}

}  // namespace sca::runner
