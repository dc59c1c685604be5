#pragma once
// Readers for the collision sidecar (YAML) and MoveIt SRDF pair exclusions.
#include <sca/collision/model.hpp>

#include <stdexcept>
#include <string>
#include <vector>

namespace sca::collision {

/// A load error whose what() is one line: "file:line: problem".
struct LoadError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Bounds the sidecar reader enforces (README, "Bounds"): primitive radii and
/// end points within kMaxPrimitiveSize [m] of the link origin; every fine
/// primitive inside its link's coarse one, to kEnclosureTolerance [m].
constexpr double kMaxPrimitiveSize = 100.0;
constexpr double kEnclosureTolerance = 1e-4;

/// How far `inner` reaches outside `outer` [m]: the largest of
/// |end point - outer segment| + r_inner - r_outer over inner's two end
/// points (the distance to a segment is convex, so the ends bound the whole
/// inner segment); <= 0 when outer encloses inner.
double enclosureExcess(const Primitive& inner, const Primitive& outer);

/// Reads `<robot>.collision.yaml`. Link names are resolved against
/// `link_names` (the kinematic model's order). Returns a model whose
/// primitives are filled and whose exclusions are in `exclusions`;
/// call finalizeModel() afterwards. Throws LoadError.
CollisionModel readSidecar(const std::string& path, const std::vector<std::string>& link_names,
                           PairExclusions& exclusions);

/// Appends `<disable_collisions link1= link2=/>` entries of a MoveIt SRDF. Throws LoadError.
void readSrdfExclusions(const std::string& path, PairExclusions& exclusions);

}  // namespace sca::collision
