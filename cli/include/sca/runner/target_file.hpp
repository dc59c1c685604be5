#pragma once
// Target files (YAML): the robot, controller, backend, timing and a list of
// episodes with timed targets per effector, and/or a random target set.
// Strict: every problem throws InputError "file:line:col: problem" (1-based)
// before anything runs. Format: README.md, examples in models/asimo/.
#include <sca/runner/episode.hpp>
#include <sca/runner/summary.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace sca::runner {

struct RandomSpec {
  bool enabled = false;
  int n = 0;
  std::uint64_t seed = 1;
  double clearance = 0.05;  ///< [m] minimum distance of the target postures (default: yellow zone)
  double duration = 0.0;    ///< [s] 0: RunConfig::duration
  double retarget_min = 0.0;  ///< [s] interactive re-targeting interval (0: off; Retarget in episode.hpp)
  double retarget_max = 0.0;  ///< [s]
  double retarget_until = 0.0;  ///< [s] no new target from this time on (0: the episode's end)
};

struct TargetFile {
  std::string path;          ///< the file as given
  std::string robot_path;    ///< resolved against the file's folder
  std::string srdf_path;     ///< resolved; empty when none
  std::string description;
  control::RobotDescription robot;
  RunConfig config;
  std::vector<Episode> episodes;  ///< the listed episodes, then the random ones
  int listed_episodes = 0;
  RandomSpec random;
};

/// Reads and validates a target file (loads the robot it names).
TargetFile readTargetFile(const std::string& path);
/// Same from text; `source` names it in messages, relative paths resolve against `base_dir`.
TargetFile parseTargetFile(const std::string& yaml, const std::string& source, const std::string& base_dir);

/// Throw InputError("<what>: unknown controller 'x' (known: ...)") for unknown names.
void checkControllerName(const std::string& name, const std::string& what);
/// Backend names: collision::backendNames() (sca/collision/backend.hpp).
void checkBackendName(const std::string& name, const std::string& what);
/// Known simulations ("kinematic", "mujoco") and the same check.
const std::vector<std::string>& simNames();
void checkSimName(const std::string& name, const std::string& what);
/// A random set's re-targeting stream: the interval at least dt, and the
/// targets in all bounded (memory). Throws InputError with the problem.
void checkRetarget(long n, int effectors, double min_interval, double horizon, double dt);
/// Validates the timing and parameters of a config (after command-line overrides).
void checkRunConfig(const RunConfig& config, const std::string& what);

/// A preset of control::applyControllerPreset ("paper", "full"); unknown names
/// throw InputError("<what>: unknown preset 'x' (known: ...)").
void applyPreset(const std::string& name, control::ControllerParams& params, const std::string& what);
/// The command-line overrides of `sca run` / `sca batch`: --preset NAME (if
/// not empty), then every --param NAME=VALUE in order (NAME a field of
/// control::controllerParamFields(), VALUE checked as the target-file reader
/// checks it). Throws InputError naming --preset or --param.
void applyParamOverrides(const std::string& preset, const std::vector<std::string>& overrides, RunConfig& config);

/// Loads a robot for commands that take --robot; errors become InputError.
control::RobotDescription loadRobotOrThrow(const std::string& path, const std::string& what);

/// "" when the robot has at least one link pair to measure; otherwise why
/// not. A model in which every pair is excluded (neighbours, the sidecar's
/// exclude_pairs, the SRDF) or rigid would report a minimum distance it never
/// measured: the commands that run or time episodes refuse it.
std::string noPairsProblem(const control::RobotDescription& robot);

/// What a batch over target file `file` records in summary.json["input"]:
/// the file, its robot and SRDF, and its random set.
void recordTargetFile(RunInfo& info, const TargetFile& tf, const std::string& file);

}  // namespace sca::runner
