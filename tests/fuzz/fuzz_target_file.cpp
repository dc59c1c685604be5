// libFuzzer harness: the target-file reader (cli/formats/target_file.cpp,
// parseTargetFile) with relative paths resolved against models/asimo, so a
// mutated file loads the real robot. Contract: an InputError with a one-line
// message, or a TargetFile.
#include "fuzz_util.hpp"

#include <sca/runner/input_error.hpp>
#include <sca/runner/target_file.hpp>

#include <yaml-cpp/yaml.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // Resource bounds of the harness, not input errors: device files are read
  // forever, and a valid random set of 10^6 targets is slow by design.
  if (text.find("/dev") != std::string::npos || text.find("/proc") != std::string::npos) return -1;
  try {
    const YAML::Node root = YAML::Load(text);
    if (root.IsMap() && root["random"] && root["random"].IsMap() && root["random"]["n"] &&
        root["random"]["n"].IsScalar()) {
      long n = 0;
      if (YAML::convert<long>::decode(root["random"]["n"], n) && n > 20) return -1;
    }
    // An impossible clearance is rejected after 10^4 distance queries per
    // target: correct, but longer than the fuzzer's time-out when instrumented.
    if (root.IsMap() && root["random"] && root["random"].IsMap() && root["random"]["clearance"]) {
      double c = 0.0;
      if (YAML::convert<double>::decode(root["random"]["clearance"], c) && c > 0.15) return -1;
    }
  } catch (const YAML::Exception&) {
    // the reader must report it itself
  }
  try {
    (void)sca::runner::parseTargetFile(text, "fuzz.yaml", sca::fuzz::asimoDir());
  } catch (const sca::runner::InputError& e) {
    sca::fuzz::checkMessage(e.what());
  }
  return 0;
}
