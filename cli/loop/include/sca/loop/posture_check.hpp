#pragma once
// The controllers' PostureCheck (control/controller.hpp) on a distance
// backend of its own, so checking a planned posture never disturbs the
// loop's backend state. sca::loop::Loop hands one to its controller; tests
// use the same one.
#include <sca/collision/backend.hpp>
#include <sca/control/controller.hpp>

#include <memory>
#include <string>
#include <vector>

namespace sca::loop {

class BackendPostureCheck : public control::PostureCheck {
 public:
  /// `backend`: one of collision::backendNames(); `options`: the loop's
  /// query options (LoopConfig::queryOptions). Reserves the report once.
  BackendPostureCheck(const std::string& backend, const collision::CollisionModel& model,
                      const collision::QueryOptions& options);
  /// The closest pair touching a moved link, from the finest layer computed
  /// for its link pair (a coarse entry counts only beyond the warning zone,
  /// where the fine layer is not computed).
  bool closestPair(const control::KinematicData& data, const std::vector<char>& moved,
                   collision::PairDistance& out) noexcept override;

 private:
  std::unique_ptr<collision::DistanceBackend> backend_;
  collision::ProximityReport report_;
  collision::QueryOptions options_;
};

}  // namespace sca::loop
