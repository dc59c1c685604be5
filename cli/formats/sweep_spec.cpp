// Study file reader (`sca sweep`). Strict like the target file reader: unknown
// and duplicate keys, wrong types and out-of-range values are errors at their
// node ("file:line:col: problem", 1-based).
#include <sca/collision/utf8.hpp>
#include <sca/control/controller.hpp>
#include <sca/runner/episode.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/sweep.hpp>
#include <sca/runner/target_file.hpp>
#include <sca/runner/text_io.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>

namespace sca::runner {

namespace fs = std::filesystem;

namespace {

constexpr long kMaxRuns = 1'000'000;
constexpr long kMaxRandom = 10'000'000;
constexpr long kMaxGridValues = 100'000;

struct Ctx {
  std::string source, base_dir;
  std::string at(const YAML::Mark& m) const {
    return source + ":" + std::to_string(m.line >= 0 ? m.line + 1 : 1) + ":" +
           std::to_string(m.column >= 0 ? m.column + 1 : 1);
  }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& problem) const { fail(n.Mark(), problem); }
  [[noreturn]] void fail(const YAML::Mark& m, const std::string& problem) const {
    throw InputError(oneLine(at(m) + ": " + problem));
  }
};

const char* kind(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null: return "null";
    case YAML::NodeType::Scalar: return "scalar";
    case YAML::NodeType::Sequence: return "list";
    case YAML::NodeType::Map: return "map";
    default: return "undefined value";
  }
}

/// A map with known keys only, each at most once; keeps the key order.
struct Map {
  std::vector<std::pair<std::string, YAML::Node>> fields;
  std::vector<YAML::Node> keys;  ///< the key nodes, as fields
  YAML::Mark mark;
  Map(const Ctx& c, const YAML::Node& node, const std::string& what, const std::vector<std::string>& allowed) {
    if (!node.IsMap()) c.fail(node, what + ": expected a map, got a " + kind(node));
    mark = node.Mark();
    for (auto it = node.begin(); it != node.end(); ++it) {
      const YAML::Node key = it->first;
      if (!key.IsScalar()) c.fail(key, what + ": keys must be names, got a " + std::string(kind(key)));
      const std::string k = key.Scalar();
      if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
        std::string known;
        for (const auto& a : allowed) known += (known.empty() ? "" : ", ") + a;
        c.fail(key, what + ": unknown key '" + collision::printable(k) + "' (known: " + known + ")");
      }
      for (const auto& f : fields)
        if (f.first == k) c.fail(key, what + ": duplicate key '" + collision::printable(k) + "'");
      fields.emplace_back(k, it->second);
      keys.push_back(key);
    }
  }
  const YAML::Node* get(const std::string& key) const {
    for (const auto& f : fields)
      if (f.first == key) return &f.second;
    return nullptr;
  }
};

double toDouble(const Ctx& c, const YAML::Node& n, const std::string& what) {
  if (!n.IsScalar()) c.fail(n, what + ": expected a number, got a " + kind(n));
  const std::string& s = n.Scalar();
  if (n.Tag() == "!") c.fail(n, what + ": expected a number, got the quoted string '" + collision::printable(s) + "'");
  double v = 0.0;
  if (!parseDouble(s, v) || !std::isfinite(v))
    c.fail(n, what + ": expected a finite number, got '" + collision::printable(s) + "'");
  return v;
}

long toLong(const Ctx& c, const YAML::Node& n, const std::string& what) {
  if (!n.IsScalar()) c.fail(n, what + ": expected an integer, got a " + kind(n));
  long v = 0;
  if (n.Tag() == "!" || !parseLong(n.Scalar(), v))
    c.fail(n, what + ": expected an integer, got '" + collision::printable(n.Scalar()) + "'");
  return v;
}

std::string toString(const Ctx& c, const YAML::Node& n, const std::string& what) {
  if (!n.IsScalar()) c.fail(n, what + ": expected a string, got a " + kind(n));
  if (n.Scalar().empty()) c.fail(n, what + ": must not be empty");
  return n.Scalar();
}

std::vector<YAML::Node> listOrScalar(const Ctx& c, const YAML::Node& n, const std::string& what) {
  std::vector<YAML::Node> v;
  if (n.IsSequence()) {
    if (n.size() == 0) c.fail(n, what + ": empty list");
    for (const auto& e : n) v.push_back(e);
  } else if (n.IsScalar()) {
    v.push_back(n);
  } else {
    c.fail(n, what + ": expected a list, got a " + kind(n));
  }
  return v;
}

/// A name that can be part of a folder name: letters, digits, '.', '_', '-'.
void checkName(const Ctx& c, const YAML::Node& n, const std::string& name, const std::string& what) {
  for (char ch : name)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' || ch == '_' || ch == '-'))
      c.fail(n, what + ": '" + collision::printable(name) + "' may hold only letters, digits, '.', '_' and '-'");
  if (name[0] == '.' || name[0] == '-') c.fail(n, what + ": '" + collision::printable(name) + "' must not start with '.' or '-'");
}

std::string resolve(const Ctx& c, const std::string& p) {
  const fs::path path(p);
  if (path.is_absolute() || c.base_dir.empty()) return fs::absolute(path).lexically_normal().string();
  return (fs::path(c.base_dir) / path).lexically_normal().string();
}

std::string knownParams() {
  std::string known;
  for (const auto& f : control::controllerParamFields()) known += (known.empty() ? "" : ", ") + std::string(f.name);
  return known;
}

double paramValue(const Ctx& c, const YAML::Node& n, const control::ControllerParamField& f, const std::string& what) {
  const double v = toDouble(c, n, what);
  if (const char* problem = control::controllerParamProblem(f, v)) c.fail(n, what + ": " + problem + ", got " + numberText(v));
  return v;
}

struct Axis {
  std::string name;
  std::vector<double> values;
};

/// A grid entry: a list of values, one value, or a range {from, to, step} / {from, to, count}.
Axis readAxis(const Ctx& c, const std::string& name, const YAML::Node& key, const YAML::Node& n) {
  const std::string what = "grid." + collision::printable(name);
  const control::ControllerParamField* f = control::findControllerParam(name);
  if (!f) c.fail(key, "grid: unknown parameter '" + collision::printable(name) + "' (known: " + knownParams() + ")");
  Axis axis{name, {}};
  if (n.IsMap()) {
    const Map m(c, n, what, {"from", "to", "step", "count"});
    const YAML::Node* from = m.get("from");
    const YAML::Node* to = m.get("to");
    if (!from || !to) c.fail(n, what + ": a range needs 'from' and 'to', and 'step' or 'count'");
    const double a = toDouble(c, *from, what + ".from"), b = toDouble(c, *to, what + ".to");
    if (b < a) c.fail(*to, what + ".to: smaller than 'from'");
    const YAML::Node* step = m.get("step");
    const YAML::Node* count = m.get("count");
    if ((step != nullptr) == (count != nullptr)) c.fail(n, what + ": give either 'step' or 'count'");
    if (step) {
      const double s = toDouble(c, *step, what + ".step");
      if (!(s > 0.0)) c.fail(*step, what + ".step: must be > 0");
      const double steps = std::floor((b - a) / s * (1.0 + 1e-12) + 1e-9);
      if (steps + 1.0 > static_cast<double>(kMaxGridValues)) c.fail(*step, what + ": more than 100000 values");
      for (long i = 0; i <= static_cast<long>(steps); ++i) axis.values.push_back(a + static_cast<double>(i) * s);
    } else {
      const long k = toLong(c, *count, what + ".count");
      if (k < 1 || k > kMaxGridValues) c.fail(*count, what + ".count: must be in [1, 100000]");
      if (k == 1 && a != b) c.fail(*count, what + ".count: 1 value needs from == to");
      for (long i = 0; i < k; ++i)
        axis.values.push_back(i + 1 == k ? b : a + (b - a) * static_cast<double>(i) / static_cast<double>(k - 1));
    }
    for (double v : axis.values)
      if (const char* problem = control::controllerParamProblem(*f, v))
        c.fail(n, what + ": the value " + numberText(v) + " of the range " + problem);
  } else {
    for (const YAML::Node& e : listOrScalar(c, n, what)) {
      const double v = paramValue(c, e, *f, what);
      if (std::find(axis.values.begin(), axis.values.end(), v) != axis.values.end())
        c.fail(e, what + ": duplicate value " + numberText(v));
      axis.values.push_back(v);
    }
  }
  return axis;
}

struct Set {
  std::string name;
  bool random = false;
  long n = 0;
  std::vector<std::uint64_t> seeds;
  double duration = 0.0, clearance = -1.0;
  std::string file;  ///< absolute
  YAML::Mark mark;
};

Set readSet(const Ctx& c, const YAML::Node& n, std::size_t index) {
  const std::string what = "sets[" + std::to_string(index) + "]";
  const Map m(c, n, what, {"name", "random", "seeds", "duration", "clearance", "file"});
  Set s;
  s.mark = n.Mark();
  const YAML::Node* random = m.get("random");
  const YAML::Node* file = m.get("file");
  if ((random != nullptr) == (file != nullptr)) c.fail(n, what + ": give either 'random: N' or 'file: PATH'");
  if (random) {
    s.random = true;
    s.n = toLong(c, *random, what + ".random");
    if (s.n < 1 || s.n > kMaxRandom) c.fail(*random, what + ".random: must be in [1, 10000000]");
    if (const YAML::Node* seeds = m.get("seeds")) {
      for (const YAML::Node& e : listOrScalar(c, *seeds, what + ".seeds")) {
        const long v = toLong(c, e, what + ".seeds");
        if (v < 0) c.fail(e, what + ".seeds: must be >= 0");
        if (std::find(s.seeds.begin(), s.seeds.end(), static_cast<std::uint64_t>(v)) != s.seeds.end())
          c.fail(e, what + ".seeds: duplicate seed " + std::to_string(v));
        s.seeds.push_back(static_cast<std::uint64_t>(v));
      }
    } else {
      s.seeds.push_back(1);
    }
    if (const YAML::Node* d = m.get("duration")) {
      s.duration = toDouble(c, *d, what + ".duration");
      if (!(s.duration > 0.0) || s.duration > 3600.0) c.fail(*d, what + ".duration: must be in (0, 3600] s");
    }
    if (const YAML::Node* cl = m.get("clearance")) {
      s.clearance = toDouble(c, *cl, what + ".clearance");
      if (s.clearance < 0.0 || s.clearance > 1.0) c.fail(*cl, what + ".clearance: must be in [0, 1] m");
    }
    s.name = "random" + std::to_string(s.n);
  } else {
    for (const char* k : {"seeds", "duration", "clearance"})
      if (const YAML::Node* x = m.get(k))
        c.fail(*x, what + "." + k + ": only with 'random' (a target file sets its own)");
    s.file = resolve(c, toString(c, *file, what + ".file"));
    std::error_code ec;
    if (!fs::is_regular_file(s.file, ec)) c.fail(*file, what + ".file: '" + collision::printable(s.file) + "' is not a file");
    s.name = fs::path(s.file).stem().string();
  }
  if (const YAML::Node* name = m.get("name")) {
    s.name = toString(c, *name, what + ".name");
    checkName(c, *name, s.name, what + ".name");
  } else if (!s.random) {
    std::string safe;
    for (char ch : s.name)
      safe += std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' || ch == '_' || ch == '-' ? ch : '_';
    s.name = safe.empty() || safe[0] == '.' || safe[0] == '-' ? "file" + safe : safe;
  }
  return s;
}

struct Robot {
  std::string name, model, effectors, chains;
  YAML::Mark mark;
};

std::string joinList(const Ctx& c, const YAML::Node& n, const std::string& what) {
  std::string s;
  for (const YAML::Node& e : listOrScalar(c, n, what)) {
    const std::string v = toString(c, e, what);
    if (v.find(',') != std::string::npos || v.find(' ') != std::string::npos)
      c.fail(e, what + ": one name per entry, got '" + collision::printable(v) + "'");
    s += (s.empty() ? "" : ",") + v;
  }
  return s;
}

Robot readRobot(const Ctx& c, const YAML::Node& n, std::size_t index) {
  const std::string what = "robots[" + std::to_string(index) + "]";
  Robot r;
  r.mark = n.Mark();
  YAML::Node model_node = n;
  const YAML::Node* name_node = nullptr;
  std::unique_ptr<Map> m;
  if (n.IsMap()) {
    m = std::make_unique<Map>(c, n, what, std::vector<std::string>{"name", "model", "effectors", "chains"});
    const YAML::Node* model = m->get("model");
    if (!model) c.fail(n, what + ": missing key 'model'");
    model_node = *model;
    name_node = m->get("name");
    if (const YAML::Node* e = m->get("effectors")) r.effectors = joinList(c, *e, what + ".effectors");
    if (const YAML::Node* ch = m->get("chains")) r.chains = joinList(c, *ch, what + ".chains");
  }
  r.model = resolve(c, toString(c, model_node, what + (n.IsMap() ? ".model" : "")));
  std::error_code ec;
  if (!fs::exists(r.model, ec)) c.fail(model_node, what + ": robot model '" + collision::printable(r.model) + "' does not exist");
  if (name_node) {
    r.name = toString(c, *name_node, what + ".name");
    checkName(c, *name_node, r.name, what + ".name");
  } else {
    fs::path p(r.model);
    if (p.filename().empty()) p = p.parent_path();  // "models/asimo/"
    if (p.filename() == "robot.yaml") p = p.parent_path();
    r.name = p.filename().string();
    std::string safe;
    for (char ch : r.name)
      safe += std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' || ch == '_' || ch == '-' ? ch : '_';
    r.name = safe.empty() || safe[0] == '.' || safe[0] == '-' ? "robot" + safe : safe;
  }
  return r;
}

}  // namespace

SweepSpec parseSweepSpec(const std::string& yaml, const std::string& source, const std::string& base_dir) {
  const Ctx c{source, base_dir};
  if (const std::size_t bad = collision::invalidUtf8Offset(yaml); bad != std::string::npos)
    throw InputError(source + ":" + collision::lineColumnOf(yaml, bad) + ": " + collision::invalidUtf8Problem(yaml, bad));
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    c.fail(e.mark, "YAML syntax error: " + e.msg);
  }
  if (!root.IsDefined() || root.IsNull()) c.fail(YAML::Mark(), "empty study file (expected a map with 'robots' and 'sets')");
  const Map top(c, root, "study file",
                {"description", "robots", "controllers", "backend", "sim", "preset", "params", "grid", "sets"});
  SweepSpec spec;
  if (const YAML::Node* d = top.get("description")) spec.description = toString(c, *d, "description");

  // Fixed settings of every run: `sca batch --backend/--sim/--preset/--param`.
  BatchOptions base;
  if (const YAML::Node* b = top.get("backend")) {
    base.backend = toString(c, *b, "backend");
    try {
      checkBackendName(base.backend, "backend");
    } catch (const InputError& e) {
      c.fail(*b, e.what());
    }
  }
  if (const YAML::Node* s = top.get("sim")) {
    base.sim = toString(c, *s, "sim");
    try {
      checkSimName(base.sim, "sim");
    } catch (const InputError& e) {
      c.fail(*s, e.what());
    }
  }
  if (const YAML::Node* p = top.get("preset")) {
    base.preset = toString(c, *p, "preset");
    const auto names = control::controllerPresetNames();
    if (std::find(names.begin(), names.end(), base.preset) == names.end()) {
      std::string known;
      for (const auto& k : names) known += (known.empty() ? "" : ", ") + k;
      c.fail(*p, "preset: unknown preset '" + collision::printable(base.preset) + "' (known: " + known + ")");
    }
  }
  if (const YAML::Node* p = top.get("params")) {
    const Map m(c, *p, "params", {});
    for (const auto& [name, value] : m.fields) {
      const control::ControllerParamField* f = control::findControllerParam(name);
      if (!f) c.fail(m.mark, "params: unknown parameter '" + collision::printable(name) + "' (known: " + knownParams() + ")");
      base.params.push_back(name + "=" + numberText(paramValue(c, value, *f, "params." + name)));
    }
  }

  const YAML::Node* robots_node = top.get("robots");
  if (!robots_node) c.fail(top.mark, "study file: missing key 'robots'");
  std::vector<Robot> robots;
  if (!robots_node->IsSequence() || robots_node->size() == 0)
    c.fail(*robots_node, "robots: expected a non-empty list of model folders");
  for (std::size_t i = 0; i < robots_node->size(); ++i) {
    robots.push_back(readRobot(c, (*robots_node)[i], i));
    for (std::size_t j = 0; j + 1 < robots.size(); ++j)
      if (robots[j].name == robots.back().name)
        c.fail((*robots_node)[i], "robots[" + std::to_string(i) + "]: duplicate robot name '" + robots.back().name +
                                      "' (give each a 'name')");
  }
  for (const Robot& r : robots) spec.robots.push_back({r.name, r.model});

  std::vector<std::string> controllers;
  if (const YAML::Node* cn = top.get("controllers")) {
    for (const YAML::Node& e : listOrScalar(c, *cn, "controllers")) {
      const std::string name = toString(c, e, "controllers");
      try {
        checkControllerName(name, "controllers");
      } catch (const InputError& err) {
        c.fail(e, err.what());
      }
      if (std::find(controllers.begin(), controllers.end(), name) != controllers.end())
        c.fail(e, "controllers: duplicate controller '" + name + "'");
      controllers.push_back(name);
    }
  } else {
    controllers.push_back("nullspace-task-interval");
  }

  std::vector<Axis> axes;
  std::vector<YAML::Mark> axis_marks;
  if (const YAML::Node* g = top.get("grid")) {
    if (!g->IsMap()) c.fail(*g, "grid: expected a map parameter -> values, got a " + std::string(kind(*g)));
    const Map m(c, *g, "grid", {});  // names, each once
    for (std::size_t i = 0; i < m.fields.size(); ++i) {
      const auto& [name, values] = m.fields[i];
      axes.push_back(readAxis(c, name, m.keys[i], values));
      axis_marks.push_back(m.keys[i].Mark());
      spec.grid.push_back(name);
    }
  }

  const YAML::Node* sets_node = top.get("sets");
  if (!sets_node) c.fail(top.mark, "study file: missing key 'sets' (episode sets: random or target files)");
  if (!sets_node->IsSequence() || sets_node->size() == 0)
    c.fail(*sets_node, "sets: expected a non-empty list of episode sets");
  std::vector<Set> sets;
  for (std::size_t i = 0; i < sets_node->size(); ++i) {
    sets.push_back(readSet(c, (*sets_node)[i], i));
    for (std::size_t j = 0; j + 1 < sets.size(); ++j)
      if (sets[j].name == sets.back().name)
        c.fail((*sets_node)[i], "sets[" + std::to_string(i) + "]: duplicate set name '" + sets.back().name +
                                    "' (give each a 'name')");
  }

  // Expansion: set, robot (random sets), seed, controller, then the grid (last parameter fastest).
  double combos = 1.0;
  for (const Axis& a : axes) combos *= static_cast<double>(a.values.size());
  double total = 0.0;
  for (const Set& s : sets)
    total += (s.random ? static_cast<double>(robots.size() * s.seeds.size()) : 1.0) *
             static_cast<double>(controllers.size()) * combos;
  if (total > static_cast<double>(kMaxRuns)) c.fail(top.mark, "study file: " + numberText(total) + " runs (at most 1000000)");
  // Each run holds its options, its checked plan and its table row: about 4 KB
  // (3.3 KB measured on 20000 ASIMO runs), before its episode set.
  constexpr double kRunBytes = 4096.0;
  if (total * kRunBytes > kMemoryBudgetBytes)
    c.fail(top.mark, "study file: " + std::to_string(static_cast<long>(total)) + " runs need " + memoryText(total * kRunBytes));

  for (const Set& s : sets) {
    const std::size_t nrobots = s.random ? robots.size() : 1;
    const std::size_t nseeds = s.random ? s.seeds.size() : 1;
    for (std::size_t ri = 0; ri < nrobots; ++ri) {
      for (std::size_t si = 0; si < nseeds; ++si) {
        for (const std::string& controller : controllers) {
          std::vector<std::size_t> at(axes.size(), 0);
          for (bool done = false; !done;) {
            SweepRun run;
            run.controller = controller;
            run.set = s.name;
            run.batch = base;
            run.batch.controller = controller;
            run.batch.quiet = true;
            run.where = c.at(s.mark);
            if (s.random) {
              const Robot& r = robots[ri];
              run.robot = r.name;
              run.seed = std::to_string(s.seeds[si]);
              run.batch.robot = r.model;
              run.batch.effectors = r.effectors;
              run.batch.chains = r.chains;
              run.batch.random = s.n;
              run.batch.seed = s.seeds[si];
              run.batch.seed_given = true;
              run.batch.duration = s.duration;
              run.batch.clearance = s.clearance;
            } else {
              run.batch.file = s.file;
            }
            for (std::size_t a = 0; a < axes.size(); ++a) {
              const double v = axes[a].values[at[a]];
              run.values.push_back(v);
              run.batch.params.push_back(axes[a].name + "=" + numberText(v));
            }
            if (!axes.empty()) run.where = c.at(axis_marks.back());
            spec.runs.push_back(std::move(run));
            done = true;  // the odometer: the last parameter turns fastest
            for (std::size_t a = axes.size(); a-- > 0;) {
              if (++at[a] < axes[a].values.size()) {
                done = false;
                break;
              }
              at[a] = 0;
            }
          }
        }
      }
    }
  }
  return spec;
}

SweepSpec readSweepSpec(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path + ":1:1: cannot read study file (no such file)");
  const std::string text = readInput(path, collision::InputKind::study, path + ":1:1: cannot open study file");
  const fs::path abs = fs::absolute(fs::path(path)).lexically_normal();
  SweepSpec spec = parseSweepSpec(text, path, abs.parent_path().string());
  spec.path = abs.string();
  return spec;
}

}  // namespace sca::runner
