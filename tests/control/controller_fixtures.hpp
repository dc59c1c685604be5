#pragma once
// Shared helpers of the controller tests: the ASIMO model, a trace recorder
// and one-target episodes.
#include <sca/runner/episode.hpp>

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace sca::test {

inline const control::RobotDescription& asimo() {
  static const control::RobotDescription robot = control::loadRobot(SCA_SOURCE_DIR "/models/asimo");
  return robot;
}

/// Everything a test wants to look at after an episode, per step.
struct Recorder : runner::TraceSink {
  std::vector<double> t, d, f, hw, speed0;
  std::vector<control::Zone> zone;
  std::vector<control::VecX> qdot;
  std::vector<control::Vec3> x0;
  void onStep(const runner::StepView& v) override {
    t.push_back(v.t);
    d.push_back(v.diag->has_pair ? v.diag->min_distance : 1.0);
    f.push_back(v.diag->f_virtual.norm());
    hw.push_back(0.5 * (v.diag->interval_hi[0] - v.diag->interval_lo[0]).cwiseAbs().maxCoeff());
    zone.push_back(v.diag->zone);
    qdot.push_back(*v.qdot);
    x0.push_back((*v.x_effector)[0]);
  }
};

inline runner::Episode oneTarget(const std::string& name, int effector, const control::Vec3& x, double duration) {
  runner::Episode ep;
  ep.name = name;
  ep.duration = duration;
  ep.targets.push_back({0.0, effector, x});
  return ep;
}

inline runner::RunConfig config(const std::string& controller) {
  runner::RunConfig c;
  c.controller = controller;
  return c;
}

}  // namespace sca::test
