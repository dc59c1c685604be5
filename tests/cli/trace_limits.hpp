#pragma once
// An independent check of a command stream: reads a trace.csv written by the
// binary (not the controller's state) and checks every limit of the robot by
// finite differences of consecutive commands (from rest).
#include <sca/control/robot.hpp>
#include <sca/runner/trace_csv.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace sca::testing {

struct LimitCheck {
  long steps = 0;
  long velocity = 0, acceleration = 0, jerk = 0, position = 0;  // steps with some joint beyond its limit
  double peak_acceleration = 0.0, peak_jerk = 0.0, min_distance = 1e9;
  std::string first;  // the first violation, readable
  long violations() const { return velocity + acceleration + jerk + position; }
};

inline LimitCheck checkTraceLimits(const std::string& trace_csv, const control::RobotDescription& robot,
                                   double dt) {
  const runner::TraceTable t = runner::readTrace(trace_csv);
  const auto& kin = robot.kin;
  control::VecX a_max = robot.qddot_max, j_max = robot.qdddot_max;
  if (a_max.size() != kin.nq) control::defaultMotionLimits(robot, a_max, j_max);
  std::vector<int> qc, vc;
  for (const auto& n : kin.q_names) {
    qc.push_back(t.column("q_" + n));
    vc.push_back(t.column("qdot_" + n));
  }
  const int dcol = t.column("min_distance");
  LimitCheck c;
  const std::size_t rows = t.numbers.empty() ? 0 : t.numbers[0].size();
  std::vector<double> v_prev(static_cast<std::size_t>(kin.nq), 0.0), a_prev(static_cast<std::size_t>(kin.nq), 0.0);
  const double rel = 1e-9, slack = 1e-9;
  auto note = [&](const char* what, std::size_t row, int i, double value, double limit) {
    if (!c.first.empty()) return;
    std::ostringstream o;
    o << what << " of " << kin.q_names[static_cast<std::size_t>(i)] << " at row " << row + 2 << ": " << value
      << " > " << limit;
    c.first = o.str();
  };
  for (std::size_t r = 0; r < rows; ++r) {
    if (dcol >= 0 && std::isfinite(t.numbers[static_cast<std::size_t>(dcol)][r]))
      c.min_distance = std::min(c.min_distance, t.numbers[static_cast<std::size_t>(dcol)][r]);
    bool pos_bad = false;
    for (int i = 0; i < kin.nq; ++i) {
      const double q = t.numbers[static_cast<std::size_t>(qc[static_cast<std::size_t>(i)])][r];
      if (q < kin.q_lower[i] - slack || q > kin.q_upper[i] + slack) {
        pos_bad = true;
        note("position", r, i, q, q < kin.q_lower[i] ? kin.q_lower[i] : kin.q_upper[i]);
      }
    }
    c.position += pos_bad ? 1 : 0;
    const double v0 = t.numbers[static_cast<std::size_t>(vc[0])][r];
    if (!std::isfinite(v0)) continue;  // the final posture commands nothing
    ++c.steps;
    bool vb = false, ab = false, jb = false;
    for (int i = 0; i < kin.nq; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const double v = t.numbers[static_cast<std::size_t>(vc[ui])][r];
      const double a = (v - v_prev[ui]) / dt, j = (a - a_prev[ui]) / dt;
      c.peak_acceleration = std::max(c.peak_acceleration, std::abs(a));
      c.peak_jerk = std::max(c.peak_jerk, std::abs(j));
      if (std::abs(v) > kin.qdot_max[i] * (1 + rel)) {
        vb = true;
        note("velocity", r, i, std::abs(v), kin.qdot_max[i]);
      }
      if (std::abs(a) > a_max[i] * (1 + rel) + slack) {
        ab = true;
        note("acceleration", r, i, std::abs(a), a_max[i]);
      }
      if (std::abs(j) > j_max[i] * (1 + rel) + slack) {
        jb = true;
        note("jerk", r, i, std::abs(j), j_max[i]);
      }
      v_prev[ui] = v;
      a_prev[ui] = a;
    }
    c.velocity += vb ? 1 : 0;
    c.acceleration += ab ? 1 : 0;
    c.jerk += jb ? 1 : 0;
  }
  return c;
}

}  // namespace sca::testing
