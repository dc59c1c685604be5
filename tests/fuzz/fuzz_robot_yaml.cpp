// libFuzzer harness: the model manifest robot.yaml (control::loadRobot), in a
// scratch folder whose asimo.urdf / asimo.collision.yaml are links to the
// bundled model, so the fuzzed manifest drives the whole loading path:
// manifest -> loadUrdf -> readSidecar -> (SRDF) -> finalizeModel.
#include "fuzz_util.hpp"

#include <sca/collision/sidecar.hpp>
#include <sca/control/robot.hpp>

#include <unistd.h>

#include <stdexcept>

namespace {
const std::string& modelDir() {
  static const std::string dir = [] {
    const std::string d = sca::fuzz::scratchDir() + "/model";
    ::mkdir(d.c_str(), 0700);
    for (const char* f : {"asimo.urdf", "asimo.collision.yaml"})
      ::symlink((sca::fuzz::asimoDir() + "/" + f).c_str(), (d + "/" + f).c_str());
    return d;
  }();
  return dir;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // Keep the fuzzer inside its folder: device files would be read forever.
  if (text.find("/dev") != std::string::npos || text.find("/proc") != std::string::npos) return -1;
  const std::string dir = modelDir();
  {
    std::ofstream out(dir + "/robot.yaml", std::ios::binary | std::ios::trunc);
    out << text;
  }
  try {
    (void)sca::control::loadRobot(dir);
  } catch (const sca::control::ModelError& e) {
    sca::fuzz::checkMessage(e.what());
  } catch (const sca::collision::LoadError& e) {
    sca::fuzz::checkMessage(e.what());
  }
  return 0;
}
