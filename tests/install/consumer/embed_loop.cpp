// Embedding the paper's controller in a robot loop: measured joints in, command out.
#include <sca/loop/loop.hpp>

#include <iostream>

int main(int argc, char** argv) {
  const auto robot = sca::control::loadRobot(argc > 1 ? argv[1] : "models/asimo");
  sca::loop::LoopConfig config;  // the paper's controller, ssl distances, dt = 5 ms
  sca::loop::Loop loop(robot, config);
  Eigen::VectorXd q = robot.q_rest;  // on a robot: the measured joint positions
  loop.reset(q);
  const Eigen::Vector3d target(0.38, -0.25, 1.20);  // left hand, world frame [m]
  loop.setTarget(0, target);
  for (int tick = 0; tick < 1200; ++tick) {
    const Eigen::VectorXd& qdot = loop.tick(q);  // sense, distances, controller
    q += qdot * config.dt;  // on a robot: send qdot, or loop.positionCommand(q_cmd)
  }
  const double error = (loop.effectorPosition(0) - target).norm();
  std::cout << "closest pair " << loop.report().min.distance << " m, hand error " << error << " m\n";
  return error < 1e-3 && loop.report().min.distance > config.params.red_zone ? 0 : 1;
}
