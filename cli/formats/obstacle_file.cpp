// Obstacles of target files and obstacle files, and the point files of point
// sets (obstacle_file.hpp). yaml-cpp marks are 0-based, messages 1-based.
#include <sca/collision/utf8.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/obstacle_file.hpp>
#include <sca/runner/text_io.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

namespace sca::runner {

namespace fs = std::filesystem;
using control::Vec3;

namespace {

// Limits that catch typos and runaway inputs rather than restrict use.
constexpr double kMaxCoordinate = 100.0;  // [m]
constexpr double kMaxRadius = 10.0;       // [m]
constexpr double kMaxSpeed = 100.0;       // [m/s]
constexpr double kMaxTime = 3600.0;       // [s]
constexpr long kMaxPoints = 1'000'000;
constexpr long kMaxPerEpisode = 1000;

struct Ctx {
  std::string source;
  std::string base_dir;
};

[[noreturn]] void fail(const Ctx& c, const YAML::Mark& m, const std::string& problem) {
  const int line = m.line >= 0 ? m.line + 1 : 1;
  const int col = m.column >= 0 ? m.column + 1 : 1;
  throw InputError(oneLine(c.source + ":" + std::to_string(line) + ":" + std::to_string(col) + ": " + problem));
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

double number(const Ctx& c, const YAML::Node& n, const std::string& what) {
  if (!n.IsScalar()) fail(c, n.Mark(), what + ": expected a number, got a " + kind(n));
  const std::string& s = n.Scalar();
  if (n.Tag() == "!") fail(c, n.Mark(), what + ": expected a number, got the quoted string '" + s + "'");
  std::string l = s;
  std::transform(l.begin(), l.end(), l.begin(), [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  if (l.find("nan") != std::string::npos || l.find("inf") != std::string::npos)
    fail(c, n.Mark(), what + ": must be a finite number, got '" + s + "'");
  double v = 0.0;
  if (!parseDouble(s, v) || !std::isfinite(v)) fail(c, n.Mark(), what + ": expected a number, got '" + s + "'");
  return v;
}

double ranged(const Ctx& c, const YAML::Node& n, const std::string& what, double lo, double hi, bool open_lo) {
  const double v = number(c, n, what);
  if (open_lo ? !(v > lo) : !(v >= lo))
    fail(c, n.Mark(), what + ": must be " + (open_lo ? "> " : ">= ") + numberText(lo) + ", got " + n.Scalar());
  if (v > hi) fail(c, n.Mark(), what + ": " + n.Scalar() + " is absurd (at most " + numberText(hi) + ")");
  return v;
}

Vec3 vec3(const Ctx& c, const YAML::Node& n, const std::string& what, double max_abs) {
  if (!n.IsSequence() || n.size() != 3) fail(c, n.Mark(), what + ": expected [x, y, z]");
  Vec3 v;
  for (int d = 0; d < 3; ++d) {
    const YAML::Node e = n[static_cast<std::size_t>(d)];
    v[d] = number(c, e, what + "[" + std::to_string(d) + "]");
    if (std::abs(v[d]) > max_abs) fail(c, e.Mark(), what + ": " + e.Scalar() + " is absurd (at most " + numberText(max_abs) + ")");
  }
  return v;
}

std::string text(const Ctx& c, const YAML::Node& n, const std::string& what) {
  if (!n.IsScalar()) fail(c, n.Mark(), what + ": expected a string, got a " + kind(n));
  if (n.Scalar().empty()) fail(c, n.Mark(), what + ": must not be empty");
  return n.Scalar();
}

/// The keys of a map, checked against an allowed list (no unknown, no duplicate).
void checkKeys(const Ctx& c, const YAML::Node& node, const std::string& what, const std::vector<std::string>& allowed) {
  if (!node.IsMap()) fail(c, node.Mark(), what + ": expected a map, got a " + kind(node));
  std::vector<std::string> seen;
  for (auto it = node.begin(); it != node.end(); ++it) {
    const YAML::Node key = it->first;
    if (!key.IsScalar()) fail(c, key.Mark(), what + ": keys must be names, got a " + std::string(kind(key)));
    const std::string& k = key.Scalar();
    if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
      std::string known;
      for (const auto& a : allowed) known += (known.empty() ? "" : ", ") + a;
      fail(c, key.Mark(), what + ": unknown key '" + k + "' (known: " + known + ")");
    }
    if (std::find(seen.begin(), seen.end(), k) != seen.end()) fail(c, key.Mark(), what + ": duplicate key '" + k + "'");
    seen.push_back(k);
  }
}

YAML::Node need(const Ctx& c, const YAML::Node& map, const char* key, const std::string& what) {
  const YAML::Node n = map[key];
  if (!n.IsDefined()) fail(c, map.Mark(), what + ": missing key '" + key + "'");
  return n;
}

// The reference point of an object: the sphere's centre, the capsule's
// midpoint, the point set's centroid (what `position:` of a waypoint places).
Vec3 referencePoint(const loop::WorldObstacle& o) {
  Vec3 s = Vec3::Zero();
  for (const collision::Obstacle& p : o.prims) s += 0.5 * (p.p0_W + p.p1_W);
  return o.prims.empty() ? s : Vec3(s / static_cast<double>(o.prims.size()));
}

loop::WorldObstacle readObstacle(const Ctx& c, const YAML::Node& node, const std::string& what) {
  checkKeys(c, node, what, {"name", "sphere", "capsule", "points", "velocity", "waypoints"});
  loop::WorldObstacle o;
  if (node["name"]) o.name = text(c, node["name"], what + ".name");
  int shapes = 0;
  for (const char* k : {"sphere", "capsule", "points"}) shapes += node[k] ? 1 : 0;
  if (shapes != 1) fail(c, node.Mark(), what + ": needs exactly one of 'sphere', 'capsule', 'points'");
  if (const YAML::Node s = node["sphere"]) {
    const std::string w = what + ".sphere";
    checkKeys(c, s, w, {"centre", "radius"});
    collision::Obstacle p;
    p.p0_W = p.p1_W = vec3(c, need(c, s, "centre", w), w + ".centre", kMaxCoordinate);
    p.radius = ranged(c, need(c, s, "radius", w), w + ".radius", 0.0, kMaxRadius, true);
    o.prims.push_back(p);
  } else if (const YAML::Node s = node["capsule"]) {
    const std::string w = what + ".capsule";
    checkKeys(c, s, w, {"p0", "p1", "radius"});
    collision::Obstacle p;
    p.p0_W = vec3(c, need(c, s, "p0", w), w + ".p0", kMaxCoordinate);
    p.p1_W = vec3(c, need(c, s, "p1", w), w + ".p1", kMaxCoordinate);
    p.radius = ranged(c, need(c, s, "radius", w), w + ".radius", 0.0, kMaxRadius, true);
    o.prims.push_back(p);
  } else {
    const YAML::Node ps = node["points"];
    const std::string w = what + ".points";
    checkKeys(c, ps, w, {"file", "format", "radius"});
    const YAML::Node fn = need(c, ps, "file", w);
    const std::string file = text(c, fn, w + ".file");
    const fs::path fp(file);
    const std::string path =
        fp.is_absolute() || c.base_dir.empty() ? fp.string() : (fs::path(c.base_dir) / fp).lexically_normal().string();
    std::string format;
    if (ps["format"]) {
      format = text(c, ps["format"], w + ".format");
      if (format != "xyz" && format != "ply") fail(c, ps["format"].Mark(), w + ".format: unknown format '" + format + "' (known: xyz, ply)");
    }
    const double radius = ranged(c, need(c, ps, "radius", w), w + ".radius", 0.0, kMaxRadius, true);
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) fail(c, fn.Mark(), w + ".file: '" + path + "' is not a file");
    if (format.empty()) {
      const std::string ext = fp.extension().string();
      if (ext == ".xyz" || ext == ".XYZ") format = "xyz";
      else if (ext == ".ply" || ext == ".PLY") format = "ply";
      else fail(c, fn.Mark(), w + ".file: cannot tell the format from '" + ext + "' (give format: xyz or ply)");
    }
    const std::vector<Vec3> pts = readPointFile(path, format);
    if (pts.empty()) fail(c, fn.Mark(), w + ".file: '" + path + "' holds no points");
    for (const Vec3& x : pts) {
      collision::Obstacle p;
      p.p0_W = p.p1_W = x;
      p.radius = radius;
      o.prims.push_back(p);
    }
    o.point_set = true;
  }
  if (node["velocity"] && node["waypoints"])
    fail(c, node["waypoints"].Mark(), what + ": give 'velocity' or 'waypoints', not both");
  if (const YAML::Node v = node["velocity"]) {
    o.velocity = vec3(c, v, what + ".velocity", kMaxSpeed);
  } else if (const YAML::Node wp = node["waypoints"]) {
    if (!wp.IsSequence() || wp.size() == 0) fail(c, wp.Mark(), what + ".waypoints: expected a non-empty list");
    const Vec3 ref = referencePoint(o);
    for (std::size_t k = 0; k < wp.size(); ++k) {
      const YAML::Node e = wp[k];
      const std::string w = what + ".waypoints[" + std::to_string(k) + "]";
      checkKeys(c, e, w, {"t", "offset", "position"});
      loop::ObstacleWaypoint p;
      const YAML::Node tn = need(c, e, "t", w);
      p.t = ranged(c, tn, w + ".t", 0.0, kMaxTime, false);
      if (k > 0 && !(p.t > o.waypoints.back().t))
        fail(c, tn.Mark(), w + ".t: waypoints out of order (t = " + tn.Scalar() + " after t = " +
                               numberText(o.waypoints.back().t) + ")");
      if (e["offset"] && e["position"]) fail(c, e.Mark(), w + ": give 'offset' or 'position', not both");
      if (e["offset"]) p.offset = vec3(c, e["offset"], w + ".offset", kMaxCoordinate);
      else if (e["position"]) p.offset = vec3(c, e["position"], w + ".position", kMaxCoordinate) - ref;
      else fail(c, e.Mark(), w + ": needs 'offset' or 'position'");
      o.waypoints.push_back(p);
    }
  }
  return o;
}

// ---- point files ----

[[noreturn]] void failAt(const std::string& path, long line, const std::string& problem) {
  throw InputError(oneLine(path + ":" + std::to_string(line) + ":1: " + problem));
}

std::vector<Vec3> readXyz(const std::string& path, const std::string& data) {
  std::vector<Vec3> out;
  std::istringstream in(data);
  std::string line;
  long no = 0;
  while (std::getline(in, line)) {
    ++no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ls(line);
    std::string tok;
    Vec3 p;
    for (int d = 0; d < 3; ++d) {
      if (!(ls >> tok)) failAt(path, no, "expected x y z, got " + std::to_string(d) + " numbers");
      double v = 0.0;
      if (!parseDouble(tok, v) || !std::isfinite(v)) failAt(path, no, "not a finite number '" + collision::printable(tok) + "'");
      if (std::abs(v) > kMaxCoordinate) failAt(path, no, "coordinate " + tok + " m is absurd");
      p[d] = v;
    }
    out.push_back(p);
    if (static_cast<long>(out.size()) > kMaxPoints) failAt(path, no, "more than " + std::to_string(kMaxPoints) + " points");
  }
  return out;
}

int plyTypeSize(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

std::vector<Vec3> readPly(const std::string& path, const std::string& data) {
  std::size_t pos = 0;
  long no = 0;
  auto nextLine = [&](std::string& line) {
    if (pos >= data.size()) return false;
    std::size_t e = data.find('\n', pos);
    if (e == std::string::npos) e = data.size();
    line = data.substr(pos, e - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = e + 1;
    ++no;
    return true;
  };
  std::string line;
  if (!nextLine(line) || line != "ply") failAt(path, 1, "not a PLY file (expected 'ply' on the first line)");
  enum class Fmt { None, Ascii, Binary } fmt = Fmt::None;
  struct Prop { std::string type, name; };
  struct Elem { std::string name; long count = 0; std::vector<Prop> props; bool list = false; };
  std::vector<Elem> elems;
  bool ended = false;
  while (nextLine(line)) {
    std::istringstream ls(line);
    std::string w;
    ls >> w;
    if (w == "end_header") { ended = true; break; }
    if (w == "comment" || w == "obj_info" || w.empty()) continue;
    if (w == "format") {
      std::string f, ver;
      ls >> f >> ver;
      if (f == "ascii") fmt = Fmt::Ascii;
      else if (f == "binary_little_endian") fmt = Fmt::Binary;
      else failAt(path, no, "unsupported PLY format '" + collision::printable(f) + "' (supported: ascii, binary_little_endian)");
    } else if (w == "element") {
      Elem e;
      std::string cnt;
      ls >> e.name >> cnt;
      long n = 0;
      if (!parseLong(cnt, n) || n < 0) failAt(path, no, "element " + collision::printable(e.name) + ": bad count '" + collision::printable(cnt) + "'");
      if (n > kMaxPoints) failAt(path, no, "more than " + std::to_string(kMaxPoints) + " elements");
      e.count = n;
      elems.push_back(e);
    } else if (w == "property") {
      if (elems.empty()) failAt(path, no, "property before any element");
      Prop p;
      ls >> p.type;
      if (p.type == "list") {
        elems.back().list = true;
        std::string ct, it;
        ls >> ct >> it >> p.name;
      } else {
        ls >> p.name;
        if (plyTypeSize(p.type) == 0) failAt(path, no, "unknown PLY property type '" + collision::printable(p.type) + "'");
      }
      elems.back().props.push_back(p);
    } else {
      failAt(path, no, "unknown PLY header line '" + collision::printable(w) + "'");
    }
  }
  if (!ended) failAt(path, no, "PLY header without end_header");
  if (fmt == Fmt::None) failAt(path, no, "PLY header without a format line");
  std::size_t vi = elems.size();
  for (std::size_t i = 0; i < elems.size(); ++i)
    if (elems[i].name == "vertex") vi = i;
  if (vi == elems.size()) failAt(path, no, "PLY file without a vertex element");
  const Elem& v = elems[vi];
  if (v.list) failAt(path, no, "PLY vertex element with a list property (not supported)");
  int ix[3] = {-1, -1, -1};
  for (std::size_t k = 0; k < v.props.size(); ++k)
    for (int d = 0; d < 3; ++d)
      if (v.props[k].name == std::string(1, static_cast<char>('x' + d))) ix[d] = static_cast<int>(k);
  for (int d = 0; d < 3; ++d)
    if (ix[d] < 0 || (v.props[static_cast<std::size_t>(ix[d])].type != "float" && v.props[static_cast<std::size_t>(ix[d])].type != "double" &&
                      v.props[static_cast<std::size_t>(ix[d])].type != "float32" && v.props[static_cast<std::size_t>(ix[d])].type != "float64"))
      failAt(path, no, std::string("PLY vertex needs a float or double property '") + static_cast<char>('x' + d) + "'");
  std::vector<Vec3> out;
  out.reserve(static_cast<std::size_t>(v.count));
  if (fmt == Fmt::Ascii) {
    for (std::size_t ei = 0; ei < elems.size(); ++ei) {
      for (long r = 0; r < elems[ei].count; ++r) {
        if (!nextLine(line)) failAt(path, no + 1, "PLY data ends early (element " + elems[ei].name + " " + std::to_string(r) + ")");
        if (ei != vi) continue;
        std::istringstream ls(line);
        std::vector<double> vals;
        std::string tok;
        while (ls >> tok) {
          double x = 0.0;
          if (!parseDouble(tok, x) || !std::isfinite(x)) failAt(path, no, "not a finite number '" + collision::printable(tok) + "'");
          vals.push_back(x);
        }
        if (vals.size() != v.props.size())
          failAt(path, no, "vertex " + std::to_string(r) + ": expected " + std::to_string(v.props.size()) + " values, got " + std::to_string(vals.size()));
        Vec3 p(vals[static_cast<std::size_t>(ix[0])], vals[static_cast<std::size_t>(ix[1])], vals[static_cast<std::size_t>(ix[2])]);
        if (p.cwiseAbs().maxCoeff() > kMaxCoordinate) failAt(path, no, "vertex " + std::to_string(r) + ": coordinate is absurd");
        out.push_back(p);
      }
      if (ei == vi) break;
    }
    return out;
  }
  if (vi != 0) failAt(path, no, "binary PLY: the vertex element must come first");
  std::size_t stride = 0;
  std::vector<std::size_t> offset(v.props.size());
  for (std::size_t k = 0; k < v.props.size(); ++k) {
    offset[k] = stride;
    stride += static_cast<std::size_t>(plyTypeSize(v.props[k].type));
  }
  if (data.size() - std::min(pos, data.size()) < stride * static_cast<std::size_t>(v.count))
    failAt(path, no, "binary PLY data ends early (" + std::to_string(v.count) + " vertices of " + std::to_string(stride) + " bytes announced)");
  for (long r = 0; r < v.count; ++r) {
    const char* base = data.data() + pos + static_cast<std::size_t>(r) * stride;
    Vec3 p;
    for (int d = 0; d < 3; ++d) {
      const auto k = static_cast<std::size_t>(ix[d]);
      if (plyTypeSize(v.props[k].type) == 4) {
        float f = 0.0f;
        std::memcpy(&f, base + offset[k], 4);
        p[d] = f;
      } else {
        std::memcpy(&p[d], base + offset[k], 8);
      }
    }
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() > kMaxCoordinate)
      failAt(path, no, "binary PLY vertex " + std::to_string(r) + ": coordinate not finite or absurd");
    out.push_back(p);
  }
  return out;
}

}  // namespace

std::vector<Vec3> readPointFile(const std::string& path, const std::string& format) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ":1:1: cannot open point file");
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string data = ss.str();
  std::string f = format;
  if (f.empty()) {
    const std::string ext = fs::path(path).extension().string();
    f = ext == ".ply" || ext == ".PLY" ? "ply" : "xyz";
  }
  return f == "ply" ? readPly(path, data) : readXyz(path, data);
}

std::vector<loop::WorldObstacle> parseObstacleList(const YAML::Node& node, const std::string& source,
                                                   const std::string& base_dir, const std::string& what) {
  const Ctx c{source, base_dir};
  if (!node.IsSequence()) fail(c, node.Mark(), what + ": expected a list, got a " + kind(node));
  std::vector<loop::WorldObstacle> out;
  for (std::size_t i = 0; i < node.size(); ++i) {
    out.push_back(readObstacle(c, node[i], what + "[" + std::to_string(i) + "]"));
    if (out.back().name.empty()) out.back().name = "obstacle-" + std::to_string(i);
  }
  return out;
}

RandomObstacleSpec parseRandomObstacles(const YAML::Node& node, const std::string& source) {
  const Ctx c{source, ""};
  const std::string w = "random_obstacles";
  checkKeys(c, node, w, {"n_per_episode", "speed", "radius", "kind", "seed"});
  RandomObstacleSpec s;
  s.enabled = true;
  if (const YAML::Node n = node["n_per_episode"]) {
    long v = 0;
    if (!n.IsScalar() || !parseLong(n.Scalar(), v) || v < 1 || v > kMaxPerEpisode)
      fail(c, n.Mark(), w + ".n_per_episode: must be an integer in [1, " + std::to_string(kMaxPerEpisode) + "]");
    s.n_per_episode = static_cast<int>(v);
  }
  auto range = [&](const char* key, double& lo, double& hi, double max) {
    const YAML::Node r = node[key];
    if (!r) return;
    const std::string k = w + "." + key;
    if (!r.IsSequence() || r.size() != 2) fail(c, r.Mark(), k + ": expected [min, max]");
    lo = ranged(c, r[0], k + "[0]", 0.0, max, true);
    hi = ranged(c, r[1], k + "[1]", 0.0, max, true);
    if (hi < lo) fail(c, r.Mark(), k + ": max is below min");
  };
  range("speed", s.speed_min, s.speed_max, kMaxSpeed);
  range("radius", s.radius_min, s.radius_max, 1.0);
  if (const YAML::Node k = node["kind"]) {
    s.kind = text(c, k, w + ".kind");
    if (s.kind != "sphere" && s.kind != "capsule" && s.kind != "mixed")
      fail(c, k.Mark(), w + ".kind: unknown kind '" + collision::printable(s.kind) + "' (known: sphere, capsule, mixed)");
  }
  if (const YAML::Node n = node["seed"]) {
    long v = 0;
    if (!n.IsScalar() || !parseLong(n.Scalar(), v) || v < 0) fail(c, n.Mark(), w + ".seed: must be an integer >= 0");
    s.seed = static_cast<std::uint64_t>(v);
  }
  return s;
}

std::vector<loop::WorldObstacle> randomObstacles(const control::RobotDescription& robot, const RandomObstacleSpec& spec,
                                                 int index, double duration) {
  (void)robot;
  // Own uniform mapping (std::uniform_real_distribution differs between
  // standard libraries): the top 53 bits of the 64-bit draw.
  std::mt19937_64 rng(spec.seed * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(index) + 1);
  auto uniform = [&rng](double lo, double hi) { return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53); };
  // The workspace in front of the robot (x forward, y left, z up; the ASIMO
  // frame of models/asimo): each object crosses it on a straight line of
  // kPath metres through a point at hand height in front of the chest, its
  // ends out of the arms' reach, mostly sideways (within 30 degrees of the
  // lateral axis, a little up or down). It waits at the start, crosses at its
  // speed, and holds at the end; the crossing ends by 70 % of the episode
  // where its speed allows.
  constexpr double kPath = 2.4;  // [m]
  std::vector<loop::WorldObstacle> out;
  for (int i = 0; i < spec.n_per_episode; ++i) {
    const Vec3 centre(uniform(0.35, 0.55), uniform(-0.2, 0.2), uniform(0.85, 1.25));
    const double yaw = uniform(-0.5236, 0.5236);
    const double side = uniform(0.0, 1.0) < 0.5 ? -1.0 : 1.0;
    Vec3 dir(std::sin(yaw), side * std::cos(yaw), uniform(-0.2, 0.2));
    dir.normalize();
    const double speed = uniform(spec.speed_min, spec.speed_max);
    const double radius = uniform(spec.radius_min, spec.radius_max);
    const bool capsule = spec.kind == "capsule" || (spec.kind == "mixed" && uniform(0.0, 1.0) < 0.5);
    const double length = uniform(0.15, 0.3);  // a capsule's segment (a forearm, a pole), held upright-ish
    const double cross = kPath / speed;
    const double t0 = uniform(0.0, std::max(0.0, 0.7 * duration - cross));
    loop::WorldObstacle o;
    o.name = "random-obstacle-" + std::to_string(i);
    collision::Obstacle p;
    const Vec3 start = centre - 0.5 * kPath * dir;
    if (capsule) {
      const Vec3 axis = Vec3(uniform(-0.3, 0.3), uniform(-0.3, 0.3), 1.0).normalized();
      p.p0_W = start - 0.5 * length * axis;
      p.p1_W = start + 0.5 * length * axis;
    } else {
      p.p0_W = p.p1_W = start;
    }
    p.radius = radius;
    o.prims.push_back(p);
    o.waypoints.push_back({t0, Vec3::Zero()});
    o.waypoints.push_back({t0 + cross, kPath * dir});
    out.push_back(std::move(o));
  }
  return out;
}

std::vector<loop::WorldObstacle> readObstacleFile(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path + ":1:1: cannot read obstacle file (no such file)");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string yaml = ss.str();
  const Ctx c{path, fs::absolute(fs::path(path)).parent_path().string()};
  if (const std::size_t bad = collision::invalidUtf8Offset(yaml); bad != std::string::npos)
    throw InputError(path + ":" + collision::lineColumnOf(yaml, bad) + ": " + collision::invalidUtf8Problem(yaml, bad));
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    fail(c, e.mark, "YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) fail(c, root.Mark(), "obstacle file: expected a map with 'obstacles'");
  checkKeys(c, root, "obstacle file", {"obstacles"});
  return parseObstacleList(need(c, root, "obstacles", "obstacle file"), path, c.base_dir, "obstacles");
}

}  // namespace sca::runner
