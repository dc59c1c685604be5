// The kinematic simulation loop of one episode and the paper's random test set.
#include <sca/control/kinematics.hpp>
#include <sca/runner/episode.hpp>
#include <sca/runner/posture_check.hpp>
#include <sca/runner/sim_mujoco.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace sca::runner {

namespace {
// Early stop: all final targets within tolerance (or the emergency stop
// latched) and every |qdot_i| below kRestSpeed for kRestTime. Deterministic:
// it depends on the simulated state only.
constexpr double kRestSpeed = 1e-4;  // [rad/s or m/s]
constexpr double kRestTime = 0.1;    // [s]
constexpr double kLimitSlack = 1e-9; // [rad or m]
// With sim = "mujoco" the simulated joints must also be still: servo settling
// and contact jitter keep them above kRestSpeed long after the command stops.
constexpr double kSimRestSpeed = 1e-3;  // [rad/s or m/s]

}  // namespace

struct EpisodeRunner::Impl {
  const control::RobotDescription& robot;
  RunConfig config;
  std::unique_ptr<collision::DistanceBackend> backend;
  std::unique_ptr<control::Controller> controller;
  control::KinematicData data;
  collision::ProximityReport report;
  VecX q, qdot, qdot_prev, acc_prev;
  std::vector<Vec3> x_eff;
  std::vector<control::Target> targets;
  control::Diagnostics diag;
  std::unique_ptr<MujocoSim> sim;  // sim = "mujoco" only
  VecX qvel_sim;
  BackendPostureCheck posture_check;

  Impl(const control::RobotDescription& r, const RunConfig& c)
      : robot(r),
        config(c),
        backend(collision::makeBackend(c.backend, r.collision)),
        controller(control::makeController(c.controller, r, c.params)),
        data(r.kin),
        posture_check(c.backend, r.collision) {
    if (!(c.dt > 0.0) || !std::isfinite(c.dt)) throw std::invalid_argument("run config: dt must be > 0");
    if (c.sim != "kinematic" && c.sim != "mujoco")
      throw std::invalid_argument("run config: unknown simulation '" + c.sim + "' (known: kinematic, mujoco)");
    if (c.sim == "mujoco") {
      SimOptions so;
      // MuJoCo reports pairs inside the warning zone: exactly those whose
      // fine distances our report holds (the comparison's domain).
      so.contact_margin = c.params.warning_zone;
      const double ticks = c.dt / so.servo_period;
      if (std::abs(ticks - std::round(ticks)) > 1e-6 || std::round(ticks) < 1.0)
        throw std::invalid_argument("run config: with sim mujoco, dt must be a multiple of the 1 ms servo period");
      sim = std::make_unique<MujocoSim>(r, so);
      qvel_sim.setZero(r.kin.nq);
    }
    report.entries.reserve(collision::maxReportEntries(r.collision));
    const int nq = r.kin.nq;
    q.setZero(nq);
    qdot.setZero(nq);
    qdot_prev.setZero(nq);
    acc_prev.setZero(nq);
    const size_t ne = r.effector_links.size();
    x_eff.assign(ne, Vec3::Zero());
    targets.assign(ne, control::Target{});
    diag.q_centre.setZero(nq);
    diag.interval_lo.assign(ne, Vec3::Zero());
    diag.interval_hi.assign(ne, Vec3::Zero());
  }
};

EpisodeRunner::EpisodeRunner(const control::RobotDescription& robot, const RunConfig& config)
    : impl_(std::make_unique<Impl>(robot, config)) {}
EpisodeRunner::~EpisodeRunner() = default;

EpisodeResult EpisodeRunner::run(const Episode& episode, TraceSink* sink) {
  Impl& s = *impl_;
  const control::RobotDescription& robot = s.robot;
  const control::KinematicModel& kin = robot.kin;
  const RunConfig& cfg = s.config;
  const int nq = kin.nq;
  const int ne = static_cast<int>(robot.effector_links.size());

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
  }
  const double duration = episode.duration > 0.0 ? episode.duration : cfg.duration;
  const long steps = std::max(0L, static_cast<long>(std::llround(duration / cfg.dt)));

  // Target bookkeeping: target k's window ends at the next target of the same effector.
  const size_t nt = episode.targets.size();
  std::vector<long> first_step(nt, -1), end_step(nt, steps);  // end: step index at which the window closes
  std::vector<char> reached(nt, 0), is_final(nt, 1);
  std::vector<long> start_step(nt, 0);
  for (size_t k = 0; k < nt; ++k) {
    start_step[k] = std::max(0L, static_cast<long>(std::ceil(episode.targets[k].t / cfg.dt - 1e-9)));
    for (size_t j = k + 1; j < nt; ++j)
      if (episode.targets[j].effector == episode.targets[k].effector) {
        end_step[k] = std::max(0L, static_cast<long>(std::ceil(episode.targets[j].t / cfg.dt - 1e-9)));
        is_final[k] = 0;
        break;
      }
  }
  std::vector<int> current(static_cast<size_t>(ne), -1);  // target index active per effector

  s.q = episode.q_start.size() == nq ? episode.q_start : robot.q_rest;
  s.controller->reset(s.q);
  if (s.sim) {
    s.sim->reset(s.q);
    s.qvel_sim.setZero();
  }
  s.qdot.setZero();
  s.qdot_prev.setZero();
  s.acc_prev.setZero();
  for (auto& t : s.targets) t = control::Target{};

  EpisodeResult res;
  res.name = episode.name;
  res.targets_total = static_cast<int>(nt);
  res.min_distance = std::numeric_limits<double>::infinity();
  double rest_time = 0.0;

  const collision::QueryOptions qopt{cfg.query_radius, cfg.params.warning_zone};
  control::StepInput in;
  in.model = &kin;
  in.data = &s.data;
  in.q = &s.q;
  in.targets = &s.targets;
  in.report = &s.report;
  in.dt = cfg.dt;
  in.posture_check = &s.posture_check;

  auto senseAndTrack = [&](long k) {
    control::forwardKinematics(kin, s.q, s.data);
    for (int e = 0; e < ne; ++e)
      s.x_eff[static_cast<size_t>(e)] = s.data.X_WL[static_cast<size_t>(robot.effector_links[static_cast<size_t>(e)])].translation();
    // Close windows that end at step k (error measured before the next target acts).
    for (size_t j = 0; j < nt; ++j) {
      const int e = episode.targets[j].effector;
      const double err = (s.x_eff[static_cast<size_t>(e)] - episode.targets[j].x_W).norm();
      if (k >= start_step[j] && k <= end_step[j] && first_step[j] < 0 && err < cfg.reach_tolerance)
        first_step[j] = k;
      if (k == end_step[j]) reached[j] = err < cfg.reach_tolerance ? 1 : 0;
    }
  };

  long k = 0;
  for (; k < steps; ++k) {
    const double t = static_cast<double>(k) * cfg.dt;
    senseAndTrack(k);
    s.backend->update(s.data.X_WL);
    s.backend->query(qopt, s.report);
    if (s.report.has_min) {
      res.min_distance = std::min(res.min_distance, s.report.min.distance);
      if (s.report.min.distance < cfg.params.red_zone) res.red_zone_entered = true;
    }
    // Active targets at t: the latest target per effector with t_i <= t.
    for (size_t j = 0; j < nt; ++j)
      if (start_step[j] <= k) current[static_cast<size_t>(episode.targets[j].effector)] = static_cast<int>(j);
    for (int e = 0; e < ne; ++e) {
      const int j = current[static_cast<size_t>(e)];
      s.targets[static_cast<size_t>(e)].active = j >= 0;
      if (j >= 0) s.targets[static_cast<size_t>(e)].x_W = episode.targets[static_cast<size_t>(j)].x_W;
    }

    s.controller->step(in, s.qdot, s.diag);
    res.nan_count += s.diag.nan_replaced;
    for (int i = 0; i < nq; ++i)
      if (!std::isfinite(s.qdot[i])) {
        s.qdot[i] = 0.0;
        ++res.nan_count;
      }
    if (s.diag.emergency_stop) res.emergency_stop = true;
    if (s.diag.walking) res.walked = true;

    if (sink != nullptr) {
      StepView v;
      v.t = t;
      v.q = &s.q;
      v.qdot = &s.qdot;
      v.x_effector = &s.x_eff;
      v.targets = &s.targets;
      v.diag = &s.diag;
      v.report = &s.report;
      if (s.sim) v.q_cmd = &s.sim->command();
      sink->onStep(v);
    }

    // Smoothness metrics: qdot jump, acceleration (qdot diff / dt), jerk.
    double jump = 0.0, jerk = 0.0;
    for (int i = 0; i < nq; ++i) {
      const double a = (s.qdot[i] - s.qdot_prev[i]) / cfg.dt;
      jump = std::max(jump, std::abs(s.qdot[i] - s.qdot_prev[i]));
      if (k >= 1) jerk = std::max(jerk, std::abs(a - s.acc_prev[i]) / cfg.dt);
      s.acc_prev[i] = a;
    }
    res.peak_qdot_jump = std::max(res.peak_qdot_jump, jump);
    res.peak_acceleration = std::max(res.peak_acceleration, jump / cfg.dt);
    res.peak_jerk = std::max(res.peak_jerk, jerk);
    s.qdot_prev = s.qdot;

    if (s.sim) {
      // The servos integrate the command (clamped to the limits); the
      // controller's next step reads the simulated joints. The limit rule is
      // the controller's contract, on the posture it was given.
      for (int i = 0; i < nq; ++i) {
        const double qi = s.q[i] + s.qdot[i] * cfg.dt;
        if (qi < kin.q_lower[i] - kLimitSlack || qi > kin.q_upper[i] + kLimitSlack) ++res.joint_limit_violations;
      }
      s.sim->advance(s.qdot, cfg.dt, &s.report, s.q, s.qvel_sim);
    } else {
      // Integrate within the joint limits.
      for (int i = 0; i < nq; ++i) {
        double qi = s.q[i] + s.qdot[i] * cfg.dt;
        if (qi < kin.q_lower[i] - kLimitSlack || qi > kin.q_upper[i] + kLimitSlack) ++res.joint_limit_violations;
        s.q[i] = std::min(std::max(qi, kin.q_lower[i]), kin.q_upper[i]);
      }
    }

    // Early stop once nothing can change any more.
    bool finals_ok = true;
    for (size_t j = 0; j < nt; ++j) {
      if (!is_final[j] || start_step[j] > k) {
        if (is_final[j]) finals_ok = false;
        continue;
      }
      const int e = episode.targets[j].effector;
      if ((s.x_eff[static_cast<size_t>(e)] - episode.targets[j].x_W).norm() >= cfg.reach_tolerance) finals_ok = false;
    }
    const bool still = s.qdot.cwiseAbs().maxCoeff() < kRestSpeed &&
                       (!s.sim || s.qvel_sim.cwiseAbs().maxCoeff() < kSimRestSpeed);
    rest_time = still ? rest_time + cfg.dt : 0.0;
    if ((finals_ok || res.emergency_stop) && rest_time >= kRestTime - 1e-12) {
      ++k;
      break;
    }
  }
  res.steps = k;
  // Final state: windows that reach the end of the episode close here.
  for (size_t j = 0; j < nt; ++j)
    if (end_step[j] >= k) end_step[j] = k;
  senseAndTrack(k);

  double sum_t = 0.0;
  res.final_error = 0.0;
  for (size_t j = 0; j < nt; ++j) {
    if (reached[j]) {
      ++res.targets_reached;
      sum_t += static_cast<double>(first_step[j] - start_step[j]) * cfg.dt;
    }
  }
  for (int e = 0; e < ne; ++e) {
    const int j = current[static_cast<size_t>(e)];
    if (j >= 0) res.final_error = std::max(res.final_error, (s.x_eff[static_cast<size_t>(e)] - episode.targets[static_cast<size_t>(j)].x_W).norm());
  }
  res.mean_time_to_reach = res.targets_reached > 0 ? sum_t / res.targets_reached : 0.0;
  if (s.sim) {
    const SimStats& st = s.sim->stats();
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
  res.status = res.emergency_stop ? "emergency_stop"
               : res.targets_reached == res.targets_total ? "reached"
                                                          : "unreachable";
  return res;
}

std::vector<Episode> randomEpisodes(const control::RobotDescription& robot, int n, std::uint64_t seed,
                                    double clearance, double duration) {
  const control::KinematicModel& kin = robot.kin;
  const int nq = kin.nq;
  const size_t ne = robot.effector_links.size();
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

  auto backend = collision::makeBackend("ssl", robot.collision);
  control::KinematicData data(kin);
  collision::ProximityReport report;
  report.entries.reserve(collision::maxReportEntries(robot.collision));
  const collision::QueryOptions opt{std::max(0.2, 2.0 * clearance), 0.1};

  std::vector<Episode> out;
  // A bound per accepted posture, not per set: an impossible clearance fails
  // after 10^4 draws whatever n is (a total bound of 10^4 n ran for hours on
  // `--random 1000000 --clearance 0.9`). Does not change the accepted sequence.
  const long max_tries = 10000L;
  long tries = 0;
  VecX q = robot.q_rest;
  while (static_cast<int>(out.size()) < n) {
    if (++tries > max_tries)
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
    if (report.has_min && !(report.min.distance > clearance)) continue;
    Episode ep;
    ep.name = "random-" + std::to_string(out.size());
    ep.duration = duration;
    for (size_t e = 0; e < ne; ++e) {
      TimedTarget tt;
      tt.t = 0.0;
      tt.effector = static_cast<int>(e);
      tt.x_W = data.X_WL[static_cast<size_t>(robot.effector_links[e])].translation();
      ep.targets.push_back(tt);
    }
    out.push_back(std::move(ep));
    tries = 0;
  }
  return out;
}

}  // namespace sca::runner
