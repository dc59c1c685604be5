#pragma once
// Obstacles in target files and obstacle files (YAML): spheres, capsules and
// point sets (ASCII XYZ, PLY), static, at a constant velocity or through timed
// waypoints, and a generated set that crosses the workspace in front of the
// robot. Strict like the target file: every problem throws InputError
// "file:line:col: problem". Format: README.md, "Obstacles".
#include <sca/control/robot.hpp>
#include <sca/loop/world.hpp>

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <string>
#include <vector>

namespace sca::runner {

/// An `obstacles:` list. `what` names the node in messages ("obstacles",
/// "episodes[2].obstacles"); point files resolve against base_dir.
std::vector<loop::WorldObstacle> parseObstacleList(const YAML::Node& node, const std::string& source,
                                                   const std::string& base_dir, const std::string& what);

/// `random_obstacles:`: n_per_episode objects per episode, each crossing the
/// workspace in front of the robot on a straight line at a speed drawn from
/// [speed_min, speed_max], starting at a random time within the episode.
struct RandomObstacleSpec {
  bool enabled = false;
  int n_per_episode = 3;
  double speed_min = 0.1, speed_max = 0.5;    ///< [m/s]
  double radius_min = 0.03, radius_max = 0.06;  ///< [m]
  std::string kind = "sphere";                ///< sphere, capsule or mixed
  std::uint64_t seed = 1;
};
RandomObstacleSpec parseRandomObstacles(const YAML::Node& node, const std::string& source);
/// The generated objects of episode `index` (deterministic from the seed and
/// the index; `duration` the episode's length [s]).
std::vector<loop::WorldObstacle> randomObstacles(const control::RobotDescription& robot, const RandomObstacleSpec& spec,
                                                 int index, double duration);

/// A file that holds an `obstacles:` list only (`sca run/batch --obstacles FILE`).
std::vector<loop::WorldObstacle> readObstacleFile(const std::string& path);

/// Points of an ASCII XYZ or PLY file (ascii, binary_little_endian; vertex
/// x y z as float or double). format: "xyz", "ply" or "" (by the extension).
/// Throws InputError "path:line:col: problem".
std::vector<control::Vec3> readPointFile(const std::string& path, const std::string& format);

}  // namespace sca::runner
