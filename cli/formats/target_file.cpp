// Target file reader. Every check names the node's position: yaml-cpp marks
// are 0-based, messages are 1-based ("file:line:col: problem").
#include <sca/collision/backend.hpp>
#include <sca/collision/utf8.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/obstacle_file.hpp>
#include <sca/runner/target_file.hpp>
#include <sca/runner/text_io.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace sca::runner {

namespace fs = std::filesystem;

namespace {

// Limits that catch typos ("dt: 5" meant 5 ms) rather than restrict use.
constexpr double kMaxDt = 0.1;            // [s]
constexpr double kMaxDuration = 3600.0;   // [s] one episode
constexpr double kMaxSteps = 1e8;         // duration / dt
constexpr long kMaxRandom = 10'000'000;
constexpr double kMaxRandomTargets = 1e7;  // a random set's targets in all with re-targeting (~1 GB)

struct Ctx {
  std::string source;
  std::string base_dir;
};

std::string where(const Ctx& c, const YAML::Mark& m) {
  const int line = m.line >= 0 ? m.line + 1 : 1;
  const int col = m.column >= 0 ? m.column + 1 : 1;
  return c.source + ":" + std::to_string(line) + ":" + std::to_string(col);
}

[[noreturn]] void fail(const Ctx& c, const YAML::Mark& m, const std::string& problem) {
  throw InputError(oneLine(where(c, m) + ": " + problem));
}

const char* kind(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null: return "null";
    case YAML::NodeType::Scalar: return "scalar";
    case YAML::NodeType::Sequence: return "list";
    case YAML::NodeType::Map: return "map";
    default: return "undefined value";
  }
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return s;
}

double toDouble(const Ctx& c, const YAML::Node& n, const std::string& what) {
  if (!n.IsScalar()) fail(c, n.Mark(), what + ": expected a number, got a " + kind(n));
  const std::string& s = n.Scalar();
  if (n.Tag() == "!") fail(c, n.Mark(), what + ": expected a number, got the quoted string '" + s + "'");
  const std::string l = lower(s);
  if (l.find("nan") != std::string::npos || l.find("inf") != std::string::npos)
    fail(c, n.Mark(), what + ": must be a finite number, got '" + s + "'");
  double v = 0.0;
  if (!parseDouble(s, v)) fail(c, n.Mark(), what + ": expected a number, got '" + s + "'");
  if (!std::isfinite(v)) fail(c, n.Mark(), what + ": number out of range: '" + s + "'");
  return v;
}

long toLong(const Ctx& c, const YAML::Node& n, const std::string& what) {
  if (!n.IsScalar()) fail(c, n.Mark(), what + ": expected an integer, got a " + kind(n));
  const std::string& s = n.Scalar();
  if (n.Tag() == "!") fail(c, n.Mark(), what + ": expected an integer, got the quoted string '" + s + "'");
  long v = 0;
  if (!parseLong(s, v)) fail(c, n.Mark(), what + ": expected an integer, got '" + s + "'");
  return v;
}

std::string toString(const Ctx& c, const YAML::Node& n, const std::string& what) {
  if (!n.IsScalar()) fail(c, n.Mark(), what + ": expected a string, got a " + kind(n));
  if (n.Scalar().empty()) fail(c, n.Mark(), what + ": must not be empty");
  return n.Scalar();
}

double positive(const Ctx& c, const YAML::Node& n, const std::string& what, double max) {
  const double v = toDouble(c, n, what);
  if (v <= 0.0) fail(c, n.Mark(), what + ": must be > 0, got " + n.Scalar());
  if (v > max) fail(c, n.Mark(), what + ": " + n.Scalar() + " is absurd (at most " + numberText(max) + ")");
  return v;
}

struct Field {
  std::string key;
  YAML::Mark key_mark;
  YAML::Node value;
};

/// A map whose keys are checked against an allowed list (no unknown, no duplicate keys).
class MapView {
 public:
  MapView(const Ctx& c, const YAML::Node& node, const std::string& what, const std::vector<std::string>& allowed)
      : ctx_(c), what_(what), mark_(node.Mark()) {
    if (!node.IsMap()) fail(c, node.Mark(), what + ": expected a map, got a " + kind(node));
    for (auto it = node.begin(); it != node.end(); ++it) {
      const YAML::Node key = it->first;
      if (!key.IsScalar()) fail(c, key.Mark(), what + ": keys must be names, got a " + std::string(kind(key)));
      const std::string k = key.Scalar();
      if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
        std::string known;
        for (const auto& a : allowed) known += (known.empty() ? "" : ", ") + a;
        fail(c, key.Mark(), what + ": unknown key '" + k + "' (known: " + known + ")");
      }
      for (const auto& f : fields_)
        if (f.key == k) fail(c, key.Mark(), what + ": duplicate key '" + k + "'");
      fields_.push_back({k, key.Mark(), it->second});
    }
  }
  const Field* get(const std::string& key) const {
    for (const auto& f : fields_)
      if (f.key == key) return &f;
    return nullptr;
  }
  const Field& require(const std::string& key) const {
    const Field* f = get(key);
    if (!f) fail(ctx_, mark_, what_ + ": missing key '" + key + "'");
    return *f;
  }
  const YAML::Mark& mark() const { return mark_; }
  const std::vector<Field>& fields() const { return fields_; }

 private:
  const Ctx& ctx_;
  std::string what_;
  YAML::Mark mark_;
  std::vector<Field> fields_;
};

const std::vector<control::ControllerParamField>& paramFields() { return control::controllerParamFields(); }

std::string resolve(const Ctx& c, const std::string& p) {
  const fs::path path(p);
  if (path.is_absolute() || c.base_dir.empty()) return path.lexically_normal().string();
  return (fs::path(c.base_dir) / path).lexically_normal().string();
}

/// The file's `params` over `params`; with `check_order`, the zone order of
/// the result too (it waits for the robot's own zones, which lie underneath).
void readParams(const Ctx& c, const YAML::Node& node, control::ControllerParams& params, bool check_order = true) {
  std::vector<std::string> names;
  for (const auto& f : paramFields()) names.emplace_back(f.name);
  const MapView map(c, node, "params", names);
  for (const auto& pf : paramFields()) {
    const Field* f = map.get(pf.name);
    if (!f) continue;
    const std::string what = std::string("params.") + pf.name;
    const double v = toDouble(c, f->value, what);
    if (const char* problem = control::controllerParamProblem(pf, v))
      fail(c, f->value.Mark(), what + ": " + problem + ", got " + f->value.Scalar());
    params.*pf.member = v;
  }
  // Zone order of the paper: red (3 mm) < yellow (50 mm) <= warning (100 mm).
  if (!check_order) return;
  if (const char* problem = control::zoneOrderProblem(params)) fail(c, map.mark(), std::string("params: ") + problem);
}

bool toBool(const Ctx& c, const YAML::Node& n, const std::string& what) {
  if (n.IsScalar() && n.Tag() != "!") {
    if (n.Scalar() == "true") return true;
    if (n.Scalar() == "false") return false;
  }
  fail(c, n.Mark(), what + ": expected true or false" + (n.IsScalar() ? ", got '" + n.Scalar() + "'" : std::string()));
}

Vec3 readPosition(const Ctx& c, const YAML::Node& n, const std::string& what) {
  if (!n.IsSequence() || n.size() != 3) fail(c, n.Mark(), what + ": expected [x, y, z] in metres");
  Vec3 x;
  for (int d = 0; d < 3; ++d) {
    const double v = toDouble(c, n[d], what + "[" + std::to_string(d) + "]");
    if (std::abs(v) > 100.0) fail(c, n[d].Mark(), what + ": " + n[d].Scalar() + " m is absurd");
    x[d] = v;
  }
  return x;
}

// A moving target's path: [{t, position}, ...], t from 0 (the target's own
// start), strictly increasing, at most kMaxPathPoints points.
constexpr std::size_t kMaxPathPoints = 100'000;
void readPath(const Ctx& c, const YAML::Node& n, const std::string& what, TimedTarget& target) {
  if (!n.IsSequence()) fail(c, n.Mark(), what + ": expected a list of {t, position}, got a " + kind(n));
  if (n.size() < 2) fail(c, n.Mark(), what + ": needs at least 2 points");
  if (n.size() > kMaxPathPoints)
    fail(c, n.Mark(), what + ": " + std::to_string(n.size()) + " points (at most " + std::to_string(kMaxPathPoints) + ")");
  for (std::size_t k = 0; k < n.size(); ++k) {
    const std::string pw = what + "[" + std::to_string(k) + "]";
    const MapView pm(c, n[k], pw, {"t", "position"});
    PathPoint p;
    const Field& tf = pm.require("t");
    p.t = toDouble(c, tf.value, pw + ".t");
    if (k == 0 && p.t != 0.0) fail(c, tf.value.Mark(), pw + ".t: a path starts at t = 0 (the target's own time)");
    if (k > 0 && !(p.t > target.path.back().t))
      fail(c, tf.value.Mark(), pw + ".t: path times must increase (t = " + tf.value.Scalar() + " after t = " +
                                   numberText(target.path.back().t) + ")");
    if (p.t > kMaxDuration) fail(c, tf.value.Mark(), pw + ".t: " + tf.value.Scalar() + " s is absurd");
    p.x_W = readPosition(c, pm.require("position").value, pw + ".position");
    target.path.push_back(p);
  }
}

Episode readEpisode(const Ctx& c, const YAML::Node& node, int index, const control::RobotDescription& robot,
                    double default_duration, double dt) {
  const std::string what = "episodes[" + std::to_string(index) + "]";
  const MapView map(c, node, what, {"name", "duration", "start", "targets", "obstacles"});
  Episode ep;
  ep.name = map.get("name") ? toString(c, map.get("name")->value, what + ".name") : "episode-" + std::to_string(index);
  double duration = default_duration;
  if (const Field* f = map.get("duration")) {
    duration = positive(c, f->value, what + ".duration", kMaxDuration);
    if (duration < dt) fail(c, f->value.Mark(), what + ".duration: shorter than dt");
    ep.duration = duration;
  }
  const control::KinematicModel& kin = robot.kin;
  if (const Field* f = map.get("start")) {
    if (!f->value.IsMap()) fail(c, f->value.Mark(), what + ".start: expected a map joint -> value, got a " + kind(f->value));
    ep.q_start = robot.q_rest;
    std::set<std::string> seen;
    for (auto it = f->value.begin(); it != f->value.end(); ++it) {
      const YAML::Node key = it->first;
      if (!key.IsScalar()) fail(c, key.Mark(), what + ".start: keys must be joint names");
      const std::string name = key.Scalar();
      const int i = kin.qIndex(name);
      if (i < 0) fail(c, key.Mark(), what + ".start: unknown joint '" + name + "' (robot " + robot.name + ")");
      if (!seen.insert(name).second) fail(c, key.Mark(), what + ".start: duplicate joint '" + name + "'");
      const double v = toDouble(c, it->second, what + ".start." + name);
      if (v < kin.q_lower[i] || v > kin.q_upper[i])
        fail(c, it->second.Mark(), what + ".start." + name + ": " + it->second.Scalar() + " is outside the joint limits [" +
                                       numberText(kin.q_lower[i]) + ", " + numberText(kin.q_upper[i]) + "]");
      ep.q_start[i] = v;
    }
  }
  if (const Field* f = map.get("targets")) {
    if (!f->value.IsSequence()) fail(c, f->value.Mark(), what + ".targets: expected a list, got a " + kind(f->value));
    double t_prev = 0.0;
    for (std::size_t k = 0; k < f->value.size(); ++k) {
      const YAML::Node tn = f->value[k];
      const std::string tw = what + ".targets[" + std::to_string(k) + "]";
      const MapView tm(c, tn, tw, {"t", "effector", "position", "path", "repeat"});
      TimedTarget target;
      const Field& tf = tm.require("t");
      target.t = toDouble(c, tf.value, tw + ".t");
      if (target.t < 0.0) fail(c, tf.value.Mark(), tw + ".t: negative time " + tf.value.Scalar());
      if (k > 0 && target.t < t_prev)
        fail(c, tf.value.Mark(), tw + ".t: targets out of order (t = " + tf.value.Scalar() + " after t = " +
                                     numberText(t_prev) + ")");
      if (target.t >= duration)
        fail(c, tf.value.Mark(), tw + ".t: " + tf.value.Scalar() + " is not before the end of the episode (" +
                                     numberText(duration) + " s)");
      t_prev = target.t;
      const Field& ef = tm.require("effector");
      const std::string eff = toString(c, ef.value, tw + ".effector");
      const auto it = std::find(robot.effector_names.begin(), robot.effector_names.end(), eff);
      if (it == robot.effector_names.end()) {
        std::string known;
        for (const auto& e : robot.effector_names) known += (known.empty() ? "" : ", ") + e;
        fail(c, ef.value.Mark(), tw + ".effector: unknown effector '" + eff + "' (known: " + known + ")");
      }
      target.effector = static_cast<int>(it - robot.effector_names.begin());
      const Field* path = tm.get("path");
      if (path && tm.get("position"))
        fail(c, path->key_mark, tw + ": give either 'position' or 'path', not both");
      if (!path) {
        target.x_W = readPosition(c, tm.require("position").value, tw + ".position");
      } else {
        readPath(c, path->value, tw + ".path", target);
        target.x_W = target.path.front().x_W;
      }
      if (const Field* rf = tm.get("repeat")) {
        if (!path) fail(c, rf->key_mark, tw + ".repeat: only with 'path'");
        target.repeat = toBool(c, rf->value, tw + ".repeat");
      }
      ep.targets.push_back(target);
    }
  }
  if (const Field* f = map.get("obstacles")) ep.obstacles = parseObstacleList(f->value, c.source, c.base_dir, what + ".obstacles");
  return ep;
}

}  // namespace

namespace {
void checkName(const std::string& name, const std::vector<std::string>& known, const std::string& kindName,
               const std::string& what) {
  if (std::find(known.begin(), known.end(), name) != known.end()) return;
  std::string list;
  for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
  throw InputError(oneLine(what + ": unknown " + kindName + " '" + name + "' (known: " + list + ")"));
}
}  // namespace

void checkControllerName(const std::string& name, const std::string& what) {
  checkName(name, control::controllerNames(), "controller", what);
}

void checkBackendName(const std::string& name, const std::string& what) {
  checkName(name, collision::backendNames(), "backend", what);
  if (collision::SimdLevel level{}; collision::sslBackendLevel(name, level) && !collision::simdLevelAvailable(level))
    throw InputError(oneLine(what + ": backend '" + name + "' is not available on this build or processor (ssl runs at " +
                             collision::simdLevelName(collision::bestSimdLevel()) + " here)"));
}

const std::vector<std::string>& simNames() {
  static const std::vector<std::string> names = {"kinematic", "mujoco"};
  return names;
}

void checkSimName(const std::string& name, const std::string& what) { checkName(name, simNames(), "simulation", what); }

void checkRunConfig(const RunConfig& config, const std::string& what) {
  auto bad = [&](const std::string& p) { throw InputError(oneLine(what + ": " + p)); };
  if (!(config.dt > 0.0) || config.dt > kMaxDt) bad("dt must be in (0, " + numberText(kMaxDt) + "] s");
  if (!(config.duration > 0.0) || config.duration > kMaxDuration)
    bad("duration must be in (0, " + numberText(kMaxDuration) + "] s");
  if (config.duration / config.dt > kMaxSteps) bad("duration / dt is absurd (more than 1e8 steps)");
  if (!(config.reach_tolerance > 0.0) || config.reach_tolerance > 1.0) bad("reach_tolerance must be in (0, 1] m");
  if (!(config.query_radius >= config.params.warning_zone))
    bad("query_radius must be at least params.warning_zone");
}

void checkRetarget(long n, int effectors, double min_interval, double horizon, double dt) {
  if (min_interval < dt) throw InputError("the interval must be at least dt (" + numberText(dt) + " s)");
  // Targets the set holds: every effector at t = 0 and at most once per
  // min_interval after it.
  const double targets = static_cast<double>(n) * effectors * (1.0 + std::floor(horizon / min_interval));
  if (targets > kMaxRandomTargets)
    throw InputError(numberText(targets) + " targets in all is too many (at most " + numberText(kMaxRandomTargets) +
                     "; fewer episodes or a longer interval)");
}

void applyPreset(const std::string& name, control::ControllerParams& params, const std::string& what) {
  try {
    control::applyControllerPreset(name, params);
  } catch (const std::invalid_argument& e) {
    throw InputError(oneLine(what + ": " + collision::printable(e.what())));
  }
}

void applyParamOverrides(const std::string& preset, const std::vector<std::string>& overrides, RunConfig& config) {
  if (!preset.empty()) applyPreset(preset, config.params, "--preset");
  for (const std::string& o : overrides) {
    const auto eq = o.find('=');
    const std::string name = o.substr(0, eq);
    if (eq == std::string::npos || name.empty())
      throw InputError(oneLine("--param: expected NAME=VALUE, got '" + collision::printable(o) + "'"));
    const std::string value = o.substr(eq + 1);
    const control::ControllerParamField* field = control::findControllerParam(name);
    if (field == nullptr) {
      std::string known;
      for (const auto& f : paramFields()) known += (known.empty() ? "" : ", ") + std::string(f.name);
      throw InputError(oneLine("--param: unknown parameter '" + collision::printable(name) + "' (known: " + known + ")"));
    }
    const std::string l = lower(value);
    double v = 0.0;
    if (l.find("nan") != std::string::npos || l.find("inf") != std::string::npos || !parseDouble(value, v) ||
        !std::isfinite(v))
      throw InputError(oneLine("--param: " + name + ": expected a finite number, got '" + collision::printable(value) + "'"));
    if (const char* problem = control::controllerParamProblem(*field, v))
      throw InputError(oneLine("--param: " + name + ": " + problem + ", got " + value));
    config.params.*field->member = v;
  }
  if (!preset.empty() || !overrides.empty()) {
    const control::ControllerParams& p = config.params;
    if (!(p.red_zone < p.yellow_zone)) throw InputError("--param: red_zone must be smaller than yellow_zone");
    if (!(p.yellow_zone <= p.warning_zone)) throw InputError("--param: yellow_zone must not exceed warning_zone");
    if (!(config.query_radius >= p.warning_zone))
      throw InputError("--param: warning_zone must not exceed the query_radius (" + numberText(config.query_radius) + " m)");
  }
}

control::RobotDescription loadRobotOrThrow(const std::string& path, const std::string& what) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(oneLine(what + ": robot model '" + path + "' does not exist"));
  try {
    return control::loadRobot(path);
  } catch (const std::exception& e) {
    throw InputError(oneLine(what + ": cannot load robot '" + path + "': " + errorText(e)));
  }
}

std::string noPairsProblem(const control::RobotDescription& robot) {
  if (!robot.collision.allowed_pairs.empty()) return "";
  return "no link pair to measure (every pair of links with geometry is excluded or rigid): "
         "a run would report a distance it never measured";
}

TargetFile parseTargetFile(const std::string& yaml, const std::string& source, const std::string& base_dir) {
  const Ctx c{source, base_dir};
  if (const std::size_t bad = collision::invalidUtf8Offset(yaml); bad != std::string::npos)
    throw InputError(source + ":" + collision::lineColumnOf(yaml, bad) + ": " + collision::invalidUtf8Problem(yaml, bad));
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::ParserException& e) {
    fail(c, e.mark, "YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    fail(c, e.mark, "YAML error: " + e.msg);
  }
  if (!root.IsDefined() || root.IsNull()) fail(c, YAML::Mark(), "empty target file (expected a map with 'robot')");
  const MapView top(c, root, "target file",
                    {"description", "robot", "srdf", "controller", "backend", "dt", "duration", "reach_tolerance",
                     "query_radius", "preset", "params", "episodes", "random", "obstacles", "random_obstacles",
                     "environment_backend"});
  TargetFile tf;
  tf.path = source;
  RunConfig& cfg = tf.config;
  if (const Field* f = top.get("description")) tf.description = toString(c, f->value, "description");
  if (const Field* f = top.get("controller")) {
    cfg.controller = toString(c, f->value, "controller");
    try {
      checkControllerName(cfg.controller, "controller");
    } catch (const InputError& e) {
      fail(c, f->value.Mark(), e.what());
    }
  }
  if (const Field* f = top.get("backend")) {
    cfg.backend = toString(c, f->value, "backend");
    try {
      checkBackendName(cfg.backend, "backend");
    } catch (const InputError& e) {
      fail(c, f->value.Mark(), e.what());
    }
  }
  if (const Field* f = top.get("dt")) cfg.dt = positive(c, f->value, "dt", kMaxDt);
  if (const Field* f = top.get("duration")) cfg.duration = positive(c, f->value, "duration", kMaxDuration);
  if (cfg.duration < cfg.dt) fail(c, top.mark(), "duration is shorter than dt");
  if (cfg.duration / cfg.dt > kMaxSteps) fail(c, top.mark(), "duration / dt is absurd (more than 1e8 steps)");
  if (const Field* f = top.get("reach_tolerance")) cfg.reach_tolerance = positive(c, f->value, "reach_tolerance", 1.0);
  // preset: the additions beyond the paper switched as a whole ("paper": all
  // off), before params, which may then set single fields.
  if (const Field* f = top.get("preset")) {
    try {
      applyPreset(toString(c, f->value, "preset"), cfg.params, "preset");
    } catch (const InputError& e) {
      fail(c, f->value.Mark(), e.what());
    }
  }
  // Names and values now; the zone order once the robot's zones are known.
  if (const Field* f = top.get("params")) readParams(c, f->value, cfg.params, false);
  if (const Field* f = top.get("environment_backend")) {
    cfg.environment_backend = toString(c, f->value, "environment_backend");
    const auto known = collision::environmentBackendNames();
    if (std::find(known.begin(), known.end(), cfg.environment_backend) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      fail(c, f->value.Mark(), "environment_backend: unknown backend '" + cfg.environment_backend + "' (known: " + list + ")");
    }
  }
  if (const Field* f = top.get("query_radius")) cfg.query_radius = positive(c, f->value, "query_radius", 10.0);

  // Shapes of episodes/random before the (slow) robot load.
  const Field* episodes = top.get("episodes");
  const Field* random = top.get("random");
  if (!episodes && !random) fail(c, top.mark(), "target file: needs 'episodes', 'random' or both");
  if (episodes && !episodes->value.IsSequence())
    fail(c, episodes->value.Mark(), "episodes: expected a list, got a " + std::string(kind(episodes->value)));

  const Field& rf = top.require("robot");
  const std::string robot = toString(c, rf.value, "robot");
  tf.robot_path = resolve(c, robot);
  std::error_code ec;
  if (!fs::exists(tf.robot_path, ec)) fail(c, rf.value.Mark(), "robot: '" + tf.robot_path + "' does not exist");
  if (const Field* f = top.get("srdf")) {
    tf.srdf_path = resolve(c, toString(c, f->value, "srdf"));
    if (!fs::is_regular_file(tf.srdf_path, ec)) fail(c, f->value.Mark(), "srdf: '" + tf.srdf_path + "' is not a file");
  }
  try {
    tf.robot = control::loadRobot(tf.robot_path, tf.srdf_path);
  } catch (const std::exception& e) {
    fail(c, rf.value.Mark(), "robot: cannot load: " + errorText(e));
  }
  if (const std::string why = noPairsProblem(tf.robot); !why.empty()) fail(c, rf.value.Mark(), "robot: " + why);
  {
    // The robot's parameters (robot.yaml `params`) lie under the file's own:
    // defaults, then the robot's, then the file's preset and params again.
    // The zone order is checked on the result: the robot's held on load, a
    // preset sets whole zone triples, and readParams checks the file's over
    // the robot's (a file may lower the warning zone under the paper's yellow
    // zone for a robot whose own yellow zone is lower still).
    control::ControllerParams p;
    control::applyRobotParams(tf.robot, p);
    if (const Field* f = top.get("preset")) applyPreset(toString(c, f->value, "preset"), p, "preset");
    if (const Field* f = top.get("params")) readParams(c, f->value, p);
    cfg.params = p;
    if (const Field* f = top.get("query_radius")) {
      if (cfg.query_radius < cfg.params.warning_zone)
        fail(c, f->value.Mark(), "query_radius: must be at least params.warning_zone");
    } else {
      cfg.query_radius = std::max(RunConfig{}.query_radius, cfg.params.warning_zone);
    }
  }

  if (episodes) {
    std::map<std::string, std::size_t> names;  // name -> first episode index
    for (std::size_t i = 0; i < episodes->value.size(); ++i) {
      tf.episodes.push_back(
          readEpisode(c, episodes->value[i], static_cast<int>(i), tf.robot, cfg.duration, cfg.dt));
      const auto [it, fresh] = names.emplace(tf.episodes.back().name, i);
      if (!fresh) {
        const YAML::Node& ep = episodes->value[i];
        fail(c, ep.IsMap() && ep["name"] ? ep["name"].Mark() : ep.Mark(),
             "episodes[" + std::to_string(i) + "].name: duplicate episode name '" + it->first + "' (also episodes[" +
                 std::to_string(it->second) + "])");
      }
    }
  }
  tf.listed_episodes = static_cast<int>(tf.episodes.size());
  if (random) {
    const MapView rm(c, random->value, "random", {"n", "seed", "clearance", "duration", "retarget_every", "retarget_until"});
    RandomSpec& rs = tf.random;
    rs.enabled = true;
    const Field& nf = rm.require("n");
    const long n = toLong(c, nf.value, "random.n");
    if (n < 1 || n > kMaxRandom)
      fail(c, nf.value.Mark(), "random.n: must be in [1, " + std::to_string(kMaxRandom) + "], got " + nf.value.Scalar());
    rs.n = static_cast<int>(n);
    if (const Field* f = rm.get("seed")) {
      const long s = toLong(c, f->value, "random.seed");
      if (s < 0) fail(c, f->value.Mark(), "random.seed: must be >= 0");
      rs.seed = static_cast<std::uint64_t>(s);
    }
    rs.clearance = cfg.params.yellow_zone;
    if (const Field* f = rm.get("clearance")) {
      rs.clearance = toDouble(c, f->value, "random.clearance");
      if (rs.clearance < 0.0 || rs.clearance > 1.0) fail(c, f->value.Mark(), "random.clearance: must be in [0, 1] m");
    }
    if (const Field* f = rm.get("duration")) {
      rs.duration = positive(c, f->value, "random.duration", kMaxDuration);
      if (rs.duration < cfg.dt) fail(c, f->value.Mark(), "random.duration: shorter than dt");
    }
    if (const Field* f = rm.get("retarget_every")) {
      // A number (a fixed interval) or [min, max].
      const std::string w = "random.retarget_every";
      if (f->value.IsSequence()) {
        if (f->value.size() != 2) fail(c, f->value.Mark(), w + ": expected [min, max] in seconds");
        rs.retarget_min = positive(c, f->value[0], w + "[0]", kMaxDuration);
        rs.retarget_max = positive(c, f->value[1], w + "[1]", kMaxDuration);
        if (rs.retarget_max < rs.retarget_min) fail(c, f->value[1].Mark(), w + ": max is below min");
      } else {
        rs.retarget_min = rs.retarget_max = positive(c, f->value, w, kMaxDuration);
      }
      try {
        checkRetarget(rs.n, static_cast<int>(tf.robot.effector_links.size()), rs.retarget_min,
                      rs.duration > 0.0 ? rs.duration : cfg.duration, cfg.dt);
      } catch (const InputError& e) {
        fail(c, f->value.Mark(), w + ": " + e.what());
      }
    }
    const double episode_end = rs.duration > 0.0 ? rs.duration : cfg.duration;
    if (const Field* f = rm.get("retarget_until")) {
      // The stream stops changing here; the last targets are held to the end.
      const std::string w = "random.retarget_until";
      if (!(rs.retarget_min > 0.0)) fail(c, f->value.Mark(), w + ": only with random.retarget_every");
      rs.retarget_until = positive(c, f->value, w, kMaxDuration);
      if (rs.retarget_until > episode_end)
        fail(c, f->value.Mark(), w + ": after the end of the episode (" + f->value.Scalar() + " s > " +
                                     numberText(episode_end) + " s)");
    }
    try {
      Retarget rt;
      rt.min = rs.retarget_min;
      rt.max = rs.retarget_max;
      rt.horizon = rs.retarget_until > 0.0 ? rs.retarget_until : episode_end;
      auto more = randomEpisodes(tf.robot, rs.n, rs.seed, rs.clearance, rs.duration, rt);
      for (auto& e : more) tf.episodes.push_back(std::move(e));
    } catch (const std::exception& e) {
      fail(c, random->value.Mark(), std::string("random: ") + e.what());
    }
  }
  // Obstacles: the top-level list and the generated set join every episode's own.
  std::vector<loop::WorldObstacle> common;
  if (const Field* f = top.get("obstacles")) common = parseObstacleList(f->value, c.source, c.base_dir, "obstacles");
  RandomObstacleSpec ro;
  if (const Field* f = top.get("random_obstacles")) ro = parseRandomObstacles(f->value, c.source);
  for (std::size_t i = 0; i < tf.episodes.size(); ++i) {
    Episode& ep = tf.episodes[i];
    ep.obstacles.insert(ep.obstacles.end(), common.begin(), common.end());
    if (ro.enabled) {
      auto more = randomObstacles(tf.robot, ro, static_cast<int>(i), ep.duration > 0.0 ? ep.duration : cfg.duration);
      ep.obstacles.insert(ep.obstacles.end(), more.begin(), more.end());
    }
  }
  return tf;
}

TargetFile readTargetFile(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path + ":1:1: cannot read target file (no such file)");
  const std::string text =
      readInput(path, collision::InputKind::target_file, path + ":1:1: cannot open target file");
  const std::string base = fs::absolute(fs::path(path)).parent_path().string();
  return parseTargetFile(text, path, base);
}

void recordTargetFile(RunInfo& info, const TargetFile& tf, const std::string& file) {
  info.target_file = std::filesystem::absolute(file).lexically_normal().string();
  info.robot = tf.robot_path;
  info.srdf = tf.srdf_path;
  info.random_n = tf.random.n;
  info.seed = tf.random.seed;
  info.clearance = tf.random.clearance;
  info.random_duration = tf.random.duration;
  info.retarget_min = tf.random.retarget_min;
  info.retarget_max = tf.random.retarget_max;
}

}  // namespace sca::runner
