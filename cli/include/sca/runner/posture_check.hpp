#pragma once
// The controllers' PostureCheck (control/controller.hpp) on a distance
// backend of its own, so checking a planned posture never disturbs the
// loop's backend state. The episode loop hands one to the controller; tests
// and benchmarks use the same one.
#include <sca/collision/backend.hpp>
#include <sca/control/controller.hpp>

#include <memory>
#include <string>
#include <vector>

namespace sca::runner {

class BackendPostureCheck : public control::PostureCheck {
 public:
  /// `backend`: one of collision::backendNames() (collision::makeBackend). Reserves the report once.
  BackendPostureCheck(const std::string& backend, const collision::CollisionModel& model);
  /// The closest pair touching a moved link, from the finest layer computed
  /// for its link pair (a coarse entry counts when the pair has no fine one).
  bool closestPair(const control::KinematicData& data, const std::vector<char>& moved,
                   collision::PairDistance& out) noexcept override;

 private:
  std::unique_ptr<collision::DistanceBackend> backend_;
  collision::ProximityReport report_;
  collision::QueryOptions options_{0.2, 0.1};
};

}  // namespace sca::runner
