#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "core/util/error.h"
#include "core/util/parallel.h"

namespace illum {
namespace {

TEST(ParallelFor, RunsEveryIndexExactlyOnce) {
  for (int threads : {1, 2, 5}) {
    std::vector<std::atomic<int>> hits(1000);
    Progress progress;
    parallel_for(hits.size(), threads, progress, [&](std::size_t i) { hits[i]++; });
    for (auto& h : hits) EXPECT_EQ(h.load(), 1);
  }
}

TEST(ParallelFor, CancelFlagStopsNewTasksAndThrowsCancelled) {
  std::atomic<int> flag{0};
  std::atomic<int> ran{0};
  Progress progress(nullptr, &flag);
  EXPECT_THROW(
      {
        try {
          parallel_for(100000, 2, progress, [&](std::size_t i) {
            if (i == 10) flag = 1;
            ran++;
          });
        } catch (const Error& e) {
          EXPECT_EQ(e.status(), Status::cancelled);
          throw;
        }
      },
      Error);
  EXPECT_LT(ran.load(), 1000);
}

TEST(ParallelFor, ProgressCallbackReturningFalseCancels) {
  int calls = 0;
  Progress progress([&](double) { return ++calls < 2; }, nullptr);
  EXPECT_THROW(parallel_for(1000, 2, progress,
                            [](std::size_t) { std::this_thread::sleep_for(std::chrono::milliseconds(5)); }),
               Error);
  EXPECT_GE(calls, 2);
}

TEST(ParallelFor, TaskExceptionIsRethrown) {
  Progress progress;
  EXPECT_THROW(parallel_for(10, 2, progress,
                            [](std::size_t i) {
                              if (i == 3) throw Error(Status::internal, "task 3");
                            }),
               Error);
}

TEST(ParallelFor, CallerWorksAndPoolThreadsAreKeptBetweenCalls) {
  std::mutex mutex;
  std::set<std::thread::id> ids;
  bool caller_worked = false;
  const std::thread::id caller = std::this_thread::get_id();
  for (int run = 0; run < 10; ++run) {
    Progress progress;
    parallel_for(32, 3, progress, [&](std::size_t) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      std::lock_guard lock(mutex);
      ids.insert(std::this_thread::get_id());
      caller_worked = caller_worked || std::this_thread::get_id() == caller;
    });
  }
  EXPECT_TRUE(caller_worked) << "the calling thread runs tasks too";
  // Threads started per call would give 1 + 10 * 2 distinct ids; the pool
  // is at most as large as the largest request of this process (5 above).
  EXPECT_LE(ids.size(), 5u);
}

TEST(ParallelFor, NestedAndConcurrentLoopsFinish) {
  std::atomic<int> sum{0};
  auto outer = [&] {
    Progress progress;
    parallel_for(8, 0, progress, [&](std::size_t) {
      Progress inner;
      parallel_for(16, 0, inner, [&](std::size_t) { sum++; });
    });
  };
  std::thread a(outer), b(outer);
  outer();
  a.join();
  b.join();
  EXPECT_EQ(sum.load(), 3 * 8 * 16);
}

TEST(MakeTiles, CoversTheImageWithoutOverlap) {
  const auto tiles = make_tiles(70, 33, 32);
  std::vector<int> cover(70 * 33, 0);
  for (const Tile& t : tiles)
    for (int y = t.y0; y < t.y1; ++y)
      for (int x = t.x0; x < t.x1; ++x) cover[y * 70 + x]++;
  for (int c : cover) EXPECT_EQ(c, 1);
}

}  // namespace
}  // namespace illum
