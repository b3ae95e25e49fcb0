// headmotion core: a small parallel map for independent work items (takes of a database,
// input files of a batch).
//
//   ParallelFor(files.size(), /*jobs=*/0,
//               [&](size_t i) { results[i] = Process(files[i]); },   // worker threads
//               [&](size_t i) { ShowProgress(i); });                 // calling thread
#pragma once

#include <cstddef>
#include <functional>

namespace headmotion {

// Threads ParallelFor uses for `jobs`: jobs itself when > 0, else one per core (at least 1).
int ResolveJobs(int jobs);

// Runs work(i) exactly once for every i in [0, count) on up to ResolveJobs(jobs) threads and
// done(i) on the calling thread as each item completes (in completion order). Items are
// handed out in index order. `work` must not throw.
void ParallelFor(size_t count, int jobs, const std::function<void(size_t)>& work,
                 const std::function<void(size_t)>& done = {});

}  // namespace headmotion
