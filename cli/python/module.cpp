// The Python module `sca` (compiled part: sca._sca). A thin layer over the
// installed C++ API: robots (control::loadRobot), kinematics, the distance
// backends (collision::makeBackend), the closed loop (loop::Loop), batches
// (runner::runEpisodesOrdered + the summary code of `sca batch`) and the
// modelling commands (runner::fitCommand / pairsCommand). Nothing here
// recomputes what the C++ computes: arrays are converted in and out, and the
// long-running calls release the GIL.
#include <sca/collision/backend.hpp>
#include <sca/collision/sidecar.hpp>
#include <sca/control/controller.hpp>
#include <sca/control/kinematics.hpp>
#include <sca/control/robot.hpp>
#include <sca/loop/loop.hpp>
#include <sca/runner/batch_plan.hpp>
#include <sca/runner/cmd_realrobot.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/parallel_runner.hpp>
#include <sca/runner/summary.hpp>
#include <sca/runner/target_file.hpp>
#include <sca/runner/text_io.hpp>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace py = pybind11;
using namespace pybind11::literals;

namespace sca::python {

using control::RobotDescription;
using control::VecX;
using control::Vec3;
using Robot = std::shared_ptr<const RobotDescription>;
using DArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

namespace {

PyObject* g_input_error = nullptr;

// ---- arrays in ----------------------------------------------------------

std::string shapeText(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  if (a.ndim() == 1) s += ",";
  return s + ")";
}

/// `obj` as a C-contiguous float64 array (a copy only when needed); TypeError
/// for anything that is not real numbers.
DArray asDoubles(py::handle obj, const std::string& what) {
  if (py::isinstance<DArray>(obj)) return py::reinterpret_borrow<DArray>(obj);
  py::array a = py::array::ensure(obj);
  if (!a) throw py::type_error(what + ": expected an array of numbers, got " + std::string(py::str(obj.get_type().attr("__name__"))));
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw py::type_error(what + ": expected real numbers (float64), got dtype " + std::string(py::str(a.dtype())));
  DArray d = DArray::ensure(a);
  if (!d) throw py::type_error(what + ": cannot convert to float64");
  return d;
}

/// A vector of length n (shape (n,)).
DArray vectorArg(py::handle obj, const std::string& what, py::ssize_t n) {
  DArray a = asDoubles(obj, what);
  if (a.ndim() != 1 || a.shape(0) != n)
    throw py::value_error(what + ": expected shape (" + std::to_string(n) + ",), got " + shapeText(a));
  return a;
}

Eigen::Map<const VecX> mapVec(const DArray& a) { return {a.data(), a.shape(0)}; }

Vec3 vec3Arg(py::handle obj, const std::string& what) {
  DArray a = vectorArg(obj, what, 3);
  return {a.data()[0], a.data()[1], a.data()[2]};
}

// ---- arrays out ---------------------------------------------------------

py::array_t<double> toArray(const VecX& v) {
  py::array_t<double> a(v.size());
  std::copy(v.data(), v.data() + v.size(), a.mutable_data());
  return a;
}

py::array_t<double> toArray(const Vec3& v) {
  py::array_t<double> a(3);
  for (int i = 0; i < 3; ++i) a.mutable_data()[i] = v[i];
  return a;
}

py::array_t<double> toArray(const std::vector<Vec3>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  double* p = a.mutable_data();
  for (const Vec3& x : v)
    for (int i = 0; i < 3; ++i) *p++ = x[i];
  return a;
}

py::array_t<std::int64_t> toIntArray(const std::vector<int>& v) {
  py::array_t<std::int64_t> a(static_cast<py::ssize_t>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) a.mutable_data()[i] = v[i];
  return a;
}

py::array strings(const std::vector<std::string>& v) {
  return py::module_::import("numpy").attr("array")(py::cast(v), "dtype"_a = "U");
}

// ---- robots -------------------------------------------------------------

int linkArg(const RobotDescription& r, py::handle link) {
  if (py::isinstance<py::str>(link)) {
    const std::string name = link.cast<std::string>();
    const int l = r.kin.linkIndex(name);
    if (l < 0) throw py::value_error("link: unknown link '" + name + "' in " + r.name);
    return l;
  }
  if (!py::isinstance<py::int_>(link) || py::isinstance<py::bool_>(link))
    throw py::type_error("link: expected a link name (str) or index (int)");
  const long l = link.cast<long>();
  if (l < 0 || l >= static_cast<long>(r.kin.link_names.size()))
    throw py::value_error("link: index " + std::to_string(l) + " out of range [0, " +
                          std::to_string(r.kin.link_names.size()) + ")");
  return static_cast<int>(l);
}

int effectorArg(const RobotDescription& r, py::handle e) {
  const int n = static_cast<int>(r.effector_names.size());
  if (py::isinstance<py::str>(e)) {
    const std::string name = e.cast<std::string>();
    for (int i = 0; i < n; ++i)
      if (r.effector_names[static_cast<std::size_t>(i)] == name) return i;
    std::string known;
    for (const auto& s : r.effector_names) known += (known.empty() ? "" : ", ") + s;
    throw py::value_error("effector: unknown effector '" + name + "' (known: " + known + ")");
  }
  if (!py::isinstance<py::int_>(e) || py::isinstance<py::bool_>(e))
    throw py::type_error("effector: expected an effector name (str) or index (int)");
  const long i = e.cast<long>();
  if (i < 0 || i >= n) throw py::value_error("effector: index " + std::to_string(i) + " out of range [0, " + std::to_string(n) + ")");
  return static_cast<int>(i);
}

py::dict primitives(const RobotDescription& r, const std::vector<collision::Primitive>& prims) {
  const auto n = static_cast<py::ssize_t>(prims.size());
  py::array_t<double> p0({n, py::ssize_t{3}}), p1({n, py::ssize_t{3}}), radius(n);
  py::array_t<std::int64_t> link(n);
  std::vector<std::string> names;
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto& p = prims[static_cast<std::size_t>(i)];
    for (int k = 0; k < 3; ++k) {
      p0.mutable_at(i, k) = p.p0_L[k];
      p1.mutable_at(i, k) = p.p1_L[k];
    }
    radius.mutable_at(i) = p.radius;
    link.mutable_at(i) = p.link;
    names.push_back(p.name);
  }
  (void)r;
  return py::dict("p0"_a = p0, "p1"_a = p1, "radius"_a = radius, "link"_a = link, "name"_a = strings(names));
}

py::array_t<double> forwardKinematics(const RobotDescription& r, py::handle q_obj) {
  DArray q = vectorArg(q_obj, "q", r.kin.nq);
  control::KinematicData data(r.kin);
  control::forwardKinematics(r.kin, mapVec(q), data);
  const auto n = static_cast<py::ssize_t>(data.X_WL.size());
  py::array_t<double> out({n, py::ssize_t{4}, py::ssize_t{4}});
  double* p = out.mutable_data();
  for (const auto& X : data.X_WL) {
    const Eigen::Matrix4d M = X.matrix();
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) *p++ = M(i, j);
  }
  return out;
}

py::array_t<double> pointJacobian(const RobotDescription& r, py::handle q_obj, py::handle link, py::handle p_obj) {
  DArray q = vectorArg(q_obj, "q", r.kin.nq);
  const int l = linkArg(r, link);
  const Vec3 p = vec3Arg(p_obj, "point_W");
  control::KinematicData data(r.kin);
  control::forwardKinematics(r.kin, mapVec(q), data);
  Eigen::Matrix<double, 3, Eigen::Dynamic> J(3, r.kin.nq);
  control::pointJacobian(r.kin, data, l, p, J);
  py::array_t<double> out({py::ssize_t{3}, static_cast<py::ssize_t>(r.kin.nq)});
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < r.kin.nq; ++j) out.mutable_at(i, j) = J(i, j);
  return out;
}

py::array_t<double> geometricJacobian(const RobotDescription& r, py::handle q_obj, py::handle link) {
  DArray q = vectorArg(q_obj, "q", r.kin.nq);
  const int l = linkArg(r, link);
  control::KinematicData data(r.kin);
  control::forwardKinematics(r.kin, mapVec(q), data);
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, r.kin.nq);
  control::geometricJacobian(r.kin, data, l, J);
  py::array_t<double> out({py::ssize_t{6}, static_cast<py::ssize_t>(r.kin.nq)});
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < r.kin.nq; ++j) out.mutable_at(i, j) = J(i, j);
  return out;
}

// ---- reports ------------------------------------------------------------

py::object linkName(const RobotDescription& r, int l) {
  if (l < 0 || l >= static_cast<int>(r.kin.link_names.size())) return py::none();
  return py::str(r.kin.link_names[static_cast<std::size_t>(l)]);
}

py::dict reportDict(const RobotDescription& r, const collision::ProximityReport& rep) {
  const auto n = static_cast<py::ssize_t>(rep.entries.size());
  py::array_t<std::int64_t> link_a(n), link_b(n), prim_a(n), prim_b(n);
  py::array_t<std::int8_t> layer(n);
  py::array_t<double> distance(n), p_a({n, py::ssize_t{3}}), p_b({n, py::ssize_t{3}}), normal({n, py::ssize_t{3}});
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto& e = rep.entries[static_cast<std::size_t>(i)];
    link_a.mutable_at(i) = e.link_a;
    link_b.mutable_at(i) = e.link_b;
    prim_a.mutable_at(i) = e.prim_a;
    prim_b.mutable_at(i) = e.prim_b;
    layer.mutable_at(i) = static_cast<std::int8_t>(e.layer);
    distance.mutable_at(i) = e.distance;
    for (int k = 0; k < 3; ++k) {
      p_a.mutable_at(i, k) = e.p_a_W[k];
      p_b.mutable_at(i, k) = e.p_b_W[k];
      normal.mutable_at(i, k) = e.normal_W[k];
    }
  }
  py::dict d("link_a"_a = link_a, "link_b"_a = link_b, "prim_a"_a = prim_a, "prim_b"_a = prim_b, "layer"_a = layer,
             "distance"_a = distance, "p_a"_a = p_a, "p_b"_a = p_b, "normal"_a = normal);
  d["has_min"] = rep.has_min;
  d["min_distance"] = rep.has_min ? rep.min.distance : std::numeric_limits<double>::infinity();
  d["min_pair"] = rep.has_min ? py::object(py::make_tuple(linkName(r, rep.min.link_a), linkName(r, rep.min.link_b)))
                              : py::object(py::none());
  if (rep.has_min) {
    const auto& m = rep.min;
    d["min"] = py::dict("link_a"_a = m.link_a, "link_b"_a = m.link_b, "prim_a"_a = m.prim_a, "prim_b"_a = m.prim_b,
                        "layer"_a = collision::layerName(m.layer), "distance"_a = m.distance, "p_a"_a = toArray(m.p_a_W),
                        "p_b"_a = toArray(m.p_b_W), "normal"_a = toArray(m.normal_W));
  } else {
    d["min"] = py::none();
  }
  d["coarse_pairs_checked"] = rep.coarse_pairs_checked;
  d["fine_pairs_checked"] = rep.fine_pairs_checked;
  return d;
}

// ---- backends -----------------------------------------------------------

struct Backend {
  Robot robot;
  std::string name;
  std::unique_ptr<collision::DistanceBackend> backend;
  control::KinematicData data;
  collision::ProximityReport report;
  collision::QueryOptions options;
  std::mutex mutex;  ///< one query at a time (min_distances runs without the GIL)

  Backend(Robot r, const std::string& n, double query_radius, double warning_zone)
      : robot(std::move(r)), name(n), backend(collision::makeBackend(n, robot->collision)), data(robot->kin) {
    if (!(query_radius > 0.0) || !std::isfinite(query_radius)) throw std::invalid_argument("query_radius: must be > 0");
    if (!(warning_zone >= 0.0) || !(warning_zone <= query_radius))
      throw std::invalid_argument("warning_zone: must be in [0, query_radius]");
    options = {query_radius, warning_zone};
    report.entries.reserve(collision::maxReportEntries(robot->collision));
  }

  double minDistance(const Eigen::Ref<const VecX>& q) {
    control::forwardKinematics(robot->kin, q, data);
    backend->update(data.X_WL);
    backend->query(options, report);
    return report.has_min ? report.min.distance : std::numeric_limits<double>::infinity();
  }
};

/// A (N, nq) float64 array.
DArray posturesArg(py::handle obj, int nq) {
  DArray a = asDoubles(obj, "Q");
  if (a.ndim() != 2 || a.shape(1) != nq)
    throw py::value_error("Q: expected shape (N, " + std::to_string(nq) + "), got " + shapeText(a));
  return a;
}

py::array_t<double> minDistances(Backend& b, py::handle Q_obj) {
  const int nq = b.robot->kin.nq;
  DArray Q = posturesArg(Q_obj, nq);
  const py::ssize_t n = Q.shape(0);
  py::array_t<double> out(n);
  const double* in = Q.data();
  double* o = out.mutable_data();
  {
    py::gil_scoped_release nogil;
    std::lock_guard<std::mutex> lock(b.mutex);
    for (py::ssize_t i = 0; i < n; ++i) o[i] = b.minDistance(Eigen::Map<const VecX>(in + i * nq, nq));
  }
  return out;
}

/// The C++ reference for the benchmark: the same loop over postures held in
/// std::vector<VecX> (copied before the clock starts), timed in C++.
py::tuple referenceMinDistances(Backend& b, py::handle Q_obj) {
  const int nq = b.robot->kin.nq;
  DArray Q = posturesArg(Q_obj, nq);
  const py::ssize_t n = Q.shape(0);
  std::vector<VecX> qs(static_cast<std::size_t>(n));
  for (py::ssize_t i = 0; i < n; ++i) qs[static_cast<std::size_t>(i)] = Eigen::Map<const VecX>(Q.data() + i * nq, nq);
  std::vector<double> d(static_cast<std::size_t>(n));
  double seconds = 0.0;
  {
    py::gil_scoped_release nogil;
    std::lock_guard<std::mutex> lock(b.mutex);
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < qs.size(); ++i) d[i] = b.minDistance(qs[i]);
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  py::array_t<double> out(n);
  std::copy(d.begin(), d.end(), out.mutable_data());
  return py::make_tuple(out, seconds);
}

// ---- parameters ---------------------------------------------------------

/// Preset, then params {name: number}, through the runner's --preset/--param
/// code (same checks as a target file); messages name `preset`/`params`.
void applyParams(const std::string& preset, const py::dict& params, runner::RunConfig& config) {
  std::vector<std::string> overrides;
  for (auto kv : params) {
    if (!py::isinstance<py::str>(kv.first)) throw py::type_error("params: keys must be parameter names (str)");
    const std::string name = kv.first.cast<std::string>();
    if (!py::isinstance<py::float_>(kv.second) && !py::isinstance<py::int_>(kv.second))
      throw py::type_error("params['" + name + "']: expected a number, got " +
                           std::string(py::str(kv.second.get_type().attr("__name__"))));
    overrides.push_back(name + "=" + runner::numberText(kv.second.cast<double>()));
  }
  try {
    runner::applyParamOverrides(preset, overrides, config);
  } catch (const runner::InputError& e) {
    std::string m = e.what();
    for (const auto& [from, to] : {std::pair<std::string, std::string>{"--param", "params"}, {"--preset", "preset"}})
      if (m.compare(0, from.size(), from) == 0) m = to + m.substr(from.size());
    throw runner::InputError(m);
  }
}

py::dict paramsDict(const control::ControllerParams& p) {
  py::dict d;
  for (const auto& f : control::controllerParamFields()) d[f.name] = p.*f.member;
  return d;
}

// ---- the loop -----------------------------------------------------------

struct PyLoop {
  Robot robot;
  std::unique_ptr<loop::Loop> loop;
  VecX q_in;

  PyLoop(Robot r, const std::string& controller, const std::string& backend, const py::dict& params,
         const std::string& preset, double dt, double query_radius)
      : robot(std::move(r)) {
    runner::RunConfig rc;
    rc.query_radius = query_radius;
    control::applyRobotParams(*robot, rc.params);  // robot.yaml params, under the given ones
    applyParams(preset, params, rc);
    loop::LoopConfig c;
    c.controller = controller;
    c.backend = backend;
    c.params = rc.params;
    c.dt = dt;
    c.query_radius = query_radius;
    if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("dt: must be > 0");
    if (!(query_radius > 0.0) || !std::isfinite(query_radius)) throw std::invalid_argument("query_radius: must be > 0");
    loop = std::make_unique<loop::Loop>(*robot, c);
    q_in = robot->q_rest;
    loop->reset(q_in);
  }
};

py::dict diagnosticsDict(const PyLoop& l) {
  const RobotDescription& r = *l.robot;
  const control::Diagnostics& d = l.loop->diagnostics();
  py::dict o;
  o["zone"] = control::zoneName(d.zone);
  o["has_pair"] = d.has_pair;
  o["link_a"] = linkName(r, d.link_a);
  o["link_b"] = linkName(r, d.link_b);
  o["closest_pair"] = d.has_pair ? py::object(py::make_tuple(linkName(r, d.link_a), linkName(r, d.link_b)))
                                 : py::object(py::none());
  o["min_distance"] = d.has_pair ? d.min_distance : std::numeric_limits<double>::infinity();
  o["p"] = toArray(d.p);
  o["virtual_force"] = toArray(d.f_virtual);
  o["q_centre"] = toArray(d.q_centre);
  o["interval_lo"] = toArray(d.interval_lo);
  o["interval_hi"] = toArray(d.interval_hi);
  o["walking"] = d.walking;
  o["emergency_stop"] = d.emergency_stop;
  o["nan_replaced"] = d.nan_replaced;
  return o;
}

// ---- batches ------------------------------------------------------------

void applyOverrides(runner::RunConfig& config, const std::string& controller, const std::string& backend,
                    const std::string& preset, const py::dict& params) {
  if (!controller.empty()) {
    runner::checkControllerName(controller, "controller");
    config.controller = controller;
  }
  if (!backend.empty()) {
    runner::checkBackendName(backend, "backend");
    config.backend = backend;
  }
  applyParams(preset, params, config);
}

/// The episodes.csv columns as one structured array (names from
/// runner::episodesCsvHeader(), so they cannot drift from the file).
py::object episodesArray(const std::vector<long>& indices, const std::vector<runner::EpisodeResult>& rs) {
  const auto n = static_cast<py::ssize_t>(rs.size());
  std::vector<std::pair<std::string, py::object>> cols;
  auto ints = [&](const char* name, auto get) {
    py::array_t<std::int64_t> a(n);
    for (py::ssize_t i = 0; i < n; ++i) a.mutable_at(i) = static_cast<std::int64_t>(get(i));
    cols.emplace_back(name, a);
  };
  auto reals = [&](const char* name, auto get) {
    py::array_t<double> a(n);
    for (py::ssize_t i = 0; i < n; ++i) a.mutable_at(i) = get(i);
    cols.emplace_back(name, a);
  };
  auto flags = [&](const char* name, auto get) {
    py::array_t<bool> a(n);
    for (py::ssize_t i = 0; i < n; ++i) a.mutable_at(i) = get(i);
    cols.emplace_back(name, a);
  };
  auto texts = [&](const char* name, auto get) {
    std::vector<std::string> v;
    for (py::ssize_t i = 0; i < n; ++i) v.push_back(get(i));
    cols.emplace_back(name, strings(v));
  };
  auto R = [&](py::ssize_t i) -> const runner::EpisodeResult& { return rs[static_cast<std::size_t>(i)]; };
  ints("index", [&](py::ssize_t i) { return indices[static_cast<std::size_t>(i)]; });
  texts("name", [&](py::ssize_t i) { return R(i).name; });
  texts("status", [&](py::ssize_t i) { return R(i).status; });
  ints("steps", [&](py::ssize_t i) { return R(i).steps; });
  ints("targets_total", [&](py::ssize_t i) { return R(i).targets_total; });
  ints("targets_reached", [&](py::ssize_t i) { return R(i).targets_reached; });
  reals("min_distance_m", [&](py::ssize_t i) { return R(i).min_distance; });
  reals("final_error_m", [&](py::ssize_t i) { return R(i).final_error; });
  reals("mean_time_to_reach_s", [&](py::ssize_t i) { return R(i).mean_time_to_reach; });
  flags("red_zone_entered", [&](py::ssize_t i) { return R(i).red_zone_entered; });
  flags("emergency_stop", [&](py::ssize_t i) { return R(i).emergency_stop; });
  ints("nan_count", [&](py::ssize_t i) { return R(i).nan_count; });
  ints("joint_limit_violations", [&](py::ssize_t i) { return R(i).joint_limit_violations; });
  reals("peak_qdot_jump", [&](py::ssize_t i) { return R(i).peak_qdot_jump; });
  reals("peak_acceleration", [&](py::ssize_t i) { return R(i).peak_acceleration; });
  reals("peak_jerk", [&](py::ssize_t i) { return R(i).peak_jerk; });
  ints("acceleration_limit_violations", [&](py::ssize_t i) { return R(i).acceleration_limit_violations; });
  ints("jerk_limit_violations", [&](py::ssize_t i) { return R(i).jerk_limit_violations; });
  ints("chatter_steps", [&](py::ssize_t i) { return R(i).chatter_steps; });
  flags("walked", [&](py::ssize_t i) { return R(i).walked; });
  ints("sim_contacts", [&](py::ssize_t i) { return R(i).sim_contacts; });
  reals("sim_max_penetration_m", [&](py::ssize_t i) { return R(i).sim_max_penetration; });
  reals("tracking_error_max", [&](py::ssize_t i) { return R(i).tracking_error_max; });
  reals("tracking_error_rms", [&](py::ssize_t i) { return R(i).tracking_error_rms; });
  reals("effector_tracking_max_m", [&](py::ssize_t i) { return R(i).effector_tracking_max; });
  reals("sim_distance_max_diff_m", [&](py::ssize_t i) { return R(i).sim_distance_max_diff; });
  ints("sim_distance_unmatched", [&](py::ssize_t i) { return R(i).sim_distance_unmatched; });
  reals("obstacle_min_distance_m", [&](py::ssize_t i) { return R(i).obstacle_min_distance; });
  ints("obstacle_red_zone_steps", [&](py::ssize_t i) { return R(i).obstacle_red_zone_steps; });
  flags("obstacle_stop", [&](py::ssize_t i) { return R(i).obstacle_stop; });
  ints("obstacle_unavoidable", [&](py::ssize_t i) { return R(i).obstacle_unavoidable; });
  ints("obstacle_avoidable_red", [&](py::ssize_t i) { return R(i).obstacle_avoidable_red; });

  std::vector<std::string> header;
  {
    std::stringstream h(runner::episodesCsvHeader());
    for (std::string c; std::getline(h, c, ',');) header.push_back(c);
  }
  if (header.size() != cols.size()) throw std::logic_error("sca: episodes.csv columns changed; update cli/python");
  py::list arrays, names;
  for (std::size_t i = 0; i < cols.size(); ++i) {
    if (cols[i].first != header[i])
      throw std::logic_error("sca: episodes.csv column " + header[i] + " changed; update cli/python");
    arrays.append(cols[i].second);
    names.append(cols[i].first);
  }
  py::module_ np = py::module_::import("numpy");
  py::object rec = np.attr("rec").attr("fromarrays")(arrays, "names"_a = names);
  return rec.attr("view")(np.attr("ndarray"));
}

py::tuple runEpisodes(const RobotDescription& robot, const runner::RunConfig& config,
                      const std::vector<runner::Episode>& episodes, runner::RunInfo info, int threads) {
  if (threads < 0 || threads > 4096) throw runner::InputError("threads: must be in [0, 4096] (0: all cores)");
  { runner::EpisodeRunner probe(robot, config); }  // constructor errors before anything runs
  info.sweep_episodes = static_cast<long>(episodes.size());
  std::vector<long> indices(episodes.size());
  for (std::size_t i = 0; i < indices.size(); ++i) indices[i] = static_cast<long>(i);
  int n_threads = threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency());
  if (n_threads < 1) n_threads = 1;
  std::vector<runner::EpisodeResult> results;
  results.reserve(episodes.size());
  runner::SummaryTotals totals;
  double wall_s = 0.0;
  {
    py::gil_scoped_release nogil;
    const auto t0 = std::chrono::steady_clock::now();
    runner::clearStopRequest();
    runner::runEpisodesOrdered(robot, config, episodes, indices, n_threads, [&](long, const runner::EpisodeResult& r) {
      totals.add(r);
      results.push_back(r);
    });
    wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const std::string json = runner::summaryJson(totals, config, info, wall_s);
  py::object summary = py::module_::import("json").attr("loads")(json);
  return py::make_tuple(summary, episodesArray(indices, results));
}

py::tuple runBatch(const std::string& file, int threads, const std::string& controller, const std::string& backend,
                   const std::string& preset, const py::dict& params) {
  runner::TargetFile tf = runner::readTargetFile(file);
  applyOverrides(tf.config, controller, backend, preset, params);
  runner::RunInfo info;
  info.command = "batch";
  runner::recordTargetFile(info, tf, file);
  runner::recordBatchInputs(info, tf.robot, "", file);
  return runEpisodes(tf.robot, tf.config, tf.episodes, info, threads);
}

py::tuple runRandom(const std::string& robot_path, long n, std::uint64_t seed, int threads, double clearance,
                    double duration, const std::string& controller, const std::string& backend,
                    const std::string& preset, const py::dict& params) {
  if (n < 1 || n > 10'000'000) throw runner::InputError("n: must be in [1, 10000000]");
  if (!std::isfinite(clearance) || clearance > 1.0) throw runner::InputError("clearance: must be in [0, 1] m");
  if (!std::isfinite(duration) || duration < 0.0 || duration > 3600.0)
    throw runner::InputError("duration: must be in (0, 3600] s");
  RobotDescription robot = runner::loadRobotOrThrow(robot_path, "robot");
  runner::RunConfig config;
  if (duration > 0.0) config.duration = duration;
  control::applyRobotParams(robot, config.params);  // robot.yaml params, under the given ones
  config.query_radius = std::max(config.query_radius, config.params.warning_zone);
  applyOverrides(config, controller, backend, preset, params);
  runner::RunInfo info;
  info.command = "batch";
  info.robot = robot_path;
  info.random_n = n;
  info.seed = seed;
  info.clearance = clearance >= 0.0 ? clearance : config.params.yellow_zone;
  info.random_duration = duration > 0.0 ? duration : 0.0;
  runner::recordBatchInputs(info, robot, "", "");
  std::vector<runner::Episode> episodes;
  {
    py::gil_scoped_release nogil;
    try {
      episodes = runner::randomEpisodes(robot, static_cast<int>(n), seed, info.clearance, info.random_duration);
    } catch (const std::exception& e) {
      throw runner::InputError(runner::oneLine(std::string("n: ") + e.what()));
    }
  }
  return runEpisodes(robot, config, episodes, info, threads);
}

// ---- modelling ----------------------------------------------------------

std::string fit(const std::string& urdf, const std::string& out, const std::vector<std::string>& package_paths,
                bool pairs, bool manifest, int max_fine, bool virtual_base, const std::string& up_axis) {
  runner::FitOptions o;
  o.urdf = urdf;
  o.out = out;
  o.package_paths = package_paths;
  o.pairs = pairs;
  o.manifest = manifest;
  o.max_fine = max_fine;
  o.virtual_base = virtual_base;
  o.up_axis = up_axis;
  std::ostringstream log;
  py::gil_scoped_release nogil;
  runner::fitCommand(o, log);
  return log.str();
}

std::string pairs(const std::string& model, const std::string& out, long samples, std::uint64_t seed, bool drop_never,
                  double never_margin) {
  runner::PairsOptions o;
  o.model = model;
  o.out = out;
  o.samples = samples;
  o.seed = seed;
  o.drop_never = drop_never;
  o.never_margin = never_margin;
  std::ostringstream log;
  py::gil_scoped_release nogil;
  runner::pairsCommand(o, log);
  return log.str();
}

}  // namespace
}  // namespace sca::python

PYBIND11_MODULE(_sca, m) {
  using namespace sca;
  using namespace sca::python;
  m.doc() = "sca: real-time self-collision avoidance for humanoids (bindings of the C++ library).";
  m.attr("__version__") = SCA_VERSION;

  static py::exception<runner::InputError> input_error(m, "InputError", PyExc_ValueError);
  input_error.doc() =
      "Bad input (a model, target file, name or parameter): the one-line message of the C++ library. "
      "A subclass of ValueError.";
  g_input_error = input_error.ptr();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const runner::InputError& e) {
      PyErr_SetString(g_input_error, runner::oneLine(e.what()).c_str());
    } catch (const control::ModelError& e) {
      PyErr_SetString(g_input_error, runner::oneLine(e.what()).c_str());
    } catch (const collision::LoadError& e) {
      PyErr_SetString(g_input_error, runner::oneLine(e.what()).c_str());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(g_input_error, runner::oneLine(e.what()).c_str());
    }
  });

  m.def("backend_names", &collision::backendNames,
        "The distance backend names (collision::backendNames()), the default first; "
        "'ssl-<level>' forces a SIMD width.");
  m.def("controller_names", &control::controllerNames, "The controller names (control::controllerNames()).");
  m.def("preset_names", &control::controllerPresetNames, "The parameter presets ('paper', 'full').");
  m.def(
      "default_params", [] { return paramsDict(control::ControllerParams{}); },
      "Every controller parameter (control::ControllerParams) by name, at its default.");

  // ---- Robot
  py::class_<RobotDescription, std::shared_ptr<RobotDescription>> robot(
      m, "Robot", "A robot model (control::RobotDescription): kinematics, collision model, effectors, rest posture.");
  robot.def_property_readonly("name", [](const RobotDescription& r) { return r.name; }, "The robot's name.")
      .def_property_readonly("folder", [](const RobotDescription& r) { return r.folder; }, "Folder of robot.yaml.")
      .def_property_readonly("nq", [](const RobotDescription& r) { return r.kin.nq; }, "Number of joints (DOFs).")
      .def_property_readonly("joint_names", [](const RobotDescription& r) { return r.kin.q_names; },
                             "Joint names in q order.")
      .def_property_readonly("lower", [](const RobotDescription& r) { return toArray(r.kin.q_lower); },
                             "Lower position limits, shape (nq,) (-inf for continuous joints).")
      .def_property_readonly("upper", [](const RobotDescription& r) { return toArray(r.kin.q_upper); },
                             "Upper position limits, shape (nq,) (+inf for continuous joints).")
      .def_property_readonly("velocity_limits", [](const RobotDescription& r) { return toArray(r.kin.qdot_max); },
                             "Velocity limits, shape (nq,) (+inf when the URDF gives none).")
      .def_property_readonly("rest_posture", [](const RobotDescription& r) { return toArray(r.q_rest); },
                             "The rest posture (default joint centre), shape (nq,).")
      .def_property_readonly("effector_names", [](const RobotDescription& r) { return r.effector_names; },
                             "Effector link names (targets are set per effector).")
      .def_property_readonly("effector_links", [](const RobotDescription& r) { return toIntArray(r.effector_links); },
                             "Link index of each effector.")
      .def_property_readonly("link_names", [](const RobotDescription& r) { return r.kin.link_names; },
                             "Link names by link index.")
      .def_property_readonly("walking_joints", [](const RobotDescription& r) { return toIntArray(r.walking_q); },
                             "q indices of the virtual base joints (walking).")
      .def_property_readonly("locked_joints", [](const RobotDescription& r) { return toIntArray(r.locked_q); },
                             "q indices the controller holds at the rest posture.")
      .def_property_readonly(
          "chains",
          [](const RobotDescription& r) {
            py::dict d;
            for (const auto& c : r.chains) d[py::str(c.first)] = toIntArray(c.second);
            return d;
          },
          "The manifest's chains: {name: q indices}.")
      .def_property_readonly(
          "allowed_pairs",
          [](const RobotDescription& r) {
            const auto n = static_cast<py::ssize_t>(r.collision.allowed_pairs.size());
            py::array_t<std::int64_t> a({n, py::ssize_t{2}});
            for (py::ssize_t i = 0; i < n; ++i) {
              a.mutable_at(i, 0) = r.collision.allowed_pairs[static_cast<std::size_t>(i)].first;
              a.mutable_at(i, 1) = r.collision.allowed_pairs[static_cast<std::size_t>(i)].second;
            }
            return a;
          },
          "The checked link pairs, shape (M, 2) (link indices, a < b).")
      .def_property_readonly("coarse", [](const RobotDescription& r) { return primitives(r, r.collision.coarse); },
                             "Coarse-layer primitives: dict of p0, p1 (N, 3) in link frames, radius (N,), link (N,), name.")
      .def_property_readonly("fine", [](const RobotDescription& r) { return primitives(r, r.collision.fine); },
                             "Fine-layer primitives: dict of p0, p1 (N, 3) in link frames, radius (N,), link (N,), name.")
      .def_property_readonly("notes", [](const RobotDescription& r) { return r.notes; }, "Loading decisions.")
      .def(
          "link_index", [](const RobotDescription& r, py::handle link) { return linkArg(r, link); }, "link"_a,
          "The index of a link given by name (ValueError when unknown).")
      .def("forward_kinematics", &forwardKinematics, "q"_a,
           "Link poses in world for posture q (nq,): array (n_links, 4, 4) of homogeneous transforms X_WL.")
      .def("point_jacobian", &pointJacobian, "q"_a, "link"_a, "point_W"_a,
           "3 x nq Jacobian of a world point point_W (3,) fixed on `link` (name or index) at posture q.")
      .def("geometric_jacobian", &geometricJacobian, "q"_a, "link"_a,
           "6 x nq geometric Jacobian of `link`'s origin at q: rows 0-2 linear, 3-5 angular (world).")
      .def("__repr__", [](const RobotDescription& r) {
        return "<sca.Robot '" + r.name + "' nq=" + std::to_string(r.kin.nq) + " links=" +
               std::to_string(r.kin.link_names.size()) + ">";
      });

  m.def(
      "load_robot",
      [](const std::string& folder, const std::string& srdf) {
        std::shared_ptr<RobotDescription> r;
        {
          py::gil_scoped_release nogil;
          r = std::make_shared<RobotDescription>(control::loadRobot(folder, srdf));
        }
        return r;
      },
      "folder"_a, "srdf"_a = "",
      "Loads a robot model folder (or its robot.yaml); `srdf` adds MoveIt pair exclusions. "
      "Raises InputError with the C++ one-line message.");

  // ---- Backend
  py::class_<Backend>(m, "Backend",
                      "A distance backend (collision::makeBackend) on a robot's collision model: two-layer distance "
                      "query of a posture.")
      .def(py::init([](const std::shared_ptr<RobotDescription>& r, const std::string& name, double radius, double wz) {
             return std::make_unique<Backend>(r, name, radius, wz);
           }),
           "robot"_a, "name"_a = "ssl", "query_radius"_a = 0.2, "warning_zone"_a = 0.1,
           "`name`: one of backend_names() (or 'fcl-broadphase' / 'fcl-allpairs'). InputError for an unknown or "
           "unavailable one, with the C++ message.")
      .def_property_readonly("name", [](const Backend& b) { return b.name; }, "The name it was made with.")
      .def_property_readonly("robot", [](const Backend& b) { return std::const_pointer_cast<RobotDescription>(b.robot); },
                             "The robot.")
      .def(
          "query",
          [](Backend& b, py::handle q_obj) {
            DArray q = vectorArg(q_obj, "q", b.robot->kin.nq);
            std::lock_guard<std::mutex> lock(b.mutex);
            b.minDistance(mapVec(q));
            return reportDict(*b.robot, b.report);
          },
          "q"_a,
          "The proximity report at posture q (nq,): dict of arrays per entry (link_a, link_b, prim_a, prim_b, "
          "layer 0 coarse / 1 fine, distance, p_a, p_b, normal (M, 3)) and min_distance, min_pair (link names), min, "
          "has_min, coarse_pairs_checked, fine_pairs_checked.")
      .def("min_distances", &minDistances, "Q"_a,
           "The closest distance (report.min, the finest layer computed per pair; inf when none in range) of every "
           "row of Q (N, nq), computed in one C++ loop without the GIL. Returns (N,).");
  m.def("_reference_min_distances", &referenceMinDistances, "backend"_a, "Q"_a,
        "Benchmark reference: the min_distances loop over postures copied into C++ vectors first, timed in C++. "
        "Returns (distances (N,), seconds).");

  // ---- Loop
  py::class_<PyLoop>(m, "Loop",
                     "The closed control step (sca::loop::Loop): kinematics, two-layer distances, controller, safety "
                     "stage, kinematic plant. Starts reset at the rest posture.")
      .def(py::init([](const std::shared_ptr<RobotDescription>& r, const std::string& controller,
                       const std::string& backend, const py::dict& params, const std::string& preset, double dt,
                       double query_radius) {
             return std::make_unique<PyLoop>(r, controller, backend, params, preset, dt, query_radius);
           }),
           "robot"_a, "controller"_a = "nullspace-task-interval", "backend"_a = "ssl", "params"_a = py::dict(),
           "preset"_a = "", "dt"_a = 0.005, "query_radius"_a = 0.2,
           "`params`: {name: value} of default_params() (checked like --param), applied after `preset` "
           "('paper' or 'full'). InputError for unknown names or bad values.")
      .def(
          "reset",
          [](PyLoop& l, py::object q_obj) {
            if (q_obj.is_none()) {
              l.loop->reset(l.robot->q_rest);
              return;
            }
            DArray q = vectorArg(q_obj, "q", l.robot->kin.nq);
            l.q_in = mapVec(q);
            l.loop->reset(l.q_in);
          },
          "q"_a = py::none(), "Start of an episode at q (default: the rest posture); every target inactive.")
      .def(
          "set_target",
          [](PyLoop& l, py::handle e, py::handle x) { l.loop->setTarget(effectorArg(*l.robot, e), vec3Arg(x, "xyz")); },
          "effector"_a, "xyz"_a, "Target of an effector (name or index): a world position (3,) [m].")
      .def(
          "clear_target", [](PyLoop& l, py::handle e) { l.loop->clearTarget(effectorArg(*l.robot, e)); }, "effector"_a,
          "Deactivates an effector's target.")
      .def(
          "tick",
          [](PyLoop& l, py::handle q_obj) {
            DArray q = vectorArg(q_obj, "q_measured", l.robot->kin.nq);
            l.q_in = mapVec(q);
            return toArray(l.loop->tick(l.q_in));
          },
          "q_measured"_a,
          "A robot's tick (Loop::tick): the measured posture in, the joint-velocity command (nq,) out. The plant "
          "does not move.")
      .def(
          "step",
          [](PyLoop& l, long n) {
            if (n < 0) throw py::value_error("n: must be >= 0");
            for (long i = 0; i < n; ++i) l.loop->step();
          },
          "n"_a = 1, "n closed steps (Loop::step): sense, act, advance the kinematic plant by dt.")
      .def("observe", [](PyLoop& l) { l.loop->observe(); },
           "Kinematics and distances of the current posture, no controller step.")
      .def(
          "position_command",
          [](const PyLoop& l) {
            VecX q_cmd(l.robot->kin.nq);
            l.loop->positionCommand(q_cmd);
            return toArray(q_cmd);
          },
          "q + qdot dt within the joint limits (a joint-position interface's command).")
      .def(
          "effector_position", [](const PyLoop& l, py::handle e) { return toArray(l.loop->effectorPosition(effectorArg(*l.robot, e))); },
          "effector"_a, "World position (3,) of an effector at the last sensed posture.")
      .def_property_readonly("q", [](const PyLoop& l) { return toArray(l.loop->q()); }, "Current posture (nq,).")
      .def_property_readonly("qdot", [](const PyLoop& l) { return toArray(l.loop->qdot()); },
                             "Last joint-velocity command (nq,).")
      .def_property_readonly("qvel", [](const PyLoop& l) { return toArray(l.loop->qvel()); },
                             "The plant's velocity after the last advance (nq,).")
      .def_property_readonly("dt", [](const PyLoop& l) { return l.loop->dt(); }, "Control period [s].")
      .def_property_readonly("controller", [](const PyLoop& l) { return l.loop->config().controller; }, "Controller name.")
      .def_property_readonly("backend", [](const PyLoop& l) { return l.loop->config().backend; }, "Backend name.")
      .def_property_readonly("params", [](const PyLoop& l) { return paramsDict(l.loop->config().params); },
                             "The controller parameters in use, by name.")
      .def_property_readonly("robot", [](const PyLoop& l) { return std::const_pointer_cast<RobotDescription>(l.robot); },
                             "The robot.")
      .def_property_readonly(
          "targets",
          [](PyLoop& l) {
            const auto& t = l.loop->targets();
            py::array_t<bool> active(static_cast<py::ssize_t>(t.size()));
            std::vector<Vec3> x;
            for (std::size_t i = 0; i < t.size(); ++i) {
              active.mutable_at(static_cast<py::ssize_t>(i)) = t[i].active;
              x.push_back(t[i].x_W);
            }
            return py::make_tuple(active, toArray(x));
          },
          "(active (n_eff,) bool, xyz (n_eff, 3)) of the targets.")
      .def_property_readonly("diagnostics", &diagnosticsDict,
                             "After a step: dict of zone, closest_pair (link names), link_a, link_b, min_distance, "
                             "p, virtual_force (3,), interval_lo/interval_hi (n_eff, 3), q_centre, walking, "
                             "emergency_stop, nan_replaced, has_pair.")
      .def_property_readonly("report", [](const PyLoop& l) { return reportDict(*l.robot, l.loop->report()); },
                             "The distance report of the last sensed posture (same dict as Backend.query).")
      .def_property_readonly("nan_replaced", [](const PyLoop& l) { return l.loop->nanReplaced(); },
                             "Non-finite command entries replaced by zero in the last step.")
      .def_property_readonly("limit_violations", [](const PyLoop& l) { return l.loop->limitViolations(); },
                             "Joints outside their limits in the last advance.");
  m.def(
      "_reference_steps",
      [](PyLoop& l, long n) {
        py::gil_scoped_release nogil;
        const auto t0 = std::chrono::steady_clock::now();
        for (long i = 0; i < n; ++i) l.loop->step();
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      },
      "loop"_a, "n"_a, "Benchmark reference: n Loop::step calls timed in C++; returns seconds.");

  // ---- batches
  m.def("run_batch", &runBatch, "target_file"_a, "threads"_a = 0, "controller"_a = "", "backend"_a = "",
        "preset"_a = "", "params"_a = py::dict(),
        "Runs every episode of a target file like `sca batch FILE` (thread pool, GIL released). Returns "
        "(summary dict = summary.json, episodes structured array with the episodes.csv columns).");
  m.def("run_random", &runRandom, "robot_folder"_a, "n"_a, "seed"_a = 1, "threads"_a = 0, "clearance"_a = -1.0,
        "duration"_a = 0.0, "controller"_a = "", "backend"_a = "", "preset"_a = "", "params"_a = py::dict(),
        "The paper's random test like `sca batch --robot MODEL --random N --seed S` (clearance < 0: the yellow "
        "zone; duration 0: the default). Returns (summary dict, episodes structured array).");

  // ---- modelling
  m.def("fit", &fit, "urdf"_a, "out_yaml"_a, "package_paths"_a = std::vector<std::string>{}, "pairs"_a = false,
        "manifest"_a = false, "max_fine"_a = 4, "virtual_base"_a = false, "up_axis"_a = "auto",
        "`sca fit`: fits two-layer capsules to the URDF's collision geometry and writes out_yaml (with `manifest` "
        "also robot.yaml, with `pairs` also the SRDF via `sca pairs`). Returns the command's report text.");
  m.def("pairs", &pairs, "model_folder"_a, "out_srdf"_a, "samples"_a = 1000, "seed"_a = 1, "drop_never"_a = false,
        "never_margin"_a = 0.05,
        "`sca pairs`: samples postures, writes the MoveIt SRDF of pair exclusions (and points the manifest at it). "
        "Returns the command's report text.");
}
