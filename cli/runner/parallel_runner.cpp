#include <sca/runner/parallel_runner.hpp>

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>

namespace sca::runner {

namespace {
// The stop flag of an interrupted batch. std::atomic rather than a bare
// volatile sig_atomic_t because worker threads read it; being lock-free makes
// the store in the signal handler async-signal-safe.
std::atomic<int> g_stop{0};
static_assert(std::atomic<int>::is_always_lock_free, "the SIGINT flag must be lock-free");

struct sigaction g_previous_sigint, g_previous_sigterm;

extern "C" void onStopSignal(int sig) {
  g_stop.store(sig, std::memory_order_relaxed);
  signal(sig, SIG_DFL);  // a second Ctrl-C (or SIGTERM) ends the process
}
}  // namespace

void requestStop() noexcept { g_stop.store(SIGINT, std::memory_order_relaxed); }
bool stopRequested() noexcept { return g_stop.load(std::memory_order_relaxed) != 0; }
int stopSignal() noexcept { return g_stop.load(std::memory_order_relaxed); }
void clearStopRequest() noexcept { g_stop.store(0, std::memory_order_relaxed); }

StopOnSigint::StopOnSigint() {
  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, &g_previous_sigint);
  sigaction(SIGTERM, &sa, &g_previous_sigterm);
}
StopOnSigint::~StopOnSigint() {
  sigaction(SIGINT, &g_previous_sigint, nullptr);
  sigaction(SIGTERM, &g_previous_sigterm, nullptr);
}

bool runEpisodesOrdered(const control::RobotDescription& robot, const RunConfig& config,
                        const std::vector<Episode>& episodes, const std::vector<long>& indices, int threads,
                        const std::function<void(long, const EpisodeResult&)>& emit) {
  const long total = static_cast<long>(indices.size());
  threads = std::max(1, std::min<int>(threads, static_cast<int>(std::max<long>(1, total))));
  const long window = 4L * threads;  // finished-but-unwritten results kept at most

  std::mutex m;
  std::condition_variable cv;
  std::vector<std::optional<EpisodeResult>> slots(static_cast<std::size_t>(window));
  long next = 0, written = 0;
  std::exception_ptr error;

  auto worker = [&]() {
    try {
      EpisodeRunner runner(robot, config);
      for (;;) {
        long k;
        {
          std::unique_lock<std::mutex> lock(m);
          // Timed wait: a signal handler cannot notify the condition variable.
          while (!cv.wait_for(lock, std::chrono::milliseconds(50),
                              [&] { return error || next >= total || next < written + window || stopRequested(); })) {
          }
          if (error || next >= total || stopRequested()) return;
          k = next++;
        }
        EpisodeResult r = runner.run(episodes[static_cast<std::size_t>(indices[static_cast<std::size_t>(k)])]);
        {
          std::lock_guard<std::mutex> lock(m);
          slots[static_cast<std::size_t>(k % window)] = std::move(r);
        }
        cv.notify_all();
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(m);
      if (!error) error = std::current_exception();
      cv.notify_all();
    }
  };

  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(threads));
  for (int i = 0; i < threads; ++i) pool.emplace_back(worker);
  bool stopped = false;
  try {
    while (written < total) {
      EpisodeResult r;
      {
        std::unique_lock<std::mutex> lock(m);
        auto& slot = slots[static_cast<std::size_t>(written % window)];
        // After a stop request only the episodes already started (k < next) are awaited.
        while (!cv.wait_for(lock, std::chrono::milliseconds(50), [&] {
          return error || slot.has_value() || (stopRequested() && written >= next);
        })) {
        }
        if (error) break;
        if (!slot.has_value()) {
          stopped = true;
          break;
        }
        r = std::move(*slot);
        slot.reset();
      }
      emit(written, r);  // outside the lock: writing may be slow
      {
        std::lock_guard<std::mutex> lock(m);
        ++written;
      }
      cv.notify_all();
    }
  } catch (...) {
    std::lock_guard<std::mutex> lock(m);
    if (!error) error = std::current_exception();
    cv.notify_all();
  }
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return stopped;
}

namespace {
double nowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

ProgressBar::ProgressBar(long total, bool enabled)
    : total_(total), enabled_(enabled && isatty(STDERR_FILENO) == 1), start_(nowSeconds()) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::update(long done) {
  if (!enabled_) return;
  const double now = nowSeconds();
  if (done < total_ && now - last_ < 0.1) return;
  last_ = now;
  constexpr int kWidth = 30;
  const double frac = total_ > 0 ? static_cast<double>(done) / static_cast<double>(total_) : 1.0;
  const int fill = static_cast<int>(frac * kWidth);
  char bar[kWidth + 1];
  for (int i = 0; i < kWidth; ++i) bar[i] = i < fill ? '#' : '.';
  bar[kWidth] = '\0';
  const double elapsed = now - start_;
  const double eta = done > 0 ? elapsed * static_cast<double>(total_ - done) / static_cast<double>(done) : 0.0;
  std::fprintf(stderr, "\r[%s] %ld/%ld episodes  %.1f s  eta %.1f s ", bar, done, total_, elapsed, eta);
  std::fflush(stderr);
}

void ProgressBar::finish() {
  if (!enabled_) return;
  std::fprintf(stderr, "\n");
  enabled_ = false;
}

}  // namespace sca::runner
