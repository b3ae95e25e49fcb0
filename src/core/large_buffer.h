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

// v.reserve(n) with the advice given before any element is written.
template <typename T>
void ReserveLarge(std::vector<T>& v, size_t n) {
  if (n <= v.capacity()) return;
  std::vector<T> fresh;
  fresh.reserve(n);
  AdviseHugePages(fresh.data(), fresh.capacity() * sizeof(T));
  for (T& item : v) fresh.push_back(std::move(item));
  v.swap(fresh);
}

// v.assign(n, value) into a buffer advised as ReserveLarge does.
template <typename T>
void AssignLarge(std::vector<T>& v, size_t n, const T& value) {
  v.clear();
  ReserveLarge(v, n);
  v.assign(n, value);
}

}  // namespace headmotion::internal
