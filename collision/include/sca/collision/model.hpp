#pragma once
// The collision model: primitives attached to link ids in two layers, plus the
// pair filter. Knows nothing of kinematics: link ids are indices into
// link_names, parents are given by the caller.
#include <sca/collision/primitives.hpp>

#include <string>
#include <utility>
#include <vector>

namespace sca::collision {

struct CollisionModel {
  std::vector<std::string> link_names;   ///< link id -> name (same order as the kinematic model)
  std::vector<Primitive> coarse;         ///< at most one per link
  std::vector<Primitive> fine;           ///< several per link, grouped by link
  std::vector<int> coarse_of_link;       ///< link id -> index into coarse, -1 if the link has no geometry
  std::vector<std::pair<int, int>> fine_range_of_link;  ///< link id -> [begin, end) into fine
  std::vector<std::pair<int, int>> allowed_pairs;       ///< link pairs (a < b) that are checked

  int numLinks() const { return static_cast<int>(link_names.size()); }
  int linkIndex(const std::string& name) const;  ///< -1 when unknown
};

/// Which link pairs to skip. Adjacent pairs (parent/child in the tree, also
/// through links without geometry joined by fixed joints) are always skipped.
struct PairExclusions {
  std::vector<std::pair<std::string, std::string>> named;  ///< from the sidecar and/or SRDF
};

/// Fills coarse_of_link, fine_range_of_link (sorting `fine` by link) and
/// allowed_pairs. `parent_link[i]` is the parent link id of link i (-1 for the root).
/// Throws std::invalid_argument on unknown link names or inconsistent input.
void finalizeModel(CollisionModel& model, const std::vector<int>& parent_link,
                   const PairExclusions& exclusions);

}  // namespace sca::collision
