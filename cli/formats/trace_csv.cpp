#include <sca/runner/input_error.hpp>
#include <sca/runner/text_io.hpp>
#include <sca/runner/trace_csv.hpp>

#include <cmath>
#include <fstream>
#include <limits>

namespace sca::runner {

namespace {
const char* const kAxes[3] = {"_x", "_y", "_z"};

bool isTextColumn(const std::string& c) { return c == "link_a" || c == "link_b" || c == "zone"; }

void appendOptional(std::string& line, bool have, double v) {
  line += ',';
  if (have) appendNumber(line, v);
}
}  // namespace

std::vector<std::string> traceColumns(const control::RobotDescription& robot) {
  std::vector<std::string> cols{"t"};
  for (const auto& j : robot.kin.q_names) cols.push_back("q_" + j);
  for (const auto& j : robot.kin.q_names) cols.push_back("qdot_" + j);
  for (const auto& e : robot.effector_names)
    for (const char* a : kAxes) cols.push_back(e + a);
  for (const auto& e : robot.effector_names) {
    cols.push_back("target_" + e + "_active");
    for (const char* a : kAxes) cols.push_back("target_" + e + a);
  }
  for (const auto& e : robot.effector_names)
    for (const char* a : kAxes) cols.push_back("interval_lo_" + e + a);
  for (const auto& e : robot.effector_names)
    for (const char* a : kAxes) cols.push_back("interval_hi_" + e + a);
  for (const char* c : {"min_distance", "link_a", "link_b", "f_x", "f_y", "f_z", "f_norm", "zone", "walking",
                        "emergency_stop"})
    cols.emplace_back(c);
  return cols;
}

TraceCsvWriter::TraceCsvWriter(std::ostream& out, const control::RobotDescription& robot) : out_(out), robot_(robot) {
  std::string header;
  for (const auto& c : traceColumns(robot)) {
    if (!header.empty()) header += ',';
    appendCsvField(header, c);
  }
  out_ << header << '\n';
  line_.reserve(4096);
}

void TraceCsvWriter::onStep(const StepView& s) {
  line_.clear();
  appendNumber(line_, s.t);
  const auto ne = robot_.effector_names.size();
  for (Eigen::Index i = 0; i < s.q->size(); ++i) {
    line_ += ',';
    appendNumber(line_, (*s.q)[i]);
  }
  // The command of this step (empty in the final row, which commands nothing).
  for (Eigen::Index i = 0; i < s.q->size(); ++i)
    appendOptional(line_, s.qdot != nullptr, s.qdot != nullptr ? (*s.qdot)[i] : 0.0);
  for (std::size_t e = 0; e < ne; ++e)
    for (int d = 0; d < 3; ++d) {
      const bool have = s.x_effector && e < s.x_effector->size();
      appendOptional(line_, have, have ? (*s.x_effector)[e][d] : 0.0);
    }
  for (std::size_t e = 0; e < ne; ++e) {
    const bool have = s.targets && e < s.targets->size();
    const bool active = have && (*s.targets)[e].active;
    line_ += active ? ",1" : ",0";
    for (int d = 0; d < 3; ++d) appendOptional(line_, active, active ? (*s.targets)[e].x_W[d] : 0.0);
  }
  const control::Diagnostics* g = s.diag;
  for (int side = 0; side < 2; ++side) {
    const std::vector<Vec3>* v = g ? (side == 0 ? &g->interval_lo : &g->interval_hi) : nullptr;
    for (std::size_t e = 0; e < ne; ++e)
      for (int d = 0; d < 3; ++d) {
        const bool have = v && e < v->size();
        appendOptional(line_, have, have ? (*v)[e][d] : 0.0);
      }
  }
  // The closest pair as the backend reported it (finest layer computed for it).
  const collision::ProximityReport* r = s.report;
  const auto& names = robot_.collision.link_names;
  auto linkName = [&](int l) { return l >= 0 && l < static_cast<int>(names.size()) ? names[l] : std::string(); };
  if (r && r->has_min) {
    appendOptional(line_, true, r->min.distance);
    line_ += ',';
    appendCsvField(line_, linkName(r->min.link_a));
    line_ += ',';
    appendCsvField(line_, linkName(r->min.link_b));
  } else if (g && g->has_pair) {
    appendOptional(line_, true, g->min_distance);
    line_ += ',';
    appendCsvField(line_, linkName(g->link_a));
    line_ += ',';
    appendCsvField(line_, linkName(g->link_b));
  } else {
    line_ += ",,,";
  }
  const Vec3 f = g ? g->f_virtual : Vec3::Zero();
  for (int d = 0; d < 3; ++d) appendOptional(line_, true, f[d]);
  appendOptional(line_, true, f.norm());
  line_ += ',';
  line_ += control::zoneName(g ? g->zone : control::Zone::Free);
  line_ += (g && g->walking) ? ",1" : ",0";
  line_ += (g && g->emergency_stop) ? ",1" : ",0";
  line_ += '\n';
  out_.write(line_.data(), static_cast<std::streamsize>(line_.size()));
}

int TraceTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return static_cast<int>(i);
  return -1;
}

TraceTable readTrace(const std::string& path) {
  checkInput(path, collision::InputKind::trace, path + ":1:1: cannot read trace");
  std::ifstream in(path);
  if (!in) throw InputError(path + ":1:1: cannot read trace");
  TraceTable t;
  std::string line;
  if (!std::getline(in, line)) throw InputError(path + ":1:1: empty trace");
  t.columns = splitCsvLine(line);
  t.numbers.assign(t.columns.size(), {});
  t.text.assign(t.columns.size(), {});
  long row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty()) continue;
    const auto f = splitCsvLine(line);
    if (f.size() != t.columns.size())
      throw InputError(path + ":" + std::to_string(row) + ":1: expected " + std::to_string(t.columns.size()) +
                       " fields, got " + std::to_string(f.size()));
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (isTextColumn(t.columns[i])) {
        t.text[i].push_back(f[i]);
        t.numbers[i].push_back(std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      double v = std::numeric_limits<double>::quiet_NaN();
      if (!f[i].empty() && !parseDouble(f[i], v))
        throw InputError(path + ":" + std::to_string(row) + ":1: column '" + t.columns[i] + "': not a number '" +
                         f[i] + "'");
      t.numbers[i].push_back(v);
    }
  }
  return t;
}

}  // namespace sca::runner
