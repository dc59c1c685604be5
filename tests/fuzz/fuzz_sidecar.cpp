// libFuzzer harness: the collision sidecar reader (collision/src/sidecar.cpp)
// and finalizeModel on what it returns, against the ASIMO link names.
// Contract: LoadError / std::invalid_argument with a one-line message, or a
// model; anything else (crash, other exception, sanitizer report) is a bug.
#include "fuzz_util.hpp"

#include <sca/collision/sidecar.hpp>

#include <stdexcept>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto& robot = sca::fuzz::asimo();
  const std::string path = sca::fuzz::writeScratch("fuzz.collision.yaml", data, size);
  try {
    sca::collision::PairExclusions exclusions;
    sca::collision::CollisionModel model = sca::collision::readSidecar(path, robot.kin.link_names, exclusions);
    sca::collision::finalizeModel(model, robot.kin.parent_link, exclusions);
  } catch (const sca::collision::LoadError& e) {
    sca::fuzz::checkMessage(e.what());
  } catch (const std::invalid_argument& e) {
    sca::fuzz::checkMessage(e.what());
  }
  return 0;
}
