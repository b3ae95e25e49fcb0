#include "headmotion/core/parallel.h"

#if defined(__linux__)
#include <sched.h>
#endif

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
#include <vector>

namespace headmotion {
namespace {

// The threads that jobs = 0 means on this thread: 0 outside any ParallelFor item, else the
// share of the innermost loop's threads that the running item may use.
thread_local int t_share = 0;

// Sets t_share for the duration of one item.
class ShareScope {
 public:
  explicit ShareScope(int share) : saved_(t_share) { t_share = share; }
  ~ShareScope() { t_share = saved_; }
  ShareScope(const ShareScope&) = delete;
  ShareScope& operator=(const ShareScope&) = delete;

 private:
  int saved_;
};

}  // namespace

int ResolveJobs(int jobs) {
  if (jobs > 0) return jobs;
  if (t_share > 0) return t_share;
  return UsableCores();
}

int UsableCores() {
#if defined(__linux__)
  // The cores this thread may run on (taskset, a container's cpuset), not all the machine's.
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0 && CPU_COUNT(&set) > 0) return CPU_COUNT(&set);
#endif
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

void ParallelFor(size_t count, int jobs, const std::function<void(size_t)>& work,
                 const std::function<void(size_t)>& done) {
  if (count == 0) return;
  const auto allowed = static_cast<size_t>(ResolveJobs(jobs));
  const size_t threads = std::min(count, allowed);
  const int share = static_cast<int>(std::max<size_t>(1, allowed / threads));
  if (threads == 1) {
    for (size_t i = 0; i < count; ++i) {
      {
        ShareScope scope(share);
        work(i);
      }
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
      ShareScope scope(share);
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
