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
    // A coarse entry inside the warning zone was refined: the backend
    // computed the fine layer for its link pair, whose entries (those within
    // the query radius) stand for it. With none, the pair is farther than the
    // radius: the coarse distance, a lower bound, would condemn the posture
    // for nothing (measured on Baxter: the pedestal's coarse capsule of
    // 0.7 m radius put every hand posture beside it 33-95 mm "inside" it, and
    // every search failed). A coarse entry beyond the warning zone counts.
    if (e.layer == collision::Layer::Coarse && e.distance < options_.warning_zone) continue;
    out = e;
    found = true;
  }
  return found;
}

}  // namespace sca::loop
