// analysePairs / writeSrdf (see collision_pairs.hpp).
#include <sca/collision/output_file.hpp>
#include <sca/collision/backend.hpp>
#include <sca/collision/segment_distance.hpp>
#include <sca/control/kinematics.hpp>
#include <sca/modeling/collision_pairs.hpp>

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <limits>
#include <random>

namespace sca::modeling {
using namespace control;  // the robot types (KinematicModel, Vec3, ...) of sca::control
namespace {
constexpr double kPi = 3.141592653589793;

/// Nearest ancestor with geometry (links without geometry are looked through,
/// as finalizeModel does for its adjacency rule).
int geometricParent(const collision::CollisionModel& cm, const std::vector<int>& parent, int link) {
  int p = parent[static_cast<std::size_t>(link)];
  while (p >= 0 && cm.coarse_of_link[static_cast<std::size_t>(p)] < 0) p = parent[static_cast<std::size_t>(p)];
  return p;
}

double fineDistance(const collision::CollisionModel& cm, const std::vector<Pose>& X_WL, int a, int b) {
  double best = std::numeric_limits<double>::infinity();
  const auto ra = cm.fine_range_of_link[static_cast<std::size_t>(a)], rb = cm.fine_range_of_link[static_cast<std::size_t>(b)];
  for (int i = ra.first; i < ra.second; ++i) {
    const collision::Primitive& p = cm.fine[static_cast<std::size_t>(i)];
    const Pose& Xa = X_WL[static_cast<std::size_t>(a)];
    const Vec3 p0 = Xa * p.p0_L, p1 = Xa * p.p1_L;
    for (int j = rb.first; j < rb.second; ++j) {
      const collision::Primitive& q = cm.fine[static_cast<std::size_t>(j)];
      const Pose& Xb = X_WL[static_cast<std::size_t>(b)];
      const auto c = collision::closestSegmentSegment(p0, p1, Xb * q.p0_L, Xb * q.p1_L);
      best = std::min(best, std::sqrt(c.dist2) - p.radius - q.radius);
    }
  }
  return best;
}

}  // namespace

std::vector<PairVerdict> analysePairs(const RobotDescription& robot, const PairOptions& options) {
  const KinematicModel& kin = robot.kin;
  const collision::CollisionModel& cm = robot.collision;
  std::vector<PairVerdict> out;
  for (int a = 0; a < cm.numLinks(); ++a)
    for (int b = a + 1; b < cm.numLinks(); ++b) {
      if (cm.coarse_of_link[static_cast<std::size_t>(a)] < 0 || cm.coarse_of_link[static_cast<std::size_t>(b)] < 0) continue;
      PairVerdict v;
      v.link_a = a;
      v.link_b = b;
      v.min_distance = std::numeric_limits<double>::infinity();
      if (geometricParent(cm, kin.parent_link, a) == b || geometricParent(cm, kin.parent_link, b) == a) v.reason = "Adjacent";
      else if (rigidlyJoined(robot, a, b)) v.reason = "Rigid";
      out.push_back(v);
    }
  KinematicData data(kin);
  forwardKinematics(kin, robot.q_rest, data);
  auto jointsApart = [&](int a, int b) {
    int n = 0;
    for (int i = 0; i < kin.nq; ++i)
      if (std::find(robot.locked_q.begin(), robot.locked_q.end(), i) == robot.locked_q.end() && kin.moves(i, a) != kin.moves(i, b)) ++n;
    return n;
  };
  for (PairVerdict& v : out) {
    if (!v.reason.empty()) continue;
    const double d = fineDistance(cm, data.X_WL, v.link_a, v.link_b);
    if (d < options.default_margin ||
        (d < options.neighbour_margin && jointsApart(v.link_a, v.link_b) <= options.neighbour_joints))
      v.reason = "Default";
  }

  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  VecX q = robot.q_rest;
  std::vector<int> collisions(out.size(), 0);
  for (int s = 0; s < options.samples; ++s) {
    for (int i = 0; i < kin.nq; ++i) {
      double lo = kin.q_lower[i], hi = kin.q_upper[i];
      if (kin.joints[static_cast<std::size_t>(kin.joint_of_q[static_cast<std::size_t>(i)])].type == JointType::Continuous)
        lo = -M_PI, hi = M_PI;
      const double r = u(rng);  // always drawn: the sequence does not depend on the limits
      const bool locked = std::find(robot.locked_q.begin(), robot.locked_q.end(), i) != robot.locked_q.end();
      q[i] = !locked && std::isfinite(lo) && std::isfinite(hi) ? lo + r * (hi - lo) : robot.q_rest[i];
    }
    forwardKinematics(kin, q, data);
    for (std::size_t k = 0; k < out.size(); ++k) {
      if (out[k].reason == "Adjacent" || out[k].reason == "Rigid" || out[k].reason == "Default") continue;
      const double d = fineDistance(cm, data.X_WL, out[k].link_a, out[k].link_b);
      out[k].min_distance = std::min(out[k].min_distance, d);
      collisions[k] += d < 0;
    }
  }
  for (std::size_t k = 0; k < out.size(); ++k) {
    PairVerdict& v = out[k];
    if (!v.reason.empty()) continue;
    v.collision_fraction = options.samples > 0 ? double(collisions[k]) / options.samples : 0.0;
    if (options.samples > 0 && v.collision_fraction >= options.always_fraction) v.reason = "Always";
    else if (options.samples > 0 && v.min_distance > options.never_margin) v.reason = "Never";
  }
  return out;
}

namespace {
/// Neither locked nor a walking DOF: a joint a written rest posture may move.
bool movableJoint(const RobotDescription& robot, int i) {
  return std::find(robot.locked_q.begin(), robot.locked_q.end(), i) == robot.locked_q.end() &&
         std::find(robot.walking_q.begin(), robot.walking_q.end(), i) == robot.walking_q.end();
}
}  // namespace

VecX restOffTheLimits(const RobotDescription& robot) {
  const KinematicModel& kin = robot.kin;
  VecX q = robot.q_rest;
  for (int i = 0; i < kin.nq; ++i) {
    const double lo = kin.q_lower[i], hi = kin.q_upper[i];
    if (!movableJoint(robot, i) || !std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo)) continue;
    const double m = kRestLimitMargin * (hi - lo);
    q[i] = std::clamp(q[i], lo + m, hi - m);
  }
  return q;
}

namespace {
/// The q indices that move effector e's link and no other effector's (locked and walking excluded).
std::vector<int> ownArmJoints(const RobotDescription& robot, int e) {
  const KinematicModel& kin = robot.kin;
  std::vector<int> out;
  for (int i = 0; i < kin.nq; ++i) {
    if (!movableJoint(robot, i) || !kin.moves(i, robot.effector_links[static_cast<std::size_t>(e)])) continue;
    bool other = false;
    for (std::size_t k = 0; k < robot.effector_links.size(); ++k)
      other = other || (static_cast<int>(k) != e && kin.moves(i, robot.effector_links[k]));
    if (!other) out.push_back(i);
  }
  return out;
}
}  // namespace

namespace {
// The joints of effector e's arm that restArmSigma measures, and the link
// whose origin it measures at. The wrist (the arm's joints whose
// origins lie within kRestWristShare of the reach from the hand point) turns
// the hand about itself: with an offset hand point it moves the point along a
// straight arm too, so a measure at the hand point is met by bending the
// wrist while the elbow stays straight (measured on dexmate_vega: wrist pitch
// 0.44 rad, elbow 5 degrees off straight, 1,848 of 2,000 targets reached; the
// elbow bent 46 degrees, 1,956). The measure is taken at the wrist, the origin
// of the wrist's first joint, over the joints before it. An arm with fewer
// than three joints before its wrist is measured at the hand over all its
// joints.
struct SigmaPoint {
  std::vector<int> joints;
  int link = -1;
  double reach = 0.0;          // from the first joint's origin, at q
};

SigmaPoint sigmaPoint(const RobotDescription& robot, const KinematicData& data, int e, bool at_hand = false) {
  const KinematicModel& kin = robot.kin;
  SigmaPoint sp;
  const std::vector<int> arm = ownArmJoints(robot, e);
  sp.link = robot.effector_links[static_cast<std::size_t>(e)];
  const Vec3 x = data.X_WL[static_cast<std::size_t>(sp.link)].translation();
  std::vector<double> dist(arm.size(), 0.0);
  std::vector<int> child(arm.size(), -1);
  for (std::size_t c = 0; c < arm.size(); ++c)
    for (const Joint& j : kin.joints)
      if (j.q_index == arm[c]) {
        child[c] = j.child_link;
        dist[c] = (x - data.X_WL[static_cast<std::size_t>(j.child_link)].translation()).norm();
      }
  const double reach = dist.empty() ? 0.0 : *std::max_element(dist.begin(), dist.end());
  sp.joints = arm;
  sp.reach = arm.empty() ? 0.0 : dist.front();
  int wrist = -1;  // the wrist joint farthest from the hand
  for (std::size_t c = 0; c < arm.size(); ++c)
    if (dist[c] < kRestWristShare * reach && (wrist < 0 || dist[c] > dist[static_cast<std::size_t>(wrist)]))
      wrist = static_cast<int>(c);
  if (wrist < 0 || at_hand) return sp;
  const auto w = static_cast<std::size_t>(wrist);
  std::vector<int> before;
  for (std::size_t c = 0; c < arm.size(); ++c)
    if (dist[c] >= kRestWristShare * reach && kin.moves(arm[c], child[w])) before.push_back(arm[c]);
  if (before.size() < 3) return sp;
  const Vec3 p = data.X_WL[static_cast<std::size_t>(child[w])].translation();
  for (std::size_t c = 0; c < arm.size(); ++c)
    if (arm[c] == before.front()) sp.reach = (p - data.X_WL[static_cast<std::size_t>(child[c])].translation()).norm();
  sp.joints = before;
  sp.link = child[w];
  return sp;
}
}  // namespace

double restArmSigma(const RobotDescription& robot, const VecX& q, int e, bool at_hand) {
  const KinematicModel& kin = robot.kin;
  if (ownArmJoints(robot, e).size() < 3) return 1.0;
  KinematicData data(kin);
  forwardKinematics(kin, q, data);
  const SigmaPoint sp = sigmaPoint(robot, data, e, at_hand);
  const Vec3 x = data.X_WL[static_cast<std::size_t>(sp.link)].translation();
  Eigen::Matrix<double, 3, Eigen::Dynamic> J(3, kin.nq), Ja(3, static_cast<Eigen::Index>(sp.joints.size()));
  pointJacobian(kin, data, sp.link, x, J);
  for (std::size_t c = 0; c < sp.joints.size(); ++c) Ja.col(static_cast<Eigen::Index>(c)) = J.col(sp.joints[c]);
  if (!(sp.reach > 1e-6)) return 1.0;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Ja);
  return svd.singularValues()[2] / sp.reach;
}

VecX restOffTheSingularity(const RobotDescription& robot, const VecX& q0) {
  const KinematicModel& kin = robot.kin;
  VecX q = q0;
  for (int e = 0; e < static_cast<int>(robot.effector_links.size()); ++e) {
    // The ascent moves the joints the measure is taken over (before the
    // wrist), so it bends the elbow rather than the wrist.
    const std::vector<int> arm = [&] {
      KinematicData data(kin);
      forwardKinematics(kin, q, data);
      return sigmaPoint(robot, data, e).joints;
    }();
    const auto range = [&](int i, double& lo, double& hi) {
      lo = kin.q_lower[i];
      hi = kin.q_upper[i];
      const double m = std::isfinite(lo) && std::isfinite(hi) ? kRestLimitMargin * (hi - lo) : 0.0;
      lo = std::isfinite(lo) ? lo + m : q[i] - kPi;
      hi = std::isfinite(hi) ? hi - m : q[i] + kPi;
    };
    // First the one joint whose smallest move reaches the bound, scanned both
    // ways in 0.01 rad steps within its margins: a gradient is local, and an
    // elbow whose margin stops it on the far side of straight (its gradient
    // pointing into the limit) can only get there through straight
    // (dexmate_vega: elbow 0.09 rad beyond straight, gradient ascent stuck at
    // sigma_min / reach 0.07 by bending the forearm roll instead).
    if (restArmSigma(robot, q, e) < kRestSigmaMin) {
      int best_i = -1;
      double best_v = 0.0, best_d = std::numeric_limits<double>::infinity();
      for (int i : arm) {
        double lo = 0.0, hi = 0.0;
        range(i, lo, hi);
        for (const double dir : {-1.0, 1.0}) {
          VecX qs = q;
          for (double d = 0.01; d < best_d; d += 0.01) {
            qs[i] = q[i] + dir * d;
            if (qs[i] < lo || qs[i] > hi) break;
            if (restArmSigma(robot, qs, e) >= kRestSigmaMin) {
              best_i = i;
              best_v = qs[i];
              best_d = d;
              break;
            }
          }
        }
      }
      if (best_i >= 0) q[best_i] = best_v;
    }
    // Gradient ascent of the bound's sigma over `joints`: a finite-difference
    // gradient, then a step of at most 0.02 rad along it, within the margins.
    const auto ascend = [&](const std::vector<int>& joints, bool at_hand) {
      for (int it = 0; it < 200 && !joints.empty(); ++it) {
        const double s0 = restArmSigma(robot, q, e, at_hand);
        if (!(s0 < kRestSigmaMin)) break;
        VecX g = VecX::Zero(kin.nq);
        for (int i : joints) {
          VecX qp = q;
          qp[i] += 1e-4;
          g[i] = (restArmSigma(robot, qp, e, at_hand) - s0) / 1e-4;
        }
        const double gm = g.cwiseAbs().maxCoeff();
        if (!(gm > 1e-9)) break;
        bool moved = false;
        for (int i : joints) {
          double lo = 0.0, hi = 0.0;
          range(i, lo, hi);
          const double next = std::clamp(q[i] + 0.02 * g[i] / gm, lo, hi);
          moved = moved || next != q[i];
          q[i] = next;
        }
        if (!moved) break;
      }
    };
    ascend(arm, false);
    // Then the hand: with the elbow bent, a hand point off the wrist can
    // still sit on its own singularity (Baxter: wrist pitch w1 straight, the
    // hand point along the forearm's line, sigma_min / reach 0.09 at the
    // hand). The wrist joints are bent until the hand-point bound holds too
    // (Baxter: w1 0.06 rad; 1,000 episodes, seeds 1 / 2007 / 5555: 1,961 /
    // 1,953 / 1,953 -> 1,963 / 1,964 / 1,955 of 2,000; the other robots
    // are above it already).
    std::vector<int> wrist;
    for (int i : ownArmJoints(robot, e))
      if (std::find(arm.begin(), arm.end(), i) == arm.end()) wrist.push_back(i);
    ascend(wrist, true);
  }
  return q;
}

bool clearRestPosture(const RobotDescription& robot, double clearance, VecX& q_out, std::string& worst,
                      int iterations, double far_aim) {
  const KinematicModel& kin = robot.kin;
  std::vector<char> movable(static_cast<std::size_t>(kin.nq), 1);
  for (int i : robot.locked_q) movable[static_cast<std::size_t>(i)] = 0;
  for (int i : robot.walking_q) movable[static_cast<std::size_t>(i)] = 0;
  auto backend = collision::makeBackend("ssl", robot.collision);
  collision::ProximityReport rep;
  rep.entries.reserve(collision::maxReportEntries(robot.collision));
  KinematicData data(kin);
  Eigen::Matrix<double, 3, Eigen::Dynamic> Ja(3, kin.nq), Jb(3, kin.nq);
  VecX q = robot.q_rest, dq(kin.nq), g(kin.nq);
  const double target = clearance + 0.005;  // aim a little beyond, so the result is not on the border
  const double far_target = std::max(target, far_aim);
  // Per link: the arm whose own joints (ownArmJoints) move it, -1 for the
  // body. A pair is inside one arm when that arm moves both links.
  std::vector<int> arm_of_link(kin.link_names.size(), -1);
  for (int e = 0; e < static_cast<int>(robot.effector_links.size()); ++e)
    for (int i : ownArmJoints(robot, e))
      for (std::size_t l = 0; l < arm_of_link.size(); ++l)
        if (kin.moves(i, static_cast<int>(l))) arm_of_link[l] = e;
  const auto insideOneArm = [&](int la, int lb) {
    const int a = arm_of_link[static_cast<std::size_t>(la)];
    return a >= 0 && a == arm_of_link[static_cast<std::size_t>(lb)];
  };
  const collision::QueryOptions opt{std::max(0.2, 2.0 * far_target), std::max(0.1, 2.0 * far_target)};
  // The push towards far_aim keeps the arms as far off the straight-arm
  // singularity as restOffTheSingularity left them (kRestSigmaMin at most),
  // at the wrist and at the hand.
  std::vector<double> sigma_floor;
  for (int e = 0; e < static_cast<int>(robot.effector_links.size()); ++e)
    for (const bool at_hand : {false, true})
      sigma_floor.push_back(std::min(kRestSigmaMin, restArmSigma(robot, q, e, at_hand)) - 1e-9);
  const auto armsBent = [&](const VecX& qq) {
    for (std::size_t k = 0; k < sigma_floor.size(); ++k)
      if (restArmSigma(robot, qq, static_cast<int>(k / 2), k % 2 == 1) < sigma_floor[k]) return false;
    return true;
  };
  VecX q_clear = q;  // the last posture that cleared `clearance` (with far_aim the push may go on)
  std::string worst_clear;
  bool cleared = false;
  for (int it = 0; it <= iterations; ++it) {
    forwardKinematics(kin, q, data);
    backend->update(data.X_WL);
    backend->query(opt, rep);
    dq.setZero();
    double dmin = std::numeric_limits<double>::infinity();
    for (const collision::PairDistance& e : rep.entries) {
      if (e.layer != collision::Layer::Fine) continue;
      if (e.distance < dmin) {
        dmin = e.distance;
        worst = kin.link_names[static_cast<std::size_t>(e.link_a)] + "-" + kin.link_names[static_cast<std::size_t>(e.link_b)] +
                " at " + std::to_string(e.distance) + " m";
      }
      const double want = far_target > target && !insideOneArm(e.link_a, e.link_b) ? far_target : target;
      if (!(e.distance < want)) continue;
      // Push the pair apart: the minimum-norm joint step of its distance,
      // Jn = n^T (J_b(p_b) - J_a(p_a)) (eq. 7), over the movable joints.
      pointJacobian(kin, data, e.link_b, e.p_b_W, Jb);
      pointJacobian(kin, data, e.link_a, e.p_a_W, Ja);
      g.noalias() = (Jb - Ja).transpose() * e.normal_W;
      for (int i = 0; i < kin.nq; ++i)
        if (!movable[static_cast<std::size_t>(i)]) g[i] = 0.0;
      const double gg = g.squaredNorm();
      if (gg > 1e-12) dq += g * (0.5 * (want - e.distance) / gg);
    }
    const double step = dq.cwiseAbs().maxCoeff();
    if (!(dmin < clearance)) {
      if (cleared && !armsBent(q)) break;  // the push on would straighten an arm: keep the last one
      q_clear = q;
      worst_clear = worst;
      cleared = true;
      if (!(far_target > target) || !(step > 1e-6)) {  // every pair at its aim, or no joint moves it further
        q_out = q;
        return true;
      }
    }
    if (it == iterations) break;
    if (step > 0.05) dq *= 0.05 / step;
    if (!(step > 0.0)) break;  // nothing movable can separate the closest pairs
    for (int i = 0; i < kin.nq; ++i) {
      if (dq[i] == 0.0) continue;
      const double lo = kin.q_lower[i], hi = kin.q_upper[i];
      const double m = std::isfinite(lo) && std::isfinite(hi) ? kRestLimitMargin * (hi - lo) : 0.0;
      q[i] = std::clamp(q[i] + dq[i], std::min(lo + m, q[i]), std::max(hi - m, q[i]));
    }
  }
  if (cleared) {  // far_aim not reached in time: the last posture that cleared `clearance`
    q_out = q_clear;
    worst = worst_clear;
    return true;
  }
  q_out = q;
  return false;
}

int writeSrdf(const std::string& path, const RobotDescription& robot, const std::vector<PairVerdict>& verdicts,
              bool drop_never) {
  std::ostringstream os;
  os << "<?xml version=\"1.0\"?>\n<!-- Written by `sca pairs`: pairs never checked, with the reason (MoveIt setup "
        "assistant convention). " << (drop_never ? "Pairs never close in the samples are disabled too."
                                                  : "Pairs never close in the samples stay enabled (a sample is no proof).")
     << " -->\n<robot name=\"" << robot.kin.name << "\">\n";
  int enabled = 0;
  for (const PairVerdict& v : verdicts) {
    if (v.reason.empty() || (v.reason == "Never" && !drop_never)) {
      ++enabled;
      continue;
    }
    os << "  <disable_collisions link1=\"" << robot.kin.link_names[static_cast<std::size_t>(v.link_a)] << "\" link2=\""
       << robot.kin.link_names[static_cast<std::size_t>(v.link_b)] << "\" reason=\"" << v.reason << "\"/>\n";
  }
  os << "</robot>\n";
  collision::writeOutputFile(path, os.str());  // a temporary renamed into place; WriteError on failure
  return enabled;
}

}  // namespace sca::modeling
