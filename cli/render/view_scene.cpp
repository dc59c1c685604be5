// The scene data of `sca view`: per run the robot's primitives in link
// coordinates (once), and per frame the pose of every link that has geometry,
// the zone, the closest link pair with its closest points (the vector p of
// eq. 6 runs from p_a to p_b), targets, task-interval boxes and the Fig. 6
// curves. Compact JSON: flat number arrays, fixed decimals.
#include <sca/collision/segment_distance.hpp>
#include <sca/control/kinematics.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/json_writer.hpp>
#include <sca/runner/view.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace sca::runner {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using control::Pose;

/// Appends v with at most `decimals` decimals (trailing zeros dropped), null when not finite.
void fixed(std::string& out, double v, int decimals) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s(buf);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  out += s;
}

/// Appends v with 7 significant digits, null when not finite.
void general(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.7g", v);
  out += buf;
}

/// A flat JSON number array built element by element.
struct Array {
  std::string text = "[";
  void sep() {
    if (text.size() > 1) text += ',';
  }
  void fix(double v, int decimals) {
    sep();
    fixed(text, v, decimals);
  }
  void gen(double v) {
    sep();
    general(text, v);
  }
  void integer(long v) {
    sep();
    text += std::to_string(v);
  }
  std::string done() const { return text + "]"; }
};

constexpr int kPos = 5;  // [m] 10 micrometre resolution: far below what a screen shows

/// One primitive as [x0,y0,z0,x1,y1,z1,r] in link coordinates.
std::string primitiveJson(const collision::Primitive& p) {
  Array a;
  for (int d = 0; d < 3; ++d) a.fix(p.p0_L[d], kPos);
  for (int d = 0; d < 3; ++d) a.fix(p.p1_L[d], kPos);
  a.fix(p.radius, kPos);
  return a.done();
}

/// Column `name` of the trace, or throws naming the trace file.
const std::vector<double>& need(const ViewRun& r, const std::string& name) {
  const int c = r.trace.column(name);
  if (c < 0) throw InputError(r.source + ":1:1: no column '" + name + "' (not a trace of " + r.robot.name + "?)");
  return r.trace.numbers[static_cast<std::size_t>(c)];
}
const std::vector<std::string>& needText(const ViewRun& r, const std::string& name) {
  const int c = r.trace.column(name);
  if (c < 0) throw InputError(r.source + ":1:1: no column '" + name + "'");
  return r.trace.text[static_cast<std::size_t>(c)];
}

int zoneCode(const std::string& z) {
  if (z == "warning") return 1;
  if (z == "yellow") return 2;
  if (z == "red") return 3;
  return 0;
}

/// The fine primitives of a link (the sidecar fills links without a fine
/// list with their coarse primitive; the coarse one if the range is empty).
std::vector<const collision::Primitive*> finePrimitives(const collision::CollisionModel& m, int link) {
  std::vector<const collision::Primitive*> out;
  const auto [b, e] = m.fine_range_of_link[static_cast<std::size_t>(link)];
  for (int i = b; i < e; ++i) out.push_back(&m.fine[static_cast<std::size_t>(i)]);
  const int c = m.coarse_of_link[static_cast<std::size_t>(link)];
  if (out.empty() && c >= 0) out.push_back(&m.coarse[static_cast<std::size_t>(c)]);
  return out;
}

struct Closest {
  double distance = std::numeric_limits<double>::infinity();
  Vec3 p_a = Vec3::Zero(), p_b = Vec3::Zero();
  int prim_a = -1, prim_b = -1;  ///< index into each link's list; -1: the coarse primitive
};

/// Brute-force closest points of two links' primitives (one layer), posed by X_WL.
Closest closestOfLinks(const std::vector<const collision::Primitive*>& A, const Pose& X_WA,
                       const std::vector<const collision::Primitive*>& B, const Pose& X_WB) {
  Closest best;
  for (std::size_t i = 0; i < A.size(); ++i)
    for (std::size_t j = 0; j < B.size(); ++j) {
      const auto *a = A[i], *b = B[j];
      Vec3 pa, pb, n;
      const double d = collision::capsuleDistance(X_WA * a->p0_L, X_WA * a->p1_L, a->radius, X_WB * b->p0_L,
                                                  X_WB * b->p1_L, b->radius, pa, pb, n);
      if (d < best.distance) best = {d, pa, pb, static_cast<int>(i), static_cast<int>(j)};
    }
  return best;
}

/// Links with geometry, in link order; geom index per link id.
struct GeomLinks {
  std::vector<int> links, of_link;
};

GeomLinks geomLinks(const collision::CollisionModel& cm) {
  GeomLinks g;
  g.of_link.assign(static_cast<std::size_t>(cm.numLinks()), -1);
  for (int l = 0; l < cm.numLinks(); ++l)
    if (!finePrimitives(cm, l).empty()) {
      g.of_link[static_cast<std::size_t>(l)] = static_cast<int>(g.links.size());
      g.links.push_back(l);
    }
  return g;
}

struct EffCols {
  const std::vector<double>*x[3], *active, *tgt[3], *lo[3], *hi[3];
};

/// The trace columns the scene reads (looked up in this order: the first one
/// missing is the one named).
struct TraceColumns {
  const std::vector<double>* t;
  std::vector<const std::vector<double>*> q;
  const std::vector<double>*min_d, *f_norm;
  const std::vector<std::string>*link_a, *link_b, *zone;
  int walk_col;
  std::vector<EffCols> eff;
  int curve_effector = -1;  ///< the first effector with an active target (0 if none)
};

TraceColumns traceColumns(const ViewRun& r) {
  const control::RobotDescription& robot = r.robot;
  TraceColumns col;
  col.t = &need(r, "t");
  for (const auto& j : robot.kin.q_names) col.q.push_back(&need(r, "q_" + j));
  col.min_d = &need(r, "min_distance");
  col.f_norm = &need(r, "f_norm");
  col.link_a = &needText(r, "link_a");
  col.link_b = &needText(r, "link_b");
  col.zone = &needText(r, "zone");
  col.walk_col = r.trace.column("walking");
  const char* axes[3] = {"_x", "_y", "_z"};
  for (const auto& e : robot.effector_names) {
    EffCols c{};
    for (int d = 0; d < 3; ++d) {
      c.x[d] = &need(r, e + axes[d]);
      c.tgt[d] = &need(r, "target_" + e + axes[d]);
      c.lo[d] = &need(r, "interval_lo_" + e + axes[d]);
      c.hi[d] = &need(r, "interval_hi_" + e + axes[d]);
    }
    c.active = &need(r, "target_" + e + "_active");
    if (col.curve_effector < 0 &&
        std::any_of(c.active->begin(), c.active->end(), [](double v) { return v == 1.0; }))
      col.curve_effector = static_cast<int>(col.eff.size());
    col.eff.push_back(c);
  }
  if (col.curve_effector < 0) col.curve_effector = 0;
  return col;
}

/// The rows shown: every stride-th, and the last; at most about max_frames.
std::vector<std::size_t> frameRows(std::size_t rows, long max_frames, std::size_t& stride) {
  std::vector<std::size_t> frames;
  stride =
      std::max<std::size_t>(1, (rows + static_cast<std::size_t>(max_frames) - 1) / static_cast<std::size_t>(max_frames));
  for (std::size_t i = 0; i < rows; i += stride) frames.push_back(i);
  if (frames.back() != rows - 1) frames.push_back(rows - 1);
  return frames;
}

/// The per-frame arrays of the scene.
struct FrameArrays {
  Array t, pose, zone, pair, p, d, f, eff, tgt, lo, hi, walk;
};

/// The posture of trace row i, or throws naming the joint that is not finite.
void postureOfRow(const ViewRun& r, const TraceColumns& col, std::size_t i, VecX& q) {
  for (std::size_t k = 0; k < col.q.size(); ++k) {
    q[static_cast<Eigen::Index>(k)] = (*col.q[k])[i];
    if (!std::isfinite(q[static_cast<Eigen::Index>(k)]))
      throw InputError(r.source + ":" + std::to_string(i + 2) + ":1: q_" + r.robot.kin.q_names[k] +
                       " is not a finite number");
  }
}

/// The closest pair of row i (links la, lb; -1: none) and its points p_a, p_b.
Closest closestPairOfRow(const ViewRun& r, const TraceColumns& col, const control::KinematicData& kd,
                         std::size_t i, int& la, int& lb) {
  const collision::CollisionModel& cm = r.robot.collision;
  const auto& link_a = *col.link_a;
  const auto& link_b = *col.link_b;
  const auto& min_d = *col.min_d;
  // The closest pair and its points p_a, p_b: recomputed from the posed
  // primitives. The backend reports the finest layer computed for the pair
  // (fine inside the warning zone, else coarse), so the layer whose distance
  // matches the trace's min_distance is the one shown.
  la = cm.linkIndex(link_a[i]), lb = cm.linkIndex(link_b[i]);
  if (!link_a[i].empty() && la < 0)
    throw InputError(r.source + ":" + std::to_string(i + 2) + ":1: unknown link '" + link_a[i] + "'");
  if (!link_b[i].empty() && lb < 0)
    throw InputError(r.source + ":" + std::to_string(i + 2) + ":1: unknown link '" + link_b[i] + "'");
  Closest c;
  if (la >= 0 && lb >= 0) {
    const Pose& XA = kd.X_WL[static_cast<std::size_t>(la)];
    const Pose& XB = kd.X_WL[static_cast<std::size_t>(lb)];
    c = closestOfLinks(finePrimitives(cm, la), XA, finePrimitives(cm, lb), XB);
    const int ca = cm.coarse_of_link[static_cast<std::size_t>(la)], cb = cm.coarse_of_link[static_cast<std::size_t>(lb)];
    if (ca >= 0 && cb >= 0 && std::isfinite(min_d[i])) {
      const Closest coarse = closestOfLinks({&cm.coarse[static_cast<std::size_t>(ca)]}, XA,
                                            {&cm.coarse[static_cast<std::size_t>(cb)]}, XB);
      if (std::abs(coarse.distance - min_d[i]) < std::abs(c.distance - min_d[i])) {
        c = coarse;
        c.prim_a = c.prim_b = -1;
      }
    }
  }
  return c;
}

/// Appends row i (posed by kd) to the frame arrays.
void appendFrame(const ViewRun& r, const TraceColumns& col, const GeomLinks& geom, const control::KinematicData& kd,
                 std::size_t i, FrameArrays& a) {
  a.t.fix((*col.t)[i], 6);
  for (int l : geom.links) {
    const Pose& X = kd.X_WL[static_cast<std::size_t>(l)];
    const Eigen::Quaterniond rot(X.rotation());
    for (int d = 0; d < 3; ++d) a.pose.fix(X.translation()[d], kPos);
    for (double c : {rot.x(), rot.y(), rot.z(), rot.w()}) a.pose.fix(c, 6);
  }
  a.zone.integer(zoneCode((*col.zone)[i]));
  int la = -1, lb = -1;
  const Closest c = closestPairOfRow(r, col, kd, i, la, lb);
  const bool have_pair = la >= 0 && lb >= 0 && std::isfinite(c.distance);
  // Per frame: link a, its primitive, link b, its primitive (-1: the coarse one).
  a.pair.integer(have_pair ? geom.of_link[static_cast<std::size_t>(la)] : -1);
  a.pair.integer(have_pair ? c.prim_a : -1);
  a.pair.integer(have_pair ? geom.of_link[static_cast<std::size_t>(lb)] : -1);
  a.pair.integer(have_pair ? c.prim_b : -1);
  for (int d = 0; d < 3; ++d) a.p.fix(have_pair ? c.p_a[d] : kNaN, kPos);
  for (int d = 0; d < 3; ++d) a.p.fix(have_pair ? c.p_b[d] : kNaN, kPos);
  a.d.fix((*col.min_d)[i], 6);
  a.f.gen((*col.f_norm)[i]);
  for (const auto& e : col.eff) {
    const bool active = (*e.active)[i] == 1.0;
    for (int d = 0; d < 3; ++d) {
      a.eff.fix((*e.x[d])[i], kPos);
      a.tgt.fix(active ? (*e.tgt[d])[i] : kNaN, kPos);
      a.lo.fix((*e.lo[d])[i], kPos);
      a.hi.fix((*e.hi[d])[i], kPos);
    }
  }
  a.walk.integer(col.walk_col >= 0 && r.trace.numbers[static_cast<std::size_t>(col.walk_col)][i] == 1.0 ? 1 : 0);
}

/// The links with geometry: name, fine primitives and coarse one (or null).
std::string linksJson(const collision::CollisionModel& cm, const std::vector<int>& geom_links) {
  std::string links = "[";
  for (std::size_t g = 0; g < geom_links.size(); ++g) {
    const int l = geom_links[g];
    if (g) links += ',';
    links += "{\"name\":" + jsonQuote(cm.link_names[static_cast<std::size_t>(l)]) + ",\"fine\":[";
    const auto fine = finePrimitives(cm, l);
    for (std::size_t k = 0; k < fine.size(); ++k) links += (k ? "," : "") + primitiveJson(*fine[k]);
    const int c = cm.coarse_of_link[static_cast<std::size_t>(l)];
    links += "],\"coarse\":" + (c >= 0 ? primitiveJson(cm.coarse[static_cast<std::size_t>(c)]) : std::string("null")) + "}";
  }
  links += "]";
  return links;
}

std::string zonesJson(const ViewRun& r) {
  const auto& zp = r.config.params;
  std::string zones;
  zones += "{\"warning\":";
  general(zones, zp.warning_zone);
  zones += ",\"yellow\":";
  general(zones, zp.yellow_zone);
  zones += ",\"red\":";
  general(zones, zp.red_zone);
  zones += "}";
  return zones;
}

// At most this many primitives of an obstacle are drawn (a point set beyond
// it is thinned evenly): the page stays a few megabytes.
constexpr std::size_t kMaxDrawnPrimitives = 20000;

/// The obstacles (primitives at t = 0, world frame), their zones, and per
/// frame the offset of every object (from its motion at the frame's time).
std::string obstaclesJson(const ViewRun& r, const std::vector<std::size_t>& frames, const std::vector<double>& t) {
  std::string s = ",\"obstacles\":[";
  for (std::size_t g = 0; g < r.obstacles.size(); ++g) {
    const loop::WorldObstacle& o = r.obstacles[g];
    s += (g ? "," : "") + std::string("{\"name\":") + jsonQuote(o.name) + ",\"points\":" + (o.point_set ? "true" : "false") +
         ",\"prims\":[";
    const std::size_t step = std::max<std::size_t>(1, (o.prims.size() + kMaxDrawnPrimitives - 1) / kMaxDrawnPrimitives);
    for (std::size_t k = 0; k < o.prims.size(); k += step) {
      Array a;
      for (int d = 0; d < 3; ++d) a.fix(o.prims[k].p0_W[d], kPos);
      for (int d = 0; d < 3; ++d) a.fix(o.prims[k].p1_W[d], kPos);
      a.fix(o.prims[k].radius, kPos);
      s += (k ? "," : "") + a.done();
    }
    s += "]}";
  }
  const auto& zp = r.config.params;
  s += "],\"obstacle_zones\":{\"warning\":";
  general(s, zp.obstacle_warning_zone);
  s += ",\"yellow\":";
  general(s, zp.obstacle_yellow_zone);
  s += ",\"red\":";
  general(s, zp.obstacle_red_zone);
  s += "},\"obst\":";
  Array off;
  for (std::size_t i : frames)
    for (const loop::WorldObstacle& o : r.obstacles) {
      Vec3 x, v;
      o.motionAt(t[i], x, v);
      for (int d = 0; d < 3; ++d) off.fix(x[d], kPos);
    }
  s += off.done();
  return s;
}

std::string runJson(const ViewRun& r, long max_frames) {
  const control::RobotDescription& robot = r.robot;
  const collision::CollisionModel& cm = robot.collision;
  const std::size_t rows = r.trace.rows();
  if (rows == 0) throw InputError(r.source + ":2:1: the trace has no steps");

  const GeomLinks geom = geomLinks(cm);
  const TraceColumns col = traceColumns(r);
  std::size_t stride = 1;
  const std::vector<std::size_t> frames = frameRows(rows, max_frames, stride);

  control::KinematicData kd(robot.kin);
  VecX q(robot.kin.nq);
  FrameArrays a;
  for (std::size_t i : frames) {
    postureOfRow(r, col, i, q);
    control::forwardKinematics(robot.kin, q, kd);
    appendFrame(r, col, geom, kd, i, a);
  }

  const std::string links = linksJson(cm, geom.links);
  std::string effs = "[";
  for (std::size_t e = 0; e < robot.effector_names.size(); ++e)
    effs += (e ? "," : "") + jsonQuote(robot.effector_names[e]);
  effs += "]";
  const std::string zones = zonesJson(r);

  std::string s = "{\"label\":" + jsonQuote(r.label) + ",\"episode\":" + jsonQuote(r.episode_name) +
                  ",\"robot\":" + jsonQuote(robot.name) + ",\"zones\":" + zones + ",\"effectors\":" + effs +
                  ",\"curve_effector\":" + std::to_string(col.curve_effector) + ",\"links\":" + links +
                  ",\"n\":" + std::to_string(frames.size()) + ",\"stride\":" + std::to_string(stride);
  s += ",\"t\":" + a.t.done() + ",\"pose\":" + a.pose.done() + ",\"zone\":" + a.zone.done() + ",\"pair\":" +
       a.pair.done() + ",\"p\":" + a.p.done() + ",\"d\":" + a.d.done() + ",\"f\":" + a.f.done() + ",\"eff\":" +
       a.eff.done() + ",\"tgt\":" + a.tgt.done() + ",\"lo\":" + a.lo.done() + ",\"hi\":" + a.hi.done() +
       ",\"walk\":" + a.walk.done();
  if (!r.obstacles.empty()) s += obstaclesJson(r, frames, *col.t);
  s += "}";
  return s;
}

}  // namespace

std::string viewSceneJson(const std::vector<ViewRun>& runs, long max_frames) {
  if (runs.empty() || runs.size() > 2) throw InputError("sca view: needs one or two runs");
  if (max_frames < 2) throw InputError("--max-frames: must be at least 2");
  std::string s = "{\"version\":1,\"runs\":[";
  for (std::size_t i = 0; i < runs.size(); ++i) s += (i ? "," : "") + runJson(runs[i], max_frames);
  s += "]}";
  return s;
}

}  // namespace sca::runner
