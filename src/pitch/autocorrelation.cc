#include "pitch/autocorrelation.h"

#include <kiss_fftr.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "headmotion/core/result.h"

namespace headmotion::pitch::internal {
namespace {

// Eight lags at a time, each accumulated in one vector of W floats, so that every load of the
// frame feeds eight multiply-adds. Terms past the frame's end multiply zero padding.
template <typename V, int W>
__attribute__((always_inline)) inline void DirectSum(const float* x, int n, int lags, float* r) {
  constexpr int kLagBlock = 8;
  for (int l0 = 0; l0 < lags; l0 += kLagBlock) {
    V acc[kLagBlock] = {};
    const int end = n - l0;  // x[i] x[i + tau] vanishes for i >= n - tau.
    for (int i = 0; i < end; i += W) {
      V a;
      __builtin_memcpy(&a, x + i, sizeof(V));
#pragma GCC unroll 8
      for (int k = 0; k < kLagBlock; ++k) {
        V b;
        __builtin_memcpy(&b, x + i + l0 + k, sizeof(V));
        acc[k] += a * b;
      }
    }
    const int count = std::min(kLagBlock, lags - l0);
    for (int k = 0; k < count; ++k) {
      float sum = 0.0f;
      for (int j = 0; j < W; ++j) sum += acc[k][j];
      r[l0 + k] = sum;
    }
  }
}

using V8 = float __attribute__((vector_size(32)));
using V16 = float __attribute__((vector_size(64)));

void DirectBaseline(const float* x, int n, int lags, float* r) { DirectSum<V8, 8>(x, n, lags, r); }

#if defined(__x86_64__) && defined(__GNUC__)
#define HEADMOTION_X86_KERNELS 1
__attribute__((target("avx2,fma"))) void DirectAvx2(const float* x, int n, int lags, float* r) {
  DirectSum<V8, 8>(x, n, lags, r);
}
__attribute__((target("avx512f,avx2,fma"))) void DirectAvx512(const float* x, int n, int lags,
                                                              float* r) {
  DirectSum<V16, 16>(x, n, lags, r);
}
#endif

// Where the routes cost the same, as n * lags (multiply-adds of the direct sum) over
// N log2 N (the FFT's work), measured with bench/autocorrelation_bench on x86-64 against
// kissfft 1.3.1 (float): about 43 with AVX-512, 30 with AVX2 + FMA and below 6 without. At 16 kHz
// and a 75 Hz floor the ratio is 18: the direct sum takes 3.7 us (AVX-512) or 4.8 us (AVX2)
// against the FFT's 8.8 us; below AVX2 the FFT wins.
double BreakEvenRatio(Kernel kernel) {
  switch (kernel) {
    case Kernel::kAvx512:
      return 40.0;
    case Kernel::kAvx2:
      return 28.0;
    case Kernel::kBaseline:
      break;
  }
  return 5.0;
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

void DirectAutocorrelation(Kernel kernel, const float* x, int n, int lags, float* r) {
  switch (kernel) {
#ifdef HEADMOTION_X86_KERNELS
    case Kernel::kAvx512:
      return DirectAvx512(x, n, lags, r);
    case Kernel::kAvx2:
      return DirectAvx2(x, n, lags, r);
#endif
    default:
      return DirectBaseline(x, n, lags, r);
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

FrameAutocorrelator::FrameAutocorrelator(int n, int lags)
    : FrameAutocorrelator(n, lags, CheaperRoute(n, lags, BestKernel()), BestKernel()) {}

FrameAutocorrelator::FrameAutocorrelator(int n, int lags, Route route, Kernel kernel)
    : n_(n), lags_(lags), route_(route), kernel_(kernel) {
  HM_ASSERT(n > 0 && lags > 0 && lags <= n);
  frame_.assign(static_cast<size_t>(n + kDirectPadding), 0.0f);
  r_.assign(static_cast<size_t>(lags), 0.0f);
  if (route_ == Route::kFft) fft_ = std::make_unique<Fft>(FftSize(n, lags));
}

FrameAutocorrelator::~FrameAutocorrelator() = default;

const float* FrameAutocorrelator::Compute() {
  if (route_ == Route::kDirect) {
    DirectAutocorrelation(kernel_, frame_.data(), n_, lags_, r_.data());
    return r_.data();
  }
  Fft& f = *fft_;
  std::copy(frame_.begin(), frame_.begin() + n_, f.time.begin());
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
