// A control step allocates nothing after warm-up: global operator new is
// counted while every controller steps on the ASIMO model.
#include "controller_fixtures.hpp"

#include <sca/control/kinematics.hpp>

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_allocs{0};
}
void* operator new(std::size_t n) {
  ++g_allocs;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace sca;

TEST(Allocation, StepDoesNotAllocateAfterWarmUp) {
  const auto& robot = test::asimo();
  auto backend = collision::makeBackend("ssl", robot.collision);
  for (const auto& name : control::controllerNames()) {
    auto c = control::makeController(name, robot, control::ControllerParams{});
    control::KinematicData data(robot.kin);
    control::VecX q = robot.q_rest;
    std::vector<control::Target> t(robot.effector_links.size());
    t[0].active = true;
    t[0].x_W = control::Vec3(-0.1526, 0.0615, 1.3824);
    collision::ProximityReport rep;
    rep.entries.reserve(4096);
    control::VecX qdot(robot.kin.nq);
    control::Diagnostics diag;
    control::StepInput in;
    in.model = &robot.kin;
    in.data = &data;
    in.q = &q;
    in.targets = &t;
    in.report = &rep;
    c->reset(q);
    long during = 0;
    for (int k = 0; k < 600; ++k) {
      control::forwardKinematics(robot.kin, q, data);
      backend->update(data.X_WL);
      backend->query({0.2, 0.1}, rep);
      const long before = g_allocs.load();
      c->step(in, qdot, diag);
      if (k >= 1) during += g_allocs.load() - before;
      q += qdot * in.dt;
    }
    EXPECT_EQ(during, 0) << name;
  }
}
