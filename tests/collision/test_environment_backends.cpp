// The environment backends against the oracle "brute" on the bundled ASIMO:
// "ssl" (the bounding-volume hierarchy) gives brute's report entry for entry
// (same link, primitive, layer, group and obstacle, the same distance and
// points); "fcl" (FCL's broadphase) gives the same (link, group) entries to
// FCL's capsule accuracy. Scenes: random spheres and capsules in several
// groups, a table top of 10,000 spheres, moving obstacles (refitted trees),
// obstacles inside the body, empty and missing groups.
#include <gtest/gtest.h>
#include <sca/collision/environment.hpp>
#include <sca/collision/segment_distance.hpp>
#include <sca/runner/obstacle_scenes.hpp>

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>


namespace {

using namespace sca::collision;
using sca::control::RobotDescription;

constexpr double kFclTol = 1e-6;  // FCL's capsule routine (see test_backends.cpp)

const RobotDescription& asimo() {
  static const RobotDescription robot = sca::control::loadRobot(std::string(SCA_SOURCE_DIR) + "/models/asimo");
  return robot;
}

struct Backends {
  std::unique_ptr<EnvironmentBackend> brute, ssl, fcl;
  explicit Backends(const CollisionModel& m)
      : brute(makeEnvironmentBackend("brute", m)), ssl(makeEnvironmentBackend("ssl", m)), fcl(makeEnvironmentBackend("fcl", m)) {}
  void set(const std::vector<Obstacle>& obs) {
    for (auto* b : {brute.get(), ssl.get(), fcl.get()}) b->setObstacles(obs);
  }
  void move(int i, const Vec3& p0, const Vec3& p1) {
    for (auto* b : {brute.get(), ssl.get(), fcl.get()}) b->moveObstacle(i, p0, p1);
  }
  void update(const std::vector<Pose>& X) {
    for (auto* b : {brute.get(), ssl.get(), fcl.get()}) b->update(X);
  }
};

void expectSameEntry(const ObstacleDistance& a, const ObstacleDistance& b, const std::string& what) {
  EXPECT_EQ(a.link, b.link) << what;
  EXPECT_EQ(a.prim, b.prim) << what;
  EXPECT_EQ(a.layer, b.layer) << what;
  EXPECT_EQ(a.group, b.group) << what;
  EXPECT_EQ(a.obstacle, b.obstacle) << what;
  EXPECT_NEAR(a.distance, b.distance, 1e-12) << what;
  EXPECT_LE((a.p_robot_W - b.p_robot_W).norm(), 1e-12) << what;
  EXPECT_LE((a.p_obstacle_W - b.p_obstacle_W).norm(), 1e-12) << what;
  EXPECT_LE((a.normal_W - b.normal_W).norm(), 1e-12) << what;
}

/// ssl against brute: identical reports.
void expectIdentical(const EnvironmentReport& bf, const EnvironmentReport& ssl, const std::string& what) {
  ASSERT_EQ(bf.entries.size(), ssl.entries.size()) << what;
  for (std::size_t k = 0; k < bf.entries.size(); ++k) expectSameEntry(bf.entries[k], ssl.entries[k], what + " entry " + std::to_string(k));
  ASSERT_EQ(bf.has_min, ssl.has_min) << what;
  if (bf.has_min) expectSameEntry(bf.min, ssl.min, what + " min");
}

struct FclStats {
  double max_diff = 0.0;
  int boundary_skips = 0;
};

/// fcl against brute: the same (link, group) entries with distances within
/// kFclTol, except where a coarse distance lies within kFclTol of the warning
/// zone or the final one within kFclTol of the query radius (a layer or an
/// entry may then flip). `coarse` is brute's coarse-only report.
void expectClose(const EnvironmentReport& bf, const EnvironmentReport& fcl, const EnvironmentReport& coarse,
                 const EnvironmentQueryOptions& opt, FclStats& st, const std::string& what) {
  std::map<std::pair<int, int>, const ObstacleDistance*> a, b, c;
  for (const auto& e : bf.entries) a[{e.link, e.group}] = &e;
  for (const auto& e : fcl.entries) b[{e.link, e.group}] = &e;
  for (const auto& e : coarse.entries) c[{e.link, e.group}] = &e;
  auto near_boundary = [&](const std::pair<int, int>& key, double d) {
    const bool at_wz = c.count(key) && std::abs(c[key]->distance - opt.warning_zone) < kFclTol;
    return at_wz || std::abs(d - opt.query_radius) < kFclTol;
  };
  for (const auto& [key, e] : a) {
    if (!b.count(key)) {
      EXPECT_TRUE(near_boundary(key, e->distance)) << what << ": fcl misses link " << key.first << " group " << key.second;
      ++st.boundary_skips;
      continue;
    }
    const ObstacleDistance& f = *b[key];
    if (f.layer != e->layer) {
      EXPECT_TRUE(near_boundary(key, e->distance)) << what << ": layer differs, link " << key.first;
      ++st.boundary_skips;
      continue;
    }
    EXPECT_NEAR(f.distance, e->distance, kFclTol) << what << " link " << key.first << " group " << key.second;
    // the closest points of another obstacle at an equal distance (a tie) are
    // as good; otherwise they agree
    if (f.obstacle == e->obstacle && f.prim == e->prim) {
      EXPECT_LE((f.p_robot_W - e->p_robot_W).norm(), 1e-5) << what;
      EXPECT_LE((f.p_obstacle_W - e->p_obstacle_W).norm(), 1e-5) << what;
    }
    st.max_diff = std::max(st.max_diff, std::abs(f.distance - e->distance));
  }
  for (const auto& [key, f] : b)
    if (!a.count(key)) {
      EXPECT_TRUE(near_boundary(key, f->distance)) << what << ": fcl has an extra link " << key.first;
      ++st.boundary_skips;
    }
  ASSERT_EQ(bf.has_min, fcl.has_min) << what;
  if (bf.has_min) {
    EXPECT_NEAR(bf.min.distance, fcl.min.distance, kFclTol) << what;
  }
}

const EnvironmentQueryOptions kOptions[] = {
    {0.2, 0.1},    // the defaults
    {0.05, 0.1},   // query radius inside the warning zone
    {0.3, 0.05},   // warning zone inside the query radius
    {1e-4, 1e-4},  // a cut of 0.1 mm
};

/// Every option set: ssl identical to brute, fcl close. Returns the number of
/// entries compared (so that a scene that reports nothing fails).
long compareAll(Backends& b, const std::string& what, FclStats& st, long* ssl_pairs = nullptr, long* brute_pairs = nullptr) {
  long entries = 0;
  EnvironmentReport rb, rs, rf, rc;
  for (const auto& opt : kOptions) {
    b.brute->query(opt, rb);
    b.ssl->query(opt, rs);
    b.fcl->query(opt, rf);
    EnvironmentQueryOptions coarse_only = opt;
    coarse_only.warning_zone = -1.0;
    coarse_only.query_radius = 10.0;
    b.brute->query(coarse_only, rc);
    const std::string w = what + " (qr " + std::to_string(opt.query_radius) + ", wz " + std::to_string(opt.warning_zone) + ")";
    expectIdentical(rb, rs, w);
    expectClose(rb, rf, rc, opt, st, w);
    entries += static_cast<long>(rb.entries.size());
    if (ssl_pairs) *ssl_pairs += rs.primitive_pairs_checked;
    if (brute_pairs) *brute_pairs += rb.primitive_pairs_checked;
  }
  return entries;
}

TEST(EnvironmentBackends, NamesSslFirstAndUnknownThrows) {
  const auto names = environmentBackendNames();
  ASSERT_EQ(names.size(), 3u);
  EXPECT_EQ(names[0], "ssl");
  EXPECT_EQ(names[1], "fcl");
  EXPECT_EQ(names[2], "brute");
  for (const auto& n : names) EXPECT_STREQ(makeEnvironmentBackend(n, asimo().collision)->name(), n.c_str());
  EXPECT_THROW(makeEnvironmentBackend("bvh", asimo().collision), std::invalid_argument);
}

TEST(EnvironmentBackends, BadObstaclesThrowInEveryBackend) {
  for (const auto& n : environmentBackendNames()) {
    auto b = makeEnvironmentBackend(n, asimo().collision);
    Obstacle o;
    o.radius = 0.1;
    o.group = -1;
    EXPECT_THROW(b->setObstacles({o}), std::invalid_argument) << n;
    o.group = 0;
    o.radius = -0.1;
    EXPECT_THROW(b->setObstacles({o}), std::invalid_argument) << n;
    o.radius = 0.1;
    o.p1_W.x() = NAN;
    EXPECT_THROW(b->setObstacles({o}), std::invalid_argument) << n;
    o.p1_W.x() = 0.0;
    b->setObstacles({o, o});
    EXPECT_EQ(b->groups(), 1) << n;
    EXPECT_EQ(b->obstacles().size(), 2u) << n;
  }
}

TEST(EnvironmentBackends, RandomSpheresAndCapsulesInSeveralGroupsMatchBrute) {
  const auto& robot = asimo();
  Backends b(robot.collision);
  std::mt19937_64 rng(7);
  FclStats st;
  long entries = 0;
  const auto postures = sca::runner::randomPostures(robot, 60, 3);
  for (int scene = 0; scene < 6; ++scene) {
    auto obs = sca::runner::randomObstacles(robot, 150, false, 0, 3, 0.2, rng);
    const auto caps = sca::runner::randomObstacles(robot, 150, true, 2, 3, 0.2, rng);
    obs.insert(obs.end(), caps.begin(), caps.end());
    b.set(obs);
    ASSERT_EQ(b.ssl->groups(), 5);
    for (int k = 0; k < 10; ++k) {
      b.update(postures[static_cast<std::size_t>(scene * 10 + k)]);
      entries += compareAll(b, "scene " + std::to_string(scene) + " posture " + std::to_string(k), st);
    }
  }
  EXPECT_GT(entries, 1000);
  std::printf("[ random ] %ld entries; fcl max |diff| %.3g m, %d boundary cases\n", entries, st.max_diff, st.boundary_skips);
}

TEST(EnvironmentBackends, TableTopOf10000SpheresMatchesBruteAndIsCulled) {
  const auto& robot = asimo();
  Backends b(robot.collision);
  auto obs = sca::runner::tableTop(robot, 10000, 0.015, 0);
  ASSERT_EQ(obs.size(), 10000u);
  std::mt19937_64 rng(5);
  const auto more = sca::runner::randomObstacles(robot, 20, true, 1, 2, 0.1, rng);
  obs.insert(obs.end(), more.begin(), more.end());
  b.set(obs);
  FclStats st;
  long entries = 0, ssl_pairs = 0, brute_pairs = 0;
  // the rest posture (hands inside the table's warning zone) and random ones
  sca::control::KinematicData data(robot.kin);
  sca::control::forwardKinematics(robot.kin, robot.q_rest, data);
  b.update(data.X_WL);
  EnvironmentReport r;
  b.brute->query({0.2, 0.1}, r);
  int hand_entries = 0;
  for (const auto& e : r.entries)
    for (int l : robot.effector_links) hand_entries += e.link == l && e.group == 0 && e.layer == Layer::Fine;
  EXPECT_EQ(hand_entries, 2) << "both rest hands within the table's warning zone";
  entries += compareAll(b, "rest", st, &ssl_pairs, &brute_pairs);
  for (const auto& X : sca::runner::randomPostures(robot, 12, 9)) {
    b.update(X);
    entries += compareAll(b, "table", st, &ssl_pairs, &brute_pairs);
  }
  EXPECT_GT(entries, 100);
  // the hierarchy computes a small part of brute's exact distances
  EXPECT_LT(ssl_pairs * 50, brute_pairs) << ssl_pairs << " vs " << brute_pairs;
  std::printf("[ table ] %ld entries; exact pairs ssl %ld vs brute %ld; fcl max |diff| %.3g m, %d boundary cases\n",
              entries, ssl_pairs, brute_pairs, st.max_diff, st.boundary_skips);
}

TEST(EnvironmentBackends, MovingObstaclesRefitAndMatchBrute) {
  const auto& robot = asimo();
  Backends b(robot.collision);
  std::mt19937_64 rng(13);
  auto obs = sca::runner::tableTop(robot, 1000, 0.02, 0);  // static
  const std::size_t first_moving = obs.size();
  auto moving = sca::runner::randomObstacles(robot, 50, false, 1, 2, 0.3, rng);
  const auto caps = sca::runner::randomObstacles(robot, 50, true, 3, 2, 0.3, rng);
  moving.insert(moving.end(), caps.begin(), caps.end());
  obs.insert(obs.end(), moving.begin(), moving.end());
  b.set(obs);
  std::vector<Vec3> v(moving.size());
  for (auto& x : v) x = Vec3(sca::runner::uniformIn(rng, -1, 1), sca::runner::uniformIn(rng, -1, 1), sca::runner::uniformIn(rng, -1, 1));
  const auto postures = sca::runner::randomPostures(robot, 40, 21);
  FclStats st;
  long entries = 0;
  for (int step = 0; step < 40; ++step) {
    for (std::size_t k = 0; k < moving.size(); ++k) {
      // 1 m/s for 20 ms per step; every 10th step one jumps across the body
      Vec3 d = 0.02 * v[k];
      if (step % 10 == 9 && k % 7 == 0) d = -0.8 * v[k];
      moving[k].p0_W += d;
      moving[k].p1_W += d;
      b.move(static_cast<int>(first_moving + k), moving[k].p0_W, moving[k].p1_W);
    }
    EXPECT_EQ(b.ssl->obstacles()[first_moving].p0_W, moving[0].p0_W);
    b.update(postures[static_cast<std::size_t>(step)]);
    entries += compareAll(b, "step " + std::to_string(step), st);
  }
  EXPECT_GT(entries, 300);
  std::printf("[ moving ] %ld entries; fcl max |diff| %.3g m, %d boundary cases\n", entries, st.max_diff, st.boundary_skips);
}

TEST(EnvironmentBackends, ObstaclesInsideTheBodyGiveNegativeDistancesLikeBrute) {
  const auto& robot = asimo();
  Backends b(robot.collision);
  FclStats st;
  long entries = 0;
  int negative = 0;
  for (const auto& X : sca::runner::randomPostures(robot, 10, 31)) {
    std::vector<Obstacle> obs;
    int g = 0;
    // a small sphere inside every coarse primitive, half its radius off the
    // axis midpoint (on the axis the normal would be any perpendicular), 3 groups
    for (const auto& p : robot.collision.coarse) {
      Obstacle o;
      const Pose& XL = X[static_cast<std::size_t>(p.link)];
      const Vec3 axis = XL.linear() * (p.p1_L - p.p0_L);
      const Vec3 off = 0.5 * p.radius * anyPerpendicular(axis.norm() > 0.0 ? axis : Vec3::UnitZ());
      o.p0_W = o.p1_W = XL * (0.5 * (p.p0_L + p.p1_L)) + off;
      o.radius = 0.01;
      o.group = g++ % 3;
      obs.push_back(o);
    }
    b.set(obs);
    b.update(X);
    entries += compareAll(b, "inside", st);
    EnvironmentReport r;
    b.ssl->query({0.2, 0.1}, r);
    for (const auto& e : r.entries) negative += e.distance < 0.0;
    ASSERT_TRUE(r.has_min);
    EXPECT_LT(r.min.distance, -0.01);
  }
  EXPECT_GT(negative, 10 * 3);
  EXPECT_GT(entries, 100);
}

// Obstacles outside the box of the robot's own coarse axes, each in a group
// of its own, from touching to 0.4 m beyond it: ssl skips whole groups by
// that box (less the largest robot radius) before the per-link descents, and
// the groups near the cut are where a wrong skip would show.
TEST(EnvironmentBackends, GroupsBesideTheRobotsBoxAreSkippedExactly) {
  const auto& robot = asimo();
  Backends b(robot.collision);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto postures = sca::runner::randomPostures(robot, 12, 17);
  FclStats st;
  long entries = 0, beyond_yellow = 0;
  for (std::size_t k = 0; k < postures.size(); ++k) {
    const auto& X = postures[k];
    Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
    for (const auto& p : robot.collision.coarse) {
      const auto& T = X[static_cast<std::size_t>(p.link)];
      for (const auto& e : {T * p.p0_L, T * p.p1_L}) lo = lo.cwiseMin(e), hi = hi.cwiseMax(e);
    }
    std::vector<Obstacle> obs;
    while (obs.size() < 300) {
      const Vec3 c(lo.x() - 0.4 + u(rng) * (hi.x() - lo.x() + 0.8), lo.y() - 0.4 + u(rng) * (hi.y() - lo.y() + 0.8),
                   lo.z() - 0.4 + u(rng) * (hi.z() - lo.z() + 0.8));
      if ((c.array() >= lo.array()).all() && (c.array() <= hi.array()).all()) continue;  // outside the box only
      Obstacle o;
      o.p0_W = o.p1_W = c;
      o.radius = 0.12 * u(rng);
      o.group = static_cast<int>(obs.size());
      obs.push_back(o);
    }
    b.set(obs);
    b.update(X);
    EnvironmentReport r;
    b.brute->query({0.2, 0.1}, r);
    for (const auto& e : r.entries) beyond_yellow += e.distance > 0.05 ? 1 : 0;
    entries += compareAll(b, "beside the box, posture " + std::to_string(k), st);
  }
  EXPECT_GT(entries, 200);
  EXPECT_GT(beyond_yellow, 50);
}

TEST(EnvironmentBackends, NoObstaclesAndGroupsWithoutObstacles) {
  const auto& robot = asimo();
  Backends b(robot.collision);
  const auto postures = sca::runner::randomPostures(robot, 5, 41);
  b.set({});
  EXPECT_EQ(b.ssl->groups(), 0);
  EnvironmentReport r;
  for (auto* be : {b.brute.get(), b.ssl.get(), b.fcl.get()}) {
    be->update(postures[0]);
    be->query({0.2, 0.1}, r);
    EXPECT_TRUE(r.entries.empty());
    EXPECT_FALSE(r.has_min);
  }
  // groups 0 and 4 only: 1..3 hold nothing
  std::mt19937_64 rng(3);
  auto obs = sca::runner::randomObstacles(robot, 100, true, 0, 1, 0.1, rng);
  for (std::size_t k = 50; k < obs.size(); ++k) obs[k].group = 4;
  b.set(obs);
  EXPECT_EQ(b.ssl->groups(), 5);
  EXPECT_EQ(b.ssl->maxReportEntries(), b.brute->maxReportEntries());
  FclStats st;
  long entries = 0;
  for (const auto& X : postures) {
    b.update(X);
    entries += compareAll(b, "gaps", st);
  }
  EXPECT_GT(entries, 20);
}

}  // namespace
