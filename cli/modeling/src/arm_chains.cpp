// guessArms / writeManifest (see arm_chains.hpp).
#include <sca/modeling/arm_chains.hpp>
#include <sca/control/kinematics.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>

namespace sca::modeling {
using namespace control;  // the robot types (KinematicModel, Vec3, ...) of sca::control
namespace {

std::vector<std::vector<int>> childrenOf(const KinematicModel& kin) {
  std::vector<std::vector<int>> ch(kin.link_names.size());
  for (std::size_t l = 0; l < kin.link_names.size(); ++l)
    if (kin.parent_link[l] >= 0) ch[static_cast<std::size_t>(kin.parent_link[l])].push_back(static_cast<int>(l));
  return ch;
}

int movingJointsBelow(const KinematicModel& kin, const std::vector<std::vector<int>>& ch, int link) {
  int best = 0;
  for (int c : ch[static_cast<std::size_t>(link)]) {
    const int own = kin.joints[static_cast<std::size_t>(kin.parent_joint[static_cast<std::size_t>(c)])].q_index >= 0;
    best = std::max(best, own + movingJointsBelow(kin, ch, c));
  }
  return best;
}

/// Follows a limb from its first link: down the child with the most moving
/// joints below; collects the moving joints; stops at the end of the chain.
int limbEnd(const KinematicModel& kin, const std::vector<std::vector<int>>& ch, int first, std::vector<int>& q) {
  int link = first;
  for (;;) {
    const int qi = kin.joints[static_cast<std::size_t>(kin.parent_joint[static_cast<std::size_t>(link)])].q_index;
    if (qi >= 0) q.push_back(qi);
    const auto& c = ch[static_cast<std::size_t>(link)];
    if (c.empty()) return link;
    int best = -1, best_n = -1;
    for (int x : c) {
      const int own = kin.joints[static_cast<std::size_t>(kin.parent_joint[static_cast<std::size_t>(x)])].q_index >= 0;
      const int n = own + movingJointsBelow(kin, ch, x);
      if (n > best_n) best_n = n, best = x;
    }
    if (best_n == 0 && c.size() != 1) return link;  // only fixed branches left: stop at the wrist
    link = best;
  }
}

}  // namespace

ArmGuess guessArms(const KinematicModel& kin) {
  const auto ch = childrenOf(kin);
  KinematicData data(kin);
  forwardKinematics(kin, VecX::Zero(kin.nq), data);
  ArmGuess g;
  double best_z = -1e300;
  std::vector<int> limbs_of_best;
  for (std::size_t l = 0; l < kin.link_names.size(); ++l) {
    std::vector<int> limbs;
    for (int c : ch[l]) {
      const int own = kin.joints[static_cast<std::size_t>(kin.parent_joint[static_cast<std::size_t>(c)])].q_index >= 0;
      if (own + movingJointsBelow(kin, ch, c) >= 3) limbs.push_back(c);
    }
    const double z = data.X_WL[l].translation().z();
    // Ties go to the later (deeper) link: a torso often sits at the pelvis origin.
    if (limbs.size() >= 2 && z >= best_z - 1e-9) best_z = z, g.torso_link = static_cast<int>(l), limbs_of_best = limbs;
  }
  if (g.torso_link < 0)
    throw ModelError(kin.name + ": no link branches into two limbs of >= 3 joints: give the effectors and chains");
  // The two limbs whose ends are farthest apart sideways.
  std::vector<std::vector<int>> q(limbs_of_best.size());
  std::vector<int> end(limbs_of_best.size());
  for (std::size_t i = 0; i < limbs_of_best.size(); ++i) end[i] = limbEnd(kin, ch, limbs_of_best[i], q[i]);
  std::size_t a = 0, b = 1;
  double sep = -1;
  for (std::size_t i = 0; i < end.size(); ++i)
    for (std::size_t j = i + 1; j < end.size(); ++j) {
      const double s = std::abs(data.X_WL[static_cast<std::size_t>(end[i])].translation().y() -
                                data.X_WL[static_cast<std::size_t>(end[j])].translation().y());
      if (s > sep) sep = s, a = i, b = j;
    }
  // Left and right: from the names when they say (left/l_ vs right/r_), else
  // +y is left (REP 103). iCub's root frame has y to the right, its names win.
  auto side = [&](int link) {
    std::string n = kin.link_names[static_cast<std::size_t>(link)];
    for (char& c : n) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (n.find("left") != std::string::npos || n.rfind("l_", 0) == 0) return 1;
    if (n.find("right") != std::string::npos || n.rfind("r_", 0) == 0) return -1;
    return 0;
  };
  const int sa = side(end[a]), sb = side(end[b]);
  if (sa != 0 && sb == -sa) {
    if (sa < 0) std::swap(a, b);
  } else if (data.X_WL[static_cast<std::size_t>(end[a])].translation().y() <
             data.X_WL[static_cast<std::size_t>(end[b])].translation().y()) {
    std::swap(a, b);
  }
  g.arm_q[0] = q[a];
  g.arm_q[1] = q[b];
  g.hand_link[0] = end[a];
  g.hand_link[1] = end[b];
  for (int l = g.torso_link; l >= 0 && kin.parent_joint[static_cast<std::size_t>(l)] >= 0; l = kin.parent_link[static_cast<std::size_t>(l)]) {
    const int qi = kin.joints[static_cast<std::size_t>(kin.parent_joint[static_cast<std::size_t>(l)])].q_index;
    if (qi >= 0) g.torso_q.insert(g.torso_q.begin(), qi);
  }
  std::ostringstream os;
  os << "torso '" << kin.link_names[static_cast<std::size_t>(g.torso_link)] << "' (" << g.torso_q.size()
     << " joints from the root), left hand '" << kin.link_names[static_cast<std::size_t>(g.hand_link[0])] << "' ("
     << g.arm_q[0].size() << " joints), right hand '" << kin.link_names[static_cast<std::size_t>(g.hand_link[1])]
     << "' (" << g.arm_q[1].size() << " joints); other joints hold their rest posture";
  g.explanation = os.str();
  return g;
}

int jointsMovingHandOrigin(const KinematicModel& kin, const ArmGuess& arms, int side) {
  // Judged at two postures, q = 0 (clamped into the limits) and the middle of
  // every range: a stretched arm at q = 0 has its yaw axes through the hand.
  VecX q0 = VecX::Zero(kin.nq), q_mid = VecX::Zero(kin.nq);
  for (int i = 0; i < kin.nq; ++i) {
    q0[i] = std::clamp(0.0, kin.q_lower[i], kin.q_upper[i]);
    q_mid[i] = std::isfinite(kin.q_lower[i]) && std::isfinite(kin.q_upper[i]) ? 0.5 * (kin.q_lower[i] + kin.q_upper[i])
                                                                              : q0[i];
  }
  KinematicData data(kin);
  std::vector<char> moves(arms.arm_q[side].size(), 0);
  for (const VecX* q : {&q0, &q_mid}) {
    forwardKinematics(kin, *q, data);
    const Vec3 p = data.X_WL[static_cast<std::size_t>(arms.hand_link[side])].translation();
    for (std::size_t k = 0; k < moves.size(); ++k) {
      const auto i = static_cast<std::size_t>(arms.arm_q[side][k]);
      const Joint& j = kin.joints[static_cast<std::size_t>(kin.joint_of_q[i])];
      if (j.type == JointType::Prismatic || (p - data.origin_W[i]).cross(data.axis_W[i]).norm() > 1e-3) moves[k] = 1;
    }
  }
  return static_cast<int>(std::count(moves.begin(), moves.end(), 1));
}

void placeHandPoints(ArmGuess& arms, const KinematicModel& kin, const ModelFit& fit) {
  for (int side = 0; side < 2; ++side) {
    const int link = arms.hand_link[side];
    const int moving = jointsMovingHandOrigin(kin, arms, side);
    if (moving >= 4) continue;
    const std::string& link_name = kin.link_names[static_cast<std::size_t>(link)];
    const auto lf = std::find_if(fit.links.begin(), fit.links.end(), [&](const LinkFit& f) { return f.link == link_name; });
    if (lf == fit.links.end()) continue;
    const collision::Capsule& c = lf->layers.coarse;
    const Vec3 end = c.p1.norm() >= c.p0.norm() ? c.p1 : c.p0;
    if (end.norm() < 0.02) continue;
    std::string name = side == 0 ? "left_hand" : "right_hand";
    if (kin.linkIndex(name) >= 0) name = link_name + "_tip";
    for (int k = 2; kin.linkIndex(name) >= 0; ++k) name = link_name + "_tip" + std::to_string(k);
    arms.hand_point[side] = end;
    arms.hand_point_name[side] = name;
    std::ostringstream os;
    os << "; " << (side == 0 ? "left" : "right") << " hand point '" << name << "': the far end of the capsule of '" << link_name
       << "', " << end.norm() << " m from its origin (only " << moving << " arm joints move the origin)";
    arms.explanation += os.str();
  }
}

void writeManifest(const std::string& path, const std::string& name, const std::string& urdf,
                   const std::string& collision, const KinematicModel& kin, const ArmGuess& arms, bool virtual_base) {
  std::ofstream os(path);
  if (!os) throw ModelError(path + ": cannot write file");
  auto list = [&](const std::vector<int>& q) {
    std::string s = "[";
    for (std::size_t i = 0; i < q.size(); ++i) s += (i ? ", " : "") + kin.q_names[static_cast<std::size_t>(q[i])];
    return s + "]";
  };
  std::vector<int> upper = arms.torso_q;
  upper.insert(upper.end(), arms.arm_q[0].begin(), arms.arm_q[0].end());
  upper.insert(upper.end(), arms.arm_q[1].begin(), arms.arm_q[1].end());
  os << "# Written by `sca fit --manifest`: " << arms.explanation << ".\n"
     << "name: " << name << "\n"
     << "urdf: " << urdf << "\n"
     << "collision: " << collision << "\n"
     << "floating_root: fixed\n";
  if (virtual_base) os << "virtual_base: true\n";
  os << "effectors:\n";
  for (int side = 0; side < 2; ++side) {
    const std::string& link = kin.link_names[static_cast<std::size_t>(arms.hand_link[side])];
    if (arms.hand_point_name[side].empty()) {
      os << "  - " << link << "\n";
      continue;
    }
    const Vec3& x = arms.hand_point[side];
    os << "  - {name: " << arms.hand_point_name[side] << ", link: " << link << ", xyz: [" << x.x() << ", " << x.y()
       << ", " << x.z() << "]}\n";
  }
  os << "# The joints the controller may move; the others hold the rest posture.\n"
     << "chains:\n";
  if (!arms.torso_q.empty()) os << "  torso: " << list(arms.torso_q) << "\n";
  os << "  left_arm: " << list(arms.arm_q[0]) << "\n"
     << "  right_arm: " << list(arms.arm_q[1]) << "\n"
     << "upper_body_joints: " << list(upper) << "\n";
  if (!os) throw ModelError(path + ": write failed");
}

}  // namespace sca::modeling
