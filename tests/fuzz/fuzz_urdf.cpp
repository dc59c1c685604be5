// libFuzzer harness: URDF text -> KinematicModel (control::parseUrdf: the
// tolerant line scanner, urdfdom, and our tree builder). Contract: a
// ModelError with a one-line message, or a model whose tree is consistent.
#include "fuzz_util.hpp"

#include <sca/control/kinematic_model.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  try {
    const sca::control::KinematicModel m = sca::control::parseUrdf(xml, "fuzz.urdf");
    // Invariants the rest of sca relies on (kinematic_model.hpp).
    const int n = static_cast<int>(m.link_names.size());
    if (n < 1 || static_cast<int>(m.parent_link.size()) != n || m.q_lower.size() != m.nq) __builtin_trap();
    for (int l = 0; l < n; ++l) {
      const int p = m.parent_link[static_cast<std::size_t>(l)];
      if (p >= l || (p < 0 && l != m.root_link)) __builtin_trap();  // parents before children
    }
  } catch (const sca::control::ModelError& e) {
    sca::fuzz::checkMessage(e.what());
  }
  return 0;
}
