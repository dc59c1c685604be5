// BackendPostureCheck (see posture_check.hpp).
#include <sca/loop/posture_check.hpp>

namespace sca::loop {

BackendPostureCheck::BackendPostureCheck(const std::string& backend, const collision::CollisionModel& model,
                                         const collision::QueryOptions& options)
    : backend_(collision::makeBackend(backend, model)), options_(options) {
  report_.entries.reserve(collision::maxReportEntries(model));
}

bool BackendPostureCheck::closestPair(const control::KinematicData& data, const std::vector<char>& moved,
                                      collision::PairDistance& out) noexcept {
  backend_->update(data.X_WL);
  backend_->query(options_, report_);
  auto counts = [&moved](const collision::PairDistance& e) {
    const auto a = static_cast<size_t>(e.link_a), b = static_cast<size_t>(e.link_b);
    return (a < moved.size() && moved[a] != 0) || (b < moved.size() && moved[b] != 0);
  };
  bool found = false;
  for (const collision::PairDistance& e : report_.entries) {
    if (!counts(e) || (found && !(e.distance < out.distance))) continue;
    // A coarse entry counts unless the pair has fine entries (which are finer).
    bool refined = false;
    if (e.layer == collision::Layer::Coarse)
      for (const collision::PairDistance& f : report_.entries)
        if (f.layer == collision::Layer::Fine && f.link_a == e.link_a && f.link_b == e.link_b) {
          refined = true;
          break;
        }
    if (refined) continue;
    out = e;
    found = true;
  }
  return found;
}

}  // namespace sca::loop
