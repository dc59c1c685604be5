#pragma once
// The "ssl" backend: our own closed-form sphere-swept-line distances
// (segment_distance.hpp) over world arrays posed once per step. No FCL.
#include <sca/collision/backend.hpp>

#include <vector>

namespace sca::collision::detail {

class SslBackend final : public DistanceBackend {
 public:
  explicit SslBackend(const CollisionModel& model);
  const char* name() const override { return "ssl"; }
  void update(const std::vector<Pose>& X_WL) noexcept override;
  void query(const QueryOptions& options, ProximityReport& report) noexcept override;

 private:
  /// A primitive posed in world, with its bounding sphere for the cull.
  struct Posed {
    WorldPrimitive w;
    Vec3 centre_W = Vec3::Zero();
    double bound = 0.0;  ///< bounding-sphere radius: half length + radius
  };
  void pose(const std::vector<Primitive>& prims, const std::vector<Pose>& X_WL,
            std::vector<Posed>& out) const noexcept;

  CollisionModel model_;  // a copy: the backend does not depend on the caller keeping the model alive
  std::vector<Posed> coarse_W_;
  std::vector<Posed> fine_W_;
  std::size_t max_entries_ = 0;
};

}  // namespace sca::collision::detail
