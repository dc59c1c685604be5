#pragma once
// Factories of the concrete backends (private to sca_collision; use makeBackend()).
#include <sca/collision/backend.hpp>
#include <sca/collision/capsule_batch.hpp>

#include <memory>

namespace sca::collision::detail {

std::unique_ptr<DistanceBackend> makeSslBackend(const CollisionModel& model, SimdLevel simd);

/// FCL modes: the dynamic AABB tree broadphase, or all allowed pairs with an
/// axis-aligned box prefilter.
enum class FclMode { Broadphase, AllPairs };
std::unique_ptr<DistanceBackend> makeFclBackend(const CollisionModel& model, FclMode mode);

}  // namespace sca::collision::detail
