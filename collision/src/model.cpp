// The collision model's bookkeeping and the pair filter (paper, section II:
// "closest points ... between all possible segment pairs", minus the pairs
// that can never collide: neighbours in the kinematic tree and listed ones).
#include <sca/collision/model.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sca::collision {

int CollisionModel::linkIndex(const std::string& name) const {
  for (std::size_t i = 0; i < link_names.size(); ++i) {
    if (link_names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

namespace {

void checkPrimitive(const CollisionModel& model, const Primitive& p, const char* what) {
  if (p.link < 0 || p.link >= model.numLinks()) {
    throw std::invalid_argument(std::string("collision model: ") + what + " primitive with link id " +
                                std::to_string(p.link) + " outside [0, " +
                                std::to_string(model.numLinks()) + ")");
  }
  const std::string& ln = model.link_names[static_cast<std::size_t>(p.link)];
  if (!std::isfinite(p.radius) || p.radius < 0.0) {
    throw std::invalid_argument("collision model: link '" + ln + "': " + what +
                                " radius must be finite and >= 0");
  }
  if (!p.p0_L.allFinite() || !p.p1_L.allFinite()) {
    throw std::invalid_argument("collision model: link '" + ln + "': " + what +
                                " end point is not finite");
  }
}

/// Nearest ancestor of `link` that carries geometry, -1 if none. Links without
/// geometry (e.g. the intermediate bodies of a 2-DoF hip) are looked through,
/// so a thigh is adjacent to the pelvis even across two bare joint links.
int nearestGeometricAncestor(int link, const std::vector<int>& parent, const std::vector<int>& coarse_of_link) {
  int p = parent[static_cast<std::size_t>(link)];
  while (p >= 0 && coarse_of_link[static_cast<std::size_t>(p)] < 0) p = parent[static_cast<std::size_t>(p)];
  return p;
}

}  // namespace

void finalizeModel(CollisionModel& model, const std::vector<int>& parent_link,
                   const PairExclusions& exclusions) {
  const int n = model.numLinks();
  if (static_cast<int>(parent_link.size()) != n) {
    throw std::invalid_argument("collision model: parent_link has " + std::to_string(parent_link.size()) +
                                " entries for " + std::to_string(n) + " links");
  }
  for (int i = 0; i < n; ++i) {
    const int p = parent_link[static_cast<std::size_t>(i)];
    if (p < -1 || p >= n || p == i) {
      throw std::invalid_argument("collision model: link '" + model.link_names[static_cast<std::size_t>(i)] +
                                  "' has invalid parent id " + std::to_string(p));
    }
  }
  // The parent chain must end at a root: no cycles.
  for (int i = 0; i < n; ++i) {
    int p = i, steps = 0;
    while (p >= 0 && steps <= n) {
      p = parent_link[static_cast<std::size_t>(p)];
      ++steps;
    }
    if (p >= 0) {
      throw std::invalid_argument("collision model: the parent chain of link '" +
                                  model.link_names[static_cast<std::size_t>(i)] + "' has a cycle");
    }
  }

  // Coarse layer: at most one primitive per link.
  model.coarse_of_link.assign(static_cast<std::size_t>(n), -1);
  for (std::size_t k = 0; k < model.coarse.size(); ++k) {
    Primitive& p = model.coarse[k];
    checkPrimitive(model, p, "coarse");
    p.layer = Layer::Coarse;
    int& slot = model.coarse_of_link[static_cast<std::size_t>(p.link)];
    if (slot >= 0) {
      throw std::invalid_argument("collision model: link '" + model.link_names[static_cast<std::size_t>(p.link)] +
                                  "' has more than one coarse primitive");
    }
    slot = static_cast<int>(k);
  }
  for (const Primitive& p : model.fine) {
    checkPrimitive(model, p, "fine");
    if (model.coarse_of_link[static_cast<std::size_t>(p.link)] < 0) {
      throw std::invalid_argument("collision model: link '" + model.link_names[static_cast<std::size_t>(p.link)] +
                                  "' has fine primitives but no coarse one");
    }
  }
  // A link without a fine list uses its coarse primitive as the fine layer,
  // so the fine pass always has something to compare.
  std::vector<char> has_fine(static_cast<std::size_t>(n), 0);
  for (const Primitive& p : model.fine) has_fine[static_cast<std::size_t>(p.link)] = 1;
  for (const Primitive& c : model.coarse) {
    if (!has_fine[static_cast<std::size_t>(c.link)]) {
      Primitive f = c;
      f.layer = Layer::Fine;
      model.fine.push_back(f);
    }
  }
  std::stable_sort(model.fine.begin(), model.fine.end(),
                   [](const Primitive& x, const Primitive& y) { return x.link < y.link; });
  model.fine_range_of_link.assign(static_cast<std::size_t>(n), {0, 0});
  for (std::size_t k = 0; k < model.fine.size(); ++k) {
    Primitive& p = model.fine[k];
    p.layer = Layer::Fine;
    auto& range = model.fine_range_of_link[static_cast<std::size_t>(p.link)];
    if (range.first == range.second) range.first = static_cast<int>(k);
    range.second = static_cast<int>(k) + 1;
  }
  for (int i = 0; i < n; ++i) {  // empty ranges point at the end, for tidiness
    auto& range = model.fine_range_of_link[static_cast<std::size_t>(i)];
    if (range.first == range.second) range = {static_cast<int>(model.fine.size()), static_cast<int>(model.fine.size())};
  }

  // Pair filter: a symmetric n x n mask of excluded pairs.
  std::vector<char> excluded(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), 0);
  auto exclude = [&](int a, int b) {
    excluded[static_cast<std::size_t>(a) * static_cast<std::size_t>(n) + static_cast<std::size_t>(b)] = 1;
    excluded[static_cast<std::size_t>(b) * static_cast<std::size_t>(n) + static_cast<std::size_t>(a)] = 1;
  };
  for (int i = 0; i < n; ++i) {
    if (model.coarse_of_link[static_cast<std::size_t>(i)] < 0) continue;
    const int anc = nearestGeometricAncestor(i, parent_link, model.coarse_of_link);
    if (anc >= 0) exclude(i, anc);
  }
  for (const auto& [name_a, name_b] : exclusions.named) {
    const int a = model.linkIndex(name_a);
    const int b = model.linkIndex(name_b);
    if (a < 0) throw std::invalid_argument("collision model: pair exclusion names unknown link '" + name_a + "'");
    if (b < 0) throw std::invalid_argument("collision model: pair exclusion names unknown link '" + name_b + "'");
    if (a != b) exclude(a, b);
  }
  model.allowed_pairs.clear();
  for (int a = 0; a < n; ++a) {
    if (model.coarse_of_link[static_cast<std::size_t>(a)] < 0) continue;
    for (int b = a + 1; b < n; ++b) {
      if (model.coarse_of_link[static_cast<std::size_t>(b)] < 0) continue;
      if (excluded[static_cast<std::size_t>(a) * static_cast<std::size_t>(n) + static_cast<std::size_t>(b)]) continue;
      model.allowed_pairs.emplace_back(a, b);
    }
  }
}

}  // namespace sca::collision
