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

namespace {

// One parallel_for in flight: its tasks are claimed in increasing order by
// the calling thread and by up to `helpers_wanted` pool threads.
struct Job {
  std::size_t count = 0;
  const std::function<void(std::size_t)>* task = nullptr;
  Progress* progress = nullptr;
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::atomic<bool> abort{false};
  std::exception_ptr failure;  // the first task exception, under Pool::mutex_
  int helpers_wanted = 0;      // pool threads that may still join (under Pool::mutex_)
  int helpers_running = 0;     // pool threads working on it now (under Pool::mutex_)
};

// The process-wide pool: threads started once (grown on demand up to the
// largest thread count asked for, less the caller) and kept, so a re-shade
// does not pay for thread start-up. A thread joins any job with a free
// helper slot; a parallel_for started from inside a task therefore never
// waits for a thread that is busy with its parent (it runs its own tasks).
class Pool {
 public:
  static Pool& instance() {
    static Pool pool;
    return pool;
  }

  ~Pool() {
    {
      std::lock_guard lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_all();
    for (auto& t : threads_) t.join();
  }

  // Offers `job` to `helpers` pool threads (growing the pool if needed).
  void offer(Job& job, int helpers) {
    std::lock_guard lock(mutex_);
    while (static_cast<int>(threads_.size()) < helpers) threads_.emplace_back([this] { serve(); });
    job.helpers_wanted = helpers;
    jobs_.push_back(&job);
    wake_.notify_all();
  }

  // Withdraws the job's free helper slots, then waits for the helpers that joined.
  void finish(Job& job) {
    std::unique_lock lock(mutex_);
    job.helpers_wanted = 0;
    std::erase(jobs_, &job);
    finished_.wait(lock, [&] { return job.helpers_running == 0; });
  }

  void record_failure(Job& job) {
    std::lock_guard lock(mutex_);
    if (!job.failure) job.failure = std::current_exception();
  }

 private:
  void serve() {
    std::unique_lock lock(mutex_);
    for (;;) {
      wake_.wait(lock, [&] { return stopping_ || open_job() != nullptr; });
      if (stopping_) return;
      Job& job = *open_job();
      --job.helpers_wanted;
      ++job.helpers_running;
      lock.unlock();
      run_tasks(job);
      lock.lock();
      if (--job.helpers_running == 0) finished_.notify_all();
    }
  }

  Job* open_job() const {
    for (Job* j : jobs_)
      if (j->helpers_wanted > 0) return j;
    return nullptr;
  }

  std::mutex mutex_;
  std::condition_variable wake_, finished_;
  std::vector<Job*> jobs_;
  std::vector<std::thread> threads_;
  bool stopping_ = false;

 public:
  // Claims and runs tasks of `job` until none is left or the job stops.
  // `report` (the caller only) runs between tasks.
  static void run_tasks(Job& job, const std::function<void()>* report = nullptr) {
    while (!job.abort.load(std::memory_order_relaxed)) {
      if (job.progress->should_stop()) {
        job.abort = true;
        break;
      }
      const std::size_t i = job.next.fetch_add(1, std::memory_order_relaxed);
      if (i >= job.count) break;
      try {
        (*job.task)(i);
      } catch (...) {
        instance().record_failure(job);
        job.abort = true;
      }
      job.done.fetch_add(1, std::memory_order_relaxed);
      if (report) (*report)();
    }
  }
};

}  // namespace

void parallel_for(std::size_t count, int threads, Progress& progress,
                  const std::function<void(std::size_t)>& task) {
  progress.check_cancelled();
  if (count == 0) return;
  const int workers = static_cast<int>(std::min<std::size_t>(resolve_thread_count(threads), count));

  Job job;
  job.count = count;
  job.task = &task;
  job.progress = &progress;
  Pool& pool = Pool::instance();
  if (workers > 1) pool.offer(job, workers - 1);
  // The caller works too, and reports progress between its tasks (at most
  // every 10 ms): the callback stays on the thread that started the loop.
  using Clock = std::chrono::steady_clock;
  Clock::time_point last_report = Clock::now();
  const std::function<void()> report = [&] {
    const Clock::time_point now = Clock::now();
    if (now - last_report < std::chrono::milliseconds(10)) return;
    last_report = now;
    progress.report(static_cast<double>(job.done.load()) / static_cast<double>(count));
  };
  try {
    Pool::run_tasks(job, &report);
  } catch (...) {  // the progress callback threw: stop the helpers first
    job.abort = true;
    if (workers > 1) pool.finish(job);
    throw;
  }
  if (workers > 1) pool.finish(job);
  if (job.failure) std::rethrow_exception(job.failure);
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
