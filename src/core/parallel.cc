#include "headmotion/core/parallel.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
#include <vector>

namespace headmotion {

int ResolveJobs(int jobs) {
  if (jobs > 0) return jobs;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

void ParallelFor(size_t count, int jobs, const std::function<void(size_t)>& work,
                 const std::function<void(size_t)>& done) {
  if (count == 0) return;
  const size_t threads = std::min(count, static_cast<size_t>(ResolveJobs(jobs)));
  if (threads == 1) {
    for (size_t i = 0; i < count; ++i) {
      work(i);
      if (done) done(i);
    }
    return;
  }
  std::atomic<size_t> next{0};
  std::mutex mutex;
  std::condition_variable finished_cv;
  std::deque<size_t> finished;
  std::vector<std::thread> pool;
  pool.reserve(threads);
  for (size_t t = 0; t < threads; ++t) {
    pool.emplace_back([&] {
      for (size_t i = next++; i < count; i = next++) {
        work(i);
        std::lock_guard<std::mutex> lock(mutex);
        finished.push_back(i);
        finished_cv.notify_one();
      }
    });
  }
  for (size_t reported = 0; reported < count; ++reported) {
    size_t i = 0;
    {
      std::unique_lock<std::mutex> lock(mutex);
      finished_cv.wait(lock, [&] { return !finished.empty(); });
      i = finished.front();
      finished.pop_front();
    }
    if (done) done(i);
  }
  for (std::thread& t : pool) t.join();
}

}  // namespace headmotion
