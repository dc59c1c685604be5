// Controller names and the factory.
#include <sca/control/baselines.hpp>
#include <sca/control/controller.hpp>
#include <sca/control/nullspace_task_interval.hpp>

#include <cmath>
#include <limits>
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
  using F = ControllerParamField;
  constexpr double keep = std::numeric_limits<double>::quiet_NaN();  // the paper preset leaves it
  const char* guard = "approach guard";
  const char* band = "hold band";
  const char* prio = "prioritised velocity stage";
  const char* reconf = "reconfiguration";
  const char* search = "posture search";
  const char* walk = "walking stall test";
  const char* limits = "joint-limit weighting";
  const char* filt = "second task low-pass";
  const char* leak = "leak correction";
  const char* shaping = "jerk-limited output stage";
  const char* stepdamp = "step-stable damping";
  const char* obstacle = "obstacle zones";
  const char* escape = "obstacle escape";
  static const std::vector<ControllerParamField> fields = {
      {"warning_zone", &P::warning_zone, true},      {"yellow_zone", &P::yellow_zone, true},
      {"red_zone", &P::red_zone, true},              {"k", &P::k, false},
      {"compliance", &P::compliance, true},          {"alpha", &P::alpha, false},
      {"interval_rate", &P::interval_rate, false},   {"nullspace_gain", &P::nullspace_gain, false},
      {"tau_task", &P::tau_task, false},             {"tau_interval", &P::tau_interval, false},
      {"tau_centre", &P::tau_centre, false},         {"max_task_speed", &P::max_task_speed, true},
      {"walking_threshold", &P::walking_threshold, true}, {"walking_speed", &P::walking_speed, false},
      {"walking_yaw_rate", &P::walking_yaw_rate, false},  {"damping", &P::damping, false},
      {"repulsive_gain", &P::repulsive_gain, false},
      // Additions beyond the paper (name, member, > 0, kind, addition, value in the paper preset).
      {"reconfigure_after", &P::reconfigure_after, false, F::Real, reconf, 0.0},
      {"approach_guard", &P::approach_guard, false, F::Switch, guard, 0.0},
      {"guard_stop_factor", &P::guard_stop_factor, false, F::Real, guard, keep},
      {"guard_brake_time", &P::guard_brake_time, true, F::Real, guard, keep},
      {"guard_braking", &P::guard_braking, false, F::Switch, guard, 0.0},
      {"guard_far_damper", &P::guard_far_damper, false, F::Switch, guard, 0.0},
      {"guard_skip_slack", &P::guard_skip_slack, false, F::Switch, guard, 0.0},
      {"braking_reach", &P::braking_reach, false, F::Real, guard, 0.0},
      {"braking_clearance", &P::braking_clearance, false, F::Switch, guard, 0.0},
      {"braking_stop_check", &P::braking_stop_check, false, F::Switch, guard, 0.0},
      {"guard_sweeps", &P::guard_sweeps, false, F::Count, guard, keep},
      {"hold_band", &P::hold_band, false, F::Real, band, 0.0},
      {"prioritized_safety", &P::prioritized_safety, false, F::Switch, prio, 0.0},
      {"stall_settle", &P::stall_settle, false, F::Real, reconf, keep},
      {"stall_progress", &P::stall_progress, false, F::Real, reconf, keep},
      {"stall_progress_ratio", &P::stall_progress_ratio, false, F::Real, reconf, keep},
      {"stall_creep_band", &P::stall_creep_band, false, F::Real, reconf, keep},
      {"stall_far_ratio", &P::stall_far_ratio, false, F::Real, reconf, 0.0},
      {"reconfigure_max_tries", &P::reconfigure_max_tries, false, F::Count, reconf, keep},
      {"search_after_walk", &P::search_after_walk, false, F::Switch, reconf, 0.0},
      {"search_iterations", &P::search_iterations, true, F::Count, reconf, keep},
      {"move_gain", &P::move_gain, false, F::Real, reconf, keep},
      {"move_speed", &P::move_speed, false, F::Real, reconf, keep},
      {"move_brake_gain", &P::move_brake_gain, false, F::Real, reconf, 0.0},
      {"move_sync", &P::move_sync, false, F::Switch, reconf, 0.0},
      {"move_blend", &P::move_blend, true, F::Real, reconf, keep},
      {"arm_move_blend", &P::arm_move_blend, true, F::Real, reconf, keep},
      {"move_done", &P::move_done, false, F::Real, reconf, keep},
      {"move_timeout", &P::move_timeout, false, F::Real, reconf, keep},
      {"move_stall_time", &P::move_stall_time, false, F::Real, reconf, 0.0},
      {"move_diverge", &P::move_diverge, false, F::Real, reconf, keep},
      {"move_carry_error", &P::move_carry_error, false, F::Real, reconf, keep},
      {"move_carry_joint", &P::move_carry_joint, false, F::Real, reconf, 0.0},
      {"move_task_fade", &P::move_task_fade, false, F::Switch, reconf, 0.0},
      {"search_tolerance", &P::search_tolerance, true, F::Real, search, keep},
      {"search_max_seeds", &P::search_max_seeds, true, F::Count, search, keep},
      {"search_max_iterations", &P::search_max_iterations, false, F::Count, search, keep},
      {"search_lambda", &P::search_lambda, true, F::Real, search, keep},
      {"search_polish", &P::search_polish, false, F::Real, search, 0.0},
      {"search_max_step", &P::search_max_step, true, F::Real, search, keep},
      {"search_seed_margin", &P::search_seed_margin, false, F::Real, search, keep},
      {"search_near_seeds", &P::search_near_seeds, false, F::Count, search, 0.0},
      {"search_near_radius", &P::search_near_radius, false, F::Real, search, keep},
      {"search_near_band", &P::search_near_band, false, F::Real, search, 0.0},
      {"search_min_move", &P::search_min_move, false, F::Real, search, 0.0},
      {"search_max_move_time", &P::search_max_move_time, false, F::Real, search, 0.0},
      {"search_check_below", &P::search_check_below, false, F::Real, search, keep},
      {"search_settle_band", &P::search_settle_band, false, F::Real, search, keep},
      {"search_clearance_margin", &P::search_clearance_margin, false, F::Real, search, keep},
      {"search_path_step", &P::search_path_step, false, F::Real, search, 0.0},
      {"search_path_penetration", &P::search_path_penetration, false, F::Real, search, keep},
      {"search_clearance_first", &P::search_clearance_first, false, F::Switch, search, 0.0},
      {"search_seed_wrists", &P::search_seed_wrists, false, F::Switch, search, 0.0},
      {"search_reach_check", &P::search_reach_check, false, F::Switch, search, 0.0},
      {"walk_stall_rate", &P::walk_stall_rate, false, F::Real, walk, keep},
      {"walk_stall_time", &P::walk_stall_time, false, F::Real, walk, 0.0},
      {"walk_give_up_time", &P::walk_give_up_time, false, F::Real, walk, 0.0},
      {"limit_margin", &P::limit_margin, false, F::Real, limits, 0.0},
      {"limit_fade_tau", &P::limit_fade_tau, false, F::Real, limits, 0.0},
      {"velocity_weight_ref", &P::velocity_weight_ref, false, F::Real, limits, 0.0},
      {"limit_passes", &P::limit_passes, false, F::Count, limits, 0.0},
      {"task_filter_ratio", &P::task_filter_ratio, false, F::Real, filt, 0.0},
      {"leak_correction", &P::leak_correction, false, F::Switch, leak, 0.0},
      {"command_shaping", &P::command_shaping, false, F::Switch, shaping, 0.0},
      {"step_damping_length", &P::step_damping_length, false, F::Real, stepdamp, 0.0},
      // The paper preset gives obstacle pairs the paper's (self) zones.
      {"obstacle_warning_zone", &P::obstacle_warning_zone, true, F::Real, obstacle, 0.100},
      {"obstacle_yellow_zone", &P::obstacle_yellow_zone, true, F::Real, obstacle, 0.050},
      {"obstacle_red_zone", &P::obstacle_red_zone, true, F::Real, obstacle, 0.003},
      {"obstacle_escape", &P::obstacle_escape, false, F::Real, escape, 0.0},
  };
  return fields;
}

const char* controllerParamProblem(const ControllerParamField& f, double v) noexcept {
  if (!std::isfinite(v)) return "must be a finite number";
  if (f.strictly_positive ? !(v > 0.0) : !(v >= 0.0)) return f.strictly_positive ? "must be > 0" : "must be >= 0";
  if (f.kind == ControllerParamField::Switch && v != 0.0 && v != 1.0) return "must be 0 (off) or 1 (on)";
  if (f.kind == ControllerParamField::Count && (v != std::floor(v) || v > 1e9))
    return "must be a whole number (a count)";
  return nullptr;
}

const ControllerParamField* findControllerParam(const std::string& name) noexcept {
  for (const auto& f : controllerParamFields())
    if (name == f.name) return &f;
  return nullptr;
}

const char* zoneOrderProblem(const ControllerParams& p) noexcept {
  if (!(p.red_zone < p.yellow_zone)) return "red_zone must be smaller than yellow_zone";
  if (!(p.yellow_zone <= p.warning_zone)) return "yellow_zone must not exceed warning_zone";
  if (!(p.obstacle_red_zone < p.obstacle_yellow_zone)) return "obstacle_red_zone must be smaller than obstacle_yellow_zone";
  if (!(p.obstacle_yellow_zone <= p.obstacle_warning_zone))
    return "obstacle_yellow_zone must not exceed obstacle_warning_zone";
  return nullptr;
}

std::vector<std::string> controllerPresetNames() { return {"paper", "full"}; }

void applyControllerPreset(const std::string& name, ControllerParams& params) {
  const ControllerParams defaults;
  if (name == "paper") {
    for (const auto& f : controllerParamFields())
      if (f.addition != nullptr && !std::isnan(f.paper_value)) params.*f.member = f.paper_value;
    return;
  }
  if (name == "full") {
    for (const auto& f : controllerParamFields())
      if (f.addition != nullptr) params.*f.member = defaults.*f.member;
    return;
  }
  std::string known;
  for (const auto& n : controllerPresetNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown preset '" + name + "' (known: " + known + ")");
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
