#pragma once
// The proximity report: what a distance backend hands to the controller.
#include <sca/collision/primitives.hpp>

#include <limits>
#include <vector>

namespace sca::collision {

/// Closest points between two primitives. Distances are signed: negative means
/// penetration depth. normal_W points from a to b (unit length, never zero).
struct PairDistance {
  PairDistance() = default;
  /// Every field (the backends construct report entries in place with it).
  PairDistance(int link_a_, int link_b_, int prim_a_, int prim_b_, Layer layer_, const Vec3& p_a, const Vec3& p_b,
               const Vec3& normal, double distance_) noexcept
      : link_a(link_a_), link_b(link_b_), prim_a(prim_a_), prim_b(prim_b_), layer(layer_), p_a_W(p_a), p_b_W(p_b),
        normal_W(normal), distance(distance_) {}

  int link_a = -1, link_b = -1;   ///< link ids, link_a < link_b
  int prim_a = -1, prim_b = -1;   ///< index into the layer's primitive array
  Layer layer = Layer::Coarse;
  Vec3 p_a_W = Vec3::Zero();      ///< closest point on the surface of a, world
  Vec3 p_b_W = Vec3::Zero();      ///< closest point on the surface of b, world
  Vec3 normal_W = Vec3::UnitX();  ///< unit vector from a to b
  double distance = std::numeric_limits<double>::infinity();
};

struct ProximityReport {
  /// Every allowed pair closer than the query radius: coarse entries for link
  /// pairs, fine entries for link pairs whose coarse distance is inside the
  /// warning zone. Capacity is reserved once; a query never reallocates.
  std::vector<PairDistance> entries;
  /// The smallest distance over all link pairs, taken from the finest layer
  /// computed for that pair (fine when the pair was inside the warning zone).
  PairDistance min;
  bool has_min = false;
  int coarse_pairs_checked = 0;
  int fine_pairs_checked = 0;

  void clear() {
    entries.clear();
    min = PairDistance{};
    has_min = false;
    coarse_pairs_checked = fine_pairs_checked = 0;
  }
};

}  // namespace sca::collision
