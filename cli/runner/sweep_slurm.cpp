// sca sweep --slurm: the runs (or their shards) as Slurm job arrays, a
// dependent job that merges the shards and writes the study table, and the
// resubmission of only the tasks whose shard is not complete.
#include <sca/runner/batch_plan.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/sweep.hpp>
#include <sca/runner/text_io.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace sca::runner {

namespace fs = std::filesystem;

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

/// The Slurm tasks of a study: task id = run index * shards + shard.
struct Task {
  long id;
  std::size_t run;
  long shard;
};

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
         shellQuote(n > 1 ? sweepShardDir(out_abs, run, t.shard) : sweepRunDir(out_abs, run));
  return cmd;
}

// Slurm's default MaxArraySize is 1001: array indices 0..1000. Larger studies
// go out as several array jobs of at most this many tasks, all before the collect job.
constexpr std::size_t kArrayChunk = 1000;

}  // namespace

int runSweepSlurm(const SweepStudy& st, const SweepOptions& o, std::ostream& out) {
  const SweepSpec& spec = st.spec;
  const long n = o.shards_per_run;
  const std::string out_abs = fs::absolute(o.out).lexically_normal().string();
  const std::string sca = o.sca_binary.empty() ? selfExecutable() : o.sca_binary;
  const int cpus = o.threads > 0 ? o.threads : 1;
  std::vector<Task> all, pending;
  for (std::size_t i = 0; i < spec.runs.size(); ++i) {
    const SweepRun& run = spec.runs[i];
    const bool run_done =
        batchFolderState(sweepRunDir(out_abs, run), st.plans[i], 0, 1, nullptr) == FolderState::Complete;
    for (long k = 0; k < n; ++k) {
      const Task t{static_cast<long>(i) * n + k, i, k};
      all.push_back(t);
      if (run_done) continue;
      if (n > 1 && batchFolderState(sweepShardDir(out_abs, run, k), st.plans[i], k, n, nullptr) == FolderState::Complete)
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
    const int code = writeStudy(st, o, out, err, true, 0.0, -1);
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


}  // namespace sca::runner
