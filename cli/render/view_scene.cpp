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

std::string runJson(const ViewRun& r, long max_frames) {
  const control::RobotDescription& robot = r.robot;
  const collision::CollisionModel& cm = robot.collision;
  const std::size_t rows = r.trace.rows();
  if (rows == 0) throw InputError(r.source + ":2:1: the trace has no steps");

  // Links with geometry, in link order; geom index per link id.
  std::vector<int> geom_links, geom_of_link(static_cast<std::size_t>(cm.numLinks()), -1);
  for (int l = 0; l < cm.numLinks(); ++l)
    if (!finePrimitives(cm, l).empty()) {
      geom_of_link[static_cast<std::size_t>(l)] = static_cast<int>(geom_links.size());
      geom_links.push_back(l);
    }

  const auto& t = need(r, "t");
  std::vector<const std::vector<double>*> q_cols;
  for (const auto& j : robot.kin.q_names) q_cols.push_back(&need(r, "q_" + j));
  const auto& min_d = need(r, "min_distance");
  const auto& f_norm = need(r, "f_norm");
  const auto& link_a = needText(r, "link_a");
  const auto& link_b = needText(r, "link_b");
  const auto& zone = needText(r, "zone");
  const int walk_col = r.trace.column("walking");
  const char* axes[3] = {"_x", "_y", "_z"};
  struct EffCols {
    const std::vector<double>*x[3], *active, *tgt[3], *lo[3], *hi[3];
  };
  std::vector<EffCols> eff;
  int curve_effector = -1;
  for (const auto& e : robot.effector_names) {
    EffCols c{};
    for (int d = 0; d < 3; ++d) {
      c.x[d] = &need(r, e + axes[d]);
      c.tgt[d] = &need(r, "target_" + e + axes[d]);
      c.lo[d] = &need(r, "interval_lo_" + e + axes[d]);
      c.hi[d] = &need(r, "interval_hi_" + e + axes[d]);
    }
    c.active = &need(r, "target_" + e + "_active");
    if (curve_effector < 0 && std::any_of(c.active->begin(), c.active->end(), [](double v) { return v == 1.0; }))
      curve_effector = static_cast<int>(eff.size());
    eff.push_back(c);
  }
  if (curve_effector < 0) curve_effector = 0;

  std::vector<std::size_t> frames;
  const std::size_t stride =
      std::max<std::size_t>(1, (rows + static_cast<std::size_t>(max_frames) - 1) / static_cast<std::size_t>(max_frames));
  for (std::size_t i = 0; i < rows; i += stride) frames.push_back(i);
  if (frames.back() != rows - 1) frames.push_back(rows - 1);

  control::KinematicData kd(robot.kin);
  VecX q(robot.kin.nq);
  Array a_t, a_pose, a_zone, a_pair, a_p, a_d, a_f, a_eff, a_tgt, a_lo, a_hi, a_walk;
  for (std::size_t i : frames) {
    for (std::size_t k = 0; k < q_cols.size(); ++k) {
      q[static_cast<Eigen::Index>(k)] = (*q_cols[k])[i];
      if (!std::isfinite(q[static_cast<Eigen::Index>(k)]))
        throw InputError(r.source + ":" + std::to_string(i + 2) + ":1: q_" + robot.kin.q_names[k] +
                         " is not a finite number");
    }
    control::forwardKinematics(robot.kin, q, kd);
    a_t.fix(t[i], 6);
    for (int l : geom_links) {
      const Pose& X = kd.X_WL[static_cast<std::size_t>(l)];
      const Eigen::Quaterniond rot(X.rotation());
      for (int d = 0; d < 3; ++d) a_pose.fix(X.translation()[d], kPos);
      for (double c : {rot.x(), rot.y(), rot.z(), rot.w()}) a_pose.fix(c, 6);
    }
    a_zone.integer(zoneCode(zone[i]));
    // The closest pair and its points p_a, p_b: recomputed from the posed
    // primitives. The backend reports the finest layer computed for the pair
    // (fine inside the warning zone, else coarse), so the layer whose distance
    // matches the trace's min_distance is the one shown.
    const int la = cm.linkIndex(link_a[i]), lb = cm.linkIndex(link_b[i]);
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
    const bool have_pair = la >= 0 && lb >= 0 && std::isfinite(c.distance);
    // Per frame: link a, its primitive, link b, its primitive (-1: the coarse one).
    a_pair.integer(have_pair ? geom_of_link[static_cast<std::size_t>(la)] : -1);
    a_pair.integer(have_pair ? c.prim_a : -1);
    a_pair.integer(have_pair ? geom_of_link[static_cast<std::size_t>(lb)] : -1);
    a_pair.integer(have_pair ? c.prim_b : -1);
    for (int d = 0; d < 3; ++d) a_p.fix(have_pair ? c.p_a[d] : kNaN, kPos);
    for (int d = 0; d < 3; ++d) a_p.fix(have_pair ? c.p_b[d] : kNaN, kPos);
    a_d.fix(min_d[i], 6);
    a_f.gen(f_norm[i]);
    for (const auto& e : eff) {
      const bool active = (*e.active)[i] == 1.0;
      for (int d = 0; d < 3; ++d) {
        a_eff.fix((*e.x[d])[i], kPos);
        a_tgt.fix(active ? (*e.tgt[d])[i] : kNaN, kPos);
        a_lo.fix((*e.lo[d])[i], kPos);
        a_hi.fix((*e.hi[d])[i], kPos);
      }
    }
    a_walk.integer(walk_col >= 0 && r.trace.numbers[static_cast<std::size_t>(walk_col)][i] == 1.0 ? 1 : 0);
  }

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
  std::string effs = "[";
  for (std::size_t e = 0; e < robot.effector_names.size(); ++e)
    effs += (e ? "," : "") + jsonQuote(robot.effector_names[e]);
  effs += "]";
  const auto& zp = r.config.params;
  std::string zones;
  zones += "{\"warning\":";
  general(zones, zp.warning_zone);
  zones += ",\"yellow\":";
  general(zones, zp.yellow_zone);
  zones += ",\"red\":";
  general(zones, zp.red_zone);
  zones += "}";

  std::string s = "{\"label\":" + jsonQuote(r.label) + ",\"episode\":" + jsonQuote(r.episode_name) +
                  ",\"robot\":" + jsonQuote(robot.name) + ",\"zones\":" + zones + ",\"effectors\":" + effs +
                  ",\"curve_effector\":" + std::to_string(curve_effector) + ",\"links\":" + links +
                  ",\"n\":" + std::to_string(frames.size()) + ",\"stride\":" + std::to_string(stride);
  s += ",\"t\":" + a_t.done() + ",\"pose\":" + a_pose.done() + ",\"zone\":" + a_zone.done() + ",\"pair\":" +
       a_pair.done() + ",\"p\":" + a_p.done() + ",\"d\":" + a_d.done() + ",\"f\":" + a_f.done() + ",\"eff\":" +
       a_eff.done() + ",\"tgt\":" + a_tgt.done() + ",\"lo\":" + a_lo.done() + ",\"hi\":" + a_hi.done() +
       ",\"walk\":" + a_walk.done() + "}";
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
