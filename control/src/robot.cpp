// loadRobot: the model manifest robot.yaml -> RobotDescription. The manifest is
// validated strictly (unknown keys, unknown names, NaN, limits); every error is
// one line "file:line: problem".
#include <sca/collision/backend.hpp>
#include <sca/collision/input_file.hpp>
#include <sca/collision/sidecar.hpp>
#include <sca/collision/utf8.hpp>
#include <sca/control/controller.hpp>
#include <sca/control/robot.hpp>

#include "urdf_scan.hpp"
#include <sca/control/urdf_options.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <sys/stat.h>

namespace sca::control {
namespace {

bool isDirectory(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

std::string folderOf(const std::string& file) {
  const std::size_t slash = file.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : file.substr(0, slash == 0 ? 1 : slash);
}

std::string resolve(const std::string& folder, const std::string& p) {
  if (!p.empty() && p[0] == '/') return p;
  return folder + "/" + p;
}

class Manifest {
 public:
  explicit Manifest(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& problem) const {
    std::ostringstream os;
    os << file_;
    const YAML::Mark mark = at.Mark();
    if (mark.line >= 0) os << ':' << mark.line + 1;
    os << ": " << collision::printable(problem);
    throw ModelError(os.str());
  }
  [[noreturn]] void fail(const std::string& problem) const {
    throw ModelError(file_ + ": " + collision::printable(problem));
  }

  YAML::Node load() const {
    std::string yaml;
    const collision::InputCheck c = collision::readInputFile(file_, collision::InputKind::manifest, yaml);
    if (c.status == collision::InputStatus::refused) throw ModelError(c.problem);
    if (c.status != collision::InputStatus::ok) fail("cannot open file");
    if (const std::size_t bad = collision::invalidUtf8Offset(yaml); bad != std::string::npos)
      throw ModelError(file_ + ":" + std::to_string(collision::lineOf(yaml, bad)) + ": " +
                       collision::invalidUtf8Problem(yaml, bad));
    try {
      return YAML::Load(yaml);
    } catch (const YAML::ParserException& e) {
      throw ModelError(file_ + ":" + std::to_string(e.mark.line + 1) + ": " + collision::printable(e.msg));
    }
  }

  std::string str(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) fail(n, what + " must be a string");
    return n.Scalar();
  }

  /// A finite number; rejects NaN and inf in every spelling (".nan", "nan", "1e999").
  double number(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) fail(n, what + " must be a number");
    const std::string& s = n.Scalar();
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    const bool parsed = !s.empty() && end == s.c_str() + s.size();
    if (!parsed) {
      std::string low;
      for (char c : s) low += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (low == ".nan" || low == ".inf" || low == "+.inf" || low == "-.inf")
        fail(n, what + " is '" + s + "': not a finite number");
      fail(n, what + " is '" + s + "': not a number");
    }
    if (!std::isfinite(v) || errno == ERANGE) fail(n, what + " is '" + s + "': not a finite number");
    return v;
  }

  std::vector<YAML::Node> list(const YAML::Node& n, const std::string& what) const {
    if (!n.IsSequence()) fail(n, what + " must be a list");
    std::vector<YAML::Node> out;
    for (const auto& e : n) out.push_back(e);
    return out;
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

/// Moving joint name -> q index, or a manifest error.
int qOf(const Manifest& mf, const KinematicModel& kin, const YAML::Node& n, const std::string& what) {
  const std::string name = mf.str(n, what);
  const int i = kin.qIndex(name);
  if (i >= 0) return i;
  if (kin.linkIndex(name) >= 0) mf.fail(n, what + " '" + name + "' is a link, not a joint");
  for (const Joint& j : kin.joints) {
    if (j.name != name) continue;
    if (j.mimic_q >= 0)  // not a DOF: it follows its master (see kinematic_model.hpp)
      mf.fail(n, what + " '" + name + "' is a mimic joint: it follows '" + kin.q_names[static_cast<std::size_t>(j.mimic_q)] +
                     "'; name that joint");
    mf.fail(n, what + " '" + name + "' is a fixed joint");
  }
  mf.fail(n, what + " '" + name + "' is not a joint of the URDF");
}

std::vector<int> jointList(const Manifest& mf, const KinematicModel& kin, const YAML::Node& n,
                           const std::string& key) {
  std::vector<int> out;
  std::set<int> seen;
  for (const YAML::Node& e : mf.list(n, key)) {
    const int i = qOf(mf, kin, e, key + " entry");
    if (!seen.insert(i).second) mf.fail(e, key + ": joint '" + e.Scalar() + "' listed twice");
    out.push_back(i);
  }
  return out;
}

}  // namespace

bool isArmJoint(const RobotDescription& robot, int i) {
  int count = 0;
  for (int link : robot.effector_links) count += robot.kin.moves(i, link) ? 1 : 0;
  const auto has = [i](const std::vector<int>& v) { return std::find(v.begin(), v.end(), i) != v.end(); };
  return count == 1 && !has(robot.walking_q) && !has(robot.locked_q);
}

std::size_t dropRigidPairs(RobotDescription& robot) {
  auto& pairs = robot.collision.allowed_pairs;
  const std::size_t before = pairs.size();
  pairs.erase(std::remove_if(pairs.begin(), pairs.end(),
                             [&robot](const std::pair<int, int>& p) { return rigidlyJoined(robot, p.first, p.second); }),
              pairs.end());
  return before - pairs.size();
}

bool rigidlyJoined(const RobotDescription& robot, int a, int b) {
  const KinematicModel& kin = robot.kin;
  for (int i = 0; i < kin.nq; ++i) {
    if (std::find(robot.locked_q.begin(), robot.locked_q.end(), i) != robot.locked_q.end()) continue;
    if (kin.moves(i, a) != kin.moves(i, b)) return false;
  }
  return true;
}

namespace {

/// Every top-level key known and given once; the required ones present.
void checkTopLevelKeys(const Manifest& mf, const YAML::Node& root) {
  static const std::set<std::string> known{"name",      "urdf",           "collision",
                                           "srdf",      "effectors",      "walking_joints",
                                           "upper_body_joints", "rest_posture", "weights",
                                           "floating_root", "virtual_base", "chains", "movable_joints",
                                           "limits", "params"};
  std::set<std::string> seen;
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    if (!known.count(key)) mf.fail(kv.first, "unknown key '" + key + "'");
    if (!seen.insert(key).second) mf.fail(kv.first, "duplicate key '" + key + "'");
  }
  for (const char* required : {"urdf", "collision", "effectors"})
    if (!root[required]) mf.fail(root, std::string("missing key '") + required + "'");
}

/// floating_root and virtual_base: how the URDF is to be loaded.
UrdfOptions readUrdfOptions(const Manifest& mf, const YAML::Node& root) {
  UrdfOptions urdf_options;
  if (const YAML::Node fr = root["floating_root"]) {
    const std::string v = mf.str(fr, "floating_root");
    if (v != "fixed" && v != "error") mf.fail(fr, "floating_root must be 'fixed' or 'error', got '" + v + "'");
    urdf_options.floating_root_as_fixed = v == "fixed";
  }
  if (const YAML::Node vb = root["virtual_base"]) {
    const std::string v = mf.str(vb, "virtual_base");
    if (v != "true" && v != "false") mf.fail(vb, "virtual_base must be true or false, got '" + v + "'");
    urdf_options.virtual_base = v == "true";
  }
  return urdf_options;
}

/// An effector point {name: N, link: L, xyz: [x, y, z]}: sets `name`, returns
/// the fixed frame N added on L.
int readEffectorPoint(const Manifest& mf, KinematicModel& kin, const YAML::Node& e, std::string& name) {
  for (const auto& kv : e) {
    const std::string key = kv.first.Scalar();
    if (key != "name" && key != "link" && key != "xyz") mf.fail(kv.first, "effector: unknown key '" + key + "'");
  }
  for (const char* required : {"name", "link", "xyz"})
    if (!e[required]) mf.fail(e, std::string("effector point: missing key '") + required + "'");
  name = mf.str(e["name"], "effector name");
  const std::string on = mf.str(e["link"], "effector link");
  const int parent = kin.linkIndex(on);
  if (parent < 0) mf.fail(e["link"], "effector '" + name + "': link '" + on + "' is not a link of the URDF");
  if (kin.linkIndex(name) >= 0) mf.fail(e["name"], "effector point '" + name + "': a link of that name exists");
  const std::vector<YAML::Node> xyz = mf.list(e["xyz"], "effector xyz");
  if (xyz.size() != 3) mf.fail(e["xyz"], "effector '" + name + "': xyz must be [x, y, z]");
  Pose X = Pose::Identity();
  for (int k = 0; k < 3; ++k) {
    const double v = mf.number(xyz[static_cast<size_t>(k)], "effector xyz");
    if (std::abs(v) > 100.0) mf.fail(xyz[static_cast<size_t>(k)], "effector '" + name + "': xyz beyond 100 m");
    X.translation()[k] = v;
  }
  return addFixedFrame(kin, name, parent, X);
}

// Effectors: links whose origin tracks a target. An entry may instead be a
// point on a link, {name: N, link: L, xyz: [x, y, z]} (L's frame, m): it
// becomes a fixed frame N on L (addFixedFrame), for a URDF whose arm ends
// without a hand link (H1's forearm; see sca/modeling/arm_chains.hpp).
void readEffectors(const Manifest& mf, const YAML::Node& root, RobotDescription& robot) {
  for (const YAML::Node& e : mf.list(root["effectors"], "effectors")) {
    std::string name;
    int link = -1;
    if (e.IsMap()) {
      link = readEffectorPoint(mf, robot.kin, e, name);
    } else {
      name = mf.str(e, "effector");
      link = robot.kin.linkIndex(name);
      if (link < 0) mf.fail(e, "effector '" + name + "' is not a link of the URDF");
    }
    if (std::find(robot.effector_links.begin(), robot.effector_links.end(), link) != robot.effector_links.end())
      mf.fail(e, "effector '" + name + "' listed twice");
    // A target for a link no joint moves can never be tracked.
    const auto& movers = robot.kin.supports[static_cast<std::size_t>(link)];
    if (std::find(movers.begin(), movers.end(), char{1}) == movers.end()) {
      const int on = e.IsMap() ? robot.kin.parent_link[static_cast<std::size_t>(link)] : link;  // a point: its link
      mf.fail(e, "effector '" + name + "': no joint moves link '" + robot.kin.link_names[static_cast<std::size_t>(on)] +
                     "' (the fixed root or rigidly attached to it)");
    }
    robot.effector_names.push_back(name);
    robot.effector_links.push_back(link);
  }
  if (robot.effector_links.empty()) mf.fail(root["effectors"], "effectors: the list is empty");
}

// Movable joints: the chains and/or the list; everything else is locked.
void readMovableJoints(const Manifest& mf, const YAML::Node& root, RobotDescription& robot) {
  const KinematicModel& kin = robot.kin;
  if (!root["chains"] && !root["movable_joints"]) return;
  std::vector<char> movable(static_cast<std::size_t>(kin.nq), 0);
  if (const YAML::Node ch = root["chains"]) {
    if (!ch.IsMap()) mf.fail(ch, "chains must be a map name: [joints]");
    for (const auto& kv : ch) {
      const std::string name = mf.str(kv.first, "chain name");
      std::vector<int> q = jointList(mf, kin, kv.second, "chains." + name);
      for (int i : q) movable[static_cast<std::size_t>(i)] = 1;
      robot.chains.emplace_back(name, std::move(q));
    }
  }
  if (const YAML::Node mj = root["movable_joints"])
    for (int i : jointList(mf, kin, mj, "movable_joints")) movable[static_cast<std::size_t>(i)] = 1;
  for (int i : robot.walking_q) movable[static_cast<std::size_t>(i)] = 1;
  for (int i = 0; i < kin.nq; ++i)
    if (!movable[static_cast<std::size_t>(i)]) robot.locked_q.push_back(i);
}

/// Every effector is moved by at least one joint the manifest leaves movable.
void checkEffectorsMovable(const Manifest& mf, const YAML::Node& root, const RobotDescription& robot) {
  if (robot.locked_q.empty()) return;
  const std::vector<YAML::Node> entries = mf.list(root["effectors"], "effectors");
  for (std::size_t k = 0; k < robot.effector_links.size() && k < entries.size(); ++k) {
    bool moved = false;
    for (int i = 0; i < robot.kin.nq && !moved; ++i)
      moved = robot.kin.moves(i, robot.effector_links[k]) &&
              std::find(robot.locked_q.begin(), robot.locked_q.end(), i) == robot.locked_q.end();
    if (!moved)
      mf.fail(entries[k], "effector '" + robot.effector_names[k] +
                              "': every joint that moves it is locked (not in chains, movable_joints or walking_joints)");
  }
}

// Rest posture = default joint centre. Joints not named: 0 when within the
// limits, else the middle of the range (or the finite limit closest to 0).
VecX readRestPosture(const Manifest& mf, const YAML::Node& root, const KinematicModel& kin) {
  VecX q_rest = VecX::Zero(kin.nq);
  for (int i = 0; i < kin.nq; ++i) {
    const double lo = kin.q_lower[i], hi = kin.q_upper[i];
    if (0.0 < lo || 0.0 > hi)
      q_rest[i] = (std::isfinite(lo) && std::isfinite(hi)) ? 0.5 * (lo + hi) : (0.0 < lo ? lo : hi);
  }
  if (const YAML::Node rest = root["rest_posture"]) {
    if (!rest.IsMap()) mf.fail(rest, "rest_posture must be a map joint: value");
    for (const auto& kv : rest) {
      const int i = qOf(mf, kin, kv.first, "rest_posture joint");
      const double v = mf.number(kv.second, "rest_posture." + kv.first.Scalar());
      if (v < kin.q_lower[i] || v > kin.q_upper[i]) {
        std::ostringstream os;
        os << "rest_posture." << kv.first.Scalar() << " = " << v << " outside the joint limits ["
           << kin.q_lower[i] << ", " << kin.q_upper[i] << "]";
        mf.fail(kv.second, os.str());
      }
      q_rest[i] = v;
    }
  }
  return q_rest;
}

/// Controller parameters of the robot: known names, valid values, and the
/// zone order kept over the defaults.
void readRobotParams(const Manifest& mf, const YAML::Node& root, RobotDescription& robot) {
  const YAML::Node node = root["params"];
  if (!node) return;
  if (!node.IsMap()) mf.fail(node, "params must be a map name: value");
  ControllerParams p;
  for (const auto& kv : node) {
    const std::string name = kv.first.Scalar();
    const ControllerParamField* field = findControllerParam(name);
    if (field == nullptr) mf.fail(kv.first, "params: unknown parameter '" + name + "'");
    const double v = mf.number(kv.second, "params." + name);
    if (const char* problem = controllerParamProblem(*field, v)) mf.fail(kv.second, "params." + name + ": " + problem);
    for (const auto& [seen, value] : robot.params)
      if (seen == name) mf.fail(kv.first, "params: duplicate parameter '" + name + "'");
    robot.params.emplace_back(name, v);
    p.*field->member = v;
  }
  if (const char* problem = zoneOrderProblem(p)) mf.fail(node, std::string("params: ") + problem);
}

/// The joint weights: 1 unless the manifest gives one (> 0).
VecX readWeights(const Manifest& mf, const YAML::Node& root, const KinematicModel& kin) {
  VecX w_diag = VecX::Ones(kin.nq);
  if (const YAML::Node w = root["weights"]) {
    if (!w.IsMap()) mf.fail(w, "weights must be a map joint: value");
    for (const auto& kv : w) {
      const int i = qOf(mf, kin, kv.first, "weights joint");
      const double v = mf.number(kv.second, "weights." + kv.first.Scalar());
      if (v <= 0) mf.fail(kv.second, "weights." + kv.first.Scalar() + " must be > 0");
      w_diag[i] = v;
    }
  }
  return w_diag;
}

/// The joint velocity caps, then the acceleration and jerk limits of the
/// `limits` map (defaults: MotionLimitDefaults):
///   limits: {acceleration: A, jerk: J, base_acceleration: A, base_jerk: J,
///            velocity_cap: V, velocity_cap_prismatic: V,
///            joints: {name: {acceleration: A, jerk: J, velocity: V}}}
/// A velocity given per joint replaces the URDF's (it may not exceed it).
void readMotionLimits(const Manifest& mf, const YAML::Node& root, RobotDescription& robot) {
  using D = MotionLimitDefaults;
  double acc = D::acceleration, jerk = D::jerk, base_acc = D::base_acceleration, base_jerk = D::base_jerk;
  double cap = D::velocity_cap, cap_prismatic = D::velocity_cap_prismatic;
  const YAML::Node lim = root["limits"];
  const auto positive = [&](const YAML::Node& n, const std::string& what) {
    const double v = mf.number(n, what);
    if (!(v > 0.0)) mf.fail(n, what + " must be > 0");
    if (v > 1e9) mf.fail(n, what + " beyond 1e9");
    return v;
  };
  if (lim) {
    if (!lim.IsMap()) mf.fail(lim, "limits must be a map");
    std::set<std::string> seen;
    for (const auto& kv : lim) {
      const std::string key = kv.first.Scalar();
      if (!seen.insert(key).second) mf.fail(kv.first, "limits: duplicate key '" + key + "'");
      if (key == "acceleration") acc = positive(kv.second, "limits.acceleration");
      else if (key == "jerk") jerk = positive(kv.second, "limits.jerk");
      else if (key == "base_acceleration") base_acc = positive(kv.second, "limits.base_acceleration");
      else if (key == "base_jerk") base_jerk = positive(kv.second, "limits.base_jerk");
      else if (key == "velocity_cap") cap = positive(kv.second, "limits.velocity_cap");
      else if (key == "velocity_cap_prismatic") cap_prismatic = positive(kv.second, "limits.velocity_cap_prismatic");
      else if (key != "joints") mf.fail(kv.first, "limits: unknown key '" + key + "'");
    }
  }
  KinematicModel& kin = robot.kin;
  const int nq = kin.nq;
  robot.qddot_max = VecX::Constant(nq, acc);
  robot.qdddot_max = VecX::Constant(nq, jerk);
  for (int i : robot.walking_q) {
    robot.qddot_max[i] = base_acc;
    robot.qdddot_max[i] = base_jerk;
  }
  // Velocity caps: URDFs state motor no-load speeds (37 rad/s) or
  // placeholders (100, 10000) that no arm motion should be commanded.
  for (int i = 0; i < nq; ++i) {
    const bool prismatic = kin.joints[static_cast<size_t>(kin.joint_of_q[static_cast<size_t>(i)])].type ==
                           JointType::Prismatic;
    const double c = prismatic ? cap_prismatic : cap;
    if (kin.qdot_max[i] > c) {
      std::ostringstream os;
      os << "joint '" << kin.q_names[static_cast<size_t>(i)] << "': velocity limit ";
      if (std::isfinite(kin.qdot_max[i])) os << kin.qdot_max[i];
      else os << "(none)";
      os << " capped to " << c << (prismatic ? " m/s" : " rad/s");
      robot.notes.push_back(os.str());
      kin.qdot_max[i] = c;
    }
  }
  if (!lim || !lim["joints"]) return;
  const YAML::Node joints = lim["joints"];
  if (!joints.IsMap()) mf.fail(joints, "limits.joints must be a map joint: {acceleration, jerk, velocity}");
  for (const auto& kv : joints) {
    const int i = qOf(mf, kin, kv.first, "limits.joints joint");
    const std::string name = "limits.joints." + kv.first.Scalar();
    if (!kv.second.IsMap()) mf.fail(kv.second, name + " must be a map {acceleration, jerk, velocity}");
    for (const auto& e : kv.second) {
      const std::string key = e.first.Scalar();
      if (key == "acceleration") robot.qddot_max[i] = positive(e.second, name + ".acceleration");
      else if (key == "jerk") robot.qdddot_max[i] = positive(e.second, name + ".jerk");
      else if (key == "velocity") {
        const double v = positive(e.second, name + ".velocity");
        if (v > kin.qdot_max[i]) {
          std::ostringstream os;
          os << name << ".velocity = " << v << " exceeds the joint's limit " << kin.qdot_max[i];
          mf.fail(e.second, os.str());
        }
        kin.qdot_max[i] = v;
      } else {
        mf.fail(e.first, name + ": unknown key '" + key + "'");
      }
    }
  }
}

// Collision model: sidecar, optional SRDF exclusions, then the pair filter.
void readCollisionModel(const Manifest& mf, const YAML::Node& root, const std::string& srdf,
                        RobotDescription& robot) {
  const KinematicModel& kin = robot.kin;
  const std::string sidecar = resolve(robot.folder, mf.str(root["collision"], "collision"));
  collision::PairExclusions exclusions;
  robot.collision = collision::readSidecar(sidecar, kin.link_names, exclusions);
  robot.files.push_back(sidecar);
  std::string srdf_path;
  if (!srdf.empty())
    srdf_path = srdf;  // the caller's SRDF overrides the manifest's
  else if (root["srdf"])
    srdf_path = resolve(robot.folder, mf.str(root["srdf"], "srdf"));
  const std::size_t sidecar_exclusions = exclusions.named.size();
  if (!srdf_path.empty()) {
    collision::readSrdfExclusions(srdf_path, exclusions);
    robot.files.push_back(srdf_path);
  }
  try {
    collision::finalizeModel(robot.collision, kin.parent_link, exclusions);
  } catch (const std::invalid_argument& e) {
    // Blame the file the bad name came from: the SRDF's entries follow the sidecar's.
    for (std::size_t i = sidecar_exclusions; i < exclusions.named.size(); ++i) {
      for (const std::string& link : {exclusions.named[i].first, exclusions.named[i].second}) {
        if (kin.linkIndex(link) >= 0) continue;
        std::string text;
        collision::readInputFile(srdf_path, collision::InputKind::srdf, text);  // read and checked just before
        const int line = detail::lineOfAttributeValue(text, link);
        throw ModelError(srdf_path + (line > 0 ? ":" + std::to_string(line) : std::string()) +
                         ": <disable_collisions> names unknown link '" + link + "'");
      }
    }
    throw ModelError(sidecar + ": " + collision::printable(e.what()));
  }
}

}  // namespace

void defaultMotionLimits(const RobotDescription& robot, VecX& a_max, VecX& j_max) {
  using D = MotionLimitDefaults;
  a_max = VecX::Constant(robot.kin.nq, D::acceleration);
  j_max = VecX::Constant(robot.kin.nq, D::jerk);
  for (int i : robot.walking_q) {
    a_max[i] = D::base_acceleration;
    j_max[i] = D::base_jerk;
  }
}

namespace {
/// Every run starts at the rest posture, and it is the joint centre the
/// nullspace criterion returns to (eq. 4): a given rest posture with a
/// checked pair inside the red zone would stop the robot on its first step
/// (and pull it back there after every avoidance), so it is refused.
void checkRestPosture(const Manifest& mf, const YAML::Node& root, RobotDescription& robot) {
  if (robot.collision.allowed_pairs.empty()) return;
  ControllerParams defaults;
  applyRobotParams(robot, defaults);  // the robot's own zones, where it has them
  KinematicData data(robot.kin);
  forwardKinematics(robot.kin, robot.q_rest, data);
  const auto backend = collision::makeBackend("ssl", robot.collision);
  backend->update(data.X_WL);
  collision::QueryOptions options;
  options.query_radius = defaults.warning_zone;
  options.warning_zone = defaults.warning_zone;
  collision::ProximityReport report;
  report.entries.reserve(collision::maxReportEntries(robot.collision));
  backend->query(options, report);
  if (!report.has_min) return;
  const auto& names = robot.kin.link_names;
  robot.rest_min_distance = report.min.distance;
  robot.rest_closest_pair = names[static_cast<std::size_t>(report.min.link_a)] + " and " +
                            names[static_cast<std::size_t>(report.min.link_b)];
  const YAML::Node rest = root["rest_posture"];
  if (!rest || !(report.min.distance < defaults.red_zone)) return;
  std::ostringstream os;
  const double mm = report.min.distance * 1000.0;
  os.setf(std::ios::fixed);
  os.precision(1);
  os << "rest_posture puts " << robot.rest_closest_pair << " " << std::abs(mm)
     << (mm < 0.0 ? " mm into each other" : " mm apart") << ", inside the red zone (" << defaults.red_zone * 1000.0
     << " mm): every run would stop on its first step";
  mf.fail(rest, os.str());
}
}  // namespace

void applyRobotParams(const RobotDescription& robot, ControllerParams& params) {
  for (const auto& [name, value] : robot.params)
    if (const ControllerParamField* f = findControllerParam(name)) params.*f->member = value;
}

std::string restPostureWarning(const RobotDescription& robot, double yellow_zone) {
  if (!(robot.rest_min_distance < yellow_zone)) return "";
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(1);
  os << "warning: " << (robot.files.empty() ? std::string("robot.yaml") : robot.files.front())
     << ": the rest posture puts " << robot.rest_closest_pair << " " << robot.rest_min_distance * 1000.0
     << " mm apart, inside the yellow zone (" << yellow_zone * 1000.0
     << " mm): avoidance acts from the first step";
  return os.str();
}

RobotDescription loadRobot(const std::string& path, const std::string& srdf) {
  std::string file = path;
  if (isDirectory(path)) file = path + "/robot.yaml";
  Manifest mf(file);
  const YAML::Node root = mf.load();
  if (!root.IsMap()) mf.fail(root, "robot.yaml must be a map of keys");
  checkTopLevelKeys(mf, root);

  RobotDescription robot;
  robot.folder = folderOf(file);
  robot.files.push_back(file);
  const UrdfOptions urdf_options = readUrdfOptions(mf, root);
  const std::string urdf = resolve(robot.folder, mf.str(root["urdf"], "urdf"));
  if (urdf_options.floating_root_as_fixed || urdf_options.virtual_base)
    robot.kin = loadUrdf(urdf, urdf_options, &robot.notes);
  else
    robot.kin = loadUrdf(urdf);
  robot.files.push_back(urdf);
  robot.name = root["name"] ? mf.str(root["name"], "name") : robot.kin.name;
  robot.notes.insert(robot.notes.end(), robot.kin.notes.begin(), robot.kin.notes.end());

  readEffectors(mf, root, robot);
  const KinematicModel& kin = robot.kin;

  if (root["walking_joints"]) robot.walking_q = jointList(mf, kin, root["walking_joints"], "walking_joints");
  else if (urdf_options.virtual_base)
    for (const std::string& j : virtualBaseJoints()) robot.walking_q.push_back(kin.qIndex(j));

  readMovableJoints(mf, root, robot);
  checkEffectorsMovable(mf, root, robot);
  if (root["upper_body_joints"])
    robot.upper_body_q = jointList(mf, kin, root["upper_body_joints"], "upper_body_joints");

  robot.q_rest = readRestPosture(mf, root, kin);
  robot.w_diag = readWeights(mf, root, kin);
  readRobotParams(mf, root, robot);
  readMotionLimits(mf, root, robot);

  readCollisionModel(mf, root, srdf, robot);
  // Pairs that no movable joint can move relative to each other (both links
  // moved by exactly the same movable joints: the same rigid body once the
  // locked joints hold) keep a constant distance. Checking them only costs
  // time, and one resting inside the yellow or red zone would hold the
  // avoidance (or the emergency stop) on for ever, so they are dropped.
  robot.pairs_before_locking = robot.collision.allowed_pairs;
  if (const std::size_t dropped = dropRigidPairs(robot))
    robot.notes.push_back(std::to_string(dropped) + " link pairs dropped: no movable joint moves them relative to each other");
  checkRestPosture(mf, root, robot);
  return robot;
}

}  // namespace sca::control
