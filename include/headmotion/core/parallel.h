// headmotion core: a small parallel map for independent work items (takes of a database,
// input files of a batch, blocks of pitch frames).
//
//   ParallelFor(files.size(), /*jobs=*/0,
//               [&](size_t i) { results[i] = Process(files[i]); },   // worker threads
//               [&](size_t i) { ShowProgress(i); });                 // calling thread
//
// Loops nest without oversubscribing the cores: inside an item, jobs = 0 means that item's
// share of the threads of the loop around it (all of them when that loop has one item, one
// when it keeps every thread busy), so a batch of one file gives the file's own analysis
// every core, and a batch of many files gives each file one.
#pragma once

#include <cstddef>
#include <functional>

namespace headmotion {

// Threads ParallelFor uses for `jobs`: jobs itself when > 0; else, inside an item of a
// ParallelFor, the item's share of that loop's threads (ResolveJobs(loop jobs) / threads
// running, at least 1); else UsableCores().
int ResolveJobs(int jobs);

// The cores the calling thread may run on: on Linux its CPU affinity (so that a process
// started with taskset or in a container limited to some cores uses those), elsewhere the
// machine's; at least 1.
int UsableCores();

// Runs work(i) exactly once for every i in [0, count) on up to ResolveJobs(jobs) threads and
// done(i) on the calling thread as each item completes (in completion order). Items are
// handed out in index order. `work` must not throw.
void ParallelFor(size_t count, int jobs, const std::function<void(size_t)>& work,
                 const std::function<void(size_t)>& done = {});

}  // namespace headmotion
