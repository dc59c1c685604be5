#pragma once
// `sca pairs`: which link pairs to skip, found like MoveIt's setup assistant
// by sampling configurations: adjacent in the tree, in collision at the
// default posture, in collision (almost) always, never close. Distances are
// those of the fine layer (the closest we have to the real geometry).
#include <sca/control/robot.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace sca::modeling {

struct PairVerdict {
  int link_a = -1, link_b = -1;
  std::string reason;            ///< "Adjacent", "Rigid", "Default", "Always", "Never", or "" (stays enabled)
  double min_distance = 0;       ///< over the samples [m]
  double collision_fraction = 0; ///< samples with distance < 0
};

struct PairOptions {
  int samples = 1000;
  std::uint64_t seed = 1;
  double always_fraction = 0.95; ///< "Always" when in collision in at least this share of samples
  double never_margin = 0.05;    ///< "Never" when never closer than this [m] (the yellow zone)
  /// "Default" when closer than this at the rest posture [m]: MoveIt's
  /// "in collision", widened to the red zone (a pair already in the red zone at
  /// rest would stop every run before it starts).
  double default_margin = 0.003;
  /// Structural neighbours, at most `neighbour_joints` movable joints apart in
  /// the tree (a shoulder link and the torso), are "Default" already when
  /// closer than neighbour_margin at rest [m] (the yellow zone): fitted
  /// capsules around a joint overlap its neighbours' a little, and such a pair
  /// would hold the avoidance on in the rest posture.
  int neighbour_joints = 3;
  double neighbour_margin = 0.05;
};

/// How far a written rest posture keeps every movable joint from its limits,
/// as a share of the joint's range: a joint at its limit at rest (a straight
/// elbow whose zero is its limit) could only move one way, and the arm would
/// start at its singularity.
constexpr double kRestLimitMargin = 0.1;

/// robot.q_rest with every movable joint (not locked, not walking) of finite
/// range moved at least kRestLimitMargin of its range inside its limits.
control::VecX restOffTheLimits(const control::RobotDescription& robot);

/// The bound of a written rest posture on the straight-arm singularity: the
/// smallest singular value of each arm's wrist-point Jacobian (3 x the joints
/// that move the wrist and no other hand) at least kRestSigmaMin times the
/// arm's reach (wrist to its first joint's origin). For two equal links,
/// sigma_min / reach = tan(theta / 2) / 2 with the elbow bent theta from
/// straight: 0.1 is about 23 degrees (a straight arm has 0: the wrist cannot
/// move along the arm).
constexpr double kRestSigmaMin = 0.1;

/// The wrist of an arm for that bound: its joints whose origins lie closer to
/// the hand point than this share of the arm's reach. The wrist point is the
/// origin of the first of them; an arm with no wrist, or fewer than three
/// joints before it, is measured at the hand point over all its joints.
constexpr double kRestWristShare = 0.3;

/// sigma_min / reach of effector e's arm at q (see kRestSigmaMin and
/// kRestWristShare); at_hand: at the hand point over all the arm's own
/// joints instead. 1 when the arm has fewer than 3 joints of its own or no
/// reach.
double restArmSigma(const control::RobotDescription& robot, const control::VecX& q, int e, bool at_hand = false);

/// q with every arm bent until restArmSigma >= kRestSigmaMin: first the one
/// joint before the wrist whose smallest move gets there, else a gradient
/// ascent over those joints; then the wrist joints by a gradient ascent
/// until the bound holds at the hand point too. Each joint is kept
/// kRestLimitMargin of its range inside its limits (an arm that cannot get
/// there ends at its best).
control::VecX restOffTheSingularity(const control::RobotDescription& robot, const control::VecX& q);

/// A rest posture near robot.q_rest whose enabled pairs are all at least
/// `clearance` apart (fine layer), found by pushing the closest pairs apart
/// with the movable joints (not locked, not walking), within the limits.
/// Returns false when `iterations` steps do not get there; q_out is then the
/// best posture found. `worst` describes the closest pair left.
///
/// With far_aim > clearance, a pair between parts that different limbs move
/// (an arm against the body, the base or the other arm: a joint outside one
/// arm's own joints moves one link and not the other) is pushed on towards
/// far_aim, within the same iterations, and the result still has to clear
/// `clearance`; a pair inside one arm (upper arm and elbow, forearm and
/// gripper) is pushed only out of `clearance`.
bool clearRestPosture(const control::RobotDescription& robot, double clearance, control::VecX& q_out,
                      std::string& worst, int iterations = 3000, double far_aim = 0.0);

/// Every pair of links with geometry. "Rigid": no movable joint moves the two
/// relative to each other (rigidlyJoined; loadRobot drops them anyway). The
/// samples draw the movable joints uniformly within the limits (continuous
/// joints in [-pi, pi], unlimited ones at their rest value); the locked joints
/// hold their rest posture, as they do in every run.
std::vector<PairVerdict> analysePairs(const control::RobotDescription& robot, const PairOptions& options = {});

/// MoveIt SRDF with one <disable_collisions> per pair with a reason; "Never"
/// pairs only when `drop_never` (a sampled "never" is no proof). Returns the
/// number of pairs left enabled.
int writeSrdf(const std::string& path, const control::RobotDescription& robot,
              const std::vector<PairVerdict>& verdicts, bool drop_never);

}  // namespace sca::modeling
