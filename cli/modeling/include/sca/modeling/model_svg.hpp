#pragma once
// A drawing of a robot's collision model in one posture: front view (looking
// along -x: y to the right, z up) and side view (looking along +y: x to the
// right, z up). Capsules are drawn as their projections (stadiums: two end
// circles and their hull); the fine layer is filled, the coarse layer outlined.
#include <sca/control/robot.hpp>

#include <string>

namespace sca::modeling {

/// A complete SVG document. Throws std::invalid_argument when q.size() != nq.
std::string modelSvg(const control::RobotDescription& robot, const control::VecX& q, const std::string& title);

}  // namespace sca::modeling
