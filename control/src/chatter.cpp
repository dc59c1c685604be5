// Chatter count of a commanded joint-velocity sequence (chatter.hpp).
#include <sca/control/chatter.hpp>

#include <algorithm>
#include <cmath>

namespace sca::control {

ChatterStats countChatter(const std::vector<VecX>& qdot, double dt, double min_acceleration, int min_run) {
  ChatterStats out;
  const auto n = static_cast<long>(qdot.size());
  if (n < 2 || !(dt > 0.0)) return out;
  const Eigen::Index nq = qdot.front().size();
  std::vector<char> chatter(static_cast<size_t>(n), 0);
  for (Eigen::Index i = 0; i < nq; ++i) {
    int run = 0;          // length of the current alternating run ending at step k
    double a_prev = 0.0;  // acceleration of step k - 1
    bool joint_chatters = false;
    // A run ending at k - 1 that is long enough marks its steps.
    auto close = [&](long k_end) {
      if (run < min_run) return;
      for (long j = k_end - run + 1; j <= k_end; ++j) chatter[static_cast<size_t>(j)] = 1;
      out.joint_steps += run;
      out.longest_run = std::max(out.longest_run, run);
      joint_chatters = true;
    };
    for (long k = 1; k < n; ++k) {
      const double a = (qdot[static_cast<size_t>(k)][i] - qdot[static_cast<size_t>(k - 1)][i]) / dt;
      if (!(std::abs(a) > min_acceleration)) {
        close(k - 1);
        run = 0;
      } else if (run > 0 && (a > 0.0) != (a_prev > 0.0)) {
        ++run;
      } else {
        close(k - 1);
        run = 1;
      }
      a_prev = a;
    }
    close(n - 1);
    if (joint_chatters) ++out.joints;
  }
  out.steps = static_cast<long>(std::count(chatter.begin(), chatter.end(), 1));
  return out;
}

}  // namespace sca::control
