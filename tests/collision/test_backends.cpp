// Both backends through the same cases: a synthetic humanoid and, when it is
// there, the ASIMO sidecar; against each other and against a brute-force
// evaluation of the two-layer rules without any culling.
#include <gtest/gtest.h>
#include <sca/collision/backend.hpp>
#include <sca/collision/segment_distance.hpp>
#include <sca/collision/sidecar.hpp>

#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "synthetic_humanoid.hpp"

namespace sca::collision {
namespace {

constexpr double kFclTol = 1e-6;  // FCL's clamped segment routine, near-parallel axes (test_fcl.cpp)
const char* const kFcl[] = {"fcl", "fcl-broadphase", "fcl-allpairs"};

using Key = std::tuple<int, int, int, int, int>;  // link_a, link_b, prim_a, prim_b, layer
Key key(const PairDistance& p) { return {p.link_a, p.link_b, p.prim_a, p.prim_b, static_cast<int>(p.layer)}; }

/// The two-layer rules evaluated on every allowed pair, nothing culled.
ProximityReport bruteForce(const CollisionModel& m, const std::vector<Pose>& X, const QueryOptions& o) {
  auto world = [&](const Primitive& p) {
    const Pose& T = X[static_cast<std::size_t>(p.link)];
    return WorldPrimitive{T * p.p0_L, T * p.p1_L, p.radius};
  };
  ProximityReport r;
  r.clear();
  for (const auto& [la, lb] : m.allowed_pairs) {
    PairDistance c;
    c.link_a = la, c.link_b = lb, c.layer = Layer::Coarse;
    c.prim_a = m.coarse_of_link[static_cast<std::size_t>(la)];
    c.prim_b = m.coarse_of_link[static_cast<std::size_t>(lb)];
    c.distance = capsuleDistance(world(m.coarse[static_cast<std::size_t>(c.prim_a)]),
                                 world(m.coarse[static_cast<std::size_t>(c.prim_b)]), c.p_a_W, c.p_b_W, c.normal_W);
    if (c.distance < o.query_radius) r.entries.push_back(c);
    PairDistance finest = c;
    if (c.distance < o.warning_zone) {
      finest.distance = INFINITY;
      for (int i = m.fine_range_of_link[static_cast<std::size_t>(la)].first; i < m.fine_range_of_link[static_cast<std::size_t>(la)].second; ++i)
        for (int j = m.fine_range_of_link[static_cast<std::size_t>(lb)].first; j < m.fine_range_of_link[static_cast<std::size_t>(lb)].second; ++j) {
          PairDistance f;
          f.link_a = la, f.link_b = lb, f.prim_a = i, f.prim_b = j, f.layer = Layer::Fine;
          f.distance = capsuleDistance(world(m.fine[static_cast<std::size_t>(i)]), world(m.fine[static_cast<std::size_t>(j)]),
                                       f.p_a_W, f.p_b_W, f.normal_W);
          if (f.distance < o.query_radius) r.entries.push_back(f);
          if (f.distance < finest.distance) finest = f;
        }
    }
    if (!r.has_min || finest.distance < r.min.distance) r.min = finest, r.has_min = true;
  }
  return r;
}

struct Stats {
  double max_min_diff = 0, max_entry_diff = 0;
  int min_pair_mismatch_ties = 0;
};

/// b must report what a reports: same minimum (pair, or a tie within tol), and
/// every entry clearly inside the query radius with the same distance.
void expectSameReport(const ProximityReport& a, const ProximityReport& b, double tol, Stats& st, const char* what) {
  ASSERT_EQ(a.has_min, b.has_min) << what;
  if (!a.has_min) return;
  const double dmin = std::abs(a.min.distance - b.min.distance);
  st.max_min_diff = std::max(st.max_min_diff, dmin);
  ASSERT_LT(dmin, tol) << what;
  if (key(a.min) != key(b.min)) {
    ++st.min_pair_mismatch_ties;  // allowed only as a tie: the other pair has the same distance
    bool found = false;
    for (const auto& e : a.entries) found = found || (key(e) == key(b.min) && std::abs(e.distance - b.min.distance) < tol);
    ASSERT_TRUE(found) << what << ": different minimum pair that is not a tie";
  }
  std::map<Key, const PairDistance*> in_b;
  for (const auto& e : b.entries) in_b[key(e)] = &e;
  for (const auto& e : a.entries) {
    auto it = in_b.find(key(e));
    if (it == in_b.end()) {
      ASSERT_GT(e.distance, 0.2 - tol) << what << ": entry missing";  // only borderline entries may be absent
      continue;
    }
    const double d = std::abs(it->second->distance - e.distance);
    st.max_entry_diff = std::max(st.max_entry_diff, d);
    ASSERT_LT(d, tol) << what;
    ASSERT_NEAR(it->second->normal_W.norm(), 1.0, 1e-9);
    if ((e.p_b_W - e.p_a_W).norm() > 1e-6) {  // closest points unique enough to compare
      ASSERT_LT((it->second->p_a_W - e.p_a_W).norm(), 1e-5) << what;
      ASSERT_LT((it->second->p_b_W - e.p_b_W).norm(), 1e-5) << what;
    }
  }
}

void runConsistency(const CollisionModel& m, int configs, unsigned seed, const char* label) {
  auto ssl = makeBackend("ssl", m);
  std::vector<std::unique_ptr<DistanceBackend>> fcl;
  for (const char* n : kFcl) fcl.push_back(makeBackend(n, m));
  std::mt19937 rng(seed);
  const QueryOptions opt;  // query radius 0.2, warning zone 0.1
  QueryOptions all;
  all.query_radius = all.warning_zone = 100.0;  // every pair, both layers
  ProximityReport rs, rf, rall;
  Stats st_oracle, st_fcl;
  double worst_fine_minus_coarse = INFINITY;
  int with_min = 0;
  for (int c = 0; c < configs; ++c) {
    const auto X = test::randomLinkPoses(m.numLinks(), rng);
    ssl->update(X);
    ssl->query(opt, rs);
    const ProximityReport bf = bruteForce(m, X, opt);
    expectSameReport(bf, rs, 1e-12, st_oracle, "ssl vs brute force");
    expectSameReport(rs, bf, 1e-12, st_oracle, "brute force vs ssl");
    with_min += rs.has_min;
    for (auto& f : fcl) {
      f->update(X);
      f->query(opt, rf);
      expectSameReport(rs, rf, kFclTol, st_fcl, f->name());
      expectSameReport(rf, rs, kFclTol, st_fcl, f->name());
    }
    // fine never smaller than coarse (every coarse primitive encloses its fine ones)
    ssl->query(all, rall);
    std::map<std::pair<int, int>, double> coarse, fine;
    for (const auto& e : rall.entries) {
      const std::pair<int, int> lp{e.link_a, e.link_b};
      if (e.layer == Layer::Coarse) coarse[lp] = e.distance;
      else fine[lp] = fine.count(lp) ? std::min(fine[lp], e.distance) : e.distance;
    }
    ASSERT_EQ(coarse.size(), m.allowed_pairs.size());
    for (const auto& [pair, fd] : fine) {
      worst_fine_minus_coarse = std::min(worst_fine_minus_coarse, fd - coarse[pair]);
      ASSERT_GE(fd, coarse[pair] - 1e-12) << label << " link pair " << pair.first << "," << pair.second;
    }
  }
  EXPECT_GT(with_min, configs / 2);
  std::printf("[ %s ] %d configs: ssl vs brute force max diff %.3g m; fcl vs ssl max |min diff| %.3g m, max entry diff %.3g m, "
              "tie-swapped minimum pairs %d; min (fine - coarse) %.3g m\n",
              label, configs, std::max(st_oracle.max_min_diff, st_oracle.max_entry_diff), st_fcl.max_min_diff,
              st_fcl.max_entry_diff, st_fcl.min_pair_mismatch_ties, worst_fine_minus_coarse);
}

TEST(Backends, SyntheticHumanoidBothBackendsAgreeOn1000Configurations) {
  auto rb = test::syntheticHumanoid();
  finalizeModel(rb.model, rb.parent, {});
  ASSERT_GE(rb.model.allowed_pairs.size(), 80u);
  runConsistency(rb.model, 1000, 1, "synthetic humanoid");
}

TEST(Backends, AsimoSidecarBothBackendsAgreeOn1000Configurations) {
  const std::string path = std::string(SCA_SOURCE_DIR) + "/models/asimo/asimo.collision.yaml";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not present";
  // the link names the sidecar lists; no tree (all pairs but the listed exclusions)
  std::vector<std::string> names;
  for (const auto& kv : YAML::LoadFile(path)["links"]) names.push_back(kv.first.as<std::string>());
  PairExclusions ex;
  CollisionModel m = readSidecar(path, names, ex);
  finalizeModel(m, std::vector<int>(names.size(), -1), ex);
  runConsistency(m, 1000, 2, "asimo sidecar");
}

/// The ssl query's passes (batched culls, then the report in pair order, then
/// the minimum over the culled pairs when nothing came within the cut) against
/// the brute force, with options that send it down each path: the defaults; a
/// query radius below the warning zone (link pairs in the warning zone whose
/// fine pairs all lie beyond the query radius take the sequential fine loop);
/// a cut so small that no pair is within it (the minimum over culled pairs).
/// And every SIMD level gives the report of the scalar level, which is the
/// one sequential loop that defines it, bit for bit.
TEST(Backends, SslPassesMatchBruteForceAndEverySimdLevelAgrees) {
  auto rb = test::syntheticHumanoid();
  finalizeModel(rb.model, rb.parent, {});
  const CollisionModel& m = rb.model;
  std::vector<std::unique_ptr<DistanceBackend>> ssl;
  std::vector<SimdLevel> levels;
  for (SimdLevel level : {SimdLevel::Scalar, SimdLevel::Avx2, SimdLevel::Avx512})
    if (simdLevelAvailable(level)) ssl.push_back(makeSslBackend(m, level)), levels.push_back(level);
  ASSERT_FALSE(ssl.empty());
  struct Case {
    double query_radius, warning_zone;
    const char* what;
  };
  const Case cases[] = {{0.2, 0.1, "defaults"}, {0.02, 0.1, "query radius inside the warning zone"},
                        {1e-4, 1e-4, "a cut of 0.1 mm"}, {-1.0, -1.0, "nothing within the cut"},
                        {0.05, 0.3, "warning zone beyond the query radius"}};
  std::mt19937 rng(11);
  int culled_minimum = 0, sequential_fine = 0;
  for (const Case& c : cases) {
    QueryOptions opt;
    opt.query_radius = c.query_radius;
    opt.warning_zone = c.warning_zone;
    Stats st;
    for (int n = 0; n < 300; ++n) {
      const auto X = test::randomLinkPoses(m.numLinks(), rng);
      std::vector<ProximityReport> r(ssl.size());
      for (std::size_t l = 0; l < ssl.size(); ++l) {
        ssl[l]->update(X);
        ssl[l]->query(opt, r[l]);
      }
      const ProximityReport bf = bruteForce(m, X, opt);
      expectSameReport(bf, r[0], 1e-12, st, c.what);
      expectSameReport(r[0], bf, 1e-12, st, c.what);
      ASSERT_EQ(r[0].entries.size(), bf.entries.size()) << c.what;
      for (std::size_t k = 0; k < bf.entries.size(); ++k)
        ASSERT_EQ(key(r[0].entries[k]), key(bf.entries[k])) << c.what << ": entry " << k << " out of order";
      if (r[0].has_min) {
        ASSERT_EQ(key(r[0].min), key(bf.min)) << c.what;  // the first smallest, as the loop
      }
      culled_minimum += r[0].has_min && r[0].min.distance >= std::max(c.query_radius, c.warning_zone);
      sequential_fine += r[0].has_min && r[0].min.layer == Layer::Fine && r[0].min.distance >= c.query_radius;
      for (std::size_t l = 1; l < ssl.size(); ++l) {
        const char* name = simdLevelName(levels[l]);
        ASSERT_EQ(r[l].has_min, r[0].has_min) << name;
        if (l > 1) {  // the SIMD widths run the same passes (the scalar width runs the loop itself)
          ASSERT_EQ(r[l].coarse_pairs_checked, r[1].coarse_pairs_checked) << name;
          ASSERT_EQ(r[l].fine_pairs_checked, r[1].fine_pairs_checked) << name;
        }
        ASSERT_EQ(r[l].entries.size(), r[0].entries.size()) << name;
        auto same = [&](const PairDistance& a, const PairDistance& b) {
          ASSERT_EQ(key(a), key(b)) << name;
          ASSERT_EQ(std::memcmp(&a.distance, &b.distance, sizeof(double)), 0) << name;
          ASSERT_EQ(std::memcmp(a.p_a_W.data(), b.p_a_W.data(), 3 * sizeof(double)), 0) << name;
          ASSERT_EQ(std::memcmp(a.p_b_W.data(), b.p_b_W.data(), 3 * sizeof(double)), 0) << name;
          ASSERT_EQ(std::memcmp(a.normal_W.data(), b.normal_W.data(), 3 * sizeof(double)), 0) << name;
        };
        for (std::size_t k = 0; k < r[0].entries.size(); ++k) same(r[l].entries[k], r[0].entries[k]);
        if (r[0].has_min) {
          same(r[l].min, r[0].min);
        }
      }
    }
  }
  // the two rare paths did run
  EXPECT_GE(culled_minimum, 300);
  EXPECT_GT(sequential_fine, 0);
  std::printf("[ ssl passes ] %zu SIMD levels; minimum from culled pairs %d times, from the sequential fine loop %d times\n",
              ssl.size(), culled_minimum, sequential_fine);
}

TEST(Backends, QueryDoesNotReallocateAndIsDeterministic) {
  auto rb = test::syntheticHumanoid();
  finalizeModel(rb.model, rb.parent, {});
  for (const char* name : {"ssl", "fcl", "fcl-broadphase"}) {
    auto b = makeBackend(name, rb.model);
    std::mt19937 rng(7);
    ProximityReport r, r2;
    QueryOptions opt;
    opt.query_radius = opt.warning_zone = 100.0;  // the largest possible report
    b->update(test::randomLinkPoses(rb.model.numLinks(), rng));
    b->query(opt, r);  // warm-up
    const auto* data = r.entries.data();
    const auto cap = r.entries.capacity();
    for (int i = 0; i < 50; ++i) {
      const auto X = test::randomLinkPoses(rb.model.numLinks(), rng);
      b->update(X);
      b->query(opt, r);
      ASSERT_EQ(r.entries.data(), data) << name;
      ASSERT_EQ(r.entries.capacity(), cap) << name;
      b->update(X);
      b->query(opt, r2);
      ASSERT_EQ(r.entries.size(), r2.entries.size());
      for (std::size_t k = 0; k < r.entries.size(); ++k) {
        ASSERT_EQ(r.entries[k].distance, r2.entries[k].distance) << name;  // bit-identical
        ASSERT_EQ(r.entries[k].p_a_W, r2.entries[k].p_a_W) << name;
      }
    }
  }
}

TEST(Backends, LayersAndCountsAreReported) {
  auto rb = test::syntheticHumanoid();
  finalizeModel(rb.model, rb.parent, {});
  auto b = makeBackend("ssl", rb.model);
  std::vector<Pose> X(static_cast<std::size_t>(rb.model.numLinks()), Pose::Identity());
  X[1].translation() = Vec3(0, 0, 0.05);  // torso on the pelvis: adjacent, excluded
  X[2].translation() = Vec3(0, 0, 0.0);   // head inside the pelvis: not adjacent
  for (std::size_t i = 3; i < X.size(); ++i) X[i].translation() = Vec3(10.0 * double(i), 0, 0);  // far away
  b->update(X);
  ProximityReport r;
  b->query(QueryOptions{}, r);
  ASSERT_TRUE(r.has_min);
  EXPECT_EQ(r.min.link_a, 0);
  EXPECT_EQ(r.min.link_b, 2);
  EXPECT_EQ(r.min.layer, Layer::Fine);
  EXPECT_LT(r.min.distance, 0.0);
  bool coarse = false, fine = false;
  for (const auto& e : r.entries) coarse |= e.layer == Layer::Coarse, fine |= e.layer == Layer::Fine;
  EXPECT_TRUE(coarse && fine);
  EXPECT_GT(r.fine_pairs_checked, 0);
  EXPECT_LT(r.coarse_pairs_checked, static_cast<int>(rb.model.allowed_pairs.size()));  // the far pairs were culled
}

// Every name offered to users is one makeBackend takes; an SIMD level the
// build or processor lacks is the documented "not available" error.
TEST(Backends, MakeBackendTakesEveryNameOfBackendNames) {
  auto rb = test::syntheticHumanoid();
  finalizeModel(rb.model, rb.parent, {});
  const std::vector<std::string> names = backendNames();
  ASSERT_GE(names.size(), 2u);
  EXPECT_EQ(names[0], "ssl");  // the default first
  EXPECT_EQ(names[1], "fcl");
  for (const std::string& name : names) {
    SimdLevel level{};
    const bool forced = sslBackendLevel(name, level);
    try {
      auto b = makeBackend(name, rb.model);
      ASSERT_NE(b, nullptr) << name;
      EXPECT_NE(std::string(b->name()), "") << name;
      if (forced) {
        EXPECT_TRUE(simdLevelAvailable(level)) << name;
      }
    } catch (const std::invalid_argument& e) {
      const bool unavailable = forced && !simdLevelAvailable(level) &&
                               std::string(e.what()).find("is not available") != std::string::npos;
      if (unavailable) {
        std::printf("[ skipped ] %s: %s\n", name.c_str(), e.what());
      } else {
        ADD_FAILURE() << name << ": " << e.what();
      }
    }
  }
  for (const char* unknown : {"bullet", "", "SSL", "ssl-avx", "ssl-", "fcl-"}) {
    try {
      makeBackend(unknown, rb.model);
      ADD_FAILURE() << "makeBackend took '" << unknown << "'";
    } catch (const std::invalid_argument& e) {
      // The message lists the names users may pick.
      for (const std::string& name : names) EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
}

TEST(Backends, UnknownNameThrows) {
  auto rb = test::syntheticHumanoid();
  finalizeModel(rb.model, rb.parent, {});
  EXPECT_THROW(makeBackend("bullet", rb.model), std::invalid_argument);
  CollisionModel raw = test::syntheticHumanoid().model;  // not finalized
  EXPECT_THROW(makeBackend("ssl", raw), std::invalid_argument);
}

}  // namespace
}  // namespace sca::collision
