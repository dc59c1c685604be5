#include <sca/runner/input_error.hpp>
#include <sca/runner/json_writer.hpp>
#include <sca/runner/summary.hpp>
#include <sca/runner/text_io.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace sca::runner {

namespace {
const char* const kEpisodeColumns[] = {"index",          "name",          "status",
                                       "steps",          "targets_total", "targets_reached",
                                       "min_distance_m", "final_error_m", "mean_time_to_reach_s",
                                       "red_zone_entered", "emergency_stop", "nan_count",
                                       "joint_limit_violations", "peak_qdot_jump", "peak_acceleration",
                                       "peak_jerk",      "acceleration_limit_violations",
                                       "jerk_limit_violations", "chatter_steps", "walked",
                                       // sim = "mujoco" (0 in a kinematic run)
                                       "sim_contacts", "sim_max_penetration_m", "tracking_error_max",
                                       "tracking_error_rms", "effector_tracking_max_m", "sim_distance_max_diff_m",
                                       "sim_distance_unmatched",
                                       // obstacles (docs/method.md, "Obstacles"; without any: query radius, 0)
                                       "obstacle_min_distance_m", "obstacle_red_zone_steps", "obstacle_stop",
                                       "obstacle_unavoidable", "obstacle_avoidable_red"};
constexpr std::size_t kNumEpisodeColumns = sizeof(kEpisodeColumns) / sizeof(kEpisodeColumns[0]);

}  // namespace

void SummaryTotals::add(const EpisodeResult& r) {
  min_distance = episodes == 0 ? r.min_distance : std::min(min_distance, r.min_distance);
  max_final_error = episodes == 0 ? r.final_error : std::max(max_final_error, r.final_error);
  ++episodes;
  steps += r.steps;
  targets_total += r.targets_total;
  targets_reached += r.targets_reached;
  red_zone_violations += r.red_zone_entered ? 1 : 0;
  emergency_stops += r.emergency_stop ? 1 : 0;
  nan_count += r.nan_count;
  joint_limit_violations += r.joint_limit_violations;
  unreachable += r.status == "unreachable" ? 1 : 0;
  reached += r.status == "reached" ? 1 : 0;
  walked += r.walked ? 1 : 0;
  time_to_reach_weighted += r.mean_time_to_reach * r.targets_reached;
  peak_qdot_jump = std::max(peak_qdot_jump, r.peak_qdot_jump);
  peak_acceleration = std::max(peak_acceleration, r.peak_acceleration);
  peak_jerk = std::max(peak_jerk, r.peak_jerk);
  acceleration_limit_violations += r.acceleration_limit_violations;
  jerk_limit_violations += r.jerk_limit_violations;
  chatter_steps += r.chatter_steps;
  chatter_episodes += r.chatter_steps > 0 ? 1 : 0;
  sim_contacts += r.sim_contacts;
  sim_contact_episodes += r.sim_contacts > 0 ? 1 : 0;
  sim_distance_unmatched += r.sim_distance_unmatched;
  sim_max_penetration = std::max(sim_max_penetration, r.sim_max_penetration);
  tracking_error_max = std::max(tracking_error_max, r.tracking_error_max);
  tracking_error_sq_steps += r.tracking_error_rms * r.tracking_error_rms * static_cast<double>(r.steps);
  effector_tracking_max = std::max(effector_tracking_max, r.effector_tracking_max);
  sim_distance_max_diff = std::max(sim_distance_max_diff, r.sim_distance_max_diff);
  obstacle_min_distance = episodes == 1 ? r.obstacle_min_distance : std::min(obstacle_min_distance, r.obstacle_min_distance);
  obstacle_red_zone_episodes += r.obstacle_red_zone_steps > 0 ? 1 : 0;
  obstacle_stops += r.obstacle_stop ? 1 : 0;
  obstacle_unavoidable += r.obstacle_unavoidable;
  obstacle_unavoidable_episodes += r.obstacle_unavoidable > 0 ? 1 : 0;
  obstacle_avoidable_red += r.obstacle_avoidable_red;
  if (r.obstacle_unavoidable == 0) {
    targets_total_avoidable += r.targets_total;
    targets_reached_avoidable += r.targets_reached;
  }
}

std::string episodesCsvHeader() {
  std::string h;
  for (const char* c : kEpisodeColumns) {
    if (!h.empty()) h += ',';
    h += c;
  }
  return h;
}

std::string episodeCsvRow(long index, const EpisodeResult& r) {
  std::string s;
  appendNumber(s, index);
  s += ',';
  appendCsvField(s, r.name);
  s += ',';
  appendCsvField(s, r.status);
  for (long v : {r.steps, static_cast<long>(r.targets_total), static_cast<long>(r.targets_reached)}) {
    s += ',';
    appendNumber(s, v);
  }
  for (double v : {r.min_distance, r.final_error, r.mean_time_to_reach}) {
    s += ',';
    appendNumber(s, v);
  }
  s += r.red_zone_entered ? ",1" : ",0";
  s += r.emergency_stop ? ",1" : ",0";
  for (long v : {r.nan_count, r.joint_limit_violations}) {
    s += ',';
    appendNumber(s, v);
  }
  for (double v : {r.peak_qdot_jump, r.peak_acceleration, r.peak_jerk}) {
    s += ',';
    appendNumber(s, v);
  }
  for (long v : {r.acceleration_limit_violations, r.jerk_limit_violations, r.chatter_steps}) {
    s += ',';
    appendNumber(s, v);
  }
  s += r.walked ? ",1" : ",0";
  s += ',';
  appendNumber(s, r.sim_contacts);
  for (double v : {r.sim_max_penetration, r.tracking_error_max, r.tracking_error_rms, r.effector_tracking_max,
                   r.sim_distance_max_diff}) {
    s += ',';
    appendNumber(s, v);
  }
  s += ',';
  appendNumber(s, r.sim_distance_unmatched);
  s += ',';
  appendNumber(s, r.obstacle_min_distance);
  s += ',';
  appendNumber(s, r.obstacle_red_zone_steps);
  s += r.obstacle_stop ? ",1" : ",0";
  for (long v : {static_cast<long>(r.obstacle_unavoidable), static_cast<long>(r.obstacle_avoidable_red)}) {
    s += ',';
    appendNumber(s, v);
  }
  s += '\n';
  return s;
}

void parseEpisodeRow(const std::string& line, const std::string& file, long line_no, long& index, EpisodeResult& r) {
  const auto f = splitCsvLine(line);
  const std::string at = file + ":" + std::to_string(line_no) + ":1: ";
  if (f.size() != kNumEpisodeColumns)
    throw InputError(at + "expected " + std::to_string(kNumEpisodeColumns) + " fields, got " + std::to_string(f.size()));
  auto num = [&](std::size_t i) {
    double v = 0;
    if (!parseDouble(f[i], v)) throw InputError(at + kEpisodeColumns[i] + ": not a number '" + f[i] + "'");
    return v;
  };
  auto integer = [&](std::size_t i) {
    long v = 0;
    if (!parseLong(f[i], v)) throw InputError(at + kEpisodeColumns[i] + ": not an integer '" + f[i] + "'");
    return v;
  };
  auto flag = [&](std::size_t i) {
    if (f[i] != "0" && f[i] != "1") throw InputError(at + kEpisodeColumns[i] + ": expected 0 or 1, got '" + f[i] + "'");
    return f[i] == "1";
  };
  index = integer(0);
  r = EpisodeResult{};
  r.name = f[1];
  r.status = f[2];
  r.steps = integer(3);
  r.targets_total = static_cast<int>(integer(4));
  r.targets_reached = static_cast<int>(integer(5));
  r.min_distance = num(6);
  r.final_error = num(7);
  r.mean_time_to_reach = num(8);
  r.red_zone_entered = flag(9);
  r.emergency_stop = flag(10);
  r.nan_count = integer(11);
  r.joint_limit_violations = integer(12);
  r.peak_qdot_jump = num(13);
  r.peak_acceleration = num(14);
  r.peak_jerk = num(15);
  r.acceleration_limit_violations = integer(16);
  r.jerk_limit_violations = integer(17);
  r.chatter_steps = integer(18);
  r.walked = flag(19);
  r.sim_contacts = integer(20);
  r.sim_max_penetration = num(21);
  r.tracking_error_max = num(22);
  r.tracking_error_rms = num(23);
  r.effector_tracking_max = num(24);
  r.sim_distance_max_diff = num(25);
  r.sim_distance_unmatched = integer(26);
  r.obstacle_min_distance = num(27);
  r.obstacle_red_zone_steps = integer(28);
  r.obstacle_stop = integer(29) != 0;
  r.obstacle_unavoidable = static_cast<int>(integer(30));
  r.obstacle_avoidable_red = static_cast<int>(integer(31));
}

void checkEpisodeRow(const EpisodeResult& r, const std::string& at) {
  auto column = [&](std::size_t i) { return std::string(kEpisodeColumns[i]); };
  const struct {
    std::size_t column;
    long v;
  } counts[] = {{3, r.steps},
                {4, r.targets_total},
                {5, r.targets_reached},
                {11, r.nan_count},
                {12, r.joint_limit_violations},
                {16, r.acceleration_limit_violations},
                {17, r.jerk_limit_violations},
                {18, r.chatter_steps},
                {20, r.sim_contacts},
                {26, r.sim_distance_unmatched}};
  for (const auto& c : counts)
    if (c.v < 0) throw InputError(at + column(c.column) + ": a count cannot be negative, got " + std::to_string(c.v));
  // min_distance_m may be negative (penetration); the others are sizes.
  const struct {
    std::size_t column;
    double v;
    bool signed_ok;
  } numbers[] = {{6, r.min_distance, true},          {7, r.final_error, false},
                 {8, r.mean_time_to_reach, false},    {13, r.peak_qdot_jump, false},
                 {14, r.peak_acceleration, false},    {15, r.peak_jerk, false},
                 {21, r.sim_max_penetration, false},  {22, r.tracking_error_max, false},
                 {23, r.tracking_error_rms, false},   {24, r.effector_tracking_max, false},
                 {25, r.sim_distance_max_diff, false}};
  for (const auto& n : numbers) {
    if (!std::isfinite(n.v)) throw InputError(at + column(n.column) + ": not a finite number (" + numberText(n.v) + ")");
    if (!n.signed_ok && n.v < 0.0)
      throw InputError(at + column(n.column) + ": cannot be negative, got " + numberText(n.v));
  }
  if (r.targets_reached > r.targets_total)
    throw InputError(at + "targets_reached: " + std::to_string(r.targets_reached) + " of " +
                     std::to_string(r.targets_total) + " targets");
  const std::string expect = r.emergency_stop                         ? "emergency_stop"
                             : r.targets_reached == r.targets_total ? "reached"
                                                                    : "unreachable";
  if (r.status != "emergency_stop" && r.status != "reached" && r.status != "unreachable")
    throw InputError(at + "status: unknown status '" + r.status + "' (reached, unreachable or emergency_stop)");
  if (r.status != expect)
    throw InputError(at + "status: '" + r.status + "' contradicts the row's counts and flags ('" + expect + "')");
}

long checkShardEpisodes(std::istream& in, const std::string& path, long shard_k, long shard_n, long sweep_episodes) {
  std::string line;
  if (!std::getline(in, line) || line != episodesCsvHeader()) throw InputError(path + ":1:1: not an episodes.csv header");
  long line_no = 1, rows = 0, expect = shard_k, last_line = 1;
  const std::string shard = std::to_string(shard_k) + "/" + std::to_string(shard_n);
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const std::string at = path + ":" + std::to_string(line_no) + ":1: ";
    long index = 0;
    EpisodeResult r;
    parseEpisodeRow(line, path, line_no, index, r);
    if (index < 0 || index >= sweep_episodes)
      throw InputError(at + "episode index " + std::to_string(index) + " outside the sweep's 0.." +
                       std::to_string(sweep_episodes - 1));
    if (index % shard_n != shard_k)
      throw InputError(at + "episode " + std::to_string(index) + " is not of shard " + shard);
    // Every index of the shard below `expect` was read: a smaller one is one of them again.
    if (index < expect) throw InputError(at + "episode " + std::to_string(index) + " listed twice");
    if (index != expect)
      throw InputError(at + "episode " + std::to_string(expect) + " missing (found " + std::to_string(index) + ")");
    checkEpisodeRow(r, at);
    expect += shard_n;
    ++rows;
    last_line = line_no;
  }
  if (in.bad()) throw InputError(path + ": cannot read file");
  if (expect < sweep_episodes)
    throw InputError(path + ":" + std::to_string(last_line) + ":1: episode " + std::to_string(expect) + " of shard " +
                     shard + " missing (the file ends)");
  return rows;
}

std::string summaryJson(const SummaryTotals& t, const RunConfig& config, const RunInfo& info, double wall_s) {
  JsonWriter j;
  j.beginObject();
  // ---- contract keys: names and meaning are fixed ----
  j.value("controller", config.controller);
  j.value("backend", config.backend);
  j.value("episodes", t.episodes);
  j.value("steps", t.steps);
  j.value("wall_s", wall_s);
  j.value("targets_total", t.targets_total);
  j.value("targets_reached", t.targets_reached);
  j.value("reach_tolerance_m", config.reach_tolerance);
  j.value("red_zone_violations", t.red_zone_violations);
  j.value("emergency_stops", t.emergency_stops);
  if (t.episodes > 0) j.value("min_distance_m", t.min_distance); else j.null("min_distance_m");
  if (t.episodes > 0) j.value("max_final_error_m", t.max_final_error); else j.null("max_final_error_m");
  j.value("nan_count", t.nan_count);
  j.value("joint_limit_violations", t.joint_limit_violations);
  j.value("unreachable", t.unreachable);
  // ---- extras ----
  j.value("reached_episodes", t.reached);
  j.value("walked_episodes", t.walked);
  j.value("safety_failure", t.safetyFailure());
  if (t.targets_reached > 0)
    j.value("mean_time_to_reach_s", t.time_to_reach_weighted / static_cast<double>(t.targets_reached));
  else
    j.null("mean_time_to_reach_s");
  j.value("peak_qdot_jump_rad_s", t.peak_qdot_jump);
  j.value("peak_acceleration_rad_s2", t.peak_acceleration);
  j.value("peak_jerk_rad_s3", t.peak_jerk);
  j.value("acceleration_limit_violations", t.acceleration_limit_violations);
  j.value("jerk_limit_violations", t.jerk_limit_violations);
  j.value("chatter_steps", t.chatter_steps);
  j.value("chatter_episodes", t.chatter_episodes);
  j.value("dt_s", config.dt);
  j.value("duration_s", config.duration);
  j.value("query_radius_m", config.query_radius);
  j.value("sim", config.sim);
  if (config.sim == "mujoco") {
    // Physics simulation: MuJoCo's own self-contacts (the oracle),
    // servo tracking, and MuJoCo's distances against ours on the simulated postures.
    j.value("sim_contacts", t.sim_contacts);
    j.value("sim_contact_episodes", t.sim_contact_episodes);
    j.value("sim_max_penetration_m", t.sim_max_penetration);
    j.value("tracking_error_max", t.tracking_error_max);
    j.value("tracking_error_rms", t.steps > 0 ? std::sqrt(t.tracking_error_sq_steps / static_cast<double>(t.steps)) : 0.0);
    j.value("effector_tracking_max_m", t.effector_tracking_max);
    j.value("sim_distance_max_diff_m", t.sim_distance_max_diff);
    j.value("sim_distance_unmatched", t.sim_distance_unmatched);
  }
  {
    // Obstacles: counted apart from the failures above (docs/method.md, "Obstacles").
    j.beginObject("obstacles");
    if (t.episodes > 0) j.value("min_distance_m", t.obstacle_min_distance); else j.null("min_distance_m");
    j.value("red_zone_episodes", t.obstacle_red_zone_episodes);
    j.value("stops", t.obstacle_stops);
    j.value("unavoidable", t.obstacle_unavoidable);
    j.value("unavoidable_episodes", t.obstacle_unavoidable_episodes);
    j.value("avoidable_red_zone_entries", t.obstacle_avoidable_red);
    j.value("targets_total_avoidable", t.targets_total_avoidable);
    j.value("targets_reached_avoidable", t.targets_reached_avoidable);
    j.endObject();
  }
  j.beginObject("params");
  for (const auto& p : control::controllerParamFields()) j.value(p.name, config.params.*p.member);
  j.endObject();
  j.beginObject("input");
  j.value("command", info.command);
  j.value("target_file", info.target_file);
  j.value("robot", info.robot);
  j.value("srdf", info.srdf);
  j.value("episode", info.episode);
  j.value("episode_name", info.episode_name);
  j.value("random_n", info.random_n);
  j.value("seed", std::to_string(info.seed));  // a string: JSON readers lose integers above 2^53
  j.value("clearance_m", info.clearance);
  j.value("random_duration_s", info.random_duration);
  j.value("retarget_min_s", info.retarget_min);
  j.value("retarget_max_s", info.retarget_max);
  j.value("effectors", info.effectors);
  j.value("chains", info.chains);
  j.value("content_hash", info.content_hash);
  j.endObject();
  j.value("shard", std::to_string(info.shard_k) + "/" + std::to_string(info.shard_n));
  j.value("sweep_episodes", info.sweep_episodes);
  j.value("interrupted", info.interrupted);
  j.endObject();
  return j.str();
}

std::string summaryTable(const SummaryTotals& t, const RunConfig& config, double wall_s) {
  std::ostringstream o;
  char buf[160];
  auto row = [&](const char* k, const std::string& v) {
    std::snprintf(buf, sizeof buf, "  %-24s %s\n", k, v.c_str());
    o << buf;
  };
  auto fmt = [&](const char* f, double v) {
    std::snprintf(buf, sizeof buf, f, v);
    return std::string(buf);
  };
  row("controller", config.controller);
  row("backend", config.backend);
  row("episodes", std::to_string(t.episodes));
  row("steps", std::to_string(t.steps));
  row("wall_s", fmt("%.3f", wall_s));
  row("targets_reached", std::to_string(t.targets_reached) + " / " + std::to_string(t.targets_total) +
                             " (tolerance " + fmt("%g", config.reach_tolerance * 1000.0) + " mm)");
  row("unreachable", std::to_string(t.unreachable));
  row("red_zone_violations", std::to_string(t.red_zone_violations));
  row("emergency_stops", std::to_string(t.emergency_stops));
  row("min_distance_m", t.episodes > 0 ? fmt("%.5f", t.min_distance) : "-");
  row("max_final_error_m", t.episodes > 0 ? fmt("%.5f", t.max_final_error) : "-");
  row("mean_time_to_reach_s",
      t.targets_reached > 0 ? fmt("%.3f", t.time_to_reach_weighted / static_cast<double>(t.targets_reached)) : "-");
  row("nan_count", std::to_string(t.nan_count));
  row("joint_limit_violations", std::to_string(t.joint_limit_violations));
  row("walked_episodes", std::to_string(t.walked));
  row("peak_acceleration", fmt("%.4g", t.peak_acceleration) + " rad/s^2, jerk " + fmt("%.4g", t.peak_jerk) +
                               " rad/s^3");
  row("limit_violations", std::to_string(t.acceleration_limit_violations) + " acceleration, " +
                              std::to_string(t.jerk_limit_violations) + " jerk (steps)");
  row("chatter", std::to_string(t.chatter_steps) + " steps in " + std::to_string(t.chatter_episodes) + " episodes");
  if (t.episodes > 0 && (t.obstacle_min_distance < config.query_radius || t.obstacle_red_zone_episodes > 0 ||
                         t.obstacle_unavoidable > 0)) {
    row("obstacle_min_distance_m", fmt("%.5f", t.obstacle_min_distance));
    row("obstacle_red_zone", std::to_string(t.obstacle_red_zone_episodes) + " episodes (" +
                                 std::to_string(t.obstacle_avoidable_red) + " avoidable entries, " +
                                 std::to_string(t.obstacle_stops) + " stops)");
    row("obstacle_unavoidable", std::to_string(t.obstacle_unavoidable) + " obstacles in " +
                                    std::to_string(t.obstacle_unavoidable_episodes) + " episodes");
    row("reached_avoidable", std::to_string(t.targets_reached_avoidable) + " / " +
                                 std::to_string(t.targets_total_avoidable) + " (episodes without unavoidable obstacles)");
  }
  if (config.sim == "mujoco") {
    row("sim", config.sim);
    row("sim_contacts", std::to_string(t.sim_contacts) + " (in " + std::to_string(t.sim_contact_episodes) +
                            " episodes, deepest " + fmt("%.4f", t.sim_max_penetration) + " m)");
    row("tracking_error_max", fmt("%.4g", t.tracking_error_max) + " rad (rms " +
                                  fmt("%.3g", t.steps > 0 ? std::sqrt(t.tracking_error_sq_steps / static_cast<double>(t.steps)) : 0.0) +
                                  "), hand " + fmt("%.4f", t.effector_tracking_max) + " m");
    row("sim_distance_max_diff_m", fmt("%.3g", t.sim_distance_max_diff) + " (" +
                                       std::to_string(t.sim_distance_unmatched) + " unmatched)");
  }
  return o.str();
}

SummaryHeader readSummaryHeader(const std::string& path) {
  YAML::Node root;
  try {
    // JSON is YAML flow syntax
    root = YAML::Load(readInput(path, collision::InputKind::summary, path + ":1:1: cannot read summary"));
  } catch (const YAML::Exception& e) {
    throw InputError(oneLine(path + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                             ": not a summary: " + e.msg));
  }
  auto at = [&](const YAML::Node& n) {
    const auto m = n.Mark();
    return path + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1) + ": ";
  };
  if (!root.IsMap()) throw InputError(path + ":1:1: not a summary (expected a JSON object)");
  SummaryHeader h;
  std::string prefix;  // "input." while reading the input object
  auto get = [&](const YAML::Node& parent, const char* key) {
    const YAML::Node n = parent[key];
    if (!n.IsDefined()) throw InputError(at(parent) + "summary: missing key '" + prefix + key + "'");
    h.lines[prefix + key] = n.Mark().line + 1;
    return n;
  };
  auto num = [&](const YAML::Node& parent, const char* key) {
    const YAML::Node n = get(parent, key);
    double v = 0.0;
    if (!n.IsScalar() || !parseDouble(n.Scalar(), v) || !std::isfinite(v))
      throw InputError(at(n) + "summary: '" + prefix + key + "' is not a finite number");
    return v;
  };
  auto integer = [&](const YAML::Node& parent, const char* key) {
    const YAML::Node n = get(parent, key);
    long v = 0;
    if (!n.IsScalar() || !parseLong(n.Scalar(), v)) throw InputError(at(n) + "summary: '" + key + "' is not an integer");
    return v;
  };
  auto str = [&](const YAML::Node& parent, const char* key) {
    const YAML::Node n = get(parent, key);
    if (!n.IsScalar()) throw InputError(at(n) + "summary: '" + key + "' is not a string");
    return n.Scalar();
  };
  h.config.controller = str(root, "controller");
  h.config.backend = str(root, "backend");
  h.config.reach_tolerance = num(root, "reach_tolerance_m");
  h.config.dt = num(root, "dt_s");
  h.config.duration = num(root, "duration_s");
  h.config.query_radius = num(root, "query_radius_m");
  if (root["sim"]) h.config.sim = str(root, "sim");  // absent: the default, kinematic
  h.wall_s = num(root, "wall_s");
  h.episodes = integer(root, "episodes");
  const YAML::Node params = get(root, "params");
  prefix = "params.";
  for (const auto& p : control::controllerParamFields()) {
    // Summaries written before the additions' constants became params ran them at their defaults.
    if (p.addition != nullptr && params.IsMap() && !params[p.name]) continue;
    h.config.params.*p.member = num(params, p.name);
  }
  prefix = "";
  const YAML::Node in = get(root, "input");
  prefix = "input.";
  RunInfo& i = h.info;
  i.command = str(in, "command");
  i.target_file = str(in, "target_file");
  i.robot = str(in, "robot");
  i.srdf = str(in, "srdf");
  i.episode = integer(in, "episode");
  i.episode_name = str(in, "episode_name");
  i.random_n = integer(in, "random_n");
  const std::string seed = str(in, "seed");
  const auto sr = std::from_chars(seed.data(), seed.data() + seed.size(), i.seed);
  if (sr.ec != std::errc() || sr.ptr != seed.data() + seed.size()) throw InputError(at(in) + "summary: bad seed");
  i.clearance = num(in, "clearance_m");
  i.random_duration = num(in, "random_duration_s");
  // Absent in summaries of sets without re-targeting written before the key.
  if (in["retarget_min_s"]) i.retarget_min = num(in, "retarget_min_s");
  if (in["retarget_max_s"]) i.retarget_max = num(in, "retarget_max_s");
  // Absent in summaries of `sca run` and of older versions: empty (merge refuses such shards).
  if (in["effectors"]) i.effectors = str(in, "effectors");
  if (in["chains"]) i.chains = str(in, "chains");
  if (in["content_hash"]) i.content_hash = str(in, "content_hash");
  prefix = "";
  const std::string shard = str(root, "shard");
  if (std::sscanf(shard.c_str(), "%ld/%ld", &i.shard_k, &i.shard_n) != 2 || i.shard_n < 1 || i.shard_k < 0 ||
      i.shard_k >= i.shard_n)
    throw InputError(at(root) + "summary: bad shard '" + shard + "'");
  i.sweep_episodes = integer(root, "sweep_episodes");
  if (root["interrupted"]) i.interrupted = str(root, "interrupted") == "true";
  return h;
}

}  // namespace sca::runner
