#pragma once
// Shared helpers of the benchmark programs: robot models (the bundled ASIMO,
// fitted public robots when their collision model exists), random in-limit
// postures through forward kinematics (the growth fits are in scripts/bench.sh).
#include <sca/control/kinematics.hpp>
#include <sca/control/robot.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

namespace sca::bench {

inline std::string sourceDir() { return SCA_SOURCE_DIR; }

/// A uniform double in [lo, hi) from the top 53 bits (platform independent).
inline double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
}

/// A random configuration within the joint limits (continuous joints: [-pi, pi]).
/// The walking DOFs stay at rest: they only translate the whole body.
inline control::VecX randomPosture(const control::RobotDescription& robot, std::mt19937_64& rng) {
  const auto& kin = robot.kin;
  control::VecX q = robot.q_rest;
  for (int i = 0; i < kin.nq; ++i) {
    bool walking = false;
    for (int w : robot.walking_q) walking = walking || w == i;
    if (walking) continue;
    const double lo = std::isfinite(kin.q_lower[i]) ? kin.q_lower[i] : -M_PI;
    const double hi = std::isfinite(kin.q_upper[i]) ? kin.q_upper[i] : M_PI;
    q[i] = uniform(rng, lo, hi);
  }
  return q;
}

/// Link poses of `n` random postures (forward kinematics done up front, so a
/// distance benchmark times update() + query() only).
inline std::vector<std::vector<control::Pose>> randomLinkPoses(const control::RobotDescription& robot, int n,
                                                               std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  control::KinematicData data(robot.kin);
  std::vector<std::vector<control::Pose>> out;
  for (int k = 0; k < n; ++k) {
    control::forwardKinematics(robot.kin, randomPosture(robot, rng), data);
    out.push_back(data.X_WL);
  }
  return out;
}

inline const control::RobotDescription& asimo() {
  static const control::RobotDescription robot = control::loadRobot(sourceDir() + "/models/asimo");
  return robot;
}

/// The public robots of ../shared/robots/ for which a collision model exists:
/// a robot.yaml in models/<name>/ (written with `sca fit` / `sca pairs`), or in
/// a folder of SCA_BENCH_MODELS (colon-separated list of model folders).
struct NamedModel {
  std::string name, path;
};
inline std::vector<NamedModel> fittedPublicRobots(std::vector<std::string>* skipped = nullptr) {
  namespace fs = std::filesystem;
  std::vector<NamedModel> out;
  const fs::path shared = fs::path(sourceDir()) / ".." / "shared" / "robots";
  std::vector<std::string> extra;
  if (const char* env = std::getenv("SCA_BENCH_MODELS")) {
    std::string s = env;
    for (std::size_t a = 0; a <= s.size();) {
      const std::size_t b = s.find(':', a);
      const std::string item = s.substr(a, b == std::string::npos ? std::string::npos : b - a);
      if (!item.empty()) extra.push_back(item);
      if (b == std::string::npos) break;
      a = b + 1;
    }
  }
  for (const auto& e : extra)
    if (fs::exists(fs::path(e) / "robot.yaml") || fs::is_regular_file(e))
      out.push_back({fs::path(e).filename().string(), e});
  if (!fs::is_directory(shared)) {
    if (skipped) skipped->push_back("../shared/robots absent");
    return out;
  }
  for (const auto& entry : fs::directory_iterator(shared)) {
    if (!entry.is_directory()) continue;
    const std::string name = entry.path().filename().string();
    const fs::path model = fs::path(sourceDir()) / "models" / name / "robot.yaml";
    bool listed = false;
    for (const auto& m : out) listed = listed || m.name == name;
    if (listed) continue;
    if (fs::exists(model))
      out.push_back({name, model.string()});
    else if (skipped)
      skipped->push_back(name + ": no collision model (models/" + name + "/robot.yaml; run `sca fit`)");
  }
  return out;
}

}  // namespace sca::bench
