// Reader for the collision sidecar `<robot>.collision.yaml`:
//
//   links:
//     torso:
//       coarse: {type: capsule, p0: [0, 0, 0.05], p1: [0, 0, 0.35], radius: 0.15}
//       fine:
//         - {type: capsule, p0: [...], p1: [...], radius: 0.1, name: chest}
//         - {type: sphere, center: [0, 0, 0.2], radius: 0.12}
//   exclude_pairs:
//     - [l_thigh, r_thigh]
//
// Points are in the link frame [m]. Every error is one line "file:line: problem".
#include <sca/collision/input_file.hpp>
#include <sca/collision/sidecar.hpp>
#include <sca/collision/utf8.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <set>
#include <string>

namespace sca::collision {
namespace {

class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& problem) const { fail(at.Mark(), problem); }
  [[noreturn]] void fail(const YAML::Mark& m, const std::string& problem) const {
    const int line = m.is_null() ? 1 : m.line + 1;  // yaml-cpp lines are 0-based
    throw LoadError(path_ + ":" + std::to_string(line) + ": " + printable(problem));
  }

  void requireMap(const YAML::Node& n, const std::string& what) const {
    if (!n.IsMap()) fail(n, what + " must be a map");
  }

  /// Only the listed keys may appear, each at most once.
  void checkKeys(const YAML::Node& map, std::initializer_list<const char*> allowed, const std::string& what) const {
    std::set<std::string> seen;
    for (const auto& kv : map) {
      if (!kv.first.IsScalar()) fail(kv.first, what + ": keys must be names");
      const std::string key = kv.first.Scalar();
      bool ok = false;
      for (const char* a : allowed) ok = ok || key == a;
      if (!ok) {
        std::string list;
        for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
        fail(kv.first, what + ": unknown key '" + key + "' (expected " + list + ")");
      }
      if (!seen.insert(key).second) fail(kv.first, what + ": duplicate key '" + key + "'");
    }
  }

  YAML::Node require(const YAML::Node& map, const char* key, const std::string& what) const {
    const YAML::Node n = map[key];
    if (!n) fail(map, what + ": missing key '" + key + "'");
    return n;
  }

  double number(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) fail(n, what + " must be a number");
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, what + " must be a number, got '" + n.Scalar() + "'");
    }
    if (!std::isfinite(v)) fail(n, what + " must be finite, got '" + n.Scalar() + "'");
    return v;
  }

  Vec3 point(const YAML::Node& n, const std::string& what) const {
    if (!n.IsSequence() || n.size() != 3) fail(n, what + " must be a list of 3 numbers [x, y, z]");
    const Vec3 p(number(n[0], what + "[0]"), number(n[1], what + "[1]"), number(n[2], what + "[2]"));
    if (p.norm() > kMaxPrimitiveSize) fail(n, what + " lies beyond 100 m of the link origin");
    return p;
  }

  Primitive primitive(const YAML::Node& n, int link, Layer layer, const std::string& what) const {
    requireMap(n, what);
    const YAML::Node type = require(n, "type", what);
    if (!type.IsScalar()) fail(type, what + ": type must be 'capsule' or 'sphere'");
    Primitive p;
    p.link = link;
    p.layer = layer;
    if (type.Scalar() == "capsule") {
      checkKeys(n, {"type", "p0", "p1", "radius", "name"}, what);
      p.p0_L = point(require(n, "p0", what), what + ".p0");
      p.p1_L = point(require(n, "p1", what), what + ".p1");
    } else if (type.Scalar() == "sphere") {
      checkKeys(n, {"type", "center", "radius", "name"}, what);
      p.p0_L = p.p1_L = point(require(n, "center", what), what + ".center");
    } else {
      fail(type, what + ": unknown type '" + type.Scalar() + "' (expected capsule or sphere)");
    }
    const YAML::Node r = require(n, "radius", what);
    p.radius = number(r, what + ".radius");
    if (p.radius < 0.0) fail(r, what + ".radius must be >= 0, got " + r.Scalar());
    if (p.radius > kMaxPrimitiveSize) fail(r, what + ".radius beyond 100 m, got " + r.Scalar());
    if (const YAML::Node name = n["name"]) {
      if (!name.IsScalar()) fail(name, what + ".name must be a string");
      p.name = name.Scalar();
    }
    return p;
  }

  std::string linkName(const YAML::Node& n, const std::vector<std::string>& link_names,
                       const std::string& what) const {
    if (!n.IsScalar()) fail(n, what + " must be a link name");
    const std::string name = n.Scalar();
    for (const auto& l : link_names) {
      if (l == name) return name;
    }
    fail(n, what + ": unknown link '" + name + "'");
  }

 private:
  std::string path_;
};

/// Distance from `p` to the segment [a, b].
double pointSegmentDistance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double dd = d.squaredNorm();
  const double t = dd > 0.0 ? std::clamp((p - a).dot(d) / dd, 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}

}  // namespace

double enclosureExcess(const Primitive& inner, const Primitive& outer) {
  const double e0 = pointSegmentDistance(inner.p0_L, outer.p0_L, outer.p1_L);
  const double e1 = pointSegmentDistance(inner.p1_L, outer.p0_L, outer.p1_L);
  return std::max(e0, e1) + inner.radius - outer.radius;
}

CollisionModel readSidecar(const std::string& path, const std::vector<std::string>& link_names,
                           PairExclusions& exclusions) {
  Reader rd(path);
  YAML::Node root;
  std::string yaml;
  const InputCheck c = readInputFile(path, InputKind::sidecar, yaml);
  if (c.status == InputStatus::refused) throw LoadError(c.problem);
  if (c.status != InputStatus::ok) throw LoadError(printable(path) + ": cannot open file");
  if (const std::size_t bad = invalidUtf8Offset(yaml); bad != std::string::npos)
    throw LoadError(path + ":" + std::to_string(lineOf(yaml, bad)) + ": " + invalidUtf8Problem(yaml, bad));
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    rd.fail(e.mark, "YAML syntax error: " + e.msg);
  }
  if (!root || root.IsNull()) throw LoadError(path + ":1: empty file (expected 'links:')");
  rd.requireMap(root, "the document");
  rd.checkKeys(root, {"links", "exclude_pairs"}, "the document");

  CollisionModel model;
  model.link_names = link_names;
  const YAML::Node links = rd.require(root, "links", "the document");
  rd.requireMap(links, "links");
  std::set<std::string> seen;
  for (const auto& kv : links) {
    const std::string name = rd.linkName(kv.first, link_names, "links");
    if (!seen.insert(name).second) rd.fail(kv.first, "links: duplicate link '" + name + "'");
    const int id = model.linkIndex(name);
    const YAML::Node body = kv.second;
    rd.requireMap(body, "link '" + name + "'");
    rd.checkKeys(body, {"coarse", "fine"}, "link '" + name + "'");
    const Primitive coarse =
        rd.primitive(rd.require(body, "coarse", "link '" + name + "'"), id, Layer::Coarse, name + ".coarse");
    model.coarse.push_back(coarse);
    if (const YAML::Node fine = body["fine"]) {
      if (!fine.IsSequence() || fine.size() == 0) rd.fail(fine, name + ".fine must be a non-empty list of primitives");
      for (std::size_t i = 0; i < fine.size(); ++i) {
        const std::string what = name + ".fine[" + std::to_string(i) + "]";
        model.fine.push_back(rd.primitive(fine[i], id, Layer::Fine, what));
        // The coarse pass stands in for the fine one only when it encloses it.
        const double excess = enclosureExcess(model.fine.back(), coarse);
        if (excess > kEnclosureTolerance) {
          std::ostringstream os;
          os.precision(3);
          os << "link '" << name << "': " << what
             << (model.fine.back().name.empty() ? std::string() : " ('" + model.fine.back().name + "')")
             << " reaches " << std::fixed << excess * 1e3 << " mm outside the coarse primitive";
          rd.fail(fine[i], os.str());
        }
      }
    } else {
      // No fine list: the fine layer of this link is its coarse primitive.
      Primitive f = coarse;
      f.layer = Layer::Fine;
      model.fine.push_back(f);
    }
  }

  if (const YAML::Node ex = root["exclude_pairs"]) {
    if (!ex.IsSequence()) rd.fail(ex, "exclude_pairs must be a list of [link, link] pairs");
    for (std::size_t i = 0; i < ex.size(); ++i) {
      const YAML::Node pair = ex[i];
      const std::string what = "exclude_pairs[" + std::to_string(i) + "]";
      if (!pair.IsSequence() || pair.size() != 2) rd.fail(pair, what + " must be a pair [link, link]");
      exclusions.named.emplace_back(rd.linkName(pair[0], link_names, what),
                                    rd.linkName(pair[1], link_names, what));
    }
  }
  return model;
}

}  // namespace sca::collision
