// One episode on the closed loop (sca::loop::Loop): the target schedule, the
// metrics and the trace around its step; and the paper's random test set.
#include <sca/control/kinematics.hpp>
#include <sca/runner/episode.hpp>
#include <sca/runner/motion_metrics.hpp>
#include <sca/runner/parallel_runner.hpp>
#include <sca/runner/sim_mujoco.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>

namespace sca::runner {

Vec3 TimedTarget::positionAt(double t_episode) const noexcept {
  if (path.size() < 2) return x_W;
  const double length = path.back().t;
  double s = t_episode - t;
  if (!(s > 0.0)) return path.front().x_W;
  if (repeat && length > 0.0) s = std::fmod(s, length);
  if (s >= length) return path.back().x_W;
  // The segment [k-1, k] with path[k-1].t <= s < path[k].t.
  const auto it = std::upper_bound(path.begin(), path.end(), s, [](double v, const PathPoint& p) { return v < p.t; });
  const PathPoint& b = *it;
  const PathPoint& a = *(it - 1);
  const double span = b.t - a.t;
  const double u = span > 0.0 ? (s - a.t) / span : 1.0;
  return a.x_W + u * (b.x_W - a.x_W);
}

namespace {
// Early stop: all final targets within tolerance (or the emergency stop
// latched) and every |qdot_i| below kRestSpeed for kRestTime. Deterministic:
// it depends on the simulated state only.
constexpr double kRestSpeed = 1e-4;  // [rad/s or m/s]
constexpr double kRestTime = 0.1;    // [s]
// With sim = "mujoco" the simulated joints must also be still: servo settling
// and contact jitter keep them above kRestSpeed long after the command stops.
constexpr double kSimRestSpeed = 1e-3;  // [rad/s or m/s]

loop::LoopConfig loopConfig(const RunConfig& c) {
  loop::LoopConfig l;
  l.controller = c.controller;
  l.backend = c.backend;
  l.params = c.params;
  l.dt = c.dt;
  l.query_radius = c.query_radius;
  l.environment_backend = c.environment_backend;
  return l;
}

// The plant of a run: null (the loop's kinematic integration) or MuJoCo.
std::unique_ptr<MujocoPlant> makePlant(const control::RobotDescription& r, const RunConfig& c) {
  if (!(c.dt > 0.0) || !std::isfinite(c.dt)) throw std::invalid_argument("run config: dt must be > 0");
  if (c.sim != "kinematic" && c.sim != "mujoco")
    throw std::invalid_argument("run config: unknown simulation '" + c.sim + "' (known: kinematic, mujoco)");
  if (c.sim != "mujoco") return nullptr;
  SimOptions so;
  // MuJoCo reports pairs inside the warning zone: exactly those whose fine
  // distances our report holds (the comparison's domain).
  so.contact_margin = c.params.warning_zone;
  const double ticks = c.dt / so.servo_period;
  if (std::abs(ticks - std::round(ticks)) > 1e-6 || std::round(ticks) < 1.0)
    throw std::invalid_argument("run config: with sim mujoco, dt must be a multiple of the 1 ms servo period");
  return std::make_unique<MujocoPlant>(r, so);
}

// The target windows of an episode: target k is active from its start step
// until the next target of the same effector (or the end).
struct Schedule {
  std::vector<long> start_step, end_step, first_step;  // end: the step at which the window closes
  std::vector<char> reached, is_final;

  Schedule(const Episode& episode, double dt, long steps) {
    const size_t nt = episode.targets.size();
    start_step.assign(nt, 0);
    end_step.assign(nt, steps);
    first_step.assign(nt, -1);
    reached.assign(nt, 0);
    is_final.assign(nt, 1);
    for (size_t k = 0; k < nt; ++k) {
      start_step[k] = std::max(0L, static_cast<long>(std::ceil(episode.targets[k].t / dt - 1e-9)));
      for (size_t j = k + 1; j < nt; ++j)
        if (episode.targets[j].effector == episode.targets[k].effector) {
          end_step[k] = std::max(0L, static_cast<long>(std::ceil(episode.targets[j].t / dt - 1e-9)));
          is_final[k] = 0;
          break;
        }
    }
  }
};

void checkEpisode(const Episode& episode, int nq, int ne) {
  if (episode.q_start.size() != 0 && episode.q_start.size() != nq)
    throw std::invalid_argument("episode '" + episode.name + "': q_start has " +
                                std::to_string(episode.q_start.size()) + " entries, the robot has " +
                                std::to_string(nq));
  for (size_t k = 0; k < episode.targets.size(); ++k) {
    const TimedTarget& tt = episode.targets[k];
    if (tt.effector < 0 || tt.effector >= ne || !tt.x_W.allFinite() || !std::isfinite(tt.t) ||
        (k > 0 && tt.t < episode.targets[k - 1].t))
      throw std::invalid_argument("episode '" + episode.name + "': target " + std::to_string(k) +
                                  " has a bad effector, time or position (or targets not sorted by t)");
    for (size_t p = 0; p < tt.path.size(); ++p)
      if (!tt.path[p].x_W.allFinite() || !std::isfinite(tt.path[p].t) || (p == 0 && tt.path[p].t != 0.0) ||
          (p > 0 && !(tt.path[p].t > tt.path[p - 1].t)))
        throw std::invalid_argument("episode '" + episode.name + "': target " + std::to_string(k) +
                                    " has a bad path (times from 0, increasing; finite positions)");
  }
}
}  // namespace

struct EpisodeRunner::Impl {
  RunConfig config;
  std::unique_ptr<MujocoPlant> sim;  // sim = "mujoco" only
  loop::Loop loop;
  MotionMeter meter;
  std::vector<Vec3> x_eff;
  VecX a_max;                                  // the robot's acceleration limits (unavoidable test)
  Eigen::Matrix<double, 3, Eigen::Dynamic> J;  // a robot point's Jacobian
  bool stop_on_request = false;

  Impl(const control::RobotDescription& r, const RunConfig& c)
      : config(c), sim(makePlant(r, c)), loop(r, loopConfig(c), sim.get()) {
    // The limits the stream is judged by: the robot's, also when the
    // jerk-limited stage is switched off.
    VecX a = r.qddot_max, j = r.qdddot_max;
    if (a.size() != r.kin.nq || j.size() != r.kin.nq) control::defaultMotionLimits(r, a, j);
    meter.configure(a, j, c.dt);
    a_max = a;
    J.setZero(3, r.kin.nq);
    x_eff.assign(r.effector_links.size(), Vec3::Zero());
  }
};

EpisodeRunner::EpisodeRunner(const control::RobotDescription& robot, const RunConfig& config)
    : impl_(std::make_unique<Impl>(robot, config)) {}
EpisodeRunner::~EpisodeRunner() = default;

namespace {

// One episode on the loop: the target schedule before the controller, the
// metrics and the trace after it (loop::StepObserver).
class EpisodeObserver final : public loop::StepObserver {
 public:
  EpisodeObserver(const Episode& episode, const RunConfig& cfg, Schedule& schedule, std::vector<Vec3>& x_eff,
                  MotionMeter& meter, EpisodeResult& res, TraceSink* sink, const VecX& a_max,
                  Eigen::Matrix<double, 3, Eigen::Dynamic>& J)
      : episode_(episode), cfg_(cfg), sch_(schedule), x_eff_(x_eff), meter_(meter), res_(res), sink_(sink),
        current_(x_eff.size(), -1), a_max_(a_max), J_(J) {}

  long k = 0;  // the step being run

  // Effector positions of the current posture; windows that close at step k
  // (error measured before the next target acts).
  void track(const loop::Loop& loop, Schedule& sch) {
    for (size_t e = 0; e < x_eff_.size(); ++e) x_eff_[e] = loop.effectorPosition(static_cast<int>(e));
    const double t = static_cast<double>(k) * cfg_.dt;
    for (size_t j = 0; j < episode_.targets.size(); ++j) {
      const int e = episode_.targets[j].effector;
      const double err = (x_eff_[static_cast<size_t>(e)] - episode_.targets[j].positionAt(t)).norm();
      if (k >= sch.start_step[j] && k <= sch.end_step[j] && sch.first_step[j] < 0 && err < cfg_.reach_tolerance)
        sch.first_step[j] = k;
      if (k == sch.end_step[j]) sch.reached[j] = err < cfg_.reach_tolerance ? 1 : 0;
    }
  }

  // Sized once per episode: per (link, group) inside the obstacle yellow zone;
  // per group judged unavoidable, entered the red zone.
  void prepareWorld(const loop::Loop& loop) {
    const std::size_t groups = episode_.obstacles.size();
    inside_.assign(static_cast<std::size_t>(loop.robot().collision.numLinks()) * std::max<std::size_t>(groups, 1), 0);
    unavoidable_.assign(groups, 0);
    red_.assign(groups, 0);
  }

  // Honest accounting (docs/method.md, "Obstacles"): when an object enters
  // the obstacle yellow zone of a link, it is unavoidable if it is already
  // inside the red zone, or if its own closing speed v_c exceeds the fastest
  // retreat of the robot point along the normal, v_r = sum |J_n,i| qdot_max,i,
  // or if the point, accelerating at a_r = sum |J_n,i| qddot_max,i, cannot
  // match v_c before the gap to the red zone is used up: v_c^2 / (2 a_r) >
  // d - d_red. Joints the controller may not move (locked, walking) do not retreat.
  void accountObstacles(const loop::Loop& loop) {
    const collision::EnvironmentReport& env = loop.environmentReport();
    const control::ControllerParams& P = cfg_.params;
    if (env.has_min) res_.obstacle_min_distance = std::min(res_.obstacle_min_distance, env.min.distance);
    if (env.has_min && env.min.distance < P.obstacle_red_zone) ++res_.obstacle_red_zone_steps;
    const control::RobotDescription& robot = loop.robot();
    const std::size_t groups = episode_.obstacles.size();
    std::fill(seen_.begin(), seen_.end(), 0);
    seen_.resize(inside_.size(), 0);
    for (const collision::ObstacleDistance& e : env.entries) {
      if (e.link < 0 || e.group < 0 || static_cast<std::size_t>(e.group) >= groups) continue;
      const std::size_t g = static_cast<std::size_t>(e.group);
      const std::size_t slot = static_cast<std::size_t>(e.link) * groups + g;
      if (e.distance < P.obstacle_red_zone) red_[g] = 1;
      if (!(e.distance < P.obstacle_yellow_zone)) continue;
      seen_[slot] = 1;
      if (inside_[slot]) continue;  // judged when it entered
      inside_[slot] = 1;
      bool unavoidable = e.distance < P.obstacle_red_zone;
      if (!unavoidable) {
        control::pointJacobian(robot.kin, loop.data(), e.link, e.p_robot_W, J_);
        double v_r = 0.0, a_r = 0.0;
        for (int i = 0; i < robot.kin.nq; ++i) {
          bool fixed = false;
          for (int l : robot.locked_q) fixed = fixed || l == i;
          for (int w : robot.walking_q) fixed = fixed || w == i;
          if (fixed) continue;
          const double jn = std::abs(J_.col(i).dot(e.normal_W));
          v_r += jn * robot.kin.qdot_max[i];
          a_r += jn * a_max_[i];
        }
        const auto& vel = loop.obstacleVelocities();
        const double v_c = e.obstacle >= 0 && static_cast<std::size_t>(e.obstacle) < vel.size()
                               ? std::max(0.0, -e.normal_W.dot(vel[static_cast<std::size_t>(e.obstacle)]))
                               : 0.0;
        unavoidable = v_c > 0.0 && (v_c > v_r || !(a_r > 0.0) || v_c * v_c / (2.0 * a_r) > e.distance - P.obstacle_red_zone);
      }
      if (unavoidable) unavoidable_[g] = 1;
    }
    for (std::size_t i = 0; i < inside_.size(); ++i)
      if (!seen_[i]) inside_[i] = 0;  // left the yellow zone: a new entry is judged again
  }

  void finishObstacles() {
    for (std::size_t g = 0; g < unavoidable_.size(); ++g) {
      res_.obstacle_unavoidable += unavoidable_[g];
      res_.obstacle_avoidable_red += red_[g] && !unavoidable_[g] ? 1 : 0;
    }
  }

  void sensed(loop::Loop& loop) override {
    track(loop, sch_);
    if (loop.hasObstacles()) accountObstacles(loop);
    const collision::ProximityReport& report = loop.report();
    if (report.has_min) {
      res_.min_distance = std::min(res_.min_distance, report.min.distance);
      if (report.min.distance < cfg_.params.red_zone) res_.red_zone_entered = true;
    }
    // Active targets at t: the latest target per effector with t_i <= t.
    for (size_t j = 0; j < episode_.targets.size(); ++j)
      if (sch_.start_step[j] <= k) current_[static_cast<size_t>(episode_.targets[j].effector)] = static_cast<int>(j);
    std::vector<control::Target>& targets = loop.targets();
    for (size_t e = 0; e < current_.size(); ++e) {
      const int j = current_[e];
      targets[e].active = j >= 0;
      if (j >= 0) targets[e].x_W = episode_.targets[static_cast<size_t>(j)].positionAt(static_cast<double>(k) * cfg_.dt);
    }
  }

  void commanded(loop::Loop& loop) override {
    const control::Diagnostics& diag = loop.diagnostics();
    res_.nan_count += loop.nanReplaced();
    if (diag.emergency_stop && !diag.obstacle_stop) res_.emergency_stop = true;
    if (diag.obstacle_stop) res_.obstacle_stop = true;
    if (diag.walking) res_.walked = true;
    if (sink_ != nullptr) {
      StepView v;
      v.t = static_cast<double>(k) * cfg_.dt;
      v.q = &loop.q();
      v.qdot = &loop.qdot();
      v.x_effector = &x_eff_;
      v.targets = &loop.targets();
      v.diag = &diag;
      v.report = &loop.report();
      v.q_cmd = loop.plant().command();
      v.loop = &loop;
      sink_->onStep(v);
    }
    // Smoothness of the command stream: jumps, acceleration, jerk, limit
    // violations and chatter, by finite differences (motion_metrics.hpp).
    meter_.add(loop.qdot());
  }

  const std::vector<int>& current() const { return current_; }

 private:
  const Episode& episode_;
  const RunConfig& cfg_;
  Schedule& sch_;
  std::vector<Vec3>& x_eff_;
  MotionMeter& meter_;
  EpisodeResult& res_;
  TraceSink* sink_;
  std::vector<int> current_;  // target index active per effector
  const VecX& a_max_;
  Eigen::Matrix<double, 3, Eigen::Dynamic>& J_;
  std::vector<char> inside_, seen_, unavoidable_, red_;
};

}  // namespace

void EpisodeRunner::stopOnRequest(bool on) { impl_->stop_on_request = on; }

EpisodeResult EpisodeRunner::run(const Episode& episode, TraceSink* sink) {
  Impl& s = *impl_;
  loop::Loop& loop = s.loop;
  const control::RobotDescription& robot = loop.robot();
  const RunConfig& cfg = s.config;
  const int nq = robot.kin.nq;
  checkEpisode(episode, nq, static_cast<int>(robot.effector_links.size()));
  const double duration = episode.duration > 0.0 ? episode.duration : cfg.duration;
  const long steps = std::max(0L, static_cast<long>(std::llround(duration / cfg.dt)));
  Schedule sch(episode, cfg.dt, steps);
  const size_t nt = episode.targets.size();

  loop.setObstacles(episode.obstacles);
  loop.reset(episode.q_start.size() == nq ? episode.q_start : robot.q_rest);
  s.meter.reset();
  EpisodeResult res;
  res.name = episode.name;
  res.targets_total = static_cast<int>(nt);
  res.min_distance = std::numeric_limits<double>::infinity();
  res.obstacle_min_distance = std::numeric_limits<double>::infinity();
  EpisodeObserver obs(episode, cfg, sch, s.x_eff, s.meter, res, sink, s.a_max, s.J);
  obs.prepareWorld(loop);
  // The time after which no obstacle moves any more (infinite for a constant
  // velocity): the episode does not stop early before it.
  double world_still = 0.0;
  for (const loop::WorldObstacle& o : episode.obstacles) {
    if (!o.waypoints.empty()) world_still = std::max(world_still, o.waypoints.back().t);
    else if (o.velocity.squaredNorm() > 0.0) world_still = std::numeric_limits<double>::infinity();
  }

  double rest_time = 0.0;
  long& k = obs.k;
  for (; k < steps; ++k) {
    if (s.stop_on_request && stopRequested()) {
      res.interrupted = true;
      break;
    }
    loop.step(&obs);
    res.joint_limit_violations += loop.limitViolations();
    // Early stop once nothing can change any more.
    bool finals_ok = true;
    for (size_t j = 0; j < nt; ++j) {
      if (!sch.is_final[j] || sch.start_step[j] > k) {
        if (sch.is_final[j]) finals_ok = false;
        continue;
      }
      const int e = episode.targets[j].effector;
      const TimedTarget& tt = episode.targets[j];
      // A repeating path never settles: the episode runs to its end.
      if (tt.repeat && tt.path.size() >= 2) finals_ok = false;
      if ((s.x_eff[static_cast<size_t>(e)] - tt.positionAt(static_cast<double>(k) * cfg.dt)).norm() >= cfg.reach_tolerance)
        finals_ok = false;
    }
    const bool still = loop.qdot().cwiseAbs().maxCoeff() < kRestSpeed &&
                       (!s.sim || loop.qvel().cwiseAbs().maxCoeff() < kSimRestSpeed);
    rest_time = still ? rest_time + cfg.dt : 0.0;
    if ((finals_ok || res.emergency_stop || res.obstacle_stop) && rest_time >= kRestTime - 1e-12 &&
        static_cast<double>(k) * cfg.dt >= world_still) {
      ++k;
      break;
    }
  }
  res.steps = k;
  res.peak_qdot_jump = s.meter.peak_jump;
  res.peak_acceleration = s.meter.peak_acceleration;
  res.peak_jerk = s.meter.peak_jerk;
  res.acceleration_limit_violations = s.meter.acceleration_violations;
  res.jerk_limit_violations = s.meter.jerk_violations;
  res.chatter_steps = s.meter.chatter_steps;
  // Final state: windows that reach the end of the episode close here.
  for (size_t j = 0; j < nt; ++j)
    if (sch.end_step[j] >= k) sch.end_step[j] = k;
  loop.observe();
  obs.track(loop, sch);
  if (sink != nullptr) {
    StepView v;
    v.t = static_cast<double>(k) * cfg.dt;
    v.q = &loop.q();
    v.qdot = nullptr;  // the final posture: no command
    v.x_effector = &s.x_eff;
    v.targets = &loop.targets();
    v.diag = &loop.diagnostics();
    v.report = &loop.report();
    v.q_cmd = loop.plant().command();
    v.loop = &loop;
    sink->onFinal(v);
  }
  double sum_t = 0.0;
  res.final_error = 0.0;
  for (size_t j = 0; j < nt; ++j) {
    if (sch.reached[j]) {
      ++res.targets_reached;
      sum_t += static_cast<double>(sch.first_step[j] - sch.start_step[j]) * cfg.dt;
    }
  }
  for (size_t e = 0; e < s.x_eff.size(); ++e) {
    const int j = obs.current()[e];
    if (j >= 0)
      res.final_error = std::max(
          res.final_error,
          (s.x_eff[e] - episode.targets[static_cast<size_t>(j)].positionAt(static_cast<double>(k) * cfg.dt)).norm());
  }
  res.mean_time_to_reach = res.targets_reached > 0 ? sum_t / res.targets_reached : 0.0;
  if (s.sim) {
    const SimStats& st = s.sim->sim().stats();
    res.sim_contacts = st.contacts;
    res.sim_max_penetration = st.max_penetration;
    res.tracking_error_max = st.tracking_error_max;
    res.tracking_error_rms =
        st.tracking_samples > 0 ? std::sqrt(st.tracking_error_sq / static_cast<double>(st.tracking_samples)) : 0.0;
    res.effector_tracking_max = st.effector_tracking_max;
    res.sim_distance_max_diff = st.distance_max_diff;
    res.sim_distance_unmatched = st.distance_unmatched;
    // A MuJoCo warning (bad qpos/qvel/qacc: an unstable simulation that
    // MuJoCo resets; a full contact list) is a numerical failure of the run.
    res.nan_count += st.warnings;
  }
  if (!std::isfinite(res.min_distance)) res.min_distance = cfg.query_radius;
  obs.finishObstacles();
  if (!std::isfinite(res.obstacle_min_distance)) res.obstacle_min_distance = cfg.query_radius;
  res.status = res.emergency_stop ? "emergency_stop"
               : res.obstacle_stop  ? "obstacle_stop"
               : res.targets_reached == res.targets_total ? "reached"
                                                          : "unreachable";
  return res;
}

double episodeSetBytes(long n, std::size_t targets) {
  constexpr double kHeapBlock = 16.0;  // allocator overhead of the target vector
  const double per_episode = static_cast<double>(sizeof(Episode)) + kHeapBlock +
                             static_cast<double>(targets) * static_cast<double>(sizeof(TimedTarget)) +
                             static_cast<double>(sizeof(long));  // the shard's index list
  return static_cast<double>(n) * per_episode;
}

std::string memoryText(double bytes) {
  char buf[120];
  std::snprintf(buf, sizeof buf, "about %.0f MB, above the limit of %.0f MB", bytes / 1048576.0,
                kMemoryBudgetBytes / 1048576.0);
  return buf;
}

std::vector<Episode> randomEpisodes(const control::RobotDescription& robot, int n, std::uint64_t seed,
                                    double clearance, double duration) {
  return randomEpisodes(robot, n, seed, clearance, duration, Retarget{});
}

std::vector<Episode> randomEpisodes(const control::RobotDescription& robot, int n, std::uint64_t seed,
                                    double clearance, double duration, const Retarget& retarget) {
  if (retarget.enabled() && !(retarget.max >= retarget.min && retarget.horizon > 0.0 && std::isfinite(retarget.max) &&
                              std::isfinite(retarget.horizon)))
    throw std::invalid_argument("randomEpisodes: retarget interval must satisfy 0 < min <= max, horizon > 0");
  const control::KinematicModel& kin = robot.kin;
  const int nq = kin.nq;
  const size_t ne = robot.effector_links.size();
  if (const double bytes = episodeSetBytes(n, ne); bytes > kMemoryBudgetBytes)
    throw std::runtime_error(std::to_string(n) + " episodes of " + std::to_string(ne) + " targets need " +
                             memoryText(bytes));
  // Arm joints: those that move exactly one effector (torso joints move both,
  // base, legs and head none) and that the controller may move (not in
  // locked_q); only they are randomised, the rest stay at rest.
  std::vector<int> arm;
  for (int i = 0; i < nq; ++i)
    if (control::isArmJoint(robot, i)) arm.push_back(i);
  std::mt19937_64 rng(seed);
  // Own uniform mapping (std::uniform_real_distribution differs between
  // standard libraries): the top 53 bits of the 64-bit draw.
  auto uniform = [&rng]() { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };

  // The set is a property of the robot and the seed, not of the backend under
  // test: it is drawn with ssl, so that every backend runs the same targets.
  auto backend = collision::makeBackend("ssl", robot.collision);
  control::KinematicData data(kin);
  collision::ProximityReport report;
  report.entries.reserve(collision::maxReportEntries(robot.collision));
  const collision::QueryOptions opt{std::max(0.2, 2.0 * clearance), control::ControllerParams{}.warning_zone};

  std::vector<Episode> out;
  out.reserve(static_cast<std::size_t>(std::max(n, 0)));
  // A bound per accepted posture, not per set: an impossible clearance fails
  // after 10^4 draws whatever n is (a total bound of 10^4 n ran for hours on
  // `--random 1000000 --clearance 0.9`). Does not change the accepted sequence.
  const long max_tries = 10000L;
  VecX q = robot.q_rest;
  // The next accepted posture into data (its forward kinematics).
  auto drawPosture = [&]() {
    for (long tries = 1;; ++tries) {
      if (tries > max_tries)
        throw std::runtime_error("randomEpisodes: no collision-free configuration found for clearance " +
                                 std::to_string(clearance));
      q = robot.q_rest;
      for (int i : arm) {
        double lo = kin.q_lower[i], hi = kin.q_upper[i];
        if (!std::isfinite(lo) || !std::isfinite(hi)) {
          lo = -3.141592653589793;
          hi = 3.141592653589793;
        }
        q[i] = lo + (hi - lo) * uniform();
      }
      control::forwardKinematics(kin, q, data);
      backend->update(data.X_WL);
      backend->query(opt, report);
      if (!report.has_min || report.min.distance > clearance) return;
    }
  };
  auto addTargets = [&](Episode& ep, double t) {
    for (size_t e = 0; e < ne; ++e) {
      TimedTarget tt;
      tt.t = t;
      tt.effector = static_cast<int>(e);
      tt.x_W = data.X_WL[static_cast<size_t>(robot.effector_links[e])].translation();
      ep.targets.push_back(tt);
    }
  };
  while (static_cast<int>(out.size()) < n) {
    drawPosture();
    Episode ep;
    ep.name = "random-" + std::to_string(out.size());
    ep.duration = duration;
    addTargets(ep, 0.0);
    if (retarget.enabled()) {
      // A target stream: the next change after an interval drawn from
      // [min, max], the new targets a further accepted posture.
      for (double t = 0.0;;) {
        t += retarget.min + (retarget.max - retarget.min) * uniform();
        if (t >= retarget.horizon) break;
        drawPosture();
        addTargets(ep, t);
      }
    }
    out.push_back(std::move(ep));
  }
  return out;
}

}  // namespace sca::runner
