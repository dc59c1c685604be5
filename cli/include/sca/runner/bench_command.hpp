#pragma once
// `sca bench`: what sca costs on a given robot. Times, with steady_clock
// around each call, the whole-robot distance query (update + query) per
// backend over random in-limit postures, and the full control step (forward
// kinematics, distances, Jacobians at the closest points inside the
// controller, controller) per controller and backend in a closed loop.
#include <cstdint>
#include <ostream>
#include <string>

namespace sca::runner {

struct BenchOptions {
  std::string robot;        ///< model folder or robot.yaml
  std::string json;         ///< optional output file
  long samples = 20000;     ///< timed calls per measurement
  std::uint64_t seed = 1;
};

/// Prints a table (median, p99, p99.9 in microseconds); writes JSON with
/// distance_query_us.{ssl,fcl} and control_step_us.{ssl,fcl}, each with
/// median, p99, p999 (control_step_us.<backend> is the paper's controller;
/// every controller is under control_step_us.<backend>.controllers).
int benchCommand(const BenchOptions& o, std::ostream& out);

}  // namespace sca::runner
