#include "headmotion/core/parallel.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace headmotion
