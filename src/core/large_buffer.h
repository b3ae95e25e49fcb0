// Large buffers filled once (decoded samples, the pitch path's lattice): on Linux the kernel
// is asked to back them with transparent huge pages, so that first touching them costs one
// page fault per 2 MiB instead of one per 4 KiB (a tenth of the pitch tracker's time on an
// 8-minute recording went to page faults). Elsewhere, and for small buffers, nothing changes.
#pragma once

#include <cstddef>
#include <vector>

namespace headmotion::internal {

// Advises huge pages for the whole 2 MiB pages inside [data, data + bytes).
void AdviseHugePages(void* data, size_t bytes);

// Maps the pages of [data, data + bytes) now, in one call, instead of one page fault at each
// first touch (on a virtual machine a fault can cost microseconds). Only for memory that is
// about to be written whole; advice too, so nothing changes where the kernel lacks it.
void PrefaultPages(void* data, size_t bytes);

// Whether ReserveLarge also maps the reserved memory at once (PrefaultPages): for a buffer
// whose reserved size is what it will hold, not an upper bound.
enum class Prefault { kNo, kYes };

// v.reserve(n) with the advice given before any element is written.
template <typename T>
void ReserveLarge(std::vector<T>& v, size_t n, Prefault prefault = Prefault::kNo) {
  if (n <= v.capacity()) return;
  std::vector<T> fresh;
  fresh.reserve(n);
  AdviseHugePages(fresh.data(), fresh.capacity() * sizeof(T));
  if (prefault == Prefault::kYes) PrefaultPages(fresh.data(), fresh.capacity() * sizeof(T));
  for (T& item : v) fresh.push_back(std::move(item));
  v.swap(fresh);
}

// v.assign(n, value) into a buffer advised and mapped as ReserveLarge with Prefault::kYes.
template <typename T>
void AssignLarge(std::vector<T>& v, size_t n, const T& value) {
  v.clear();
  ReserveLarge(v, n, Prefault::kYes);
  v.assign(n, value);
}

}  // namespace headmotion::internal
