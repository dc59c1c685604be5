// The study table of `sca sweep` (study.csv), its timings (timings.csv) and
// its plots (an SVG per swept parameter).
#include <sca/runner/input_error.hpp>
#include <sca/runner/svg.hpp>
#include <sca/runner/sweep.hpp>
#include <sca/runner/text_io.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>

namespace sca::runner {

namespace fs = std::filesystem;

namespace {

/// summary.json keys copied into the table, in column order.
const char* const kFigures[] = {"episodes",        "steps",          "targets_total",     "targets_reached",
                                "reached_episodes", "unreachable",   "red_zone_violations", "emergency_stops",
                                "min_distance_m",  "max_final_error_m", "mean_time_to_reach_s", "peak_jerk_rad_s3",
                                "peak_acceleration_rad_s2", "nan_count", "joint_limit_violations", "walked_episodes",
                                "safety_failure"};

/// A figure as summary.json writes it ("" for null or absent).
std::string scalar(const YAML::Node& root, const char* key) {
  const YAML::Node n = root[key];
  if (!n.IsDefined() || !n.IsScalar() || n.Scalar() == "null") return "";
  return n.Scalar();
}

YAML::Node loadSummary(const std::string& path) {
  try {
    return YAML::Load(readInput(path, collision::InputKind::summary, path + ":1:1: cannot read summary"));
  } catch (const YAML::Exception& e) {
    throw InputError(oneLine(path + ":1:1: cannot read summary: " + e.what()));
  }
}

std::string runSummaryPath(const std::string& out_dir, const SweepRun& run) {
  return (fs::path(out_dir) / "runs" / run.id / "summary.json").string();
}

}  // namespace

std::string studyCsv(const SweepSpec& spec, const std::vector<bool>& complete, const std::string& out_dir) {
  std::string s = "run,status,robot,controller,set,seed";
  for (const std::string& g : spec.grid) s += "," + g;
  s += ",reach_rate";
  for (const char* f : kFigures) s += std::string(",") + f;
  s += '\n';
  for (std::size_t i = 0; i < spec.runs.size(); ++i) {
    const SweepRun& run = spec.runs[i];
    appendCsvField(s, run.id);
    s += complete[i] ? ",complete," : ",missing,";
    appendCsvField(s, run.robot);
    s += ',';
    appendCsvField(s, run.controller);
    s += ',';
    appendCsvField(s, run.set);
    s += ',' + run.seed;
    for (double v : run.values) {
      s += ',';
      appendNumber(s, v);
    }
    if (!complete[i]) {
      for (std::size_t k = 0; k <= sizeof(kFigures) / sizeof(kFigures[0]); ++k) s += ',';
      s += '\n';
      continue;
    }
    const YAML::Node root = loadSummary(runSummaryPath(out_dir, run));
    double reached = 0.0, total = 0.0;
    s += ',';
    if (parseDouble(scalar(root, "targets_reached"), reached) && parseDouble(scalar(root, "targets_total"), total) &&
        total > 0.0)
      appendNumber(s, reached / total);
    for (const char* f : kFigures) {
      s += ',';
      appendCsvField(s, scalar(root, f));
    }
    s += '\n';
  }
  return s;
}

std::string timingsCsv(const SweepSpec& spec, const std::vector<bool>& complete, const std::string& out_dir,
                       double* wall_sum) {
  std::string s = "run,status,batch_wall_s\n";
  double sum = 0.0;
  for (std::size_t i = 0; i < spec.runs.size(); ++i) {
    appendCsvField(s, spec.runs[i].id);
    s += complete[i] ? ",complete," : ",missing,";
    if (complete[i]) {
      const std::string w = scalar(loadSummary(runSummaryPath(out_dir, spec.runs[i])), "wall_s");
      double v = 0.0;
      if (parseDouble(w, v)) sum += v;
      s += w;
    }
    s += '\n';
  }
  if (wall_sum) *wall_sum = sum;
  return s;
}

std::vector<std::pair<std::string, std::string>> studyPlots(const SweepSpec& spec, const std::string& study_csv) {
  // Read the table back: one place decides what a row says.
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> header;
  {
    std::size_t pos = 0;
    while (pos < study_csv.size()) {
      const std::size_t end = study_csv.find('\n', pos);
      const std::string line = study_csv.substr(pos, end - pos);
      pos = end == std::string::npos ? study_csv.size() : end + 1;
      if (header.empty())
        header = splitCsvLine(line);
      else
        rows.push_back(splitCsvLine(line));
    }
  }
  auto column = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  auto number = [](const std::string& text) {
    double v = 0.0;
    return parseDouble(text, v) ? v : std::numeric_limits<double>::quiet_NaN();
  };
  struct Figure {
    const char* column;
    const char* title;
    const char* ylabel;
    double scale;
  };
  const Figure figures[] = {{"reach_rate", "Reach rate (targets within the tolerance)", "reached [fraction]", 1.0},
                            {"red_zone_violations", "Red-zone episodes", "episodes", 1.0},
                            {"min_distance_m", "Minimum distance over the run", "distance [mm]", 1000.0},
                            {"peak_jerk_rad_s3", "Peak jerk", "jerk [rad/s^3]", 1.0}};
  const char* const palette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                                 "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  constexpr std::size_t kLegendMax = 12;

  std::vector<std::pair<std::string, std::string>> plots;
  for (std::size_t g = 0; g < spec.grid.size(); ++g) {
    const std::string& param = spec.grid[g];
    const std::size_t xcol = column(param);
    // A line per combination of the other inputs (robot, controller, set, seed, other parameters).
    std::vector<std::size_t> key_cols = {column("robot"), column("controller"), column("set"), column("seed")};
    for (std::size_t h = 0; h < spec.grid.size(); ++h)
      if (h != g) key_cols.push_back(column(spec.grid[h]));
    std::map<std::string, std::size_t> group_of;
    std::vector<std::string> labels;
    std::vector<std::vector<std::size_t>> members;
    std::size_t distinct = 0;
    {
      std::vector<std::string> xs;
      for (const auto& r : rows)
        if (std::find(xs.begin(), xs.end(), r[xcol]) == xs.end()) xs.push_back(r[xcol]);
      distinct = xs.size();
    }
    if (distinct < 2) continue;
    // Labels name only the inputs that differ between rows.
    std::vector<bool> varies(key_cols.size(), false);
    for (std::size_t k = 0; k < key_cols.size(); ++k)
      for (const auto& r : rows) varies[k] = varies[k] || r[key_cols[k]] != rows.front()[key_cols[k]];
    for (std::size_t i = 0; i < rows.size(); ++i) {
      std::string key, label;
      for (std::size_t k = 0; k < key_cols.size(); ++k) {
        const std::string& v = rows[i][key_cols[k]];
        key += v + '\x1f';
        if (v.empty() || !varies[k]) continue;
        const bool named = k >= 4 || k == 3;  // seed and parameters: "name=value"
        label += (label.empty() ? "" : " / ") + (named ? header[key_cols[k]] + "=" + v : v);
      }
      auto [it, fresh] = group_of.emplace(key, labels.size());
      if (fresh) {
        labels.push_back(label);
        members.emplace_back();
      }
      members[it->second].push_back(i);
    }
    std::vector<svg::Panel> panels;
    for (const Figure& fig : figures) {
      svg::Panel p;
      p.title = fig.title;
      p.xlabel = param;
      p.ylabel = fig.ylabel;
      const std::size_t ycol = column(fig.column);
      for (std::size_t grp = 0; grp < members.size(); ++grp) {
        std::vector<std::pair<double, double>> pts;
        for (std::size_t i : members[grp]) pts.emplace_back(number(rows[i][xcol]), number(rows[i][ycol]) * fig.scale);
        std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
        svg::Series s;
        for (const auto& [x, y] : pts) {
          s.x.push_back(x);
          s.y.push_back(y);  // a missing run is NaN: a gap in the line
        }
        s.color = palette[grp % (sizeof(palette) / sizeof(palette[0]))];
        s.dashed = (grp / (sizeof(palette) / sizeof(palette[0]))) % 2 == 1;
        if (panels.empty() && grp < kLegendMax) s.label = labels[grp];  // the legend once, above the first panel
        if (panels.empty() && grp == kLegendMax) s.label = "... (" + std::to_string(members.size() - kLegendMax) + " more)";
        p.series.push_back(std::move(s));
        svg::Series m = p.series.back();
        m.markers = true;
        m.label.clear();
        p.series.push_back(std::move(m));
      }
      panels.push_back(std::move(p));
    }
    // Wide enough for the legend row (svg.cpp: 46 px per entry plus 5.6 px per character).
    double legend = 0.0;
    for (const svg::Series& se : panels.front().series)
      if (!se.label.empty()) legend += 46.0 + 5.6 * static_cast<double>(se.label.size());
    const double width = std::max(720.0, legend + 78.0 + 24.0 + 8.0);
    plots.emplace_back(param + ".svg", svg::render(panels, "sca sweep: " + param + " (" + std::to_string(rows.size()) +
                                                               " runs)", width));
  }
  return plots;
}

}  // namespace sca::runner
