#include "core/util/parallel.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

#include "core/util/error.h"

namespace illum {

bool Progress::should_stop() const {
  if (stop_.load(std::memory_order_relaxed)) return true;
  if (interrupt_flag_ != nullptr && interrupt_flag_->load(std::memory_order_relaxed) != 0) return true;
  return cancel_flag_ != nullptr && cancel_flag_->load(std::memory_order_relaxed) != 0;
}

void Progress::check_cancelled() const {
  if (should_stop()) throw Error(Status::cancelled, "cancelled by the caller");
}

void Progress::report(double stage_fraction) {
  if (!callback_) return;
  const double f = stage_begin_ + (stage_end_ - stage_begin_) * std::clamp(stage_fraction, 0.0, 1.0);
  if (!callback_(f)) stop_.store(true, std::memory_order_relaxed);
}

int resolve_thread_count(int requested) {
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

void parallel_for(std::size_t count, int threads, Progress& progress,
                  const std::function<void(std::size_t)>& task) {
  progress.check_cancelled();
  if (count == 0) return;
  const int workers = static_cast<int>(std::min<std::size_t>(resolve_thread_count(threads), count));

  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::atomic<bool> abort{false};
  std::exception_ptr failure;
  std::mutex mutex;
  std::condition_variable finished;
  int running = workers;

  auto work = [&] {
    while (!abort.load(std::memory_order_relaxed)) {
      if (progress.should_stop()) {
        abort = true;
        break;
      }
      const std::size_t i = next.fetch_add(1, std::memory_order_relaxed);
      if (i >= count) break;
      try {
        task(i);
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!failure) failure = std::current_exception();
        abort = true;
      }
      done.fetch_add(1, std::memory_order_relaxed);
    }
    std::lock_guard lock(mutex);
    if (--running == 0) finished.notify_all();
  };

  std::vector<std::thread> pool;
  pool.reserve(workers);
  for (int t = 0; t < workers; ++t) pool.emplace_back(work);
  {
    std::unique_lock lock(mutex);
    while (running > 0) {
      finished.wait_for(lock, std::chrono::milliseconds(10));
      if (running == 0) break;
      lock.unlock();
      progress.report(static_cast<double>(done.load()) / static_cast<double>(count));
      lock.lock();
    }
  }
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  progress.check_cancelled();
  progress.report(1.0);
}

std::vector<Tile> make_tiles(int width, int height, int size) {
  std::vector<Tile> tiles;
  for (int y = 0; y < height; y += size)
    for (int x = 0; x < width; x += size)
      tiles.push_back({x, y, std::min(x + size, width), std::min(y + size, height)});
  return tiles;
}

}  // namespace illum
