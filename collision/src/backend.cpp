// makeBackend(): the backend by name.
#include <sca/collision/backend.hpp>

#include <stdexcept>

#include "backends_internal.hpp"

namespace sca::collision {

std::size_t maxReportEntries(const CollisionModel& model) {
  std::size_t n = 0;
  for (const auto& [a, b] : model.allowed_pairs) {
    const auto& ra = model.fine_range_of_link[static_cast<std::size_t>(a)];
    const auto& rb = model.fine_range_of_link[static_cast<std::size_t>(b)];
    n += 1 + static_cast<std::size_t>(ra.second - ra.first) * static_cast<std::size_t>(rb.second - rb.first);
  }
  return n;
}

namespace {
void requireFinalized(const CollisionModel& model) {
  if (model.coarse_of_link.size() != model.link_names.size() ||
      model.fine_range_of_link.size() != model.link_names.size()) {
    throw std::invalid_argument("makeBackend: the collision model is not finalized (call finalizeModel)");
  }
}
}  // namespace

std::unique_ptr<DistanceBackend> makeSslBackend(const CollisionModel& model, SimdLevel simd) {
  requireFinalized(model);
  if (!simdLevelAvailable(simd))
    throw std::invalid_argument(std::string("makeSslBackend: SIMD level ") + simdLevelName(simd) +
                                " is not available on this build or processor");
  return detail::makeSslBackend(model, simd);
}

std::vector<std::string> backendNames() {
  // ssl-LEVEL forces the width of ssl's exact pass (simdLevelName of each
  // level): every level gives the same results bit for bit.
  return {"ssl", "fcl", "ssl-scalar", "ssl-avx2", "ssl-avx512"};
}

std::unique_ptr<DistanceBackend> makeBackend(const std::string& name, const CollisionModel& model) {
  requireFinalized(model);
  if (name == "ssl") return detail::makeSslBackend(model, bestSimdLevel());
  if (SimdLevel level{}; sslBackendLevel(name, level)) return makeSslBackend(model, level);
  // "fcl" is the faster of the two FCL modes on humanoid-sized models (see
  // bench/bench_collision.cpp): the box-prefiltered all-pairs loop.
  if (name == "fcl" || name == "fcl-allpairs") return detail::makeFclBackend(model, detail::FclMode::AllPairs);
  if (name == "fcl-broadphase") return detail::makeFclBackend(model, detail::FclMode::Broadphase);
  std::string expected;
  for (const std::string& n : backendNames()) expected += n + ", ";
  throw std::invalid_argument("unknown distance backend '" + name + "' (expected " + expected +
                              "fcl-broadphase or fcl-allpairs)");
}

bool sslBackendLevel(const std::string& name, SimdLevel& level) noexcept {
  if (name.rfind("ssl-", 0) != 0) return false;
  for (SimdLevel l : {SimdLevel::Scalar, SimdLevel::Avx2, SimdLevel::Avx512}) {
    if (name.compare(4, std::string::npos, simdLevelName(l)) == 0) {
      level = l;
      return true;
    }
  }
  return false;
}

}  // namespace sca::collision
