// Controller names and the factory.
#include <sca/control/baselines.hpp>
#include <sca/control/controller.hpp>
#include <sca/control/nullspace_task_interval.hpp>

#include <stdexcept>

namespace sca::control {

const char* zoneName(Zone z) {
  switch (z) {
    case Zone::Free: return "free";
    case Zone::Warning: return "warning";
    case Zone::Yellow: return "yellow";
    case Zone::Red: return "red";
  }
  return "?";
}

const std::vector<ControllerParamField>& controllerParamFields() {
  using P = ControllerParams;
  static const std::vector<ControllerParamField> fields = {
      {"warning_zone", &P::warning_zone, true},      {"yellow_zone", &P::yellow_zone, true},
      {"red_zone", &P::red_zone, true},              {"k", &P::k, false},
      {"compliance", &P::compliance, true},          {"alpha", &P::alpha, false},
      {"interval_rate", &P::interval_rate, false},   {"nullspace_gain", &P::nullspace_gain, false},
      {"tau_task", &P::tau_task, false},             {"tau_interval", &P::tau_interval, false},
      {"tau_centre", &P::tau_centre, false},         {"max_task_speed", &P::max_task_speed, true},
      {"walking_threshold", &P::walking_threshold, true}, {"walking_speed", &P::walking_speed, false},
      {"walking_yaw_rate", &P::walking_yaw_rate, false},  {"damping", &P::damping, false},
      {"repulsive_gain", &P::repulsive_gain, false},   {"reconfigure_after", &P::reconfigure_after, false},
  };
  return fields;
}

std::vector<std::string> controllerNames() {
  return {"nullspace-task-interval", "none", "emergency-stop", "gradient-nullspace", "repulsive-task-priority"};
}

std::unique_ptr<Controller> makeController(const std::string& name, const RobotDescription& robot,
                                           const ControllerParams& params) {
  using K = BaselineController::Kind;
  if (name == "nullspace-task-interval") return std::make_unique<NullspaceTaskIntervalController>(robot, params);
  if (name == "none") return std::make_unique<BaselineController>(K::None, robot, params);
  if (name == "emergency-stop") return std::make_unique<BaselineController>(K::EmergencyStop, robot, params);
  if (name == "gradient-nullspace") return std::make_unique<BaselineController>(K::GradientNullspace, robot, params);
  if (name == "repulsive-task-priority")
    return std::make_unique<BaselineController>(K::RepulsiveTaskPriority, robot, params);
  std::string known;
  for (const auto& n : controllerNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown controller '" + name + "' (known: " + known + ")");
}

}  // namespace sca::control
