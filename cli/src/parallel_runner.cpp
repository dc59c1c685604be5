#include <sca/runner/parallel_runner.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>

namespace sca::runner {

void runEpisodesOrdered(const control::RobotDescription& robot, const RunConfig& config,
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
          cv.wait(lock, [&] { return error || next >= total || next < written + window; });
          if (error || next >= total) return;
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
  try {
    while (written < total) {
      EpisodeResult r;
      {
        std::unique_lock<std::mutex> lock(m);
        auto& slot = slots[static_cast<std::size_t>(written % window)];
        cv.wait(lock, [&] { return error || slot.has_value(); });
        if (error) break;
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
