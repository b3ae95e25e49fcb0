// The per-frame level and windowing loops of the tracker (Boersma 1993, steps 1-2 and the
// windowing of step 4), vectorised for the processor it runs on like the autocorrelation
// (pitch/autocorrelation.h: the same Kernel, chosen at run time), each giving the same
// numbers, bit for bit, on every kernel: sums keep four chains of doubles (lane j adds the
// terms j, j + 4, j + 8, .. in order, the terms after the last whole group go to lane 0,
// and the lanes are added as (l0 + l1) + (l2 + l3)), products and differences are the same
// operations in the same order (no fused multiply-add), and maxima do not depend on order.
#pragma once

#include <cstdint>

#include "pitch/autocorrelation.h"

namespace headmotion::pitch::internal {

// The sum of term(i) over i in [0, n) in the four chains (i mod 4, the tail in the first),
// so that the additions do not wait on each other: the portable form of every sum here.
template <typename Term>
double ChainedTerms(int64_t n, Term&& term) {
  double part[4] = {0.0, 0.0, 0.0, 0.0};
  int64_t i = 0;
  for (; i + 4 <= n; i += 4) {
    for (int j = 0; j < 4; ++j) part[j] += term(i + j);
  }
  for (; i < n; ++i) part[0] += term(i);
  return (part[0] + part[1]) + (part[2] + part[3]);
}

// The sum of x[0, n) as doubles, in the four chains.
double ChainedSum(Kernel kernel, const float* x, int n);

// The sum of w[k] * v * v with v = x[k] - mean (in double), over k in [0, n), in the four
// chains.
double WindowedPower(Kernel kernel, const float* x, const float* w, int n, double mean);

// The largest |(x[k] - mean) * w[k]| over k in [lo, hi) (0 when the range is empty).
double WindowedPeak(Kernel kernel, const float* x, const float* w, int lo, int hi, double mean);

// out[k] = float(x[k] - mean) * w[k] for k in [0, n).
void WindowFrame(Kernel kernel, const float* x, const float* w, int n, double mean, float* out);

}  // namespace headmotion::pitch::internal
