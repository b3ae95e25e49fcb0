#include "headmotion/core/parallel.h"

#include <gtest/gtest.h>

#if defined(__linux__)
#include <sched.h>
#endif

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace headmotion {
namespace {

TEST(ParallelFor, RunsEveryItemOnceAndReportsEachOnTheCallingThread) {
  for (int jobs : {0, 1, 2, 7}) {
    std::vector<std::atomic<int>> runs(100);
    std::vector<int> done;
    const auto caller = std::this_thread::get_id();
    bool on_caller = true;
    ParallelFor(
        runs.size(), jobs, [&](size_t i) { ++runs[i]; },
        [&](size_t i) {
          on_caller = on_caller && std::this_thread::get_id() == caller;
          done.push_back(static_cast<int>(i));
        });
    for (const auto& r : runs) EXPECT_EQ(r.load(), 1);
    EXPECT_EQ(done.size(), runs.size());
    EXPECT_TRUE(on_caller);
  }
  ParallelFor(0, 2, [](size_t) { FAIL(); });
  EXPECT_EQ(ResolveJobs(3), 3);
  EXPECT_GE(ResolveJobs(0), 1);
}

TEST(ParallelFor, AnItemGetsItsShareOfTheLoopsThreads) {
  // One item of a loop of 6 threads may use all 6; items of a loop that keeps its 6 threads
  // busy get one each; of 3 busy threads, 2 each. An explicit count is kept.
  std::vector<int> inner(12, -1);
  ParallelFor(1, 6, [&](size_t) { inner[0] = ResolveJobs(0); });
  EXPECT_EQ(inner[0], 6);
  ParallelFor(inner.size(), 6, [&](size_t i) { inner[i] = ResolveJobs(0); });
  for (int share : inner) EXPECT_EQ(share, 1);
  ParallelFor(3, 6, [&](size_t i) { inner[i] = ResolveJobs(0); });
  for (size_t i = 0; i < 3; ++i) EXPECT_EQ(inner[i], 2);
  ParallelFor(2, 6, [&](size_t i) { inner[i] = ResolveJobs(5); });
  EXPECT_EQ(inner[0], 5);
  // Nested loops: the inner one's items share the outer item's threads; outside any loop
  // jobs = 0 is one per core again.
  ParallelFor(1, 4,
              [&](size_t) { ParallelFor(2, 0, [&](size_t i) { inner[i] = ResolveJobs(0); }); });
  EXPECT_EQ(inner[0], 2);
  EXPECT_EQ(inner[1], 2);
  EXPECT_EQ(ResolveJobs(0), UsableCores());
}

#if defined(__linux__)
TEST(ParallelFor, OnePerCoreMeansTheCoresTheThreadMayUse) {
  EXPECT_GE(UsableCores(), 1);
  EXPECT_LE(UsableCores(), std::max(1, static_cast<int>(std::thread::hardware_concurrency())));
  // Pinned to one core (as by taskset -c), the default is one thread.
  cpu_set_t saved;
  ASSERT_EQ(sched_getaffinity(0, sizeof(saved), &saved), 0);
  int first = 0;
  while (!CPU_ISSET(first, &saved)) ++first;
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(first, &one);
  ASSERT_EQ(sched_setaffinity(0, sizeof(one), &one), 0);
  const int pinned = ResolveJobs(0);
  ASSERT_EQ(sched_setaffinity(0, sizeof(saved), &saved), 0);
  EXPECT_EQ(pinned, 1);
}
#endif

}  // namespace
}  // namespace headmotion
