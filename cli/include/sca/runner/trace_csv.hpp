#pragma once
// A TraceSink writing one CSV row per control step (sca run's trace.csv).
// Columns: t, q_<joint>..., <eff>_x/y/z, target_<eff>_active/x/y/z,
// interval_lo_<eff>_x/y/z, interval_hi_<eff>_x/y/z, min_distance, link_a,
// link_b, f_x, f_y, f_z, f_norm, zone, walking, emergency_stop.
// Values not available in a step (no pair in range, no task interval) are empty.
// The last row is the posture after the last step (TraceSink::onFinal).
#include <sca/runner/episode.hpp>

#include <ostream>
#include <string>
#include <vector>

namespace sca::runner {

std::vector<std::string> traceColumns(const control::RobotDescription& robot);

class TraceCsvWriter : public TraceSink {
 public:
  TraceCsvWriter(std::ostream& out, const control::RobotDescription& robot);  ///< writes the header
  void onStep(const StepView& step) override;
  void onFinal(const StepView& final) override { onStep(final); }

 private:
  std::ostream& out_;
  const control::RobotDescription& robot_;
  std::string line_;
};

/// A trace read back: column names and numeric columns (empty cells are NaN;
/// text columns link_a, link_b, zone are kept as text).
struct TraceTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> numbers;     ///< per column
  std::vector<std::vector<std::string>> text;   ///< per column (only for text columns)
  int column(const std::string& name) const;    ///< -1 when absent
  std::size_t rows() const { return numbers.empty() ? 0 : numbers[0].size(); }
};
TraceTable readTrace(const std::string& path);  ///< throws InputError

}  // namespace sca::runner
