// The per-frame level and windowing loops of the tracker (Boersma 1993, steps 1-2 and the
// windowing of step 4), vectorised for the processor it runs on like the autocorrelation
// (pitch/autocorrelation.h: the same Kernel, chosen at run time), each giving the same
// numbers, bit for bit, on every kernel: sums keep four chains of doubles (lane j adds the
// terms j, j + 4, j + 8, .. in order, the terms after the last whole group go to lane 0,
// and the lanes are added as (l0 + l1) + (l2 + l3)), products and differences are the same
// operations in the same order (no fused multiply-add), and maxima do not depend on order.
#pragma once

#include "pitch/autocorrelation.h"

namespace headmotion::pitch::internal {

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
