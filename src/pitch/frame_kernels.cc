#include "pitch/frame_kernels.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace headmotion::pitch::internal {
namespace {

// The portable loops: the reference every kernel equals.
double ChainedSumBaseline(const float* x, int n) {
  return ChainedTerms(n, [x](int64_t i) { return static_cast<double>(x[i]); });
}

double WindowedPowerBaseline(const float* x, const float* w, int n, double mean) {
  return ChainedTerms(n, [x, w, mean](int64_t k) {
    const double v = x[k] - mean;
    return w[k] * v * v;
  });
}

double WindowedPeakBaseline(const float* x, const float* w, int lo, int hi, double mean) {
  // In four running maxima, so that the comparisons do not wait on each other.
  double lane[4] = {0.0, 0.0, 0.0, 0.0};
  int i = lo;
  for (; i + 4 <= hi; i += 4) {
    for (int j = 0; j < 4; ++j) lane[j] = std::max(lane[j], std::abs((x[i + j] - mean) * w[i + j]));
  }
  for (; i < hi; ++i) lane[0] = std::max(lane[0], std::abs((x[i] - mean) * w[i]));
  return std::max(std::max(lane[0], lane[1]), std::max(lane[2], lane[3]));
}

void WindowFrameBaseline(const float* x, const float* w, int n, double mean, float* out) {
  for (int i = 0; i < n; ++i) out[i] = static_cast<float>(x[i] - mean) * w[i];
}

#if defined(__x86_64__) && defined(__GNUC__)
#define HEADMOTION_X86_FRAME_KERNELS 1
// AVX2 without FMA, so that no product and sum are fused: the same operations as the
// baseline, four doubles at a time (one chain per lane).
using V4D = double __attribute__((vector_size(32)));
using V4F = float __attribute__((vector_size(16)));

__attribute__((target("avx2"))) inline V4D Load4(const float* x) {
  V4F f;
  std::memcpy(&f, x, sizeof f);
  return __builtin_convertvector(f, V4D);
}

__attribute__((target("avx2"))) double ChainedSumAvx2(const float* x, int n) {
  V4D acc = {0.0, 0.0, 0.0, 0.0};
  int i = 0;
  for (; i + 4 <= n; i += 4) acc += Load4(x + i);
  double part[4] = {acc[0], acc[1], acc[2], acc[3]};
  for (; i < n; ++i) part[0] += static_cast<double>(x[i]);
  return (part[0] + part[1]) + (part[2] + part[3]);
}

__attribute__((target("avx2"))) double WindowedPowerAvx2(const float* x, const float* w, int n,
                                                         double mean) {
  V4D acc = {0.0, 0.0, 0.0, 0.0};
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    const V4D v = Load4(x + i) - mean;
    acc += Load4(w + i) * v * v;
  }
  double part[4] = {acc[0], acc[1], acc[2], acc[3]};
  for (; i < n; ++i) {
    const double v = x[i] - mean;
    part[0] += w[i] * v * v;
  }
  return (part[0] + part[1]) + (part[2] + part[3]);
}

__attribute__((target("avx2"))) double WindowedPeakAvx2(const float* x, const float* w, int lo,
                                                        int hi, double mean) {
  V4D peak = {0.0, 0.0, 0.0, 0.0};
  int i = lo;
  for (; i + 4 <= hi; i += 4) {
    const V4D v = (Load4(x + i) - mean) * Load4(w + i);
    const V4D magnitude = v < 0.0 ? -v : v;
    peak = peak < magnitude ? magnitude : peak;
  }
  double most = std::max(std::max(peak[0], peak[1]), std::max(peak[2], peak[3]));
  for (; i < hi; ++i) most = std::max(most, std::abs((x[i] - mean) * w[i]));
  return most;
}

__attribute__((target("avx2"))) void WindowFrameAvx2(const float* x, const float* w, int n,
                                                     double mean, float* out) {
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    V4F wf;
    std::memcpy(&wf, w + i, sizeof wf);
    const V4F d = __builtin_convertvector(Load4(x + i) - mean, V4F) * wf;
    std::memcpy(out + i, &d, sizeof d);
  }
  for (; i < n; ++i) out[i] = static_cast<float>(x[i] - mean) * w[i];
}
#endif

bool UsesAvx2(Kernel kernel) {
#ifdef HEADMOTION_X86_FRAME_KERNELS
  return kernel == Kernel::kAvx2 || kernel == Kernel::kAvx512;
#else
  (void)kernel;
  return false;
#endif
}

}  // namespace

double ChainedSum(Kernel kernel, const float* x, int n) {
#ifdef HEADMOTION_X86_FRAME_KERNELS
  if (UsesAvx2(kernel)) return ChainedSumAvx2(x, n);
#endif
  (void)kernel;
  return ChainedSumBaseline(x, n);
}

double WindowedPower(Kernel kernel, const float* x, const float* w, int n, double mean) {
#ifdef HEADMOTION_X86_FRAME_KERNELS
  if (UsesAvx2(kernel)) return WindowedPowerAvx2(x, w, n, mean);
#endif
  (void)kernel;
  return WindowedPowerBaseline(x, w, n, mean);
}

double WindowedPeak(Kernel kernel, const float* x, const float* w, int lo, int hi, double mean) {
#ifdef HEADMOTION_X86_FRAME_KERNELS
  if (UsesAvx2(kernel)) return WindowedPeakAvx2(x, w, lo, hi, mean);
#endif
  (void)kernel;
  return WindowedPeakBaseline(x, w, lo, hi, mean);
}

void WindowFrame(Kernel kernel, const float* x, const float* w, int n, double mean, float* out) {
#ifdef HEADMOTION_X86_FRAME_KERNELS
  if (UsesAvx2(kernel)) return WindowFrameAvx2(x, w, n, mean, out);
#endif
  (void)kernel;
  WindowFrameBaseline(x, w, n, mean, out);
}

}  // namespace headmotion::pitch::internal
