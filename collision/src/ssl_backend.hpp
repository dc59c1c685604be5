#pragma once
// The "ssl" backend: our own closed-form sphere-swept-line distances
// (segment_distance.hpp) over world arrays posed once per step. No FCL.
//
// Layout (profiled on ASIMO, see bench/RESULTS.md): per layer the posed
// segments (origin, direction, squared length and its reciprocal: one cache
// line each) for the exact distance, and the bounding spheres (centre x, y, z
// and radius, packed per primitive) for the cull that rejects most pairs
// before any segment arithmetic. Pair indices are resolved once at
// construction.
//
// A query runs in passes so that the exact distances are computed in SIMD
// batches (capsule_batch.hpp) instead of one dependent pair after another:
// cull the coarse pairs, batch the survivors, cull the fine pairs of those
// inside the warning zone, batch them, then walk the pairs in order to build
// the report. The report is the one of the single sequential loop
// (querySequential; ssl_backend.cpp argues it), entry for entry and bit for bit.
#include <sca/collision/backend.hpp>
#include <sca/collision/capsule_batch.hpp>
#include <sca/collision/segment_distance.hpp>

#include <cstdint>

#include <vector>

namespace sca::collision::detail {

class SslBackend final : public DistanceBackend {
 public:
  SslBackend(const CollisionModel& model, SimdLevel simd);
  const char* name() const override { return "ssl"; }
  void update(const std::vector<Pose>& X_WL) noexcept override;
  void query(const QueryOptions& options, ProximityReport& report) noexcept override;

 private:
  /// One layer's primitives: constant local data and the posed world data.
  struct LayerData {
    // constant (link frame)
    std::vector<int> link;
    std::vector<double> local_L;   ///< per primitive: segment start p0_L, direction p1_L - p0_L (6 doubles)
    std::vector<double> radius;
    // posed (world), refreshed by update(); |d|^2, 1/|d|^2 (rotation
    // invariant) and the bounding-sphere radii are constants set by init()
    std::vector<Segment> seg_W;
    std::vector<double> sphere_W;  ///< bounding spheres, kSphereStride per primitive: centre x, y, z, radius

    void init(const std::vector<Primitive>& prims);
    void pose(const std::vector<Pose>& X_WL, SimdLevel simd) noexcept;
    /// Skip test of the pair (i, j): true when the bounding spheres are at
    /// least `threshold` apart, i.e. |c_i - c_j| >= threshold + r_i + r_j
    /// (their radii; capsule_lanes.hpp, spheresFarApart).
    bool farApart(int i, int j, double threshold) const noexcept;
    const double* segments() const noexcept { return reinterpret_cast<const double*>(seg_W.data()); }
  };
  struct CoarsePair {
    int link_a, link_b;  ///< link ids (link_a < link_b)
    int prim_a, prim_b;  ///< coarse primitive indices
  };

  /// The report's definition, one pair after another (the scalar width).
  void querySequential(const QueryOptions& options, ProximityReport& report) noexcept;
  /// The fine pass of one link pair, one pair after another with a running
  /// minimum: the smallest fine distance (first in order on ties) into pd,
  /// and with `entries` the fine pairs below the query radius into the report.
  void fineSequential(const CoarsePair& P, double query_radius, PairDistance& pd, ProximityReport& report,
                      bool entries) noexcept;
  /// One coarse pair: its coarse distance (an entry below the query radius,
  /// with `entries`), then the fine pass inside the warning zone; the link
  /// pair's finest distance into pd.
  void pairSequential(const CoarsePair& P, double warning_zone, double query_radius, PairDistance& pd,
                      ProximityReport& report, bool entries) noexcept;

  LayerData coarse_, fine_;
  std::vector<CoarsePair> pairs_;
  std::vector<std::pair<int, int>> fine_range_of_link_;
  std::size_t max_entries_ = 0;
  SimdLevel simd_ = SimdLevel::Scalar;
  // Scratch of query(), sized at construction (padded to the kernel's width).
  std::vector<std::int32_t> coarse_a_, coarse_b_, coarse_pair_;  ///< coarse survivors: primitives, pair index
  std::vector<std::int32_t> pair_a_, pair_b_;                    ///< per pair: its coarse primitives
  std::vector<std::uint8_t> coarse_keep_;                        ///< per pair: 1 if it survives the cut
  std::vector<std::int32_t> fine_a_, fine_b_;                    ///< fine survivors: primitives
  std::vector<std::int32_t> fine_parent_;                        ///< fine survivor -> its coarse survivor
  std::vector<std::int32_t> entry_;                              ///< report entries: coarse m or kFine | u
  std::vector<std::uint8_t> has_fine_;                           ///< per pair: both links have fine primitives
  std::vector<std::int32_t> fine_begin_;  ///< coarse survivor m's fine survivors: [fine_begin_[m], fine_begin_[m + 1])
  CapsuleBatchBuffer coarse_out_, fine_out_;
  PairDistance pd_;  ///< the sequential passes' result
};

}  // namespace sca::collision::detail
