#pragma once
// The last stage of every controller, in this order:
//  1. non-finite entries of qdot are replaced by zero (counted);
//  2. the whole qdot is scaled so that every |qdot_i| <= qdot_max_i: scaling
//     keeps the direction, so the task-space direction is kept; clipping single
//     joints would leave the task space and is never done for velocity;
//  3. last-resort position guard: each joint is clamped so that q + qdot dt
//     stays within [lower, upper]. This clips single joints (it can bend the
//     task direction) and only acts when the nullspace joint-limit criterion
//     (eq. 4) did not keep the joint away from its limit.
#include <sca/control/controller.hpp>
#include <sca/control/kinematic_model.hpp>

namespace sca::control {

/// Returns the number of non-finite entries replaced by zero.
int applyJointSafety(const KinematicModel& model, const VecX& q, double dt, VecX& qdot) noexcept;

/// Same stages, but when the velocity limits bind, the nullspace share
/// `null_part` of qdot is given up first (the largest s in [0, 1] such that
/// qdot - (1 - s) null_part is within the limits). When the task share
/// alone is too fast, it is scaled to the limits (by c < 1, keeping its
/// direction) and the nullspace share keeps the room that leaves:
/// c (qdot - null_part) + s null_part. The task then keeps its full speed
/// whenever the joints allow it (a retreating hand is never slowed by the
/// avoidance's nullspace push).
int applyJointSafetyPrioritized(const KinematicModel& model, const VecX& q, double dt, const VecX& null_part,
                                VecX& qdot) noexcept;

/// The stage with the jerk-limited output stage (in.shaper non-null): stages
/// 1 and 2 above, then the shaper's tracking inside its box (which keeps the
/// position limits with room to brake, so stage 3 is not needed); without a
/// shaper, applyJointSafety. Returns the non-finite entries replaced.
int finishCommand(const StepInput& in, const VecX& q, VecX& qdot) noexcept;

/// Scale factor s <= 1 such that s * |qdot_i| <= qdot_max_i for all i.
double velocityScale(const VecX& qdot_max, const VecX& qdot) noexcept;

}  // namespace sca::control
