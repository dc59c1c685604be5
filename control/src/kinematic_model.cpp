// URDF -> KinematicModel with urdfdom. urdfdom checks the XML and the tree;
// we add the checks it lacks (joint types we support, zero axes, limits, NaN)
// and keep the document's order of children, which urdfdom loses.
#include <sca/collision/input_file.hpp>
#include <sca/collision/utf8.hpp>
#include <sca/collision/xml_depth.hpp>
#include <sca/control/kinematic_model.hpp>

#include "urdf_scan.hpp"

#include <console_bridge/console.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <mutex>
#include <sstream>
#include <unordered_map>

namespace sca::control {

int KinematicModel::linkIndex(const std::string& link) const {
  for (std::size_t i = 0; i < link_names.size(); ++i)
    if (link_names[i] == link) return static_cast<int>(i);
  return -1;
}

int KinematicModel::qIndex(const std::string& joint) const {
  for (std::size_t i = 0; i < q_names.size(); ++i)
    if (q_names[i] == joint) return static_cast<int>(i);
  return -1;
}

int KinematicModel::jointIndex(const std::string& joint) const {
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == joint) return static_cast<int>(i);
  return -1;
}

bool KinematicModel::moves(int i, int link) const {
  if (link < 0 || link >= static_cast<int>(supports.size()) || i < 0 || i >= nq) return false;
  return supports[static_cast<std::size_t>(link)][static_cast<std::size_t>(i)] != 0;
}

int addFixedFrame(KinematicModel& kin, const std::string& name, int parent_link, const Pose& X_PF) {
  if (kin.linkIndex(name) >= 0) throw ModelError(kin.name + ": frame '" + name + "': a link of that name exists");
  if (parent_link < 0 || parent_link >= static_cast<int>(kin.link_names.size()))
    throw ModelError(kin.name + ": frame '" + name + "': unknown parent link");
  const int id = static_cast<int>(kin.link_names.size());
  Joint j;
  j.name = name + "_fixed";
  j.type = JointType::Fixed;
  j.parent_link = parent_link;
  j.child_link = id;
  j.X_PJ = X_PF;
  kin.link_names.push_back(name);
  kin.parent_link.push_back(parent_link);
  kin.parent_joint.push_back(static_cast<int>(kin.joints.size()));
  kin.joints.push_back(j);  // last: after its parent's joint, the order stays topological
  if (!kin.link_inertial.empty()) kin.link_inertial.emplace_back();
  const auto p = static_cast<std::size_t>(parent_link);
  kin.supports.push_back(kin.supports[p]);
  kin.direct_supports.push_back(kin.direct_supports[p]);
  kin.path_followers.push_back(kin.path_followers[p]);
  return id;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Collects urdfdom's console_bridge messages instead of printing them.
class CaptureHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error.empty()) first_error = text;
  }
  std::string first_error;
};

/// Runs urdfdom with its console output captured; the handler is global in
/// console_bridge, so loads are serialised.
urdf::ModelInterfaceSharedPtr parseCaptured(const std::string& xml, std::string& error) {
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  CaptureHandler handler;
  console_bridge::OutputHandler* previous = console_bridge::getOutputHandler();
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {  // urdfdom throws on some malformed numbers
    if (handler.first_error.empty()) handler.first_error = e.what();
    model.reset();
  }
  console_bridge::useOutputHandler(previous);
  error = handler.first_error;
  return model;
}

/// urdfdom's message in our words where it passes on its XML parser's
/// ("Error parsing Element.", "Error document empty.") or its number
/// parser's ("Unable to parse component [x] to a double ..."); its own
/// messages about the robot (which name the link or joint) are kept.
std::string urdfdomProblem(const std::string& error) {
  const auto has = [&](const char* s) { return error.find(s) != std::string::npos; };
  if (has("document empty") || has("Could not find the 'robot' element") || has("Could not find the robot element"))
    return "not a URDF: no <robot> element";
  if (error.rfind("Error", 0) == 0 && !has("[")) return "malformed XML (an element or attribute is broken or not closed)";
  const std::size_t c = error.find("Unable to parse component [");
  if (c != std::string::npos) {
    const std::size_t b = c + 27, e = error.find(']', b);
    return "'" + error.substr(b, e == std::string::npos ? std::string::npos : e - b) + "' is not a finite number";
  }
  return error;
}

class Builder {
 public:
  Builder(const std::string& xml, const std::string& source)
      : source_(source), xml_(xml), scan_(detail::scanUrdf(xml)) {}

  [[noreturn]] void fail(int line, const std::string& problem) const {
    std::ostringstream os;
    os << source_;
    if (line > 0) os << ':' << line;
    os << ": " << collision::printable(problem);
    throw ModelError(os.str());
  }
  int jointLine(const std::string& joint) const {
    auto it = scan_.joints.find(joint);
    return it == scan_.joints.end() ? 0 : it->second.line;
  }
  int linkLine(const std::string& link) const {
    auto it = scan_.links.find(link);
    return it == scan_.links.end() ? 0 : it->second.line;
  }
  int jointOrder(const std::string& joint) const {
    auto it = scan_.joints.find(joint);
    return it == scan_.joints.end() ? std::numeric_limits<int>::max() : it->second.order;
  }

  /// urdfdom's messages name the offending element or value in [brackets] or
  /// (parentheses) but give no line: find it in the text. XML syntax errors
  /// take the scanner's first mismatched tag.
  int lineOfMessage(const std::string& message) const {
    std::vector<std::string> tokens;
    for (std::size_t pos = 0; pos < message.size(); ++pos) {
      const char open = message[pos];
      if (open != '[' && open != '(') continue;
      const std::size_t end = message.find(open == '[' ? ']' : ')', pos);
      if (end == std::string::npos) break;
      tokens.push_back(message.substr(pos + 1, end - pos - 1));
      pos = end;
    }
    for (const std::string& t : tokens) {
      if (int l = jointLine(t)) return l;
      if (int l = linkLine(t)) return l;
    }
    for (const std::string& t : tokens)
      if (int l = detail::lineOfAttributeValue(xml_, t)) return l;
    return scan_.syntax_error_line;
  }

  KinematicModel build(const urdf::ModelInterface& urdf) {
    KinematicModel m;
    m.name = urdf.getName();
    checkSupported(urdf);
    const urdf::LinkConstSharedPtr root = urdf.getRoot();
    if (!root) fail(0, "no root link");
    // Depth-first, children in document order: parents come before children
    // and the order is the same on every machine (urdfdom's own child lists
    // follow std::map order of joint names).
    std::vector<urdf::LinkConstSharedPtr> stack{root};
    std::vector<int> stack_parent{-1};
    std::vector<urdf::JointConstSharedPtr> stack_joint{nullptr};
    while (!stack.empty()) {
      const urdf::LinkConstSharedPtr link = stack.back();
      const int parent = stack_parent.back();
      const urdf::JointConstSharedPtr via = stack_joint.back();
      stack.pop_back();
      stack_parent.pop_back();
      stack_joint.pop_back();
      const int id = static_cast<int>(m.link_names.size());
      m.link_names.push_back(link->name);
      m.parent_link.push_back(parent);
      m.link_inertial.push_back(makeInertial(*link));
      if (via) {
        m.parent_joint.push_back(static_cast<int>(m.joints.size()));
        m.joints.push_back(makeJoint(*via, parent, id, m));
      } else {
        m.parent_joint.push_back(-1);
      }
      std::vector<urdf::JointSharedPtr> children = link->child_joints;
      std::stable_sort(children.begin(), children.end(), [this](const auto& a, const auto& b) {
        return jointOrder(a->name) < jointOrder(b->name);
      });
      for (auto it = children.rbegin(); it != children.rend(); ++it) {  // reversed: stack
        stack.push_back(urdf.getLink((*it)->child_link_name));
        stack_parent.push_back(id);
        stack_joint.push_back(*it);
      }
    }
    // urdfdom accepts a joint cycle that is detached from the root (e.g. world
    // plus a -> b -> c -> a): its links never appear in the tree walk above.
    if (m.link_names.size() != urdf.links_.size()) {
      std::string first;
      int first_line = std::numeric_limits<int>::max();
      for (const auto& kv : urdf.links_) {
        if (std::find(m.link_names.begin(), m.link_names.end(), kv.first) != m.link_names.end()) continue;
        const int line = linkLine(kv.first);
        if (first.empty() || (line > 0 && line < first_line)) {
          first = kv.first;
          first_line = line > 0 ? line : first_line;
        }
      }
      fail(linkLine(first), "link '" + first + "' is not connected to the root link '" + root->name +
                                "' (a cycle of joints?)");
    }
    m.root_link = 0;
    m.nq = static_cast<int>(m.q_names.size());
    resolveMimics(m);
    limitMastersByFollowers(m);
    m.q_lower.resize(m.nq);
    m.q_upper.resize(m.nq);
    m.qdot_max.resize(m.nq);
    m.effort_max.resize(m.nq);
    m.damping.resize(m.nq);
    for (int i = 0; i < m.nq; ++i) {
      m.q_lower[i] = lower_[static_cast<std::size_t>(i)];
      m.q_upper[i] = upper_[static_cast<std::size_t>(i)];
      m.qdot_max[i] = velocity_[static_cast<std::size_t>(i)];
      m.effort_max[i] = effort_[static_cast<std::size_t>(i)];
      m.damping[i] = damping_[static_cast<std::size_t>(i)];
    }
    // supports[link][i]: joint i, or a follower of it, lies on the path root
    // -> link (parents first); direct_supports: joint i itself.
    const std::size_t nl = m.link_names.size();
    m.supports.assign(nl, std::vector<char>(static_cast<std::size_t>(m.nq), 0));
    m.direct_supports = m.supports;
    m.path_followers.assign(nl, {});
    for (std::size_t l = 1; l < nl; ++l) {
      const auto parent = static_cast<std::size_t>(m.parent_link[l]);
      m.supports[l] = m.supports[parent];
      m.direct_supports[l] = m.direct_supports[parent];
      m.path_followers[l] = m.path_followers[parent];
      const Joint& j = m.joints[static_cast<std::size_t>(m.parent_joint[l])];
      if (j.q_index >= 0) {
        m.supports[l][static_cast<std::size_t>(j.q_index)] = 1;
        m.direct_supports[l][static_cast<std::size_t>(j.q_index)] = 1;
      } else if (j.mimic_slot >= 0) {
        m.supports[l][static_cast<std::size_t>(j.mimic_q)] = 1;
        m.path_followers[l].push_back(j.mimic_slot);
      }
    }
    return m;
  }

 private:
  void checkSupported(const urdf::ModelInterface& urdf) const {
    // Iterate in document order so the first bad joint is reported.
    std::vector<urdf::JointSharedPtr> joints;
    for (const auto& kv : urdf.joints_) joints.push_back(kv.second);
    std::stable_sort(joints.begin(), joints.end(), [this](const auto& a, const auto& b) {
      return jointOrder(a->name) < jointOrder(b->name);
    });
    for (const auto& j : joints) {
      const int line = jointLine(j->name);
      if (j->mimic && j->type != urdf::Joint::FIXED) {
        const urdf::JointMimic& mm = *j->mimic;
        if (!std::isfinite(mm.multiplier) || !std::isfinite(mm.offset))
          fail(line, "joint '" + j->name + "': mimic multiplier and offset must be finite numbers");
        if (mm.joint_name == j->name) fail(line, "joint '" + j->name + "' mimics itself");
        const auto master = urdf.joints_.find(mm.joint_name);
        if (master == urdf.joints_.end())
          fail(line, "joint '" + j->name + "' mimics '" + mm.joint_name + "': no joint of that name");
        if (master->second->type == urdf::Joint::FIXED)
          fail(line, "joint '" + j->name + "' mimics '" + mm.joint_name + "': a fixed joint");
      }
      if (j->type == urdf::Joint::FLOATING)
        fail(line, "joint '" + j->name + "' is floating: not supported (model the base as "
                   "prismatic/revolute joints)");
      if (j->type == urdf::Joint::PLANAR) fail(line, "joint '" + j->name + "' is planar: not supported");
      if (j->type == urdf::Joint::UNKNOWN) fail(line, "joint '" + j->name + "' has an unknown type");
    }
  }

  static bool finite3(const urdf::Vector3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
  }

  /// The link's <inertial>, checked (finite, mass >= 0, a rotation); absent: given = false.
  LinkInertial makeInertial(const urdf::Link& link) const {
    LinkInertial li;
    if (!link.inertial) return li;
    const urdf::Inertial& u = *link.inertial;
    const int line = linkLine(link.name);
    double qx, qy, qz, qw;
    u.origin.rotation.getQuaternion(qx, qy, qz, qw);
    const double vals[] = {u.mass, u.ixx, u.ixy, u.ixz, u.iyy, u.iyz, u.izz, qx, qy, qz, qw};
    for (double v : vals)
      if (!std::isfinite(v)) fail(line, "link '" + link.name + "': inertial is not finite");
    if (!finite3(u.origin.position)) fail(line, "link '" + link.name + "': inertial origin is not finite");
    if (u.mass < 0.0) fail(line, "link '" + link.name + "': inertial mass is negative");
    const Eigen::Quaterniond quat(qw, qx, qy, qz);
    if (std::abs(quat.norm() - 1.0) > 1e-6) fail(line, "link '" + link.name + "': inertial rotation is not a rotation");
    li.given = true;
    li.mass = u.mass;
    li.X_LI.linear() = quat.normalized().toRotationMatrix();
    li.X_LI.translation() = Vec3(u.origin.position.x, u.origin.position.y, u.origin.position.z);
    li.I_I << u.ixx, u.ixy, u.ixz, u.ixy, u.iyy, u.iyz, u.ixz, u.iyz, u.izz;
    return li;
  }

  Joint makeJoint(const urdf::Joint& u, int parent, int child, KinematicModel& m) {
    const int line = jointLine(u.name);
    Joint j;
    j.name = u.name;
    j.parent_link = parent;
    j.child_link = child;
    const urdf::Pose& o = u.parent_to_joint_origin_transform;
    double qx, qy, qz, qw;
    o.rotation.getQuaternion(qx, qy, qz, qw);
    if (!finite3(o.position) || !std::isfinite(qx) || !std::isfinite(qy) || !std::isfinite(qz) ||
        !std::isfinite(qw))
      fail(line, "joint '" + u.name + "': origin is not finite");
    const Eigen::Quaterniond quat(qw, qx, qy, qz);
    if (std::abs(quat.norm() - 1.0) > 1e-6) fail(line, "joint '" + u.name + "': origin rotation is not a rotation");
    j.X_PJ = Pose::Identity();
    j.X_PJ.linear() = quat.normalized().toRotationMatrix();
    j.X_PJ.translation() = Vec3(o.position.x, o.position.y, o.position.z);
    switch (u.type) {
      case urdf::Joint::REVOLUTE: j.type = JointType::Revolute; break;
      case urdf::Joint::CONTINUOUS: j.type = JointType::Continuous; break;
      case urdf::Joint::PRISMATIC: j.type = JointType::Prismatic; break;
      default: j.type = JointType::Fixed; break;  // others were rejected in checkSupported
    }
    if (j.type == JointType::Fixed) return j;

    const Vec3 axis(u.axis.x, u.axis.y, u.axis.z);
    if (!finite3(u.axis)) fail(line, "joint '" + u.name + "': axis is not finite");
    if (axis.norm() < 1e-9) fail(line, "joint '" + u.name + "': axis is zero");
    // Scaled by its largest component first: the norm of (1e308, 1e308, 0)
    // overflows to inf, and normalizing by it would give a zero axis.
    j.axis_J = (axis / axis.cwiseAbs().maxCoeff()).normalized();

    double lo = -kInf, hi = kInf, vel = kInf, effort = kInf, damping = 0.0;
    if (u.dynamics && std::isfinite(u.dynamics->damping) && u.dynamics->damping > 0.0) damping = u.dynamics->damping;
    if (u.limits) {
      const urdf::JointLimits& lim = *u.limits;
      if (!std::isfinite(lim.velocity) || lim.velocity < 0)
        fail(line, "joint '" + u.name + "': velocity limit must be a finite number >= 0");
      // velocity="0" is how many hand-written URDFs say "not given": read as unlimited.
      if (lim.velocity > 0) vel = lim.velocity;
      // Same reading for effort="0" (and urdfdom's default when absent).
      if (std::isfinite(lim.effort) && lim.effort > 0) effort = lim.effort;
      if (j.type != JointType::Continuous) {
        if (std::isnan(lim.lower) || std::isnan(lim.upper))
          fail(line, "joint '" + u.name + "': position limit is NaN");
        if (lim.lower > lim.upper) {
          std::ostringstream os;
          os << "joint '" << u.name << "': lower limit " << lim.lower << " above upper limit " << lim.upper;
          fail(line, os.str());
        }
        lo = lim.lower;
        hi = lim.upper;
      }
    } else if (j.type != JointType::Continuous) {
      fail(line, "joint '" + u.name + "': <limit> missing");  // urdfdom also insists
    }
    if (u.mimic) {
      // Not a DOF: resolveMimics ties it to its master once every joint is known.
      j.mimic_master = u.mimic->joint_name;
      j.mimic_multiplier = u.mimic->multiplier;
      j.mimic_offset = u.mimic->offset;
      j.mimic_slot = static_cast<int>(m.followers.size());
      m.followers.push_back(static_cast<int>(m.joints.size()));
      follower_limits_.push_back({lo, hi, vel});
      return j;
    }
    j.q_index = static_cast<int>(m.q_names.size());
    m.q_names.push_back(u.name);
    m.joint_of_q.push_back(static_cast<int>(m.joints.size()));
    lower_.push_back(lo);
    upper_.push_back(hi);
    velocity_.push_back(vel);
    effort_.push_back(effort);
    damping_.push_back(damping);
    return j;
  }

  /// Each follower's independent joint and composed multiplier and offset:
  /// f = m1 * g + o1 with g = m2 * q + o2 gives f = m1 m2 q + (m1 o2 + o1).
  /// A cycle of followers has no independent joint: an error.
  void resolveMimics(KinematicModel& m) const {
    // The URDF's own multipliers and offsets: the loop below overwrites them
    // with the composed ones, which a later follower must not compose again.
    std::vector<std::pair<double, double>> own(m.joints.size());
    for (std::size_t k = 0; k < m.joints.size(); ++k) own[k] = {m.joints[k].mimic_multiplier, m.joints[k].mimic_offset};
    for (int ji : m.followers) {
      Joint& f = m.joints[static_cast<std::size_t>(ji)];
      double mult = f.mimic_multiplier, off = f.mimic_offset;
      std::string master = f.mimic_master;
      std::vector<int> seen{ji};
      for (;;) {
        const int mi = m.jointIndex(master);
        if (mi < 0) fail(jointLine(f.name), "joint '" + f.name + "' mimics '" + master + "': no joint of that name");
        const Joint& g = m.joints[static_cast<std::size_t>(mi)];
        if (g.q_index >= 0) {
          f.mimic_q = g.q_index;
          break;
        }
        if (g.mimic_slot < 0) fail(jointLine(f.name), "joint '" + f.name + "' mimics '" + master + "': a fixed joint");
        if (std::find(seen.begin(), seen.end(), mi) != seen.end())
          fail(jointLine(f.name), "joint '" + f.name + "': its mimic joints form a cycle through '" + g.name + "'");
        seen.push_back(mi);
        off = mult * own[static_cast<std::size_t>(mi)].second + off;
        mult = mult * own[static_cast<std::size_t>(mi)].first;
        master = g.mimic_master;
      }
      f.mimic_multiplier = mult;
      f.mimic_offset = off;
    }
  }

  /// A follower f = m q + o stays within its own [lo_f, hi_f] when q lies in
  /// [(lo_f - o) / m, (hi_f - o) / m] (ends swapped for m < 0): the master's
  /// range is narrowed to it, and the master's velocity limit to v_f / |m|.
  /// A follower limit that would leave the master a single point or nothing
  /// contradicts the mimic (pr2's r_parallel_root joints: multiplier -1, own
  /// limit [0, 0.548]); it is ignored with a note. Followers themselves are
  /// never clamped.
  void limitMastersByFollowers(KinematicModel& m) {
    for (std::size_t s = 0; s < m.followers.size(); ++s) {
      const Joint& f = m.joints[static_cast<std::size_t>(m.followers[s])];
      const FollowerLimits& fl = follower_limits_[s];
      const auto q = static_cast<std::size_t>(f.mimic_q);
      const double mult = f.mimic_multiplier, off = f.mimic_offset;
      if (mult == 0.0) continue;  // constant: the master is free
      if (std::isfinite(fl.velocity)) velocity_[q] = std::min(velocity_[q], fl.velocity / std::abs(mult));
      double lo = (fl.lower - off) / mult, hi = (fl.upper - off) / mult;
      if (mult < 0) std::swap(lo, hi);
      const double new_lo = std::max(lower_[q], lo), new_hi = std::min(upper_[q], hi);
      const bool had_motion = upper_[q] > lower_[q];
      if (new_hi > new_lo || (!had_motion && new_hi >= new_lo)) {
        lower_[q] = new_lo;
        upper_[q] = new_hi;
        continue;
      }
      std::ostringstream os;
      os << source_;
      if (const int line = jointLine(f.name)) os << ':' << line;
      os << ": joint '" << f.name << "' follows '" << m.q_names[q] << "' (x " << mult << (off < 0 ? " - " : " + ")
         << std::abs(off) << "): its limit [" << fl.lower << ", " << fl.upper << "] leaves '" << m.q_names[q]
         << "' no motion in [" << lower_[q] << ", " << upper_[q] << "]; that limit is ignored";
      m.notes.push_back(collision::printable(os.str()));
    }
  }

  struct FollowerLimits {
    double lower, upper, velocity;
  };

  std::string source_;
  const std::string& xml_;
  detail::UrdfScan scan_;
  std::vector<double> lower_, upper_, velocity_, effort_, damping_;
  std::vector<FollowerLimits> follower_limits_;  ///< mimic slot -> the follower's own limits
};

}  // namespace

KinematicModel parseUrdf(const std::string& xml, const std::string& source) {
  Builder builder(xml, source);
  if (const std::size_t bad = collision::invalidUtf8Offset(xml); bad != std::string::npos)
    builder.fail(collision::lineOf(xml, bad), collision::invalidUtf8Problem(xml, bad));
  // Before urdfdom: its XML parser recurses per element.
  if (const int deep = collision::xmlDepthExceededLine(xml)) builder.fail(deep, collision::xmlDepthProblem());
  std::string error;
  const urdf::ModelInterfaceSharedPtr urdf = parseCaptured(xml, error);
  if (!urdf) {
    if (error.empty()) error = "not a valid URDF";
    // Keep the message on one line.
    std::replace(error.begin(), error.end(), '\n', ' ');
    const int line = builder.lineOfMessage(error);
    builder.fail(line, urdfdomProblem(error));
  }
  return builder.build(*urdf);
}

KinematicModel loadUrdf(const std::string& path) {
  std::string xml;
  const collision::InputCheck c = collision::readInputFile(path, collision::InputKind::urdf, xml);
  if (c.status == collision::InputStatus::refused) throw ModelError(c.problem);
  if (c.status != collision::InputStatus::ok) throw ModelError(collision::printable(path) + ": cannot open file");
  return parseUrdf(xml, path);
}

}  // namespace sca::control
