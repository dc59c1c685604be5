// sca pairs MODEL [--samples N] [--drop-never] -o MODEL.srdf
#include <sca/modeling/collision_pairs.hpp>
#include <sca/runner/cmd_realrobot.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/output_folder.hpp>
#include <sca/runner/text_io.hpp>
#include <sca/runner/target_file.hpp>

#include <CLI/CLI.hpp>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <memory>

namespace sca::runner {

namespace fs = std::filesystem;

int pairsCommand(const PairsOptions& o, std::ostream& out) {
  if (o.samples < 0 || o.samples > 10000000) throw InputError("--samples: must be in [0, 1e7]");
  if (!(o.never_margin >= 0) || !std::isfinite(o.never_margin)) throw InputError("--never-margin: must be >= 0");
  const fs::path out_path = fs::absolute(o.out);
  if (!fs::is_directory(out_path.parent_path()))
    throw InputError("-o: folder '" + out_path.parent_path().string() + "' does not exist");
  const control::RobotDescription robot = loadRobotOrThrow(o.model, "pairs");
  {
    // The SRDF the model names may be rewritten; robot.yaml, the URDF and the sidecar never.
    std::vector<std::string> inputs;
    for (const std::string& f : robot.files)
      if (f.size() < 5 || f.compare(f.size() - 5, 5, ".srdf") != 0) inputs.push_back(f);
    refuseInputAsOutput("-o", out_path.string(), inputs);
  }
  modeling::PairOptions po;
  po.samples = static_cast<int>(o.samples);
  po.seed = o.seed;
  po.never_margin = o.never_margin;
  const std::vector<modeling::PairVerdict> verdicts = modeling::analysePairs(robot, po);
  int enabled = 0;
  try {
    enabled = modeling::writeSrdf(out_path.string(), robot, verdicts, o.drop_never);
  } catch (const WriteError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(errorText(e));
  }
  std::map<std::string, int> count;
  for (const auto& v : verdicts) ++count[v.reason.empty() ? "checked" : v.reason];
  out << verdicts.size() << " link pairs with geometry, " << o.samples << " samples:";
  for (const auto& kv : count) out << " " << kv.first << " " << kv.second;
  out << "\n" << enabled << " pairs enabled" << (o.drop_never ? "" : " (never-close pairs kept; --drop-never drops them)")
      << "\nwrote " << out_path.string() << "\n";

  // Point the manifest at the SRDF when it names none yet.
  const std::string manifest = fs::is_directory(o.model) ? (fs::path(o.model) / "robot.yaml").string() : o.model;
  const std::string manifest_text = readInput(manifest, collision::InputKind::manifest, manifest + ": cannot open file");
  const YAML::Node root = YAML::Load(manifest_text);
  // The additions go to the manifest (through a symlink to its file) as a whole new file renamed into place.
  const std::string manifest_file = fs::canonical(manifest).string();
  std::string manifest_new = manifest_text;
  if (!root["srdf"]) {
    const std::string rel = fs::relative(out_path, fs::absolute(manifest).parent_path()).string();
    manifest_new += "# Pair exclusions written by `sca pairs`.\nsrdf: " + rel + "\n";
    writeFileAtomic(manifest_file, manifest_new);
    out << "added 'srdf: " << rel << "' to " << manifest << "\n";
  }
  control::RobotDescription check = loadRobotOrThrow(o.model, "pairs");  // read back
  out << "the model now checks " << check.collision.allowed_pairs.size() << " link pairs\n";

  // The rest posture is the default joint centre (eq. 4) and where every run
  // starts: with a checked pair inside the yellow zone there, avoidance
  // would act from the first step and the targets could not be reached
  // exactly. When the manifest gives no rest posture, write one that clears
  // the yellow zone, found near the URDF's zero posture.
  control::ControllerParams zones;
  control::applyRobotParams(check, zones);  // the robot's own zones, where robot.yaml sizes them
  const double clearance = zones.yellow_zone;
  // A written rest posture also pushes every pair between different limbs
  // (an arm against the body, the base or the other arm) towards the
  // warning zone, so that at rest it is out of the approach guard's reach
  // (measured on PR2, whose upper arms hang beside its base: 76 % of 2,000
  // random targets reached instead of 64 % from a rest at 52 mm).
  const double aim = std::max(clearance, zones.warning_zone);
  control::VecX q_clear;
  std::string worst;
  // Without a rest posture in the manifest, the search starts from the
  // URDF's zero with every movable joint moved 10 % of its range off its
  // limits (modeling::kRestLimitMargin) and stays that far inside them.
  // The arms are then bent off the straight-arm singularity
  // (modeling::kRestSigmaMin), and the search keeps them so.
  control::RobotDescription start = check;
  if (!root["rest_posture"]) {
    start.q_rest = modeling::restOffTheSingularity(check, modeling::restOffTheLimits(check));
    std::ostringstream arms;
    for (int e = 0; e < static_cast<int>(check.effector_links.size()); ++e)
      arms << (e ? ", " : "") << check.effector_names[static_cast<std::size_t>(e)] << " "
           << modeling::restArmSigma(check, check.q_rest, e) << " -> " << modeling::restArmSigma(start, start.q_rest, e);
    out << "arms off the straight-arm singularity (sigma_min / reach >= " << modeling::kRestSigmaMin
        << ", the URDF's zero -> the start of the rest posture): " << arms.str()
        << "\n";
  }
  const bool clear = modeling::clearRestPosture(start, clearance, q_clear, worst, 0);
  if (clear && q_clear == check.q_rest) {
    out << "the rest posture clears the yellow zone (" << clearance << " m); closest pair " << worst << "\n";
  } else if (root["rest_posture"]) {
    out << "warning: the manifest's rest_posture has a checked pair inside the yellow zone (" << worst
        << "); runs start with avoidance acting\n";
  } else {
    const bool found = modeling::clearRestPosture(start, clearance, q_clear, worst, 3000, aim);
    std::ostringstream map;
    int changed = 0;
    for (int i = 0; i < check.kin.nq; ++i) {
      if (q_clear[i] == check.q_rest[i]) continue;
      map << (changed++ ? ", " : "") << check.kin.q_names[static_cast<std::size_t>(i)] << ": " << q_clear[i];
    }
    std::ostringstream app;
    app << "# Rest posture written by `sca pairs`: near the URDF's zero, every joint at least 10 % of its range\n"
           "# inside its limits, checked pairs clear of the yellow zone (" << clearance << " m), pairs between\n"
           "# limbs pushed towards the warning zone (" << aim << " m)"
        << (found ? "" : "; NOT reached, closest pair " + worst) << ".\n"
        << "rest_posture: {" << map.str() << "}\n";
    manifest_new += app.str();
    writeFileAtomic(manifest_file, manifest_new);
    out << (found ? "" : "warning: ") << "wrote a rest posture to " << manifest << " (" << changed << " joints moved; closest pair "
        << worst << ")\n";
  }
  return 0;
}

void addPairsCommand(CLI::App& app, std::function<int()>& action) {
  auto o = std::make_shared<PairsOptions>();
  auto* c = app.add_subcommand("pairs", "Find pairs to skip by sampling (adjacent, default, always, never); writes SRDF");
  c->add_option("MODEL", o->model, "Model folder or robot.yaml")->required();
  c->add_option("--samples", o->samples, "Random configurations (default 1000)");
  c->add_option("--seed", o->seed, "Seed of the samples");
  c->add_flag("--drop-never", o->drop_never, "Also disable pairs never closer than --never-margin in the samples");
  c->add_option("--never-margin", o->never_margin, "Distance that counts as close [m] (default 0.05)");
  c->add_option("-o,--out", o->out, "Output MODEL.srdf")->required();
  c->callback([o, &action] { action = [o] { return pairsCommand(*o, std::cout); }; });
}

}  // namespace sca::runner
