// sca fit URDF [--package-path DIR]... [-K N] -o MODEL.collision.yaml [--manifest]
#include <sca/collision/sidecar.hpp>
#include <sca/control/robot.hpp>
#include <sca/control/urdf_options.hpp>
#include <sca/modeling/arm_chains.hpp>
#include <sca/modeling/fit_model.hpp>
#include <sca/runner/cmd_realrobot.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/output_folder.hpp>
#include <sca/runner/text_io.hpp>

#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

namespace sca::runner {

namespace fs = std::filesystem;

int fitCommand(const FitOptions& o, std::ostream& out) {
  if (!fs::exists(o.urdf)) throw InputError("fit: URDF '" + o.urdf + "' does not exist");
  if (o.max_fine < 1 || o.max_fine > 16) throw InputError("-K: must be in [1, 16]");
  const fs::path out_path = fs::absolute(o.out);
  if (!fs::is_directory(out_path.parent_path()))
    throw InputError("-o: folder '" + out_path.parent_path().string() + "' does not exist");
  for (const std::string& p : o.package_paths)
    if (!fs::is_directory(p)) throw InputError("--package-path: '" + p + "' is not a folder");
  refuseInputAsOutput("-o", out_path.string(), {o.urdf});
  if (o.manifest || o.pairs) refuseInputAsOutput("--manifest", (out_path.parent_path() / "robot.yaml").string(), {o.urdf});
  std::vector<std::string> hands;  // --hands LEFT,RIGHT
  if (!o.hands.empty()) {
    const std::size_t comma = o.hands.find(',');
    if (comma != std::string::npos) hands = {o.hands.substr(0, comma), o.hands.substr(comma + 1)};
    if (hands.size() != 2 || hands[0].empty() || hands[1].empty() || hands[1].find(',') != std::string::npos)
      throw InputError("--hands: expected LEFT,RIGHT (two link names), got '" + o.hands + "'");
    if (!o.manifest && !o.pairs) throw InputError("--hands: only with --manifest or --pairs");
  }
  modeling::FitUrdfOptions fo;
  fo.geometry.package_paths = o.package_paths;
  if (o.up_axis == "auto") fo.geometry.collada_up_axis = modeling::UpAxis::Auto;
  else if (o.up_axis == "honour") fo.geometry.collada_up_axis = modeling::UpAxis::Honour;
  else if (o.up_axis == "ignore") fo.geometry.collada_up_axis = modeling::UpAxis::Ignore;
  else throw InputError("--up-axis: '" + o.up_axis + "' (expected auto, honour or ignore)");
  fo.fit.max_fine = o.max_fine;

  control::KinematicModel kin;
  modeling::ModelFit fit;
  std::vector<std::string> notes;
  try {
    control::UrdfOptions uo;
    uo.floating_root_as_fixed = true;
    kin = control::loadUrdf(o.urdf, uo, &notes);
  } catch (const std::exception& e) {
    throw InputError(oneLine(std::string("fit: ") + errorText(e)));
  }
  // The hands first: a bad --hands is an input error before anything is written.
  modeling::ArmGuess arms;
  if (o.manifest || o.pairs) {
    try {
      if (hands.empty()) {
        arms = modeling::guessArms(kin);
        if (!arms.warning.empty()) std::cerr << "warning: fit: " << arms.warning << "\n";
      } else {
        arms = modeling::armsFromHands(kin, hands[0], hands[1]);
      }
    } catch (const WriteError&) {
      throw;
    } catch (const std::exception& e) {
      throw InputError(oneLine(std::string("fit --manifest: ") + errorText(e)));
    }
  }
  try {
    fit = modeling::fitUrdf(o.urdf, kin, fo);
  } catch (const std::exception& e) {
    throw InputError(oneLine(std::string("fit: ") + errorText(e)));
  }
  if (notes.empty())
    notes.push_back("root link '" + kin.link_names[0] + "' has no floating joint: its pose is the world frame (fixed base)");
  for (const std::string& n : notes) out << "note: " << n << "\n";
  for (const std::string& n : kin.notes) out << "note: " << n << "\n";
  for (const std::string& n : fit.notes) out << "note: " << n << "\n";
  modeling::printFitReport(fit, out);
  out << "fit time: " << fit.seconds << " s\n";
  try {
    modeling::writeSidecar(out_path.string(), fit);
  } catch (const WriteError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(errorText(e));
  }
  out << "wrote " << out_path.string() << "\n";
  if (o.manifest || o.pairs) {
    const fs::path dir = out_path.parent_path();
    const fs::path manifest = dir / "robot.yaml";
    try {
      modeling::placeHandPoints(arms, kin, fit);
      out << "chains: " << arms.explanation << "\n";
      // The URDF path in robot.yaml: relative when the URDF lies inside the
      // model folder (the folder moves with it), absolute otherwise (the
      // folder can be copied or moved anywhere on this machine); never a
      // chain of "../" that breaks when the folder moves.
      const fs::path urdf_abs = fs::weakly_canonical(fs::absolute(o.urdf));
      const fs::path dir_abs = fs::weakly_canonical(fs::absolute(dir.empty() ? fs::path(".") : dir));
      const fs::path inside = urdf_abs.lexically_relative(dir_abs);
      const bool below = !inside.empty() && *inside.begin() != "..";
      const std::string urdf_path = below ? inside.generic_string() : urdf_abs.generic_string();
      // Zones sized to the robot (modeling::zoneScale): a small robot's
      // forearms and hands would otherwise sit in ASIMO's 50 mm yellow zone.
      const double arm_length = modeling::armLength(kin, arms);
      const double zone_scale = modeling::zoneScale(arm_length);
      std::ostringstream zones;
      zones.precision(3);
      zones << "arm length: " << arm_length << " m (ASIMO's " << modeling::kReferenceArmLength << " m): zones ";
      if (zone_scale < 1.0) zones << "scaled by " << zone_scale;
      else zones << "the paper's";
      // The effector speed cap sized to a long arm (modeling::speedScale).
      const double speed_scale = modeling::speedScale(arm_length);
      if (speed_scale > 1.0) zones << "; effector speed cap scaled by " << speed_scale;
      out << zones.str() << "\n";
      modeling::writeManifest(manifest.string(), kin.name, urdf_path, out_path.filename().string(), kin, arms,
                              o.virtual_base, zone_scale, speed_scale);
      const control::RobotDescription robot = control::loadRobot(manifest.string());  // read back
      out << "wrote " << manifest.string() << " (" << robot.collision.allowed_pairs.size()
          << " allowed pairs before `sca pairs`)\n";
    } catch (const std::exception& e) {
      throw InputError(oneLine(std::string("fit --manifest: ") + errorText(e)));
    }
    if (o.pairs) {
      // `sca pairs MODEL -o MODEL/<name>.srdf` with its defaults: one command
      // from a URDF to a model that `sca batch --robot MODEL` runs.
      PairsOptions po;
      po.model = dir.string();
      std::string stem = out_path.filename().string();
      const std::string suffix = ".collision.yaml";
      if (stem.size() > suffix.size() && stem.compare(stem.size() - suffix.size(), suffix.size(), suffix) == 0)
        stem.resize(stem.size() - suffix.size());
      po.out = (dir / (stem + ".srdf")).string();
      out << "pairs:\n";
      pairsCommand(po, out);
    }
  }
  return 0;
}

void addFitCommand(CLI::App& app, std::function<int()>& action) {
  auto o = std::make_shared<FitOptions>();
  auto* c = app.add_subcommand("fit", "Fit two-layer capsules to a URDF's collision geometry; writes the sidecar");
  c->add_option("URDF", o->urdf, "The robot's URDF")->required();
  c->add_option("--package-path", o->package_paths, "Search root for package:// mesh URIs (repeatable)");
  c->add_option("-K", o->max_fine, "At most K fine primitives per link (default 4)");
  c->add_option("-o,--out", o->out, "Output MODEL.collision.yaml")->required();
  c->add_flag("--manifest", o->manifest, "Also write robot.yaml beside it (hands and chains found automatically)");
  c->add_flag("--pairs", o->pairs, "Also write robot.yaml and run `sca pairs` on the model (pair exclusions, rest posture)");
  c->add_flag("--virtual-base", o->virtual_base, "Manifest: add virtual x, y, yaw base joints for walking");
  c->add_option("--hands", o->hands, "Manifest: the left and right hand links, LEFT,RIGHT (default: found automatically)");
  c->add_option("--up-axis", o->up_axis, "COLLADA up axis: auto (checked against the joints), honour, ignore");
  c->callback([o, &action] { action = [o] { return fitCommand(*o, std::cout); }; });
}

}  // namespace sca::runner
