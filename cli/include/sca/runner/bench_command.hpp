#pragma once
// `sca bench`: what sca costs on a given robot. Times, with steady_clock
// around each call, the whole-robot distance query (update + query) per
// backend over random in-limit postures, and the full control step (forward
// kinematics, distances, Jacobians at the closest points inside the
// controller, controller) per controller and backend in a closed loop.
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace sca::runner {

struct BenchOptions {
  std::string robot;        ///< model folder or robot.yaml
  std::string json;         ///< optional output file
  long samples = 20000;     ///< timed calls per measurement
  std::uint64_t seed = 1;
  bool samples_given = false;  ///< --samples was on the command line
  /// --param NAME=VALUE of the timed control steps (over robot.yaml's params)
  std::vector<std::string> params;
  // The robot against obstacles (--obstacles N > 0 times this instead).
  long obstacles = 0;             ///< spheres of the table top under the hands
  double obstacle_radius = 0.015; ///< [m]
  long moving = 100;              ///< moving spheres and capsules beside the table (0: no such row)
  bool no_scaling = false;        ///< skip the rows for 100 .. 100,000 spheres and the exponent
};

/// Prints a table (median, p99, p99.9 in microseconds); writes JSON with
/// distance_query_us.{ssl,fcl} and control_step_us.{ssl,fcl}, each with
/// median, p99, p999 (control_step_us.<backend> is the paper's controller;
/// every controller is under control_step_us.<backend>.controllers), and
/// params: the steps' controller parameters that differ from the defaults.
/// With o.obstacles > 0: the environment backends ("ssl", "fcl", "brute") on a table top of o.obstacles spheres under the
/// hands, in postures near rest, update() + query() per call; the fcl/ssl
/// ratio of the medians; the cost for 100 .. 100,000 spheres with the fitted
/// log-log exponent; o.moving moving obstacles beside the table (moved every
/// call). Default samples there: 2000 calls per row, fewer where a row would
/// take more than about 3 s (at least 20). JSON: obstacles.{count, radius,
/// calls, query_us, ratio_fcl_ssl, scaling, exponent, moving_us}.
int benchCommand(const BenchOptions& o, std::ostream& out);

}  // namespace sca::runner
