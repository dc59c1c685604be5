// libFuzzer harness: the MoveIt SRDF pair-exclusion reader
// (collision/src/srdf.cpp), then finalizeModel of ASIMO's collision model
// with the exclusions it read (unknown link names must be rejected there).
#include "fuzz_util.hpp"

#include <sca/collision/sidecar.hpp>

#include <stdexcept>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto& robot = sca::fuzz::asimo();
  const std::string path = sca::fuzz::writeScratch("fuzz.srdf", data, size);
  try {
    sca::collision::PairExclusions exclusions;
    sca::collision::readSrdfExclusions(path, exclusions);
    sca::collision::CollisionModel model = robot.collision;
    sca::collision::finalizeModel(model, robot.kin.parent_link, exclusions);
  } catch (const sca::collision::LoadError& e) {
    sca::fuzz::checkMessage(e.what());
  } catch (const std::invalid_argument& e) {
    sca::fuzz::checkMessage(e.what());
  }
  return 0;
}
