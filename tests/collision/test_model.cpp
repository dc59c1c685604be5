// The pair filter of finalizeModel(): adjacency through links without
// geometry, named exclusions, bookkeeping of the two layers.
#include <gtest/gtest.h>
#include <sca/collision/model.hpp>

#include <algorithm>
#include <random>
#include <set>

namespace sca::collision {
namespace {

Primitive capsule(int link, Layer layer, double r = 0.05) {
  Primitive p;
  p.link = link;
  p.layer = layer;
  p.p0_L = Vec3(0, 0, 0);
  p.p1_L = Vec3(0, 0, 0.3);
  p.radius = r;
  return p;
}

// 0 pelvis* - 1 hip_yaw - 2 hip_roll - 3 thigh* - 4 shin*
//           \ 5 torso* - 6 head*     (* = has geometry)
CollisionModel chain() {
  CollisionModel m;
  m.link_names = {"pelvis", "hip_yaw", "hip_roll", "thigh", "shin", "torso", "head"};
  for (int l : {0, 3, 4, 5, 6}) m.coarse.push_back(capsule(l, Layer::Coarse));
  m.fine.push_back(capsule(4, Layer::Fine, 0.03));
  m.fine.push_back(capsule(0, Layer::Fine, 0.02));
  m.fine.push_back(capsule(4, Layer::Fine, 0.04));
  return m;
}
const std::vector<int> kParents = {-1, 0, 1, 2, 3, 0, 5};

std::set<std::pair<int, int>> bruteForceAllowed(const CollisionModel& m, const std::vector<int>& parent,
                                                const std::set<std::pair<int, int>>& named) {
  // independent: walk the tree up from each geometric link to the first geometric ancestor
  std::vector<int> geom(m.link_names.size(), 0);
  for (const auto& p : m.coarse) geom[static_cast<std::size_t>(p.link)] = 1;
  std::set<std::pair<int, int>> out;
  for (int a = 0; a < m.numLinks(); ++a)
    for (int b = a + 1; b < m.numLinks(); ++b) {
      if (!geom[a] || !geom[b]) continue;
      auto anc = [&](int x) { int p = parent[x]; while (p >= 0 && !geom[p]) p = parent[p]; return p; };
      if (anc(a) == b || anc(b) == a) continue;
      if (named.count({a, b}) || named.count({b, a})) continue;
      out.insert({a, b});
    }
  return out;
}

TEST(PairFilter, AdjacencyLooksThroughLinksWithoutGeometry) {
  CollisionModel m = chain();
  finalizeModel(m, kParents, {});
  const std::set<std::pair<int, int>> allowed(m.allowed_pairs.begin(), m.allowed_pairs.end());
  EXPECT_FALSE(allowed.count({0, 3}));  // pelvis - thigh across hip_yaw, hip_roll
  EXPECT_FALSE(allowed.count({3, 4}));
  EXPECT_FALSE(allowed.count({0, 5}));
  EXPECT_FALSE(allowed.count({5, 6}));
  EXPECT_TRUE(allowed.count({0, 4}));
  EXPECT_TRUE(allowed.count({3, 6}));
  EXPECT_FALSE(allowed.count({1, 4}));  // no geometry
  EXPECT_EQ(allowed, bruteForceAllowed(m, kParents, {}));
  for (const auto& [a, b] : m.allowed_pairs) EXPECT_LT(a, b);
}

TEST(PairFilter, NamedExclusionsAreRemovedInEitherOrder) {
  CollisionModel m = chain();
  PairExclusions ex;
  ex.named = {{"head", "thigh"}, {"pelvis", "shin"}, {"hip_yaw", "head"}};
  finalizeModel(m, kParents, ex);
  const std::set<std::pair<int, int>> allowed(m.allowed_pairs.begin(), m.allowed_pairs.end());
  EXPECT_EQ(allowed, bruteForceAllowed(m, kParents, {{6, 3}, {0, 4}, {1, 6}}));
  EXPECT_FALSE(allowed.count({3, 6}));
  EXPECT_FALSE(allowed.count({0, 4}));
}

TEST(PairFilter, UnknownLinkNameThrowsNamingIt) {
  CollisionModel m = chain();
  PairExclusions ex;
  ex.named = {{"head", "tail"}};
  try {
    finalizeModel(m, kParents, ex);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'tail'"), std::string::npos) << e.what();
  }
}

TEST(PairFilter, RandomTreesMatchBruteForce) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 2 + static_cast<int>(rng() % 25);
    CollisionModel m;
    std::vector<int> parent(static_cast<std::size_t>(n), -1);
    for (int i = 0; i < n; ++i) {
      m.link_names.push_back("l" + std::to_string(i));
      if (i > 0) parent[static_cast<std::size_t>(i)] = static_cast<int>(rng() % static_cast<unsigned>(i));
      if (rng() % 3 != 0) m.coarse.push_back(capsule(i, Layer::Coarse));
    }
    PairExclusions ex;
    std::set<std::pair<int, int>> named;
    for (int k = 0; k < 3; ++k) {
      const int a = static_cast<int>(rng() % static_cast<unsigned>(n)), b = static_cast<int>(rng() % static_cast<unsigned>(n));
      ex.named.emplace_back(m.link_names[static_cast<std::size_t>(a)], m.link_names[static_cast<std::size_t>(b)]);
      named.insert({a, b});
    }
    finalizeModel(m, parent, ex);
    const std::set<std::pair<int, int>> allowed(m.allowed_pairs.begin(), m.allowed_pairs.end());
    ASSERT_EQ(allowed, bruteForceAllowed(m, parent, named)) << "trial " << trial;
  }
}

TEST(Model, FineSortedByLinkAndRangesFilled) {
  CollisionModel m = chain();
  finalizeModel(m, kParents, {});
  ASSERT_EQ(m.coarse_of_link.size(), 7u);
  EXPECT_EQ(m.coarse_of_link[1], -1);
  EXPECT_EQ(m.coarse_of_link[3], 1);
  for (std::size_t k = 1; k < m.fine.size(); ++k) EXPECT_LE(m.fine[k - 1].link, m.fine[k].link);
  for (int l = 0; l < m.numLinks(); ++l) {
    const auto [b, e] = m.fine_range_of_link[static_cast<std::size_t>(l)];
    for (int k = b; k < e; ++k) EXPECT_EQ(m.fine[static_cast<std::size_t>(k)].link, l);
    const int count = static_cast<int>(std::count_if(m.fine.begin(), m.fine.end(), [&](const Primitive& p) { return p.link == l; }));
    EXPECT_EQ(e - b, count);
    // every geometric link has a fine layer (its coarse primitive when none was given)
    EXPECT_EQ(count > 0, m.coarse_of_link[static_cast<std::size_t>(l)] >= 0) << l;
  }
  EXPECT_EQ(m.fine_range_of_link[4].second - m.fine_range_of_link[4].first, 2);
  const auto [b3, e3] = m.fine_range_of_link[3];
  ASSERT_EQ(e3 - b3, 1);
  EXPECT_EQ(m.fine[static_cast<std::size_t>(b3)].radius, 0.05);  // the coarse copy
  EXPECT_EQ(m.fine[static_cast<std::size_t>(b3)].layer, Layer::Fine);
  // idempotent
  CollisionModel again = m;
  finalizeModel(again, kParents, {});
  EXPECT_EQ(again.fine.size(), m.fine.size());
  EXPECT_EQ(again.allowed_pairs, m.allowed_pairs);
}

TEST(Model, LinkIndex) {
  const CollisionModel m = chain();
  EXPECT_EQ(m.linkIndex("thigh"), 3);
  EXPECT_EQ(m.linkIndex("nope"), -1);
}

TEST(Model, InconsistentInputThrows) {
  CollisionModel m = chain();
  EXPECT_THROW(finalizeModel(m, {-1, 0}, {}), std::invalid_argument);  // wrong size
  m = chain();
  m.coarse.push_back(capsule(3, Layer::Coarse));
  EXPECT_THROW(finalizeModel(m, kParents, {}), std::invalid_argument);  // two coarse
  m = chain();
  m.coarse[0].radius = std::nan("");
  EXPECT_THROW(finalizeModel(m, kParents, {}), std::invalid_argument);
  m = chain();
  m.fine.push_back(capsule(2, Layer::Fine));  // fine without coarse
  EXPECT_THROW(finalizeModel(m, kParents, {}), std::invalid_argument);
  m = chain();
  m.coarse[0].link = 9;
  EXPECT_THROW(finalizeModel(m, kParents, {}), std::invalid_argument);
  m = chain();
  EXPECT_THROW(finalizeModel(m, {1, 0, 1, 2, 3, 0, 5}, {}), std::invalid_argument);  // cycle
}

}  // namespace
}  // namespace sca::collision
