#pragma once
// Runs many episodes on a thread pool (one EpisodeRunner per thread) and hands
// the results back in episode order, so the output never depends on the
// thread count. At most a small window of finished results waits in memory.
#include <sca/runner/episode.hpp>

#include <functional>
#include <vector>

namespace sca::runner {

/// Runs episodes[indices[k]] for k = 0.. and calls emit(k, result) on the
/// calling thread in increasing k. Rethrows the first worker exception.
/// Between episodes the workers check stopRequested(): once it is set no new
/// episode starts, the ones under way finish and are emitted, and the call
/// returns true (false when every episode ran). The emitted rows are always
/// the prefix k = 0..m-1, so an interrupted run loses no finished episode.
bool runEpisodesOrdered(const control::RobotDescription& robot, const RunConfig& config,
                        const std::vector<Episode>& episodes, const std::vector<long>& indices, int threads,
                        const std::function<void(long k, const EpisodeResult& result)>& emit);

/// Asks a running runEpisodesOrdered to stop (async-signal-safe: a lock-free
/// atomic store, callable from a SIGINT handler).
void requestStop() noexcept;
bool stopRequested() noexcept;
/// The signal that asked to stop (SIGINT for requestStop()), 0 when none did.
int stopSignal() noexcept;
void clearStopRequest() noexcept;

/// While alive, SIGINT and SIGTERM call requestStop() instead of killing the
/// process; a second one kills it as usual. The previous handlers are restored on exit.
class StopOnSigint {
 public:
  StopOnSigint();
  ~StopOnSigint();
  StopOnSigint(const StopOnSigint&) = delete;
  StopOnSigint& operator=(const StopOnSigint&) = delete;
};

/// A one-line progress bar on stderr; silent unless stderr is a terminal.
class ProgressBar {
 public:
  ProgressBar(long total, bool enabled);
  ~ProgressBar();
  void update(long done);
  void finish();

 private:
  long total_;
  bool enabled_;
  double start_, last_ = -1.0;
};

}  // namespace sca::runner
