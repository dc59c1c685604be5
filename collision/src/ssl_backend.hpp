#pragma once
// The "ssl" backend: our own closed-form sphere-swept-line distances
// (segment_distance.hpp) over world arrays posed once per step. No FCL.
//
// Layout (profiled on ASIMO, see bench/RESULTS.md): per layer the posed
// segments (origin, direction, squared length and its reciprocal: one cache
// line each) for the exact distance, and the bounding spheres (centre x, y, z
// and radius) as separate arrays for the cull that rejects most pairs before
// any segment arithmetic. Pair indices are resolved once at construction.
#include <sca/collision/backend.hpp>
#include <sca/collision/segment_distance.hpp>

#include <vector>

namespace sca::collision::detail {

class SslBackend final : public DistanceBackend {
 public:
  explicit SslBackend(const CollisionModel& model);
  const char* name() const override { return "ssl"; }
  void update(const std::vector<Pose>& X_WL) noexcept override;
  void query(const QueryOptions& options, ProximityReport& report) noexcept override;

 private:
  /// One layer's primitives: constant local data and the posed world data.
  struct LayerData {
    // constant (link frame)
    std::vector<int> link;
    std::vector<Vec3> p0_L, d_L;   ///< segment start and direction p1_L - p0_L
    std::vector<double> dd, inv_dd; ///< |d|^2 (rotation invariant) and its reciprocal
    std::vector<double> radius;
    std::vector<double> bound;     ///< bounding-sphere radius: |d| / 2 + radius
    // posed (world), refreshed by update()
    std::vector<Segment> seg_W;
    std::vector<double> cx_W, cy_W, cz_W;  ///< bounding-sphere centres

    void init(const std::vector<Primitive>& prims);
    void pose(const std::vector<Pose>& X_WL) noexcept;
    /// Skip test of the pair (i, j): true when the bounding spheres are at
    /// least `threshold` apart, i.e. |c_i - c_j| >= threshold + bound_i + bound_j.
    bool farApart(int i, int j, double threshold) const noexcept;
  };
  struct CoarsePair {
    int link_a, link_b;  ///< link ids (link_a < link_b)
    int prim_a, prim_b;  ///< coarse primitive indices
  };

  LayerData coarse_, fine_;
  std::vector<CoarsePair> pairs_;
  std::vector<std::pair<int, int>> fine_range_of_link_;
  std::size_t max_entries_ = 0;
};

}  // namespace sca::collision::detail
