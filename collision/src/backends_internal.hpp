#pragma once
// Factories of the concrete backends (private to sca_collision; use makeBackend()).
#include <sca/collision/backend.hpp>

#include <memory>

namespace sca::collision::detail {

std::unique_ptr<DistanceBackend> makeSslBackend(const CollisionModel& model);

/// FCL modes: the dynamic AABB tree broadphase, or all allowed pairs with an
/// axis-aligned box prefilter.
enum class FclMode { Broadphase, AllPairs };
std::unique_ptr<DistanceBackend> makeFclBackend(const CollisionModel& model, FclMode mode);

/// Upper bound on the number of report entries of one query: every allowed
/// link pair once coarse, plus every fine primitive pair of every allowed pair.
std::size_t maxReportEntries(const CollisionModel& model);

}  // namespace sca::collision::detail
