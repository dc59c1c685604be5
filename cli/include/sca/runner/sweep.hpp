#pragma once
// `sca sweep`: a parameter study. A study file (YAML, format in README.md)
// names robots, controllers, a grid of controller parameters and episode sets;
// it expands to runs, each one `sca batch` with its own folder
// (DIR/runs/RUN), run on this machine or as a Slurm job array, and ends in a
// study table (DIR/study.csv) and plots (DIR/plots/PARAM.svg).
#include <sca/runner/batch_plan.hpp>
#include <sca/runner/commands.hpp>

#include <cstdint>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace sca::runner {

/// One run of a study: its inputs (the study table's first columns) and the
/// `sca batch` options that run it (out, shard, threads, quiet left empty).
struct SweepRun {
  std::string id;          ///< folder name under DIR/runs (set by sweepCommand once the robot is known)
  std::string robot;       ///< the study's robot name ("" for a target file set until resolved)
  std::string controller;
  std::string set;         ///< the episode set's name
  std::string seed;        ///< the random set's seed; empty for a target file
  std::vector<double> values;  ///< one per grid parameter (SweepSpec::grid)
  BatchOptions batch;
  std::string where;       ///< "file:line:col" of the spec entry the run comes from
};

struct SweepRobot {
  std::string name, model;  ///< model: absolute path
};

struct SweepSpec {
  std::string path;                 ///< absolute
  std::string description;
  std::vector<SweepRobot> robots;
  std::vector<std::string> grid;    ///< swept parameter names, in file order
  std::vector<SweepRun> runs;       ///< in expansion order (the rows of study.csv)
};

/// Reads and expands a study file; every problem throws InputError
/// "file:line:col: problem". Loads nothing (sweepCommand checks each run as
/// `sca batch` would, before anything is written).
SweepSpec readSweepSpec(const std::string& path);
SweepSpec parseSweepSpec(const std::string& yaml, const std::string& source, const std::string& base_dir);

struct SweepOptions {
  std::string spec;
  std::string out;
  int threads = 0;            ///< local: cores to use (0: all); Slurm: CPUs per array task (0: 1)
  bool quiet = false;
  bool collect = false;       ///< only merge finished shards and write the table and plots
  bool slurm = false;         ///< submit the runs as a Slurm job array and a dependent collect job
  bool dry_run = false;       ///< with slurm: print the job scripts, submit and write nothing
  std::string partition;      ///< sbatch --partition (empty: the cluster's default)
  std::string time;           ///< sbatch --time (empty: the partition's default)
  long shards_per_run = 1;    ///< array tasks per run (`sca batch --shard K/N`, merged by the collect job)
  std::string sbatch = "sbatch";  ///< the submit command (PATH lookup)
  std::string sca_binary;     ///< the `sca` the job scripts call (empty: this process's executable)
};

/// Exit code: 0 the study table is complete; 1 runs are missing from it
/// (named on stderr and as status `missing` rows); 2 bad input (InputError,
/// nothing written); 130 interrupted (SIGINT).
int sweepCommand(const SweepOptions& o, std::ostream& out);

}  // namespace sca::runner

// ---- The pieces of sweepCommand: cli/runner/sweep_runs.cpp (this machine),
// cli/runner/sweep_slurm.cpp (Slurm), cli/formats/study_table.cpp (table, plots).

namespace sca::runner {

/// A study ready to run: the expanded spec (run ids set) and each run's
/// batch (unsharded), checked as `sca batch` checks its options.
struct SweepStudy {
  SweepSpec spec;
  std::vector<BatchPlan> plans;  ///< plans[i]: spec.runs[i]
};
/// Reads the spec, plans every run (robots loaded and random sets made once),
/// names the robots of target-file sets and sets the run ids. Creates nothing;
/// throws InputError "file:line:col: ..." naming the spec entry of a bad run.
SweepStudy planSweep(const SweepOptions& o);

/// DIR/runs/RUN and DIR/shards/RUN/K.
std::string sweepRunDir(const std::string& out, const SweepRun& run);
std::string sweepShardDir(const std::string& out, const SweepRun& run, long k);
/// When every shard of some shard count is complete, merges them (`sca merge`)
/// into the run folder and returns true; `why` (may be null) gets a failed merge.
bool mergeSweepShards(const std::string& out, const SweepRun& run, const BatchPlan& plan, std::string* why);

/// Writes DIR/study.csv, DIR/timings.csv and the plots (merging finished
/// shards first when `merge`); names each missing run, and its Slurm tasks
/// from DIR/slurm, on `err`. `ran` >= 0: the runs just run, in `wall_s`.
/// Returns 0 when the table is complete, else 1.
int writeStudy(const SweepStudy& st, const SweepOptions& o, std::ostream& out, std::ostream& err, bool merge,
               double wall_s, long ran);
/// The runs whose folder is not complete, in this process; then writeStudy.
int runSweepLocal(const SweepStudy& st, const SweepOptions& o, std::ostream& out);
/// Job arrays of the tasks not complete, and the dependent collect job (or
/// their scripts, with o.dry_run); writeStudy when nothing is left to run.
int runSweepSlurm(const SweepStudy& st, const SweepOptions& o, std::ostream& out);

/// What a run or shard folder holds, checked against the batch it should hold.
enum class FolderState { Complete, Absent, Incomplete };
/// Complete: summary.json and episodes.csv present, not interrupted, the
/// summary's inputs those of `plan` as shard k/n and every episode of the shard
/// in it. `why` (may be null) gets the reason otherwise.
FolderState batchFolderState(const std::string& dir, const BatchPlan& plan, long shard_k, long shard_n,
                             std::string* why);

/// The study table: one row per run, in spec order; the inputs, `status`
/// (`complete` or `missing`) and the summary figures of DIR/runs/RUN/summary.json
/// (copied as written there, so equal runs give equal bytes). No wall times, no paths.
std::string studyCsv(const SweepSpec& spec, const std::vector<bool>& complete, const std::string& out_dir);
/// DIR/timings.csv: run, status, the batch's wall_s.
std::string timingsCsv(const SweepSpec& spec, const std::vector<bool>& complete, const std::string& out_dir,
                       double* wall_sum);
/// One SVG per grid parameter with at least two values: reach rate, red-zone
/// episodes, minimum distance and peak jerk against it, a line per
/// combination of the other inputs. Returns (file name, SVG text) pairs.
std::vector<std::pair<std::string, std::string>> studyPlots(const SweepSpec& spec, const std::string& study_csv);

}  // namespace sca::runner
