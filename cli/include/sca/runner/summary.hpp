#pragma once
// Episode rows (episodes.csv) and the run summary (summary.json, a contract:
// the keys of the issue keep their names and meaning). The summary is always
// computed from rows, so a merge of shards reproduces an unsharded run.
#include <sca/runner/episode.hpp>

#include <cstdint>
#include <istream>
#include <map>
#include <string>
#include <vector>

namespace sca::runner {

/// What produced a run; recorded in summary.json["input"] so that `sca plot`
/// can rerun an episode and `sca merge` can check that shards belong together.
struct RunInfo {
  std::string command;        ///< "run" or "batch"
  std::string target_file;    ///< absolute path; empty for `batch --robot`
  std::string robot;          ///< robot model path as loaded
  std::string srdf;
  long episode = -1;          ///< `run`: the episode index
  std::string episode_name;
  long random_n = 0;          ///< `batch --robot`: the random set
  std::uint64_t seed = 0;
  double clearance = 0.0;
  double random_duration = 0.0;
  double retarget_min = 0.0, retarget_max = 0.0;  ///< [s] the random set's re-targeting interval (0: off)
  long shard_k = 0, shard_n = 1;
  long sweep_episodes = 0;    ///< episodes over all shards
  std::string effectors;      ///< `batch`: the effector links in use, comma-separated
  std::string chains;         ///< `batch`: the manifest's chains the controller may move, comma-separated
  std::string content_hash;   ///< `batch`: contentHash() of the model files and the target file
  bool interrupted = false;   ///< `batch` stopped by SIGINT: the rows are the episodes that finished
};

/// Running totals over episode rows, added in episode order.
struct SummaryTotals {
  long episodes = 0, steps = 0, targets_total = 0, targets_reached = 0;
  long red_zone_violations = 0, emergency_stops = 0, nan_count = 0, joint_limit_violations = 0;
  long unreachable = 0, reached = 0, walked = 0;
  double min_distance = 0.0, max_final_error = 0.0;  ///< valid when episodes > 0
  double time_to_reach_weighted = 0.0;               ///< sum of mean_time_to_reach * targets_reached
  double peak_qdot_jump = 0.0, peak_acceleration = 0.0, peak_jerk = 0.0;
  long acceleration_limit_violations = 0, jerk_limit_violations = 0, chatter_steps = 0, chatter_episodes = 0;
  // sim = "mujoco" (zero otherwise)
  long sim_contacts = 0, sim_contact_episodes = 0, sim_distance_unmatched = 0;
  double sim_max_penetration = 0.0, tracking_error_max = 0.0, tracking_error_sq_steps = 0.0;
  double effector_tracking_max = 0.0, sim_distance_max_diff = 0.0;
  // obstacles (counted apart from the failures; summary.json "obstacles")
  double obstacle_min_distance = 0.0;
  long obstacle_red_zone_episodes = 0, obstacle_stops = 0, obstacle_unavoidable = 0, obstacle_unavoidable_episodes = 0;
  long obstacle_avoidable_red = 0, targets_total_avoidable = 0, targets_reached_avoidable = 0;
  void add(const EpisodeResult& r);
  bool safetyFailure() const {
    return red_zone_violations > 0 || emergency_stops > 0 || nan_count > 0 || joint_limit_violations > 0;
  }
};

std::string episodesCsvHeader();  ///< without newline
std::string episodeCsvRow(long index, const EpisodeResult& r);  ///< with newline
/// Parses one data row; throws InputError "file:line:1: problem".
void parseEpisodeRow(const std::string& line, const std::string& file, long line_no, long& index,
                     EpisodeResult& r);
/// Reads a shard's episodes.csv (the header, then the rows) and refuses it
/// unless it holds exactly the episodes k, k+n, ... below `sweep_episodes`
/// of shard k/n, in order, each once, each row passing checkEpisodeRow.
/// Returns the number of rows; throws InputError "path:line:1: problem".
long checkShardEpisodes(std::istream& in, const std::string& path, long shard_k, long shard_n, long sweep_episodes);

/// Refuses a row no run writes (NaN or infinite numbers, negative counts,
/// an unknown status or one that contradicts the counts, flags other than
/// 0/1 are caught by parseEpisodeRow): throws InputError "`at`problem".
void checkEpisodeRow(const EpisodeResult& r, const std::string& at);

std::string summaryJson(const SummaryTotals& t, const RunConfig& config, const RunInfo& info, double wall_s);
/// The human table printed on stdout.
std::string summaryTable(const SummaryTotals& t, const RunConfig& config, double wall_s);

/// Reads back the config and input of a summary.json (throws InputError).
struct SummaryHeader {
  RunConfig config;
  RunInfo info;
  double wall_s = 0.0;
  long episodes = 0;
  /// The line of each key read, by its path in the file ("seed" is "input.seed").
  std::map<std::string, int> lines;
  int lineOf(const std::string& key) const {
    const auto it = lines.find(key);
    return it == lines.end() ? 1 : it->second;
  }
};
SummaryHeader readSummaryHeader(const std::string& path);

}  // namespace sca::runner
