#pragma once
// Real robots from their URDF: `sca fit` (capsules fitted to the collision
// meshes, optionally a robot.yaml manifest) and `sca pairs` (MoveIt-style
// pair exclusions as SRDF). Both register themselves on the CLI11 app and set
// `action` when chosen, like the commands of cli/main.cpp.
#include <cstdint>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace sca::runner {

struct FitOptions {
  std::string urdf;
  std::vector<std::string> package_paths;
  int max_fine = 4;
  std::string out;          ///< MODEL.collision.yaml
  bool manifest = false;    ///< also write robot.yaml beside it
  bool pairs = false;       ///< then run `sca pairs` on it (implies manifest)
  bool virtual_base = false;
  std::string up_axis = "auto";
  std::string hands;        ///< "LEFT,RIGHT": the hand links of the manifest (empty: found automatically)
};
int fitCommand(const FitOptions& o, std::ostream& out);

struct PairsOptions {
  std::string model;
  long samples = 1000;
  std::uint64_t seed = 1;
  bool drop_never = false;
  double never_margin = 0.05;
  std::string out;          ///< MODEL.srdf
};
int pairsCommand(const PairsOptions& o, std::ostream& out);

void addFitCommand(CLI::App& app, std::function<int()>& action);
void addPairsCommand(CLI::App& app, std::function<int()>& action);

}  // namespace sca::runner
