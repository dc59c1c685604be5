// sca plot DIR: figures like the paper's Fig. 6 from a `sca run` folder.
// (a) the effector's XY path with (trace.csv) and without avoidance (the
// episode rerun with controller `none`); (b) over time: the distance of the two
// closest model pairs, the virtual force |f| (eq. 6) and the effector's Y with
// the task-interval borders, zone thresholds dashed; (c) the velocity and the
// acceleration of the joint with the largest acceleration, by finite
// differences of the commands in trace.csv, with the robot's limits.
//
// The per-pair distances are not in trace.csv (it keeps the minimum pair
// only), so the episode is also rerun with the recorded controller; runs are
// deterministic, and the rerun's minimum is checked against the trace.
#include <sca/runner/commands.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/output_folder.hpp>
#include <sca/runner/summary.hpp>
#include <sca/runner/svg.hpp>
#include <sca/runner/target_file.hpp>
#include <sca/runner/text_io.hpp>
#include <sca/runner/trace_csv.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>

namespace sca::runner {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Per step: the finest-layer distance of every link pair in the report.
struct PairRecorder : TraceSink {
  std::vector<double> t, min_distance;
  std::vector<double> obstacle;  // the closest robot-obstacle distance (NaN without obstacles)
  bool has_obstacles = false;
  std::map<std::pair<int, int>, std::vector<double>> pairs;
  void onStep(const StepView& s) override {
    const std::size_t k = t.size();
    t.push_back(s.t);
    min_distance.push_back(s.report && s.report->has_min ? s.report->min.distance : kNaN);
    const bool world = s.loop != nullptr && s.loop->hasObstacles();
    has_obstacles = has_obstacles || world;
    obstacle.push_back(world && s.loop->environmentReport().has_min ? s.loop->environmentReport().min.distance : kNaN);
    if (!s.report) return;
    std::map<std::pair<int, int>, std::pair<double, double>> step;  // (coarse, fine)
    for (const auto& e : s.report->entries) {
      auto& v = step.try_emplace({e.link_a, e.link_b}, INFINITY, INFINITY).first->second;
      double& d = e.layer == collision::Layer::Fine ? v.second : v.first;
      d = std::min(d, e.distance);
    }
    for (const auto& [key, v] : step) {
      auto& series = pairs[key];
      series.resize(k + 1, kNaN);
      series[k] = std::isfinite(v.second) ? v.second : v.first;
    }
  }
  void onFinal(const StepView& s) override { onStep(s); }  // the trace's last row
};

struct PathRecorder : TraceSink {
  int effector = 0;
  std::vector<double> x, y;
  void onStep(const StepView& s) override {
    x.push_back((*s.x_effector)[static_cast<std::size_t>(effector)].x());
    y.push_back((*s.x_effector)[static_cast<std::size_t>(effector)].y());
  }
  void onFinal(const StepView& s) override { onStep(s); }
};

const std::vector<double>& column(const TraceTable& t, const std::string& name, const std::string& file) {
  const int c = t.column(name);
  if (c < 0) throw InputError(file + ":1:1: no column '" + name + "'");
  return t.numbers[static_cast<std::size_t>(c)];
}

std::string lower(std::string s) {
  for (auto& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

/// The effector plotted: --effector, else the episode's first target's.
int plotEffector(const PlotOptions& o, const control::RobotDescription& robot, const Episode& episode) {
  if (!o.effector.empty()) {
    const auto it = std::find(robot.effector_names.begin(), robot.effector_names.end(), o.effector);
    if (it == robot.effector_names.end()) throw InputError("--effector: unknown effector '" + o.effector + "'");
    return static_cast<int>(it - robot.effector_names.begin());
  }
  return episode.targets.empty() ? 0 : episode.targets.front().effector;
}

// Reruns: the recorded controller (pair distances) and `none` (no avoidance).
void rerunEpisode(const control::RobotDescription& robot, RunConfig cfg, const Episode& episode, PairRecorder& pairs,
                  PathRecorder& free_path) {
  {
    EpisodeRunner runner(robot, cfg);
    runner.run(episode, &pairs);
  }
  cfg.controller = "none";
  {
    EpisodeRunner runner(robot, cfg);
    runner.run(episode, &free_path);
  }
}

/// Warns when the rerun's minimum distance is not the trace's.
void warnIfRerunDiffers(const std::vector<double>& rerun_min, const std::vector<double>& trace_min,
                        const std::string& trace_path) {
  double mismatch = 0.0;
  const std::size_t n = std::min(rerun_min.size(), trace_min.size());
  for (std::size_t i = 0; i < n; ++i)
    if (std::isfinite(trace_min[i]) && std::isfinite(rerun_min[i]))
      mismatch = std::max(mismatch, std::abs(trace_min[i] - rerun_min[i]));
  if (rerun_min.size() != trace_min.size() || mismatch > 1e-9)
    std::cerr << "sca plot: warning: the rerun differs from " << trace_path << " (max " << mismatch
              << " m): was it written by another build?\n";
}

// (a) XY path.
svg::Panel xyPanel(const std::string& effn, int eff, const Episode& episode, const PathRecorder& free_path,
                   const std::vector<double>& hx, const std::vector<double>& hy, const std::string& controller) {
  svg::Panel xy;
  xy.title = "(a) " + effn + " XY path";
  xy.xlabel = "x [m]";
  xy.ylabel = "y [m]";
  xy.equal_aspect = true;
  xy.series.push_back({free_path.x, free_path.y, "#d62728", "without avoidance (none)", true, false, 1.6});
  xy.series.push_back({hx, hy, "#1f77b4", "with avoidance (" + controller + ")", false, false, 1.8});
  svg::Series targets{{}, {}, "#2ca02c", "targets", false, true, 1.0};
  for (const auto& tt : episode.targets)
    if (tt.effector == eff) {
      targets.x.push_back(tt.x_W.x());
      targets.y.push_back(tt.x_W.y());
    }
  if (!targets.x.empty()) xy.series.push_back(targets);
  return xy;
}

/// The distance of the two closest model pairs (by their minimum over the
/// episode), zone thresholds dashed.
svg::Panel distancePanel(PairRecorder& pairs, const std::vector<std::string>& names, const control::ControllerParams& zp) {
  std::vector<std::pair<double, std::pair<int, int>>> ranked;
  for (const auto& [key, series] : pairs.pairs) {
    double m = INFINITY;
    for (double d : series)
      if (std::isfinite(d)) m = std::min(m, d);
    ranked.push_back({m, key});
  }
  std::sort(ranked.begin(), ranked.end());
  svg::Panel dist;
  dist.title = "closest distance of the two closest model pairs";
  dist.xlabel = "t [s]";
  dist.ylabel = "distance [m]";
  const char* colors[] = {"#1f77b4", "#d62728"};
  for (std::size_t i = 0; i < ranked.size() && i < 2; ++i) {
    auto series = pairs.pairs[ranked[i].second];
    series.resize(pairs.t.size(), kNaN);
    dist.series.push_back({pairs.t, series, colors[i],
                           names[static_cast<std::size_t>(ranked[i].second.first)] + " - " +
                               names[static_cast<std::size_t>(ranked[i].second.second)],
                           false, false, 1.6});
  }
  // Beside the self distance: the closest robot-obstacle distance, with the
  // obstacle red zone.
  if (pairs.has_obstacles) {
    dist.title = "closest distance of the two closest model pairs, and to the obstacles";
    dist.series.push_back({pairs.t, pairs.obstacle, "#9467bd", "closest robot - obstacle", false, false, 1.6});
    dist.lines.push_back({true, zp.obstacle_red_zone, "#9467bd", "obstacle red zone"});
  }
  dist.lines.push_back({true, zp.warning_zone, "#7f7f7f", "warning zone"});
  dist.lines.push_back({true, zp.yellow_zone, "#e6a800", "yellow zone"});
  dist.lines.push_back({true, zp.red_zone, "#d62728", "red zone"});
  return dist;
}

// t1 / t2: entering and leaving the yellow zone (first and last yellow-or-red step).
void markYellowZone(const std::vector<std::string>& z, const std::vector<double>& t,
                    std::initializer_list<svg::Panel*> panels) {
  double t1 = kNaN, t2 = kNaN;
  for (std::size_t i = 0; i < z.size(); ++i) {
    const std::string zl = lower(z[i]);
    if (zl == "yellow" || zl == "red") {
      if (std::isnan(t1)) t1 = t[i];
      t2 = t[i];
    }
  }
  for (auto* p : panels) {
    if (std::isfinite(t1)) p->lines.push_back({false, t1, "#555555", "t1"});
    if (std::isfinite(t2)) p->lines.push_back({false, t2, "#555555", "t2"});
  }
}

/// Backward differences of a commanded velocity: the robot starts at rest, so
/// the first row's acceleration is qdot_0 / dt.
std::vector<double> accelerations(const std::vector<double>& v, const std::vector<double>& t) {
  std::vector<double> a(std::min(v.size(), t.size()), kNaN);
  for (std::size_t k = 0; k < a.size(); ++k) {
    const double h = k > 0 ? t[k] - t[k - 1] : (t.size() > 1 ? t[1] - t[0] : 0.0);
    if (h > 0.0) a[k] = (v[k] - (k > 0 ? v[k - 1] : 0.0)) / h;
  }
  return a;
}

/// (c) The joint whose commanded velocity changes fastest (the largest
/// |qdot_k - qdot_k-1| / dt of trace.csv; the first on a tie): its velocity
/// and acceleration over time, the robot's limits dashed.
std::vector<svg::Panel> jointPanels(const TraceTable& trace, const control::RobotDescription& robot,
                                    const std::vector<double>& t, const std::string& trace_path) {
  const control::KinematicModel& kin = robot.kin;
  int worst = 0;
  double peak = -1.0;
  for (int j = 0; j < kin.nq; ++j)
    for (double a : accelerations(column(trace, "qdot_" + kin.q_names[static_cast<std::size_t>(j)], trace_path), t))
      if (std::isfinite(a) && std::abs(a) > peak) {
        peak = std::abs(a);
        worst = j;
      }
  const std::string name = kin.q_names[static_cast<std::size_t>(worst)];
  const auto& v = column(trace, "qdot_" + name, trace_path);
  const std::vector<double> acc = accelerations(v, t);
  VecX a_max = robot.qddot_max, j_max = robot.qdddot_max;
  if (a_max.size() != kin.nq) control::defaultMotionLimits(robot, a_max, j_max);
  svg::Panel vel;
  vel.title = "(c) velocity of " + name + ", the joint with the largest acceleration";
  vel.xlabel = "t [s]";
  const bool prismatic =
      kin.joints[static_cast<std::size_t>(kin.joint_of_q[static_cast<std::size_t>(worst)])].type ==
      control::JointType::Prismatic;
  vel.ylabel = prismatic ? "qdot [m/s]" : "qdot [rad/s]";
  vel.series.push_back({t, v, "#1f77b4", "commanded velocity", false, false, 1.6});
  if (std::isfinite(kin.qdot_max[worst])) {
    vel.lines.push_back({true, kin.qdot_max[worst], "#d62728", "velocity limit"});
    vel.lines.push_back({true, -kin.qdot_max[worst], "#d62728", ""});
  }
  svg::Panel ac;
  ac.title = "acceleration of " + name + " (finite differences of the commands)";
  ac.xlabel = "t [s]";
  ac.ylabel = prismatic ? "qddot [m/s^2]" : "qddot [rad/s^2]";
  ac.series.push_back({std::vector<double>(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(acc.size())), acc,
                       "#1f77b4", "commanded acceleration", false, false, 1.2});
  if (a_max.size() == kin.nq && std::isfinite(a_max[worst])) {
    ac.lines.push_back({true, a_max[worst], "#d62728", "acceleration limit"});
    ac.lines.push_back({true, -a_max[worst], "#d62728", ""});
  }
  return {vel, ac};
}

}  // namespace

int plotCommand(const PlotOptions& o, std::ostream& out) {
  const fs::path dir(o.dir);
  const std::string summary_path = (dir / "summary.json").string(), trace_path = (dir / "trace.csv").string();
  checkFolderComplete(o.dir);
  if (!fs::exists(summary_path) || !fs::exists(trace_path))
    throw InputError(o.dir + ": not a run folder (needs trace.csv and summary.json from `sca run`)");
  const SummaryHeader head = readSummaryHeader(summary_path);
  if (head.info.command != "run") throw InputError(summary_path + ":1:1: plot needs the output of `sca run`");
  TargetFile tf = readTargetFile(head.info.target_file);
  if (head.info.episode < 0 || head.info.episode >= static_cast<long>(tf.episodes.size()))
    throw InputError(summary_path + ":1:1: episode " + std::to_string(head.info.episode) + " is not in " +
                     head.info.target_file + " any more");
  const Episode& episode = tf.episodes[static_cast<std::size_t>(head.info.episode)];
  const control::RobotDescription& robot = tf.robot;
  const int eff = plotEffector(o, robot, episode);
  const std::string effn = robot.effector_names[static_cast<std::size_t>(eff)];
  const std::string out_dir = o.out_dir.empty() ? o.dir : o.out_dir;
  checkOutputDir(out_dir, "-o");
  {
    std::vector<std::string> inputs = robot.files;
    inputs.insert(inputs.end(), {summary_path, trace_path, head.info.target_file});
    refuseInputAsOutputDir("-o", out_dir, {"fig6a_xy.svg", "fig6b_time.svg", "joints_time.svg"}, inputs);
  }
  const TraceTable trace = readTrace(trace_path);
  const auto& t = column(trace, "t", trace_path);
  const auto& hx = column(trace, effn + "_x", trace_path);
  const auto& hy = column(trace, effn + "_y", trace_path);
  const auto& f_norm = column(trace, "f_norm", trace_path);
  const auto& lo_y = column(trace, "interval_lo_" + effn + "_y", trace_path);
  const auto& hi_y = column(trace, "interval_hi_" + effn + "_y", trace_path);
  const auto& tgt_y = column(trace, "target_" + effn + "_y", trace_path);
  const auto& trace_min = column(trace, "min_distance", trace_path);
  const int zone_col = trace.column("zone");
  const std::vector<svg::Panel> joints = jointPanels(trace, robot, t, trace_path);

  PairRecorder pairs;
  PathRecorder free_path;
  free_path.effector = eff;
  rerunEpisode(robot, head.config, episode, pairs, free_path);
  warnIfRerunDiffers(pairs.min_distance, trace_min, trace_path);

  createOutputDir(out_dir);
  const svg::Panel xy = xyPanel(effn, eff, episode, free_path, hx, hy, head.config.controller);
  const std::string a_path = (fs::path(out_dir) / "fig6a_xy.svg").string();
  writeFileAtomic(a_path, svg::render({xy}, episode.name + ": " + effn + " path", 640.0, 480.0));

  // (b) stacked panels over time.
  svg::Panel dist = distancePanel(pairs, robot.collision.link_names, head.config.params);
  svg::Panel force;
  force.title = "virtual force |f| (eq. 6)";
  force.xlabel = "t [s]";
  force.ylabel = "|f|";
  force.series.push_back({t, f_norm, "#1f77b4", "", false, false, 1.6});
  svg::Panel ypos;
  ypos.title = effn + " Y position and task interval";
  ypos.xlabel = "t [s]";
  ypos.ylabel = "y [m]";
  ypos.series.push_back({t, hy, "#d62728", "actual y", false, false, 1.8});
  ypos.series.push_back({t, lo_y, "#1f77b4", "task interval borders", false, false, 1.2});
  ypos.series.push_back({t, hi_y, "#1f77b4", "", false, false, 1.2});
  ypos.series.push_back({t, tgt_y, "#2ca02c", "target y", true, false, 1.2});
  if (zone_col >= 0) markYellowZone(trace.text[static_cast<std::size_t>(zone_col)], t, {&dist, &force, &ypos});
  const std::string b_path = (fs::path(out_dir) / "fig6b_time.svg").string();
  writeFileAtomic(b_path, svg::render({dist, force, ypos}, episode.name + ": distance, force, task interval", 760.0,
                                      190.0));
  const std::string c_path = (fs::path(out_dir) / "joints_time.svg").string();
  writeFileAtomic(c_path, svg::render(joints, episode.name + ": the joint with the largest acceleration", 760.0, 190.0));
  out << "wrote " << a_path << ", " << b_path << ", " << c_path << "\n";
  return 0;
}

}  // namespace sca::runner
