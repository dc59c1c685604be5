// sca model MODEL [--svg FILE]: what the robot description holds.
#include <sca/modeling/model_svg.hpp>
#include <sca/runner/commands.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/output_folder.hpp>
#include <sca/runner/target_file.hpp>
#include <sca/runner/text_io.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>

namespace sca::runner {

namespace fs = std::filesystem;

int modelCommand(const ModelOptions& o, std::ostream& out) {
  if (!o.svg.empty()) {
    const fs::path parent = fs::absolute(o.svg).parent_path();
    if (!fs::is_directory(parent)) throw InputError("--svg: folder '" + parent.string() + "' does not exist");
    if (fs::is_directory(o.svg)) throw InputError("--svg: '" + o.svg + "' is a folder");
  }
  const control::RobotDescription robot = loadRobotOrThrow(o.model, "model");
  const control::KinematicModel& kin = robot.kin;
  const collision::CollisionModel& cm = robot.collision;
  char buf[256];
  out << "robot: " << robot.name << " (" << robot.folder << ")\n";
  out << "dof: " << kin.nq << "\n";
  out << "joints:\n";
  std::snprintf(buf, sizeof buf, "  %3s  %-28s %10s %10s %10s %9s  %s\n", "q", "name", "lower", "upper", "qdot_max",
                "rest", "role");
  out << buf;
  for (int i = 0; i < kin.nq; ++i) {
    const bool walking = std::find(robot.walking_q.begin(), robot.walking_q.end(), i) != robot.walking_q.end();
    const bool upper = std::find(robot.upper_body_q.begin(), robot.upper_body_q.end(), i) != robot.upper_body_q.end();
    std::snprintf(buf, sizeof buf, "  %3d  %-28s %10.4f %10.4f %10.4g %9.4f  %s\n", i, kin.q_names[i].c_str(),
                  kin.q_lower[i], kin.q_upper[i], kin.qdot_max[i], robot.q_rest.size() > i ? robot.q_rest[i] : 0.0,
                  walking ? "walking" : (upper ? "upper-body" : ""));
    out << buf;
  }
  if (!kin.followers.empty()) {
    out << "mimic joints (not DOFs; value = multiplier * q + offset):\n";
    for (int f : kin.followers) {
      const control::Joint& j = kin.joints[static_cast<std::size_t>(f)];
      std::snprintf(buf, sizeof buf, "  %-28s = %.6g * %s %+.6g\n", j.name.c_str(), j.mimic_multiplier,
                    kin.q_names[static_cast<std::size_t>(j.mimic_q)].c_str(), j.mimic_offset);
      out << buf;
    }
  }
  out << "effectors:";
  for (const auto& e : robot.effector_names) out << " " << e;
  out << "\n";
  int with_geometry = 0;
  for (int l = 0; l < cm.numLinks(); ++l)
    if (l < static_cast<int>(cm.coarse_of_link.size()) && cm.coarse_of_link[l] >= 0) ++with_geometry;
  out << "links: " << kin.link_names.size() << " (" << with_geometry << " with collision geometry)\n";
  out << "primitives: coarse " << cm.coarse.size() << ", fine " << cm.fine.size() << "\n";
  std::snprintf(buf, sizeof buf, "  %-28s %6s %5s\n", "link", "coarse", "fine");
  out << buf;
  for (int l = 0; l < cm.numLinks(); ++l) {
    const int c = l < static_cast<int>(cm.coarse_of_link.size()) ? cm.coarse_of_link[l] : -1;
    const auto range = l < static_cast<int>(cm.fine_range_of_link.size()) ? cm.fine_range_of_link[l]
                                                                           : std::pair<int, int>{0, 0};
    if (c < 0 && range.second <= range.first) continue;
    std::snprintf(buf, sizeof buf, "  %-28s %6d %5d\n", cm.link_names[l].c_str(), c >= 0 ? 1 : 0,
                  range.second - range.first);
    out << buf;
  }
  out << "allowed pairs: " << cm.allowed_pairs.size() << "\n";
  for (const auto& p : cm.allowed_pairs) out << "  " << cm.link_names[p.first] << " - " << cm.link_names[p.second] << "\n";
  if (!o.svg.empty()) {
    refuseInputAsOutput("--svg", o.svg, robot.files);
    writeFileAtomic(o.svg, modeling::modelSvg(robot, robot.q_rest, robot.name + " rest posture"));
    out << "wrote " << o.svg << "\n";
  }
  return 0;
}

}  // namespace sca::runner
