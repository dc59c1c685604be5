// The MuJoCo simulation behind the episode loop (see sim_mujoco.hpp for the
// model and the reasons for its choices).
#include <sca/control/kinematics.hpp>
#include <sca/runner/sim_mujoco.hpp>

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace sca::runner {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kUnmatchedSlack = 1e-3;  // [m] below margin - slack one side must see the pair
constexpr double kPi = 3.141592653589793;

/// Shortest round-trip text of a double (%.17g).
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
std::string vec3(const control::Vec3& v) { return num(v.x()) + " " + num(v.y()) + " " + num(v.z()); }

/// The allowed fine primitive pairs, in allowed_pairs order.
std::vector<std::pair<int, int>> finePairs(const collision::CollisionModel& c) {
  std::vector<std::pair<int, int>> out;
  for (const auto& [la, lb] : c.allowed_pairs) {
    const auto [a0, a1] = c.fine_range_of_link[static_cast<std::size_t>(la)];
    const auto [b0, b1] = c.fine_range_of_link[static_cast<std::size_t>(lb)];
    for (int i = a0; i < a1; ++i)
      for (int j = b0; j < b1; ++j) out.emplace_back(i, j);
  }
  return out;
}

bool isSphere(const collision::Primitive& p) { return (p.p1_L - p.p0_L).norm() < 1e-9; }

// MuJoCo's default handlers print to stdout and append to MUJOCO_LOG.TXT in
// the current folder (and exit on an error). Ours: warnings are silent (each
// one is counted from mjData::warning into SimStats::warnings, which marks
// the run), an error becomes an exception with our own wording.
void silentWarning(const char*) {}
[[noreturn]] void throwingError(const char*) {
  throw std::runtime_error("mujoco: the simulation failed (an internal MuJoCo error)");
}
void installMujocoHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_warning = silentWarning;
    mju_user_error = throwingError;
  });
}

/// One line in our words for MuJoCo's refusal of the generated model: the
/// generated names (b<link>, g<primitive>, j<q>) mapped back to the robot's.
std::string mujocoLoadProblem(const control::RobotDescription& robot, const std::string& error) {
  // MuJoCo names the element as "Object name = b12, id = 12, ...".
  std::string where;
  const std::size_t at = error.find("name = ");
  if (at != std::string::npos && at + 8 < error.size()) {
    const char kind = error[at + 7];
    std::size_t k = at + 8, id = 0;
    bool digits = false;
    while (k < error.size() && std::isdigit(static_cast<unsigned char>(error[k])) && id < 1000000000)
      id = id * 10 + static_cast<std::size_t>(error[k++] - '0'), digits = true;
    if (digits && kind == 'b' && id < robot.kin.link_names.size()) where = "link '" + robot.kin.link_names[id] + "': ";
    else if (digits && kind == 'g' && id < robot.collision.fine.size())
      where = "link '" + robot.kin.link_names[static_cast<std::size_t>(robot.collision.fine[id].link)] + "' (fine primitive " +
              std::to_string(id) + "): ";
    else if (digits && kind == 'j' && id < robot.kin.q_names.size()) where = "joint '" + robot.kin.q_names[id] + "': ";
  }
  std::string why = "the simulation model built from it is invalid";
  if (error.find("A + B") != std::string::npos)
    why = "its mass or inertia cannot be simulated (principal moments must satisfy the triangle inequality)";
  else if (error.find("inertia") != std::string::npos || error.find("mass") != std::string::npos)
    why = "its mass or inertia cannot be simulated (too small, or not positive)";
  else if (error.find("size") != std::string::npos)
    why = "a geometry size MuJoCo cannot simulate";
  return "mujoco: robot '" + robot.folder + "': " + where + why;
}

}  // namespace

std::string mujocoMjcf(const control::RobotDescription& robot, const SimOptions& o, const std::vector<double>& effort) {
  const control::KinematicModel& kin = robot.kin;
  const collision::CollisionModel& col = robot.collision;
  const auto pairs = finePairs(col);
  const std::size_t nl = kin.link_names.size();
  std::vector<std::vector<int>> children(nl);
  for (std::size_t l = 1; l < nl; ++l) children[static_cast<std::size_t>(kin.parent_link[l])].push_back(static_cast<int>(l));

  std::ostringstream x;
  // Names are generated (b<link>, j<q>, g<fine primitive>, a<q>): no escaping,
  // no clash with MuJoCo's reserved "world".
  x << "<mujoco model=\"sca\">\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"auto\" boundmass=\"0.001\" boundinertia=\"1e-06\"/>\n"
    << "  <option timestep=\"" << num(o.timestep) << "\" integrator=\"Euler\" gravity=\"0 0 "
    << num(o.gravity ? -9.81 : 0.0) << "\"/>\n"
    << "  <size nconmax=\"" << 2 * pairs.size() + 64 << "\" njmax=\"" << 8 * pairs.size() + 4 * static_cast<std::size_t>(kin.nq) + 64
    << "\"/>\n"
    << "  <default>\n"
    << "    <geom contype=\"0\" conaffinity=\"0\" density=\"" << num(o.density) << "\"/>\n"
    << "    <joint armature=\"" << num(o.armature) << "\"/>\n"
    << "  </default>\n"
    << "  <worldbody>\n";
  auto geoms = [&](int link, const std::string& indent) {
    const auto [f0, f1] = col.fine_range_of_link[static_cast<std::size_t>(link)];
    for (int k = f0; k < f1; ++k) {
      const collision::Primitive& p = col.fine[static_cast<std::size_t>(k)];
      x << indent << "<geom name=\"g" << k << "\" ";
      if (isSphere(p))
        x << "type=\"sphere\" pos=\"" << vec3(p.p0_L) << "\" size=\"" << num(p.radius) << "\"/>\n";
      else
        x << "type=\"capsule\" fromto=\"" << vec3(p.p0_L) << " " << vec3(p.p1_L) << "\" size=\"" << num(p.radius)
          << "\"/>\n";
    }
  };
  // Depth-first over the tree (links are stored parents first).
  std::vector<std::pair<int, int>> stack;  // (link, depth); depth < 0: close tag of -depth-1
  geoms(kin.root_link, "    ");
  for (auto it = children[static_cast<std::size_t>(kin.root_link)].rbegin();
       it != children[static_cast<std::size_t>(kin.root_link)].rend(); ++it)
    stack.emplace_back(*it, 1);
  while (!stack.empty()) {
    const auto [link, depth] = stack.back();
    stack.pop_back();
    if (depth < 0) {
      x << std::string(static_cast<std::size_t>(2 * (-depth - 1) + 4), ' ') << "</body>\n";
      continue;
    }
    const std::string ind(static_cast<std::size_t>(2 * depth + 2), ' ');
    const control::Joint& j = kin.joints[static_cast<std::size_t>(kin.parent_joint[static_cast<std::size_t>(link)])];
    const Eigen::Quaterniond quat(j.X_PJ.linear());
    x << ind << "<body name=\"b" << link << "\" pos=\"" << vec3(j.X_PJ.translation()) << "\" quat=\"" << num(quat.w())
      << " " << num(quat.x()) << " " << num(quat.y()) << " " << num(quat.z()) << "\">\n";
    const std::string in2 = ind + "  ";
    const auto li = static_cast<std::size_t>(link);
    if (li < kin.link_inertial.size() && kin.link_inertial[li].given && kin.link_inertial[li].mass > 0.0) {
      const control::LinkInertial& I = kin.link_inertial[li];
      // fullinertia (ixx iyy izz ixy ixz iyz) is itself an orientation
      // specifier in MJCF (no quat beside it): the tensor about the centre
      // of mass, rotated into the link frame.
      const Eigen::Matrix3d R = I.X_LI.linear();
      const Eigen::Matrix3d J = R * I.I_I * R.transpose();
      x << in2 << "<inertial pos=\"" << vec3(I.X_LI.translation()) << "\" mass=\"" << num(I.mass) << "\" fullinertia=\""
        << num(J(0, 0)) << " " << num(J(1, 1)) << " " << num(J(2, 2)) << " " << num(J(0, 1)) << " " << num(J(0, 2)) << " "
        << num(J(1, 2)) << "\"/>\n";
    }
    if (j.type != control::JointType::Fixed && j.q_index < 0) {
      // A mimic follower: its own joint, tied to its master by an equality below.
      x << in2 << "<joint name=\"m" << j.mimic_slot << "\" type=\""
        << (j.type == control::JointType::Prismatic ? "slide" : "hinge") << "\" axis=\"" << vec3(j.axis_J)
        << "\" limited=\"false\"/>\n";
    } else if (j.type != control::JointType::Fixed) {
      const int q = j.q_index;
      const bool limited = std::isfinite(kin.q_lower[q]) && std::isfinite(kin.q_upper[q]);
      x << in2 << "<joint name=\"j" << q << "\" type=\""
        << (j.type == control::JointType::Prismatic ? "slide" : "hinge") << "\" axis=\"" << vec3(j.axis_J) << "\"";
      if (limited) x << " limited=\"true\" range=\"" << num(kin.q_lower[q]) << " " << num(kin.q_upper[q]) << "\"";
      else x << " limited=\"false\"";
      if (kin.damping.size() == kin.nq && kin.damping[q] > 0.0) x << " damping=\"" << num(kin.damping[q]) << "\"";
      x << "/>\n";
    }
    geoms(link, in2);
    stack.emplace_back(link, -depth - 1);
    const auto& ch = children[li];
    for (auto it = ch.rbegin(); it != ch.rend(); ++it) stack.emplace_back(*it, depth + 1);
  }
  x << "  </worldbody>\n  <contact>\n";
  for (const auto& [a, b] : pairs)
    x << "    <pair geom1=\"g" << a << "\" geom2=\"g" << b << "\" margin=\"" << num(o.contact_margin) << "\" gap=\""
      << num(o.contact_margin) << "\"/>\n";
  x << "  </contact>\n";
  if (!kin.followers.empty()) {
    x << "  <equality>\n";
    for (std::size_t k = 0; k < kin.followers.size(); ++k) {
      const control::Joint& f = kin.joints[static_cast<std::size_t>(kin.followers[k])];
      x << "    <joint joint1=\"m" << k << "\" joint2=\"j" << f.mimic_q << "\" polycoef=\"" << num(f.mimic_offset) << " "
        << num(f.mimic_multiplier) << " 0 0 0\"/>\n";
    }
    x << "  </equality>\n";
  }
  x << "  <actuator>\n";
  for (int q = 0; q < kin.nq; ++q) {
    double e = kInf;
    if (static_cast<int>(effort.size()) == kin.nq) e = effort[static_cast<std::size_t>(q)];
    else if (kin.effort_max.size() == kin.nq) e = kin.effort_max[q];
    x << "    <motor name=\"a" << q << "\" joint=\"j" << q << "\" gear=\"1\"";
    if (std::isfinite(e)) x << " ctrllimited=\"true\" ctrlrange=\"" << num(-e) << " " << num(e) << "\"";
    else x << " ctrllimited=\"false\"";
    x << "/>\n";
  }
  x << "  </actuator>\n</mujoco>\n";
  return x.str();
}

struct MujocoSim::Impl {
  const control::RobotDescription& robot;
  SimOptions opt;
  mjModel* m = nullptr;
  mjData* d = nullptr;
  std::string xml;
  std::vector<std::pair<int, int>> pairs;  // fine primitive pairs
  std::vector<int> pair_of_geoms;          // ngeom x ngeom -> pair index or -1
  std::vector<int> pair_of_prims;          // nfine x nfine -> pair index or -1
  std::vector<int> prim_of_geom;           // geom id -> fine primitive
  std::vector<int> qadr, dadr;             // q index -> qpos / dof address
  std::vector<int> follower_qadr;          // mimic slot -> qpos address
  control::VecX kp, kd, limit, q_cmd, q_from, q_to, qd_ref, q_sim;
  std::vector<double> acc_des, tau;       // nv: servo scratch
  std::vector<char> pen_prev, pen_now;
  std::vector<double> mj_min;
  std::vector<int> touched;
  std::vector<char> matched;
  control::KinematicData data_sim, data_cmd;
  SimStats stats;
  std::vector<std::string> notes;
  double mass = 0.0;
  int substeps = 1;

  Impl(const control::RobotDescription& r, const SimOptions& o)
      : robot(r), opt(o), data_sim(r.kin), data_cmd(r.kin) {
    if (!(o.timestep > 0.0) || !(o.servo_period >= o.timestep) || !std::isfinite(o.servo_period))
      throw std::invalid_argument("mujoco: need 0 < timestep <= servo_period");
    substeps = static_cast<int>(std::lround(o.servo_period / o.timestep));
    if (std::abs(substeps * o.timestep - o.servo_period) > 1e-9 * o.servo_period)
      throw std::invalid_argument("mujoco: servo_period must be a multiple of timestep");
    const control::KinematicModel& kin = r.kin;
    const int nq = kin.nq;
    pairs = finePairs(r.collision);
    std::vector<double> effort(static_cast<std::size_t>(nq), kInf);
    if (kin.effort_max.size() == nq)
      for (int i = 0; i < nq; ++i) effort[static_cast<std::size_t>(i)] = kin.effort_max[i];
    load(mujocoMjcf(r, o, effort));

    const int ng = m->ngeom;
    prim_of_geom.assign(static_cast<std::size_t>(ng), -1);
    for (std::size_t k = 0; k < r.collision.fine.size(); ++k) {
      const std::string name = "g" + std::to_string(k);
      const int g = mj_name2id(m, mjOBJ_GEOM, name.c_str());
      if (g < 0) throw std::runtime_error("mujoco: fine primitive " + std::to_string(k) + " missing from the compiled model");
      prim_of_geom[static_cast<std::size_t>(g)] = static_cast<int>(k);
    }
    const std::size_t nf = r.collision.fine.size();
    pair_of_prims.assign(nf * nf, -1);
    pair_of_geoms.assign(static_cast<std::size_t>(ng) * static_cast<std::size_t>(ng), -1);
    std::vector<int> geom_of_prim(nf, -1);
    for (int g = 0; g < ng; ++g)
      if (prim_of_geom[static_cast<std::size_t>(g)] >= 0) geom_of_prim[static_cast<std::size_t>(prim_of_geom[static_cast<std::size_t>(g)])] = g;
    for (std::size_t p = 0; p < pairs.size(); ++p) {
      const auto a = static_cast<std::size_t>(pairs[p].first), b = static_cast<std::size_t>(pairs[p].second);
      pair_of_prims[a * nf + b] = pair_of_prims[b * nf + a] = static_cast<int>(p);
      const auto ga = static_cast<std::size_t>(geom_of_prim[a]), gb = static_cast<std::size_t>(geom_of_prim[b]);
      pair_of_geoms[ga * static_cast<std::size_t>(ng) + gb] = pair_of_geoms[gb * static_cast<std::size_t>(ng) + ga] =
          static_cast<int>(p);
    }
    qadr.resize(static_cast<std::size_t>(nq));
    dadr.resize(static_cast<std::size_t>(nq));
    for (int i = 0; i < nq; ++i) {
      const std::string name = "j" + std::to_string(i);
      const int jid = mj_name2id(m, mjOBJ_JOINT, name.c_str());
      const int aid = mj_name2id(m, mjOBJ_ACTUATOR, ("a" + std::to_string(i)).c_str());
      if (jid < 0 || aid != i) throw std::runtime_error("mujoco: joint '" + kin.q_names[static_cast<std::size_t>(i)] + "' missing from the compiled model");
      qadr[static_cast<std::size_t>(i)] = m->jnt_qposadr[jid];
      dadr[static_cast<std::size_t>(i)] = m->jnt_dofadr[jid];
    }
    for (std::size_t k = 0; k < robot.kin.followers.size(); ++k) {
      const std::string name = "m" + std::to_string(k);
      const int jid = mj_name2id(m, mjOBJ_JOINT, name.c_str());
      if (jid < 0) throw std::runtime_error("mujoco: mimic joint " + std::to_string(k) + " missing from the compiled model");
      follower_qadr.push_back(m->jnt_qposadr[jid]);
    }
    mass = m->body_subtreemass[0];

    // The servo is a computed-torque PD (see advance): the gains below are
    // only its equivalent per-joint stiffness and damping at the rest posture
    // (kp = M_ii w^2, kd = 2 zeta M_ii w; M_ii includes the armature), for
    // the record.
    setState(r.q_rest);
    mj_forward(m, d);
    // The virtual base: from the root down to the first link with geometry or mass.
    std::vector<char> virtual_base(static_cast<std::size_t>(nq), 0);
    {
      auto massive = [&](std::size_t l) {
        const auto [f0, f1] = r.collision.fine_range_of_link[l];
        return f1 > f0 || (l < kin.link_inertial.size() && kin.link_inertial[l].given && kin.link_inertial[l].mass > 0);
      };
      std::size_t l = static_cast<std::size_t>(kin.root_link);
      std::vector<int> path;
      while (!massive(l)) {
        int next = -1, count = 0;
        for (std::size_t c = 0; c < kin.link_names.size(); ++c)
          if (kin.parent_link[c] == static_cast<int>(l)) {
            next = static_cast<int>(c);
            ++count;
          }
        if (count != 1) break;  // a branch (or a leaf) before any mass: no virtual chain
        const control::Joint& j = kin.joints[static_cast<std::size_t>(kin.parent_joint[static_cast<std::size_t>(next)])];
        if (j.q_index >= 0) path.push_back(j.q_index);
        l = static_cast<std::size_t>(next);
      }
      if (massive(l))
        for (int q : path) virtual_base[static_cast<std::size_t>(q)] = 1;
    }
    const double w = 2.0 * kPi * o.servo_bandwidth_hz;
    kp.resize(nq);
    kd.resize(nq);
    limit.resize(nq);
    for (int i = 0; i < nq; ++i) {
      const int dof = dadr[static_cast<std::size_t>(i)];
      const double mii = d->qM[m->dof_Madr[dof]];
      kp[i] = mii * w * w;
      kd[i] = 2.0 * o.servo_damping_ratio * mii * w;
      // Torque limit: the URDF effort, except on the virtual base (see SimOptions).
      double e = effort[static_cast<std::size_t>(i)];
      if (o.unlimited_virtual_base && virtual_base[static_cast<std::size_t>(i)] && std::isfinite(e)) {
        notes.push_back("joint " + kin.q_names[static_cast<std::size_t>(i)] + ": virtual base DOF, effort " + num(e) +
                        " of the URDF not applied (unlimited)");
        e = kInf;
      }
      limit[i] = e;
      effort[static_cast<std::size_t>(i)] = e;
      m->actuator_ctrllimited[i] = std::isfinite(e) ? 1 : 0;
      m->actuator_ctrlrange[2 * i] = std::isfinite(e) ? -e : 0.0;
      m->actuator_ctrlrange[2 * i + 1] = std::isfinite(e) ? e : 0.0;
    }
    xml = mujocoMjcf(r, o, effort);  // the document with the limits in force
    acc_des.assign(static_cast<std::size_t>(m->nv), 0.0);
    tau.assign(static_cast<std::size_t>(m->nv), 0.0);
    q_cmd.setZero(nq);
    q_sim.setZero(nq);
    q_from.setZero(nq);
    q_to.setZero(nq);
    qd_ref.setZero(nq);
    pen_prev.assign(pairs.size(), 0);
    pen_now.assign(pairs.size(), 0);
    mj_min.assign(pairs.size(), kInf);
    matched.assign(pairs.size(), 0);
    touched.reserve(pairs.size());
  }

  ~Impl() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }

  void load(const std::string& text) {
    // mj_loadXML reads a file: an in-memory one in a VFS. The parser keeps
    // global state (the last loaded XML), so loads are serialised.
    static std::mutex mutex;
    std::lock_guard<std::mutex> lock(mutex);
    auto vfs = std::make_unique<mjVFS>();
    mj_defaultVFS(vfs.get());
    const char* name = "sca_model.xml";
    if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(text.size())) != 0)
      throw std::runtime_error("mujoco: cannot create the in-memory model file");
    const int f = mj_findFileVFS(vfs.get(), name);
    std::copy(text.begin(), text.end(), static_cast<char*>(vfs->filedata[f]));
    installMujocoHandlers();
    char error[1000] = "";
    m = mj_loadXML(name, vfs.get(), error, sizeof error);
    mj_deleteVFS(vfs.get());
    if (!m) throw std::runtime_error(mujocoLoadProblem(robot, error));
    d = mj_makeData(m);
    if (!d) throw std::runtime_error("mujoco: cannot allocate mjData");
  }

  void setState(const control::VecX& q) {
    mj_resetData(m, d);
    for (int i = 0; i < robot.kin.nq; ++i) d->qpos[qadr[static_cast<std::size_t>(i)]] = q[i];
    for (std::size_t k = 0; k < follower_qadr.size(); ++k) {
      const control::Joint& f = robot.kin.joints[static_cast<std::size_t>(robot.kin.followers[k])];
      d->qpos[follower_qadr[k]] = control::jointValue(f, q);
    }
  }

  /// Contacts of the current mjData (after collision detection): penetration
  /// bookkeeping; with `report`, the distance comparison.
  void scanContacts(const collision::ProximityReport* report) {
    std::fill(pen_now.begin(), pen_now.end(), 0);
    const int ng = m->ngeom;
    bool any = false;
    for (int c = 0; c < d->ncon; ++c) {
      const mjContact& con = d->contact[c];
      const int p = pair_of_geoms[static_cast<std::size_t>(con.geom1) * static_cast<std::size_t>(ng) +
                                  static_cast<std::size_t>(con.geom2)];
      if (p < 0) continue;
      const auto pi = static_cast<std::size_t>(p);
      if (con.dist < 0.0) {
        pen_now[pi] = 1;
        any = true;
        stats.max_penetration = std::max(stats.max_penetration, -con.dist);
      }
      if (report) {
        if (mj_min[pi] == kInf) touched.push_back(p);
        mj_min[pi] = std::min(mj_min[pi], static_cast<double>(con.dist));
      }
    }
    for (std::size_t p = 0; p < pairs.size(); ++p) {
      if (pen_now[p] && !pen_prev[p]) ++stats.contacts;
      pen_prev[p] = pen_now[p];
    }
    if (any) ++stats.contact_steps;
    if (!report) return;
    const std::size_t nf = robot.collision.fine.size();
    const double cut = opt.contact_margin - kUnmatchedSlack;
    for (const collision::PairDistance& e : report->entries) {
      if (e.layer != collision::Layer::Fine) continue;
      const int p = pair_of_prims[static_cast<std::size_t>(e.prim_a) * nf + static_cast<std::size_t>(e.prim_b)];
      if (p < 0) continue;
      const auto pi = static_cast<std::size_t>(p);
      if (mj_min[pi] < kInf) {
        stats.distance_max_diff = std::max(stats.distance_max_diff, std::abs(mj_min[pi] - e.distance));
        ++stats.distance_compared;
        matched[pi] = 1;
      } else if (e.distance < cut) {
        ++stats.distance_unmatched;
      }
    }
    for (int p : touched) {
      const auto pi = static_cast<std::size_t>(p);
      if (!matched[pi] && mj_min[pi] < cut) ++stats.distance_unmatched;
      mj_min[pi] = kInf;
      matched[pi] = 0;
    }
    touched.clear();
  }

  void countWarnings() {
    for (int w = 0; w < mjNWARNING; ++w) {
      stats.warnings += d->warning[w].number;
      d->warning[w].number = 0;
    }
  }
};

MujocoSim::MujocoSim(const control::RobotDescription& robot, const SimOptions& options)
    : impl_(std::make_unique<Impl>(robot, options)) {}
MujocoSim::~MujocoSim() = default;

void MujocoSim::reset(const control::VecX& q) {
  Impl& s = *impl_;
  s.setState(q);
  s.q_cmd = q;
  s.stats = SimStats{};
  std::fill(s.pen_prev.begin(), s.pen_prev.end(), 0);
}

void MujocoSim::advance(const control::VecX& qdot, double dt, const collision::ProximityReport* report,
                        control::VecX& q, control::VecX& qvel) {
  Impl& s = *impl_;
  const control::KinematicModel& kin = s.robot.kin;
  const int nq = kin.nq;
  const int ticks = std::max(1, static_cast<int>(std::lround(dt / s.opt.servo_period)));

  // Tracking error at this control instant (command vs simulated state).
  for (int i = 0; i < nq; ++i) {
    const double e = s.q_cmd[i] - s.d->qpos[s.qadr[static_cast<std::size_t>(i)]];
    s.stats.tracking_error_max = std::max(s.stats.tracking_error_max, std::abs(e));
    s.stats.tracking_error_sq += e * e;
  }
  s.stats.tracking_samples += nq;
  {
    control::VecX& qs = s.q_sim;
    for (int i = 0; i < nq; ++i) qs[i] = s.d->qpos[s.qadr[static_cast<std::size_t>(i)]];
    control::forwardKinematics(kin, qs, s.data_sim);
    control::forwardKinematics(kin, s.q_cmd, s.data_cmd);
    for (int link : s.robot.effector_links) {
      const auto l = static_cast<std::size_t>(link);
      s.stats.effector_tracking_max = std::max(
          s.stats.effector_tracking_max, (s.data_cmd.X_WL[l].translation() - s.data_sim.X_WL[l].translation()).norm());
    }
  }

  // The reference of this period: a ramp from q_cmd to the clamped target.
  s.q_from = s.q_cmd;
  for (int i = 0; i < nq; ++i) {
    const double v = std::isfinite(qdot[i]) ? qdot[i] : 0.0;
    s.q_to[i] = std::min(std::max(s.q_cmd[i] + v * dt, kin.q_lower[i]), kin.q_upper[i]);
    s.qd_ref[i] = (s.q_to[i] - s.q_from[i]) / dt;
  }
  for (int k = 0; k < ticks; ++k) {
    // Reference at the end of this servo interval (known ahead: it is the controller's ramp).
    const double a = static_cast<double>(k + 1) / static_cast<double>(ticks);
    for (int sub = 0; sub < s.substeps; ++sub) {
      mj_step1(s.m, s.d);  // positions, velocities, collision at the current state
      s.scanContacts(k == 0 && sub == 0 ? report : nullptr);
      if (sub == 0) {
        // Computed-torque PD: tau = M(q) (w^2 e + 2 zeta w de) + bias, so
        // every joint (and every coupled mode) is a critically damped
        // second-order loop of bandwidth w. Independent per-joint PD with
        // gains from the diagonal of M went unstable on ASIMO: base_yaw and
        // waist_yaw are nearly collinear, and their counter-rotating mode has
        // the small inertia of pelvis + legs under the gains of the whole
        // body (kd h / M > 2), chattering at the torque limit. Torque limits
        // still apply per joint (clamped below, and ctrlrange).
        const double w = 2.0 * kPi * s.opt.servo_bandwidth_hz;
        const double kpa = w * w, kda = 2.0 * s.opt.servo_damping_ratio * w;
        std::fill(s.acc_des.begin(), s.acc_des.end(), 0.0);
        for (int i = 0; i < nq; ++i) {
          const int qa = s.qadr[static_cast<std::size_t>(i)], da = s.dadr[static_cast<std::size_t>(i)];
          const double q_ref = s.q_from[i] + a * (s.q_to[i] - s.q_from[i]);
          s.acc_des[static_cast<std::size_t>(da)] = kpa * (q_ref - s.d->qpos[qa]) + kda * (s.qd_ref[i] - s.d->qvel[da]);
        }
        mj_mulM(s.m, s.d, s.tau.data(), s.acc_des.data());  // M from this step's mj_step1
        for (int i = 0; i < nq; ++i) {
          const int da = s.dadr[static_cast<std::size_t>(i)];
          double u = s.tau[static_cast<std::size_t>(da)];
          if (s.opt.gravity_compensation) u += s.d->qfrc_bias[da];
          s.d->ctrl[i] = std::min(std::max(u, -s.limit[i]), s.limit[i]);
        }
      }
      mj_step2(s.m, s.d);
      ++s.stats.physics_steps;
    }
  }
  s.q_cmd = s.q_to;
  s.countWarnings();
  for (int i = 0; i < nq; ++i) {
    q[i] = s.d->qpos[s.qadr[static_cast<std::size_t>(i)]];
    qvel[i] = s.d->qvel[s.dadr[static_cast<std::size_t>(i)]];
  }
}

void MujocoSim::pairDistances(const control::VecX& q, std::vector<SimPairDistance>& out) {
  Impl& s = *impl_;
  s.setState(q);
  mj_forward(s.m, s.d);
  out.resize(s.pairs.size());
  for (std::size_t p = 0; p < s.pairs.size(); ++p) out[p] = {s.pairs[p].first, s.pairs[p].second, kInf};
  const int ng = s.m->ngeom;
  for (int c = 0; c < s.d->ncon; ++c) {
    const mjContact& con = s.d->contact[c];
    const int p = s.pair_of_geoms[static_cast<std::size_t>(con.geom1) * static_cast<std::size_t>(ng) +
                                  static_cast<std::size_t>(con.geom2)];
    if (p >= 0) out[static_cast<std::size_t>(p)].distance = std::min(out[static_cast<std::size_t>(p)].distance, static_cast<double>(con.dist));
  }
}

const control::VecX& MujocoSim::command() const { return impl_->q_cmd; }
const SimStats& MujocoSim::stats() const { return impl_->stats; }
const SimOptions& MujocoSim::options() const { return impl_->opt; }
double MujocoSim::totalMass() const { return impl_->mass; }
const control::VecX& MujocoSim::kp() const { return impl_->kp; }
const control::VecX& MujocoSim::kd() const { return impl_->kd; }
const control::VecX& MujocoSim::torqueLimit() const { return impl_->limit; }
const std::vector<std::string>& MujocoSim::notes() const { return impl_->notes; }
const std::string& MujocoSim::mjcf() const { return impl_->xml; }

}  // namespace sca::runner
