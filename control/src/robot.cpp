// loadRobot: the model manifest robot.yaml -> RobotDescription. The manifest is
// validated strictly (unknown keys, unknown names, NaN, limits); every error is
// one line "file:line: problem".
#include <sca/collision/sidecar.hpp>
#include <sca/control/robot.hpp>

#include <yaml-cpp/yaml.h>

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
    os << ": " << problem;
    throw ModelError(os.str());
  }
  [[noreturn]] void fail(const std::string& problem) const { throw ModelError(file_ + ": " + problem); }

  YAML::Node load() const {
    std::ifstream in(file_);
    if (!in) fail("cannot open file");
    try {
      return YAML::Load(in);
    } catch (const YAML::ParserException& e) {
      throw ModelError(file_ + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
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
  for (const Joint& j : kin.joints)
    if (j.name == name) mf.fail(n, what + " '" + name + "' is a fixed joint");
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

RobotDescription loadRobot(const std::string& path, const std::string& srdf) {
  std::string file = path;
  if (isDirectory(path)) file = path + "/robot.yaml";
  Manifest mf(file);
  const YAML::Node root = mf.load();
  if (!root.IsMap()) mf.fail(root, "robot.yaml must be a map of keys");

  static const std::set<std::string> known{"name",      "urdf",           "collision",
                                           "srdf",      "effectors",      "walking_joints",
                                           "upper_body_joints", "rest_posture", "weights"};
  std::set<std::string> seen;
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    if (!known.count(key)) mf.fail(kv.first, "unknown key '" + key + "'");
    if (!seen.insert(key).second) mf.fail(kv.first, "duplicate key '" + key + "'");
  }
  for (const char* required : {"urdf", "collision", "effectors"})
    if (!root[required]) mf.fail(root, std::string("missing key '") + required + "'");

  RobotDescription robot;
  robot.folder = folderOf(file);
  robot.kin = loadUrdf(resolve(robot.folder, mf.str(root["urdf"], "urdf")));
  const KinematicModel& kin = robot.kin;
  robot.name = root["name"] ? mf.str(root["name"], "name") : kin.name;

  // Effectors: links whose origin tracks a target.
  for (const YAML::Node& e : mf.list(root["effectors"], "effectors")) {
    const std::string name = mf.str(e, "effector");
    const int link = kin.linkIndex(name);
    if (link < 0) mf.fail(e, "effector '" + name + "' is not a link of the URDF");
    robot.effector_names.push_back(name);
    robot.effector_links.push_back(link);
  }
  if (robot.effector_links.empty()) mf.fail(root["effectors"], "effectors: the list is empty");

  if (root["walking_joints"]) robot.walking_q = jointList(mf, kin, root["walking_joints"], "walking_joints");
  if (root["upper_body_joints"])
    robot.upper_body_q = jointList(mf, kin, root["upper_body_joints"], "upper_body_joints");

  // Rest posture = default joint centre. Joints not named: 0 when within the
  // limits, else the middle of the range (or the finite limit closest to 0).
  robot.q_rest = VecX::Zero(kin.nq);
  for (int i = 0; i < kin.nq; ++i) {
    const double lo = kin.q_lower[i], hi = kin.q_upper[i];
    if (0.0 < lo || 0.0 > hi)
      robot.q_rest[i] = (std::isfinite(lo) && std::isfinite(hi)) ? 0.5 * (lo + hi) : (0.0 < lo ? lo : hi);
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
      robot.q_rest[i] = v;
    }
  }

  robot.w_diag = VecX::Ones(kin.nq);
  if (const YAML::Node w = root["weights"]) {
    if (!w.IsMap()) mf.fail(w, "weights must be a map joint: value");
    for (const auto& kv : w) {
      const int i = qOf(mf, kin, kv.first, "weights joint");
      const double v = mf.number(kv.second, "weights." + kv.first.Scalar());
      if (v <= 0) mf.fail(kv.second, "weights." + kv.first.Scalar() + " must be > 0");
      robot.w_diag[i] = v;
    }
  }

  // Collision model: sidecar, optional SRDF exclusions, then the pair filter.
  const std::string sidecar = resolve(robot.folder, mf.str(root["collision"], "collision"));
  collision::PairExclusions exclusions;
  robot.collision = collision::readSidecar(sidecar, kin.link_names, exclusions);
  std::string srdf_path;
  if (!srdf.empty())
    srdf_path = srdf;  // the caller's SRDF overrides the manifest's
  else if (root["srdf"])
    srdf_path = resolve(robot.folder, mf.str(root["srdf"], "srdf"));
  if (!srdf_path.empty()) collision::readSrdfExclusions(srdf_path, exclusions);
  try {
    collision::finalizeModel(robot.collision, kin.parent_link, exclusions);
  } catch (const std::invalid_argument& e) {
    throw ModelError(sidecar + ": " + e.what());
  }
  return robot;
}

}  // namespace sca::control
