#include "pitch/autocorrelation.h"

#include <kiss_fftr.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "headmotion/core/result.h"

namespace headmotion::pitch::internal {
namespace {

// W terms of the windowed sinc sum at a time, then the rest one by one.
template <typename VD, typename VF, int W>
__attribute__((always_inline)) inline double SincSum(const float* r, int count, double offset,
                                                     double s, double ca, double sa,
                                                     const double* cos_m, const double* sin_m) {
  VD iota, sign;
  for (int j = 0; j < W; ++j) {
    iota[j] = j;
    sign[j] = (j & 1) ? -s : s;
  }
  VD acc = {};
  int m = 0;
  for (; m + W <= count; m += W) {
    VF rf;
    __builtin_memcpy(&rf, r + m, sizeof(VF));
    VD c, sn;
    __builtin_memcpy(&c, cos_m + m, sizeof(VD));
    __builtin_memcpy(&sn, sin_m + m, sizeof(VD));
    const VD d = (offset - m) - iota;
    const VD window = 0.5 + 0.5 * (ca * c + sa * sn);
    acc += __builtin_convertvector(rf, VD) * (sign / d) * window;
  }
  double sum = 0.0;
  for (int j = 0; j < W; ++j) sum += acc[j];
  for (; m < count; ++m) {
    const double window = 0.5 + 0.5 * (ca * cos_m[m] + sa * sin_m[m]);
    sum += r[m] * (((m & 1) ? -s : s) / (offset - m)) * window;
  }
  return sum;
}

using V2D = double __attribute__((vector_size(16)));
using V2F = float __attribute__((vector_size(8)));
using V4D = double __attribute__((vector_size(32)));
using V4F = float __attribute__((vector_size(16)));
using V8D = double __attribute__((vector_size(64)));
using V8F = float __attribute__((vector_size(32)));

using V16F = float __attribute__((vector_size(64)));

double SincBaseline(const float* r, int count, double offset, double s, double ca, double sa,
                    const double* cos_m, const double* sin_m) {
  return SincSum<V2D, V2F, 2>(r, count, offset, s, ca, sa, cos_m, sin_m);
}

// Each unaligned load of x[i + tau ..] serves lags tau, tau + W, tau + 2W, .. (kGroups of
// them), paired with the aligned x[i ..], x[i - W ..], .. (zero before the frame), so that
// a pass over the frame yields kGroups * kLags lags for kGroups + kLags loads per step.
// Lags [first, lags) only; whichever block a lag falls in, its products go to the lane of
// their first sample's index modulo W and each lane adds them in order (the extra products
// the blocks read past the frame are zeros), so a lag's sum does not depend on `first`.
// With first > 0, r[0] as well, by the same lanes (Energy).
template <typename V, int W>
__attribute__((always_inline)) inline float Energy(const float* x, int n) {
  V acc = {};
  for (int i = 0; i < n; i += W) {
    V a;
    __builtin_memcpy(&a, x + i, sizeof(V));
    acc += a * a;
  }
  float sum = 0.0f;
  for (int j = 0; j < W; ++j) sum += acc[j];
  return sum;
}

template <typename V, int W, int kLags, int kGroups>
__attribute__((always_inline)) inline void DirectBlocks(const float* x, int n, int first, int lags,
                                                        float* r) {
  static_assert(W % kLags == 0, "the lag blocks tile the vector width");
  for (int base = first; base < lags; base += W * kGroups) {
    for (int half = 0; half < W; half += kLags) {
      const int l0 = base + half;
      if (l0 >= lags) break;
      V acc[kGroups][kLags] = {};
      const int end = n - l0;
      for (int i = 0; i < end; i += W) {
        V a[kGroups];
#pragma GCC unroll 4
        for (int g = 0; g < kGroups; ++g) __builtin_memcpy(&a[g], x + i - W * g, sizeof(V));
#pragma GCC unroll 8
        for (int k = 0; k < kLags; ++k) {
          V b;
          __builtin_memcpy(&b, x + i + l0 + k, sizeof(V));
#if !defined(__clang__)
          // Held in a register: otherwise GCC folds the load into each group's multiply-add
          // and loads it kGroups times. (Clang checks the constraint against the template's
          // own target, which lacks the vector registers, so it goes without.)
          if constexpr (kGroups > 1) asm("" : "+v"(b));
#endif
#pragma GCC unroll 4
          for (int g = 0; g < kGroups; ++g) acc[g][k] += a[g] * b;
        }
      }
      for (int g = 0; g < kGroups; ++g) {
        for (int k = 0; k < kLags; ++k) {
          const int lag = l0 + k + W * g;
          if (lag >= lags) continue;
          float sum = 0.0f;
          for (int j = 0; j < W; ++j) sum += acc[g][k][j];
          r[lag] = sum;
        }
      }
    }
  }
}

// Lags [first, lags) in blocks of kGroups * W, the rest in blocks of W lags (one group), so
// that a short range computes few lags it does not need; with `zero`, r[0] as well.
template <typename V, int W, int kLags, int kGroups>
__attribute__((always_inline)) inline void DirectBlocked(const float* x, int n, int first, int lags,
                                                         float* r, bool zero) {
  if (zero && first > 0) r[0] = Energy<V, W>(x, n);
  if constexpr (kGroups == 1) {
    DirectBlocks<V, W, kLags, 1>(x, n, first, lags, r);
  } else {
    const int split = first + (lags - first) / (W * kGroups) * (W * kGroups);
    DirectBlocks<V, W, kLags, kGroups>(x, n, first, split, r);
    DirectBlocks<V, W, kLags, 1>(x, n, split, lags, r);
  }
}

// The portable kernel: one group of eight lags, two SSE registers per vector on x86-64.
void DirectBaseline(const float* x, int n, int first, int lags, float* r, bool zero) {
  DirectBlocked<V8F, 8, 8, 1>(x, n, first, lags, r, zero);
}

#if defined(__x86_64__) && defined(__GNUC__)
#define HEADMOTION_X86_KERNELS 1
__attribute__((target("avx2,fma"))) double SincAvx2(const float* r, int count, double offset,
                                                    double s, double ca, double sa,
                                                    const double* cos_m, const double* sin_m) {
  return SincSum<V4D, V4F, 4>(r, count, offset, s, ca, sa, cos_m, sin_m);
}
__attribute__((target("avx512f,avx2,fma"))) double SincAvx512(const float* r, int count,
                                                              double offset, double s, double ca,
                                                              double sa, const double* cos_m,
                                                              const double* sin_m) {
  return SincSum<V8D, V8F, 8>(r, count, offset, s, ca, sa, cos_m, sin_m);
}
// 32 registers: 3 groups of 8 lags; 16 registers: 2 groups of 4.
__attribute__((target("avx512f,avx2,fma"))) void DirectAvx512(const float* x, int n, int first,
                                                              int lags, float* r, bool zero) {
  DirectBlocked<V16F, 16, 8, 3>(x, n, first, lags, r, zero);
}
__attribute__((target("avx2,fma"))) void DirectAvx2(const float* x, int n, int first, int lags,
                                                    float* r, bool zero) {
  DirectBlocked<V8F, 8, 4, 2>(x, n, first, lags, r, zero);
}
#endif

// Where the routes cost the same, as n * lags (multiply-adds of the direct sum) over
// N log2 N (the FFT's work), measured with bench/autocorrelation_bench on x86-64 against
// kissfft 1.3.1 (float): about 100 with AVX-512, 50 with AVX2 + FMA and 8 without. At 16 kHz
// and a 75 Hz floor the ratio is 18: the direct sum takes 0.21 (AVX-512) or 0.29 (AVX2) of
// the FFT's time; without AVX2 the FFT wins.
double BreakEvenRatio(Kernel kernel) {
  switch (kernel) {
    case Kernel::kAvx512:
      return 100.0;
    case Kernel::kAvx2:
      return 50.0;
    case Kernel::kBaseline:
      break;
  }
  return 8.0;
}

int FftSize(int n, int lags) {
  // Circular correlation of N points equals the linear one at lags below N - n + 1.
  int nfft = 2;
  while (nfft < n + lags) nfft *= 2;
  return nfft;
}

}  // namespace

std::string_view KernelName(Kernel kernel) {
  switch (kernel) {
    case Kernel::kAvx512:
      return "avx512";
    case Kernel::kAvx2:
      return "avx2";
    case Kernel::kBaseline:
      break;
  }
  return "baseline";
}

std::vector<Kernel> SupportedKernels() {
  std::vector<Kernel> kernels{Kernel::kBaseline};
#ifdef HEADMOTION_X86_KERNELS
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
    kernels.push_back(Kernel::kAvx2);
    if (__builtin_cpu_supports("avx512f")) kernels.push_back(Kernel::kAvx512);
  }
#endif
  return kernels;
}

Kernel BestKernel() {
  static const Kernel best = SupportedKernels().back();
  return best;
}

namespace {

void Direct(Kernel kernel, const float* x, int n, int first, int lags, float* r, bool zero) {
  switch (kernel) {
#ifdef HEADMOTION_X86_KERNELS
    case Kernel::kAvx512:
      return DirectAvx512(x, n, first, lags, r, zero);
    case Kernel::kAvx2:
      return DirectAvx2(x, n, first, lags, r, zero);
#endif
    default:
      return DirectBaseline(x, n, first, lags, r, zero);
  }
}

}  // namespace

void DirectAutocorrelation(Kernel kernel, const float* x, int n, int lags, float* r, int first) {
  HM_ASSERT(first >= 0 && first < lags);
  Direct(kernel, x, n, first, lags, r, true);
}

void DirectLags(Kernel kernel, const float* x, int n, int from, int to, float* r) {
  HM_ASSERT(from >= 1 && from <= to);
  if (from < to) Direct(kernel, x, n, from, to, r, false);
}

double WindowedSincSum(Kernel kernel, const float* r, int count, double offset, double s, double ca,
                       double sa, const double* cos_m, const double* sin_m) {
  switch (kernel) {
#ifdef HEADMOTION_X86_KERNELS
    case Kernel::kAvx512:
      return SincAvx512(r, count, offset, s, ca, sa, cos_m, sin_m);
    case Kernel::kAvx2:
      return SincAvx2(r, count, offset, s, ca, sa, cos_m, sin_m);
#endif
    default:
      return SincBaseline(r, count, offset, s, ca, sa, cos_m, sin_m);
  }
}

Route CheaperRoute(int n, int lags, Kernel kernel) {
  const double nfft = FftSize(n, lags);
  const double ratio = static_cast<double>(n) * lags / (nfft * std::log2(nfft));
  return ratio <= BreakEvenRatio(kernel) ? Route::kDirect : Route::kFft;
}

struct FrameAutocorrelator::Fft {
  struct Deleter {
    void operator()(kiss_fftr_state* s) const { kiss_fftr_free(s); }
  };
  explicit Fft(int size)
      : nfft(size),
        forward(kiss_fftr_alloc(size, 0, nullptr, nullptr)),
        inverse(kiss_fftr_alloc(size, 1, nullptr, nullptr)),
        time(static_cast<size_t>(size), 0.0f),
        spectrum(static_cast<size_t>(size / 2 + 1)) {
    HM_ASSERT(forward && inverse);
  }
  int nfft;
  std::unique_ptr<kiss_fftr_state, Deleter> forward, inverse;
  std::vector<float> time;
  std::vector<kiss_fft_cpx> spectrum;
};

FrameAutocorrelator::FrameAutocorrelator(int n, int lags, int first)
    : FrameAutocorrelator(n, lags, CheaperRoute(n, lags - first, BestKernel()), BestKernel(),
                          first) {}

FrameAutocorrelator::FrameAutocorrelator(int n, int lags, Route route, Kernel kernel, int first)
    : n_(n), lags_(lags), first_(first), route_(route), kernel_(kernel) {
  HM_ASSERT(n > 0 && lags > 0 && lags <= n && first >= 0 && first < lags);
  constexpr int kAlign = 16;  // Floats in 64 bytes.
  storage_.assign(static_cast<size_t>(n + 2 * kDirectPadding + kAlign), 0.0f);
  const auto address = reinterpret_cast<uintptr_t>(storage_.data() + kDirectPadding);
  const auto misalign = static_cast<size_t>((64 - address % 64) % 64 / sizeof(float));
  frame_ = storage_.data() + kDirectPadding + misalign;
  r_.assign(static_cast<size_t>(lags), 0.0f);
  if (route_ == Route::kFft) fft_ = std::make_unique<Fft>(FftSize(n, lags));
}

FrameAutocorrelator::~FrameAutocorrelator() = default;

void FrameAutocorrelator::More(int from, int to) {
  HM_ASSERT(first_ <= from && from <= to && to <= lags_);
  if (route_ == Route::kDirect) DirectLags(kernel_, frame_, n_, std::max(from, 1), to, r_.data());
}

const float* FrameAutocorrelator::Compute(int from, int to) {
  HM_ASSERT(first_ <= from && from <= to && to <= lags_);
  if (route_ == Route::kDirect) {
    // An empty range still gives r[0].
    DirectAutocorrelation(kernel_, frame_, n_, from < to ? to : 1, r_.data(), from < to ? from : 0);
    return r_.data();
  }
  Fft& f = *fft_;
  std::copy(frame_, frame_ + n_, f.time.begin());
  std::fill(f.time.begin() + n_, f.time.end(), 0.0f);
  kiss_fftr(f.forward.get(), f.time.data(), f.spectrum.data());
  for (kiss_fft_cpx& c : f.spectrum) {
    c.r = c.r * c.r + c.i * c.i;
    c.i = 0.0f;
  }
  kiss_fftri(f.inverse.get(), f.spectrum.data(), f.time.data());
  // kissfft's inverse is unnormalised: scale by 1 / N so both routes give the same r.
  const float scale = 1.0f / static_cast<float>(f.nfft);
  for (int lag = 0; lag < lags_; ++lag) r_[lag] = f.time[lag] * scale;
  return r_.data();
}

}  // namespace headmotion::pitch::internal
