#pragma once
// One interface, two backends: "ssl" (hand-rolled sphere-swept lines) and
// "fcl" (FCL capsules/spheres in a broadphase).
#include <sca/collision/capsule_batch.hpp>
#include <sca/collision/model.hpp>
#include <sca/collision/report.hpp>

#include <memory>
#include <string>
#include <vector>

namespace sca::collision {

struct QueryOptions {
  double query_radius = 0.2;   ///< report pairs closer than this [m]
  double warning_zone = 0.1;   ///< coarse distance below which the fine layer is used [m]
};

class DistanceBackend {
 public:
  virtual ~DistanceBackend() = default;
  virtual const char* name() const = 0;
  /// Pose every primitive from the link poses X_WL (indexed by link id).
  virtual void update(const std::vector<Pose>& X_WL) noexcept = 0;
  /// Coarse pass over allowed pairs, fine pass inside the warning zone.
  virtual void query(const QueryOptions& options, ProximityReport& report) noexcept = 0;
};

/// Upper bound on the number of report entries of one query: every allowed
/// link pair once coarse, plus every fine primitive pair of every allowed pair.
/// Reserve a ProximityReport with it and no query ever reallocates.
std::size_t maxReportEntries(const CollisionModel& model);

/// The backend names to offer a user, the default first: {"ssl", "fcl",
/// "ssl-scalar", "ssl-avx2", "ssl-avx512"} (makeBackend also takes FCL's two
/// modes, "fcl-broadphase" and "fcl-allpairs", to compare them).
std::vector<std::string> backendNames();

/// "ssl" or "fcl"; throws std::invalid_argument for other names. "ssl" runs
/// its exact pass at the widest SIMD level of the processor (bestSimdLevel());
/// "ssl-scalar", "ssl-avx2" and "ssl-avx512" force a level (the same report
/// bit for bit, to compare widths or machines; std::invalid_argument when the
/// level is not available). "fcl-broadphase" and "fcl-allpairs" choose FCL's
/// mode ("fcl" is the all-pairs loop).
std::unique_ptr<DistanceBackend> makeBackend(const std::string& name, const CollisionModel& model);

/// True when name is "ssl-" followed by a SIMD level's name (simdLevelName),
/// which goes to level.
bool sslBackendLevel(const std::string& name, SimdLevel& level) noexcept;

/// "ssl" at a given SIMD level (the same report bit for bit at every level);
/// throws std::invalid_argument when the level is not available.
std::unique_ptr<DistanceBackend> makeSslBackend(const CollisionModel& model, SimdLevel simd);

}  // namespace sca::collision
