#pragma once
// All parallelism in the library goes through this file. Work is split into
// independent tasks (image tiles, triangle chunks, patches); each task writes
// only its own outputs and any reduction is done afterwards in task order, so
// results are bit-identical for any thread count.
#include <atomic>
#include <cstddef>
#include <functional>
#include <vector>

namespace illum {

// Progress reporting and cancellation for one long operation.
// The callback runs only on the thread that started the operation, roughly
// every 10 ms while parallel work is in flight; returning false cancels.
// `cancel_flag` may be set to non-zero from any thread at any time.
class Progress {
 public:
  using Callback = std::function<bool(double fraction)>;

  Progress() = default;
  Progress(Callback callback, const std::atomic<int>* cancel_flag)
      : callback_(std::move(callback)), cancel_flag_(cancel_flag) {}

  // A second flag that also cancels (a Session interrupting its own render
  // when an edit arrives). Set it before the operation starts.
  void set_interrupt_flag(const std::atomic<int>* flag) { interrupt_flag_ = flag; }

  // The share [begin, end] of the whole operation that the next stage covers.
  void set_stage(double begin, double end) { stage_begin_ = begin; stage_end_ = end; }
  double stage_begin() const { return stage_begin_; }
  double stage_end() const { return stage_end_; }

  // True once cancellation was requested by the flag or by the callback.
  bool should_stop() const;
  // Throws Error(Status::cancelled) when should_stop().
  void check_cancelled() const;
  // Reports `stage_fraction` in [0,1] of the current stage. Call it only from
  // the thread that owns the operation.
  void report(double stage_fraction);

 private:
  Callback callback_;
  const std::atomic<int>* cancel_flag_ = nullptr;
  const std::atomic<int>* interrupt_flag_ = nullptr;
  std::atomic<bool> stop_{false};
  double stage_begin_ = 0.0, stage_end_ = 1.0;
};

// Number of worker threads for a request: 0 means all hardware threads.
int resolve_thread_count(int requested);

// Runs task(i) once for every i in [0, count) on resolve_thread_count(threads)
// workers: the calling thread and threads of one persistent pool (started on
// first use, kept for the process). Indices are claimed in increasing order.
// The calling thread reports progress between its own tasks (the callback
// never runs elsewhere); once cancelled no new task starts, and
// Error(Status::cancelled) is thrown after the workers have finished.
// An exception thrown by a task stops the loop and is rethrown here.
void parallel_for(std::size_t count, int threads, Progress& progress,
                  const std::function<void(std::size_t)>& task);

// A rectangle of pixels [x0, x1) x [y0, y1).
struct Tile {
  int x0, y0, x1, y1;
};

// Tiles of `size` x `size` pixels covering a width x height image, row by row.
std::vector<Tile> make_tiles(int width, int height, int size = 32);

}  // namespace illum
