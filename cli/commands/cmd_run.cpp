// sca run FILE --out DIR: one episode with a per-step trace.
#include <sca/runner/commands.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/obstacle_file.hpp>
#include <sca/runner/output_folder.hpp>
#include <sca/runner/parallel_runner.hpp>
#include <sca/runner/summary.hpp>
#include <sca/runner/target_file.hpp>
#include <sca/runner/text_io.hpp>
#include <sca/runner/trace_csv.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

namespace sca::runner {

namespace fs = std::filesystem;

int runCommand(const RunOptions& o, std::ostream& out) {
  TargetFile tf = readTargetFile(o.file);
  if (!o.controller.empty()) {
    checkControllerName(o.controller, "--controller");
    tf.config.controller = o.controller;
  }
  if (!o.backend.empty()) {
    checkBackendName(o.backend, "--backend");
    tf.config.backend = o.backend;
  }
  if (!o.sim.empty()) {
    checkSimName(o.sim, "--sim");
    tf.config.sim = o.sim;
  }
  applyParamOverrides(o.preset, o.params, tf.config);
  const long n = static_cast<long>(tf.episodes.size());
  if (n == 0) throw InputError(o.file + ":1:1: the target file has no episodes");
  if (o.episode < 0 || o.episode >= n)
    throw InputError("--episode: " + std::to_string(o.episode) + " is out of range (the file has " +
                     std::to_string(n) + " episode" + (n == 1 ? "" : "s") + ", 0.." + std::to_string(n - 1) + ")");
  checkOutputDir(o.out);
  std::vector<std::string> inputs = tf.robot.files;
  inputs.push_back(o.file);
  inputs.push_back(tf.robot_path);
  if (!o.obstacles.empty()) inputs.push_back(o.obstacles);
  refuseInputAsOutputDir("--out", o.out, {"trace.csv", "summary.json", "run.html", kLockFile, kIncompleteMarker},
                         inputs);
  Episode& episode = tf.episodes[static_cast<std::size_t>(o.episode)];
  if (!o.obstacles.empty()) {
    auto more = readObstacleFile(o.obstacles);
    episode.obstacles.insert(episode.obstacles.end(), more.begin(), more.end());
  }
  EpisodeRunner runner(tf.robot, tf.config);  // may throw for a bad robot/config: before DIR exists
  if (const std::string w = control::restPostureWarning(tf.robot, tf.config.params.yellow_zone); !w.empty())
    std::cerr << w << "\n";

  OutputFolder folder(o.out, {"summary.json", "trace.csv", "run.html"});
  const auto t0 = std::chrono::steady_clock::now();
  AtomicFile trace((fs::path(o.out) / "trace.csv").string());
  TraceCsvWriter sink(trace.stream(), tf.robot);
  // SIGINT / SIGTERM: the episode ends at the current step; the trace up to it is kept, the summary says so.
  clearStopRequest();
  EpisodeResult result;
  {
    StopOnSigint on_signal;
    runner.stopOnRequest(true);
    result = runner.run(episode, &sink);
  }
  trace.commit();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  SummaryTotals totals;
  totals.add(result);
  RunInfo info;
  info.command = "run";
  info.target_file = fs::absolute(o.file).lexically_normal().string();
  info.robot = tf.robot_path;
  info.srdf = tf.srdf_path;
  info.episode = o.episode;
  info.episode_name = episode.name;
  info.sweep_episodes = 1;
  info.interrupted = result.interrupted;
  writeFileAtomic((fs::path(o.out) / "summary.json").string(), summaryJson(totals, tf.config, info, wall_s));
  folder.finish();
  if (result.interrupted) {
    std::fprintf(stderr, "sca run: interrupted at t = %g s; %s holds the trace up to there\n",
                 static_cast<double>(result.steps) * tf.config.dt, (fs::path(o.out) / "trace.csv").string().c_str());
    return 128 + stopSignal();  // the shell's convention: 130 SIGINT, 143 SIGTERM
  }
  out << "episode " << o.episode << " (" << episode.name << "): " << result.status << "\n"
      << summaryTable(totals, tf.config, wall_s) << "wrote " << (fs::path(o.out) / "trace.csv").string() << ", "
      << (fs::path(o.out) / "summary.json").string() << "\n";
  return totals.safetyFailure() ? 1 : 0;
}

}  // namespace sca::runner
