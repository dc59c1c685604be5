#pragma once
// The sca sub-commands as library functions (cli/main.cpp only parses flags).
// Each returns the exit code: 0 success, 1 finished with safety failures;
// bad input throws InputError (exit code 2) before any output is created.
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace sca::runner {

struct RunOptions {
  std::string file;
  long episode = 0;
  std::string controller, backend;  ///< empty: from the target file
  std::string sim;                  ///< empty: kinematic; "mujoco": physics simulation
  std::string preset;               ///< --preset (empty: none), applied before the params
  std::vector<std::string> params;  ///< --param NAME=VALUE, in order
  std::string obstacles;            ///< --obstacles FILE: added to every episode (empty: none)
  std::string out;
};
int runCommand(const RunOptions& o, std::ostream& out);

struct BatchOptions {
  std::string file;                 ///< a target file, or
  std::string robot;                ///< a model with --random N --seed S
  long random = 0;
  std::uint64_t seed = 1;
  bool seed_given = false;          ///< --seed was on the command line
  double clearance = -1.0;          ///< < 0: the yellow zone
  double duration = 0.0;            ///< <= 0: the default
  std::string retarget_every;       ///< "MIN,MAX" or "S" [s]: re-targeting of the random set (empty: off)
  bool clearance_given = false;     ///< --clearance was on the command line (then it must be in [0, 1])
  bool duration_given = false;      ///< --duration was on the command line (then it must be in (0, 3600])
  std::string controller, backend;
  std::string sim;                  ///< empty: kinematic; "mujoco": physics simulation
  std::string effectors;            ///< "A,B": effector links (with --robot); empty: the manifest's
  std::string chains;               ///< "torso,left_arm": the manifest's chains to move (with --robot); empty: all
  std::string shard;                ///< "K/N", empty: 0/1
  int threads = 0;                  ///< <= 0: hardware concurrency
  bool quiet = false;
  std::string preset;               ///< --preset (empty: none), applied before the params
  std::vector<std::string> params;  ///< --param NAME=VALUE, in order
  std::string obstacles;            ///< --obstacles FILE: added to every episode (empty: none)
  std::string out;
};
int batchCommand(const BatchOptions& o, std::ostream& out);

struct MergeOptions {
  std::vector<std::string> dirs;
  std::string out;
};
int mergeCommand(const MergeOptions& o, std::ostream& out);

struct CompareOptions {
  std::string robot;
  long samples = 1000;
  std::uint64_t seed = 1;
  std::string trace;                ///< optional trace.csv whose postures are added
  std::string json;                 ///< optional output
  double query_radius = 0.2;
  double warning_zone = 0.1;
};
int compareDistanceCommand(const CompareOptions& o, std::ostream& out);

struct PlotOptions {
  std::string dir;
  std::string out_dir;              ///< empty: dir
  std::string effector;             ///< empty: the first effector with targets
};
int plotCommand(const PlotOptions& o, std::ostream& out);

struct ModelOptions {
  std::string model;
  std::string svg;
};
int modelCommand(const ModelOptions& o, std::ostream& out);

/// "K/N" -> (K, N); throws InputError.
void parseShard(const std::string& text, long& k, long& n);
/// --retarget-every "MIN,MAX" or "S" (seconds, 0 < MIN <= MAX <= 3600); throws InputError.
void parseRetargetEvery(const std::string& text, double& min, double& max);

}  // namespace sca::runner
