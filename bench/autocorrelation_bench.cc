// Cost of one frame's autocorrelation by each route the pitch tracker can take: the direct
// sum with every kernel this processor runs, and the FFT (kissfft), for the frame sizes of
// common rates and floors (window of 3 periods of the floor; lags up to one period plus the
// interpolation depth of 70). pitch/autocorrelation.cc's break-even ratios come from these.
//
//   build/release/bench/autocorrelation_bench [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "pitch/autocorrelation.h"

namespace {

using headmotion::pitch::internal::FrameAutocorrelator;
using headmotion::pitch::internal::Kernel;
using headmotion::pitch::internal::KernelName;
using headmotion::pitch::internal::Route;
using headmotion::pitch::internal::SupportedKernels;

struct FrameSize {
  const char* name;
  int n, lags;
};
// rate/floor: n = 3 fs / floor, lags = fs / floor + 2 + 70 + 1.
constexpr FrameSize kSizes[] = {{"8k/75", 320, 180},   {"16k/75", 640, 286},
                                {"20k/60", 1000, 406}, {"44.1k/75", 1764, 661},
                                {"48k/60", 2400, 873}, {"48k/30", 4800, 1673}};

void Run(benchmark::State& state, FrameSize size, Route route, Kernel kernel) {
  FrameAutocorrelator ac(size.n, size.lags, route, kernel);
  std::mt19937 rng(7);
  std::normal_distribution<float> noise;
  for (int i = 0; i < size.n; ++i) ac.frame()[i] = noise(rng);
  for (auto _ : state) {
    ac.frame()[0] += 1e-7f;
    benchmark::DoNotOptimize(ac.Compute());
  }
}

const bool kRegistered = [] {
  for (const FrameSize& size : kSizes) {
    benchmark::RegisterBenchmark((std::string("fft/") + size.name).c_str(), Run, size, Route::kFft,
                                 Kernel::kBaseline);
    for (Kernel kernel : SupportedKernels()) {
      benchmark::RegisterBenchmark(
          (std::string("direct-") + std::string(KernelName(kernel)) + "/" + size.name).c_str(), Run,
          size, Route::kDirect, kernel);
    }
  }
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
