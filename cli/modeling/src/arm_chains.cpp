// guessArms / writeManifest (see arm_chains.hpp).
#include <sca/collision/output_file.hpp>
#include <sca/modeling/arm_chains.hpp>
#include <sca/control/controller.hpp>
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

/// q index of the joint above `link` (-1: the root, a fixed joint or a mimic follower).
int ownQ(const KinematicModel& kin, int link) {
  const int j = kin.parent_joint[static_cast<std::size_t>(link)];
  return j < 0 ? -1 : kin.joints[static_cast<std::size_t>(j)].q_index;
}

/// True when the joint above `link` moves (an independent joint or a mimic follower).
bool ownMoves(const KinematicModel& kin, int link) {
  const int j = kin.parent_joint[static_cast<std::size_t>(link)];
  return j >= 0 && kin.joints[static_cast<std::size_t>(j)].type != JointType::Fixed;
}

/// True when some joint of the subtree of `link` (its own included) moves.
bool anyMoving(const KinematicModel& kin, const std::vector<std::vector<int>>& ch, int link) {
  if (ownMoves(kin, link)) return true;
  for (int c : ch[static_cast<std::size_t>(link)])
    if (anyMoving(kin, ch, c)) return true;
  return false;
}

int movingJointsBelow(const KinematicModel& kin, const std::vector<std::vector<int>>& ch, int link) {
  int best = 0;
  for (int c : ch[static_cast<std::size_t>(link)])
    best = std::max(best, (ownQ(kin, c) >= 0 ? 1 : 0) + movingJointsBelow(kin, ch, c));
  return best;
}

/// Largest distance from `from` to a link of the subtree of `link` (itself included), at q = 0.
double extentBelow(const std::vector<std::vector<int>>& ch, const KinematicData& data, int link, const Vec3& from) {
  double d = (data.X_WL[static_cast<std::size_t>(link)].translation() - from).norm();
  for (int c : ch[static_cast<std::size_t>(link)]) d = std::max(d, extentBelow(ch, data, c, from));
  return d;
}

/// Follows an arm from its first link: collects the moving joints while the
/// chain leads to exactly one child with moving joints below; stops where it
/// ends or branches into two or more moving sub-chains (fingers, the jaws of a
/// gripper). Then the hand: from the last arm joint's link, down through fixed
/// joints while the chain does not branch. Sets `branch` to the link where
/// the chain branched into fingers (-1: none).
int armEnd(const KinematicModel& kin, const std::vector<std::vector<int>>& ch, int first, std::vector<int>& q,
           int& branch) {
  int link = first, last_moving = first;
  branch = -1;
  for (;;) {
    if (const int qi = ownQ(kin, link); qi >= 0) q.push_back(qi), last_moving = link;
    std::vector<int> moving;
    for (int c : ch[static_cast<std::size_t>(link)])
      if (anyMoving(kin, ch, c)) moving.push_back(c);
    if (moving.empty()) break;
    if (moving.size() >= 2) {
      branch = link;
      break;
    }
    link = moving[0];
  }
  int hand = last_moving;
  while (ch[static_cast<std::size_t>(hand)].size() == 1 && !ownMoves(kin, ch[static_cast<std::size_t>(hand)][0]))
    hand = ch[static_cast<std::size_t>(hand)][0];
  return hand;
}

/// +1 when the name says left (left, l_, L_), -1 right, 0 neither.
int sideOfName(const std::string& name) {
  std::string n = name;
  for (char& c : n) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (n.find("left") != std::string::npos || n.rfind("l_", 0) == 0) return 1;
  if (n.find("right") != std::string::npos || n.rfind("r_", 0) == 0) return -1;
  return 0;
}

bool fingerName(const std::string& name) {
  std::string n = name;
  for (char& c : n) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* w : {"finger", "thumb", "knuckle", "phalan", "tip", "jaw"})
    if (n.find(w) != std::string::npos) return true;
  return false;
}

/// Moving joints on the path from `from` (exclusive; -1: the root) down to `to`, in order.
std::vector<int> pathQ(const KinematicModel& kin, int from, int to) {
  std::vector<int> q;
  for (int l = to; l >= 0 && l != from; l = kin.parent_link[static_cast<std::size_t>(l)])
    if (const int qi = ownQ(kin, l); qi >= 0) q.insert(q.begin(), qi);
  return q;
}

bool isAncestor(const KinematicModel& kin, int a, int link) {
  for (int l = link; l >= 0; l = kin.parent_link[static_cast<std::size_t>(l)])
    if (l == a) return true;
  return false;
}

std::string describe(const KinematicModel& kin, const ArmGuess& g) {
  std::ostringstream os;
  os << "torso '" << kin.link_names[static_cast<std::size_t>(g.torso_link)] << "' (" << g.torso_q.size()
     << " joints from the root), left hand '" << kin.link_names[static_cast<std::size_t>(g.hand_link[0])] << "' ("
     << g.arm_q[0].size() << " joints), right hand '" << kin.link_names[static_cast<std::size_t>(g.hand_link[1])]
     << "' (" << g.arm_q[1].size() << " joints); other joints hold their rest posture";
  return os.str();
}

}  // namespace

int commonAncestor(const KinematicModel& kin, const std::vector<int>& links) {
  if (links.empty()) return kin.root_link;
  int a = links[0];
  for (int l : links)
    while (!isAncestor(kin, a, l)) a = kin.parent_link[static_cast<std::size_t>(a)];
  return a;
}

ArmGuess guessArms(const KinematicModel& kin) {
  const auto ch = childrenOf(kin);
  KinematicData data(kin);
  VecX q0 = VecX::Zero(kin.nq);
  for (int i = 0; i < kin.nq; ++i) q0[i] = std::clamp(0.0, kin.q_lower[i], kin.q_upper[i]);
  forwardKinematics(kin, q0, data);
  // A limb reaches at least 15 % of the robot's size (the diagonal of the box
  // around every link origin): fingers under a palm, however many joints
  // they have, do not make the palm a torso.
  Vec3 lo = data.X_WL[0].translation(), hi = lo;
  for (const Pose& X : data.X_WL) lo = lo.cwiseMin(X.translation()), hi = hi.cwiseMax(X.translation());
  const double min_reach = 0.15 * (hi - lo).norm();
  ArmGuess g;
  double best_z = -1e300;
  std::vector<int> limbs_of_best;
  for (std::size_t l = 0; l < kin.link_names.size(); ++l) {
    std::vector<int> limbs;
    const Vec3 origin = data.X_WL[l].translation();
    for (int c : ch[l])
      if ((ownQ(kin, c) >= 0 ? 1 : 0) + movingJointsBelow(kin, ch, c) >= 3 && extentBelow(ch, data, c, origin) >= min_reach)
        limbs.push_back(c);
    const double z = origin.z();
    // Ties go to the later (deeper) link: a torso often sits at the pelvis origin.
    if (limbs.size() >= 2 && z >= best_z - 1e-9) best_z = z, g.torso_link = static_cast<int>(l), limbs_of_best = limbs;
  }
  if (g.torso_link < 0)
    throw ModelError(kin.name + ": no link branches into two limbs of >= 3 joints: give the hands (fit --hands L,R)");
  // The two limbs whose hands are farthest apart sideways.
  const std::size_t n = limbs_of_best.size();
  std::vector<std::vector<int>> q(n);
  std::vector<int> end(n), branch(n);
  for (std::size_t i = 0; i < n; ++i) end[i] = armEnd(kin, ch, limbs_of_best[i], q[i], branch[i]);
  auto sep = [&](std::size_t i, std::size_t j) {
    return std::abs(data.X_WL[static_cast<std::size_t>(end[i])].translation().y() -
                    data.X_WL[static_cast<std::size_t>(end[j])].translation().y());
  };
  std::size_t a = 0, b = 1;
  double best = -1, second = -1;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const double s = sep(i, j);
      if (s > best) second = best, best = s, a = i, b = j;
      else if (s > second) second = s;
    }
  // Left and right: from the names when they say (left/l_ vs right/r_), else
  // +y is left (REP 103). iCub's root frame has y to the right, its names win.
  const int sa = sideOfName(kin.link_names[static_cast<std::size_t>(end[a])]);
  const int sb = sideOfName(kin.link_names[static_cast<std::size_t>(end[b])]);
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
  g.torso_q = pathQ(kin, -1, g.torso_link);
  g.explanation = describe(kin, g);
  // Doubtful guesses: another pair of limbs nearly as far apart, arms of
  // different lengths, fingers on one side only, a hand named like a finger.
  std::vector<std::string> doubts;
  if (n > 2 && second >= 0.8 * best) doubts.push_back("another pair of limbs is nearly as far apart sideways");
  if (g.arm_q[0].size() != g.arm_q[1].size()) doubts.push_back("the arms have different numbers of joints");
  if ((branch[a] < 0) != (branch[b] < 0)) doubts.push_back("only one arm ends in fingers");
  for (int side = 0; side < 2; ++side)
    if (fingerName(kin.link_names[static_cast<std::size_t>(g.hand_link[side])]))
      doubts.push_back("hand '" + kin.link_names[static_cast<std::size_t>(g.hand_link[side])] + "' is named like a finger");
  if (!doubts.empty()) {
    std::ostringstream os;
    os << "hands uncertain (";
    for (std::size_t i = 0; i < doubts.size(); ++i) os << (i ? "; " : "") << doubts[i];
    os << "): chose '" << kin.link_names[static_cast<std::size_t>(g.hand_link[0])] << "', '"
       << kin.link_names[static_cast<std::size_t>(g.hand_link[1])] << "' under '"
       << kin.link_names[static_cast<std::size_t>(g.torso_link)] << "'; candidates:";
    for (std::size_t i = 0; i < n; ++i) os << (i ? ", " : " ") << kin.link_names[static_cast<std::size_t>(end[i])];
    os << "; choose with --hands LEFT,RIGHT";
    g.warning = os.str();
  }
  return g;
}

ArmGuess armsFromHands(const KinematicModel& kin, const std::string& left, const std::string& right) {
  ArmGuess g;
  const std::string names[2] = {left, right};
  for (int side = 0; side < 2; ++side) {
    g.hand_link[side] = kin.linkIndex(names[side]);
    if (g.hand_link[side] < 0) throw ModelError("--hands: '" + names[side] + "' is not a link of " + kin.name);
  }
  if (g.hand_link[0] == g.hand_link[1]) throw ModelError("--hands: '" + left + "' given for both hands");
  for (int side = 0; side < 2; ++side)
    if (isAncestor(kin, g.hand_link[side], g.hand_link[1 - side]))
      throw ModelError("--hands: '" + names[side] + "' lies on the chain of '" + names[1 - side] + "'");
  g.torso_link = commonAncestor(kin, {g.hand_link[0], g.hand_link[1]});
  g.torso_q = pathQ(kin, -1, g.torso_link);
  for (int side = 0; side < 2; ++side) {
    g.arm_q[side] = pathQ(kin, g.torso_link, g.hand_link[side]);
    if (g.arm_q[side].empty()) throw ModelError("--hands: no moving joint between '" +
                                                kin.link_names[static_cast<std::size_t>(g.torso_link)] + "' and '" +
                                                names[side] + "'");
  }
  g.explanation = describe(kin, g) + " (--hands)";
  return g;
}

EffectorChains chainsToEffectors(const KinematicModel& kin, const std::vector<int>& effector_links,
                                 const std::vector<int>& exclude) {
  EffectorChains out;
  auto keep = [&](std::vector<int> q) {
    q.erase(std::remove_if(q.begin(), q.end(), [&](int i) { return std::find(exclude.begin(), exclude.end(), i) != exclude.end(); }),
            q.end());
    return q;
  };
  const int common = commonAncestor(kin, effector_links);
  out.torso_q = keep(pathQ(kin, -1, common));
  for (int l : effector_links) out.effector_q.push_back(keep(pathQ(kin, common, l)));
  return out;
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

double armLength(const KinematicModel& kin, const ArmGuess& arms) {
  control::KinematicData data(kin);
  control::forwardKinematics(kin, VecX::Zero(kin.nq), data);
  double sum = 0.0;
  int sides = 0;
  for (int side = 0; side < 2; ++side) {
    const std::vector<int>& q = arms.arm_q[side];
    if (q.empty() || arms.hand_link[side] < 0) continue;
    double len = 0.0;
    for (std::size_t k = 1; k < q.size(); ++k)
      len += (data.origin_W[static_cast<std::size_t>(q[k])] - data.origin_W[static_cast<std::size_t>(q[k - 1])]).norm();
    const Vec3 hand = data.X_WL[static_cast<std::size_t>(arms.hand_link[side])] * arms.hand_point[side];
    len += (hand - data.origin_W[static_cast<std::size_t>(q.back())]).norm();
    sum += len;
    ++sides;
  }
  return sides > 0 ? sum / sides : 0.0;
}

double zoneScale(double arm_length) {
  if (!(arm_length > 0.0) || !std::isfinite(arm_length)) return 1.0;
  return std::clamp(arm_length / kReferenceArmLength, 0.5, 1.0);
}

double speedScale(double arm_length) {
  if (!(arm_length > 0.0) || !std::isfinite(arm_length)) return 1.0;
  return std::clamp(arm_length / kReferenceArmLength, 1.0, kMaxSpeedScale);
}

void writeManifest(const std::string& path, const std::string& name, const std::string& urdf,
                   const std::string& collision, const KinematicModel& kin, const ArmGuess& arms, bool virtual_base,
                   double zone_scale, double speed_scale) {
  std::ostringstream os;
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
  const control::ControllerParams paper;
  if (zone_scale < 1.0) {
    os << "# Zones sized to the robot: the paper's yellow and warning zones times its arm length over\n"
          "# ASIMO's (" << zone_scale << "); the red zone stays.\n"
       << "params: {yellow_zone: " << paper.yellow_zone * zone_scale << ", warning_zone: " << paper.warning_zone * zone_scale
       << "}\n";
  } else if (speed_scale > 1.0) {
    os << "# The effector speed cap sized to the robot: the paper's times its arm length over ASIMO's\n"
          "# (" << speed_scale << ", at most " << kMaxSpeedScale << "); the zones stay the paper's.\n"
       << "params: {max_task_speed: " << paper.max_task_speed * speed_scale << "}\n";
  }
  collision::writeOutputFile(path, os.str());  // a temporary renamed into place; WriteError on failure
}

}  // namespace sca::modeling
