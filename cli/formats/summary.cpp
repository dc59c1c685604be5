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
                                       "sim_distance_unmatched"};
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
  r.red_zone_entered = integer(9) != 0;
  r.emergency_stop = integer(10) != 0;
  r.nan_count = integer(11);
  r.joint_limit_violations = integer(12);
  r.peak_qdot_jump = num(13);
  r.peak_acceleration = num(14);
  r.peak_jerk = num(15);
  r.acceleration_limit_violations = integer(16);
  r.jerk_limit_violations = integer(17);
  r.chatter_steps = integer(18);
  r.walked = integer(19) != 0;
  r.sim_contacts = integer(20);
  r.sim_max_penetration = num(21);
  r.tracking_error_max = num(22);
  r.tracking_error_rms = num(23);
  r.effector_tracking_max = num(24);
  r.sim_distance_max_diff = num(25);
  r.sim_distance_unmatched = integer(26);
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
  auto get = [&](const YAML::Node& parent, const char* key) {
    const YAML::Node n = parent[key];
    if (!n.IsDefined()) throw InputError(at(parent) + "summary: missing key '" + key + "'");
    return n;
  };
  auto num = [&](const YAML::Node& parent, const char* key) {
    const YAML::Node n = get(parent, key);
    double v = 0.0;
    if (!n.IsScalar() || !parseDouble(n.Scalar(), v)) throw InputError(at(n) + "summary: '" + key + "' is not a number");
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
  SummaryHeader h;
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
  for (const auto& p : control::controllerParamFields()) {
    // Summaries written before the additions' constants became params ran them at their defaults.
    if (p.addition != nullptr && params.IsMap() && !params[p.name]) continue;
    h.config.params.*p.member = num(params, p.name);
  }
  const YAML::Node in = get(root, "input");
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
  const std::string shard = str(root, "shard");
  if (std::sscanf(shard.c_str(), "%ld/%ld", &i.shard_k, &i.shard_n) != 2 || i.shard_n < 1 || i.shard_k < 0 ||
      i.shard_k >= i.shard_n)
    throw InputError(at(root) + "summary: bad shard '" + shard + "'");
  i.sweep_episodes = integer(root, "sweep_episodes");
  if (root["interrupted"]) i.interrupted = str(root, "interrupted") == "true";
  return h;
}

}  // namespace sca::runner
