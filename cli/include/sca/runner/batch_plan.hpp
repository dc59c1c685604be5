#pragma once
// One `sca batch`, checked and ready to run: the robot, the config, the
// episode set, what summary.json records as its input, and the shard. The
// command (cmd_batch.cpp) and `sca sweep` (many batches in one process) build
// and run batches through these functions, so a sweep's run folder is the
// folder `sca batch` writes for the same options.
#include <sca/runner/commands.hpp>
#include <sca/runner/episode.hpp>
#include <sca/runner/summary.hpp>

#include <map>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

namespace sca::runner {

/// Limits of `sca batch`, `sca merge` and `sca sweep` (README, "Limits").
constexpr long kMaxShards = 100'000;         ///< --shard K/N: N; shard folders of one merge
constexpr long kMaxEpisodes = 10'000'000;    ///< episodes of one batch (all shards)
constexpr int kMaxThreads = 256;             ///< --threads

struct BatchPlan {
  std::shared_ptr<const control::RobotDescription> robot;
  std::shared_ptr<const std::vector<Episode>> episodes;  ///< the whole set (every shard)
  RunConfig config;
  RunInfo info;             ///< shard_k / shard_n and sweep_episodes set
  std::vector<long> indices;  ///< the episodes of this shard, in order
  std::string chosen;       ///< with --robot: the effectors and chains in use (printed unless --quiet)
};

/// Robots, target files and random sets shared by the batches of one process
/// (a sweep loads each robot and generates each set once). Not thread-safe.
struct BatchCache {
  std::map<std::string, std::shared_ptr<const control::RobotDescription>> robots;  ///< key: path, effectors, chains
  std::map<std::string, std::shared_ptr<const std::vector<Episode>>> episode_sets;
  struct File {
    std::shared_ptr<const control::RobotDescription> robot;
    std::shared_ptr<const std::vector<Episode>> episodes;
    RunConfig config;
    RunInfo info;
  };
  std::map<std::string, File> target_files;
};

/// Checks the options of `sca batch` and builds the batch (loads the robot,
/// reads the target file or generates the random set); creates nothing.
/// Throws InputError as the command reports it. `cache` may be null.
BatchPlan planBatch(const BatchOptions& o, BatchCache* cache = nullptr);

struct BatchRunControl {
  bool handle_sigint = true;  ///< install StopOnSigint and clear the stop flag (false: the caller does)
};

/// Runs a planned batch into `o.out` (episodes.csv streamed, then
/// summary.json); uses o.out, o.threads and o.quiet. Returns the exit code of
/// `sca batch`: 0, 1 (safety failures), 130 (interrupted).
int runBatchPlan(const BatchPlan& plan, const BatchOptions& o, std::ostream& out, const BatchRunControl& control = {});

/// Records in `info` the effectors and chains a batch on `robot` uses
/// (`chains`: the --chains list, empty: all of the manifest's) and the
/// content hash of its model files and of `target_file` (may be empty).
void recordBatchInputs(RunInfo& info, const control::RobotDescription& robot, const std::string& chains,
                       const std::string& target_file);

/// The inputs two batch summaries must share to be shards of one batch (or
/// the same batch): config, parameters, robot, set and shard count.
bool sameBatchInputs(const SummaryHeader& a, const SummaryHeader& b);
/// The first of those inputs in which `a` and `b` differ, by its key in
/// summary.json ("input.seed", "params.yellow_zone", ...); empty when none does.
std::string batchInputDifference(const SummaryHeader& a, const SummaryHeader& b);

/// Refuses a summary that cannot be a complete shard of `sca batch`
/// (another command, interrupted, no content hash, episode and shard counts
/// out of range or not adding up); InputError "path:line:1: problem".
void checkShardSummary(const SummaryHeader& h, const std::string& path);

}  // namespace sca::runner
