#include "pitch/autocorrelation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace headmotion::pitch::internal {
namespace {

// r[tau] = sum x[i] x[i + tau] in double, term by term.
std::vector<double> Reference(const std::vector<float>& x, int lags) {
  std::vector<double> r(static_cast<size_t>(lags), 0.0);
  for (int tau = 0; tau < lags; ++tau) {
    for (size_t i = 0; i + static_cast<size_t>(tau) < x.size(); ++i) {
      r[static_cast<size_t>(tau)] += static_cast<double>(x[i]) * x[i + static_cast<size_t>(tau)];
    }
  }
  return r;
}

struct Size {
  int n, lags;
};

// Every route and kernel gives the term-by-term sum, for the frame sizes of real rates and for
// sizes that are not multiples of the vector width or of the block of lags.
TEST(AutocorrelationTest, EveryRouteAndKernelGivesTheDirectSum) {
  const Size sizes[] = {{1, 1},     {5, 3},     {37, 37},    {100, 9},
                        {320, 180}, {640, 286}, {1000, 406}, {1001, 1001}};
  std::mt19937 rng(11);
  std::normal_distribution<float> noise;
  for (const Size size : sizes) {
    std::vector<float> x(static_cast<size_t>(size.n));
    for (float& v : x) v = noise(rng);
    const std::vector<double> want = Reference(x, size.lags);
    std::vector<std::pair<Route, Kernel>> ways{{Route::kFft, Kernel::kBaseline}};
    for (Kernel k : SupportedKernels()) ways.emplace_back(Route::kDirect, k);
    for (const auto& [route, kernel] : ways) {
      const std::string name = (route == Route::kFft ? "fft" : std::string(KernelName(kernel))) +
                               " n=" + std::to_string(size.n) +
                               " lags=" + std::to_string(size.lags);
      FrameAutocorrelator ac(size.n, size.lags, route, kernel);
      ASSERT_EQ(ac.route(), route);
      // Twice: the second frame must not see anything left from the first.
      for (int pass = 0; pass < 2; ++pass) {
        std::copy(x.begin(), x.end(), ac.frame());
        const float* r = ac.Compute();
        for (int tau = 0; tau < size.lags; ++tau) {
          ASSERT_NEAR(r[tau], want[static_cast<size_t>(tau)], 2e-5 * want[0] + 1e-6)
              << name << " tau=" << tau << " pass " << pass;
        }
      }
    }
  }
}

TEST(AutocorrelationTest, KnownSignalsGiveTheirAutocorrelation) {
  // A unit impulse correlates only with itself; a constant gives the overlap length.
  for (Kernel kernel : SupportedKernels()) {
    FrameAutocorrelator ac(64, 20, Route::kDirect, kernel);
    std::fill(ac.frame(), ac.frame() + 64, 0.0f);
    ac.frame()[10] = 2.0f;
    const float* r = ac.Compute();
    EXPECT_FLOAT_EQ(r[0], 4.0f) << KernelName(kernel);
    for (int tau = 1; tau < 20; ++tau) EXPECT_EQ(r[tau], 0.0f) << KernelName(kernel);
    std::fill(ac.frame(), ac.frame() + 64, 1.0f);
    r = ac.Compute();
    for (int tau = 0; tau < 20; ++tau) EXPECT_FLOAT_EQ(r[tau], 64.0f - tau) << KernelName(kernel);
  }
}

TEST(AutocorrelationTest, TheCheaperRouteIsChosenBySize) {
  // Short windows need few lags: the direct sum wins wherever AVX2 runs; very long windows
  // (a 30 Hz floor at 96 kHz) go through the FFT whatever the processor.
  EXPECT_EQ(CheaperRoute(640, 286, Kernel::kAvx512), Route::kDirect);
  EXPECT_EQ(CheaperRoute(640, 286, Kernel::kAvx2), Route::kDirect);
  EXPECT_EQ(CheaperRoute(640, 286, Kernel::kBaseline), Route::kFft);
  EXPECT_EQ(CheaperRoute(9600, 3273, Kernel::kAvx512), Route::kFft);
  EXPECT_EQ(CheaperRoute(9600, 3273, Kernel::kAvx2), Route::kFft);
  EXPECT_EQ(CheaperRoute(4800, 1673, Kernel::kAvx2), Route::kFft);
  EXPECT_EQ(SupportedKernels().front(), Kernel::kBaseline);
  EXPECT_EQ(BestKernel(), SupportedKernels().back());
}

// Leaving out the short lags changes none of the others, bit for bit, on every kernel.
TEST(AutocorrelationTest, LagsFromAFirstOneAreTheSameNumbers) {
  std::mt19937 rng(5);
  std::normal_distribution<float> noise;
  for (const Size size : {Size{640, 286}, Size{100, 60}, Size{37, 37}}) {
    constexpr int kPad = kDirectPadding;
    std::vector<float> padded(static_cast<size_t>(size.n + 2 * kPad), 0.0f);
    for (int i = 0; i < size.n; ++i) padded[static_cast<size_t>(kPad + i)] = noise(rng);
    const float* x = padded.data() + kPad;
    for (Kernel kernel : SupportedKernels()) {
      std::vector<float> all(static_cast<size_t>(size.lags));
      DirectAutocorrelation(kernel, x, size.n, size.lags, all.data());
      for (int first : {1, 7, 8, 13, 25, size.lags - 1}) {
        if (first >= size.lags) continue;
        std::vector<float> part(static_cast<size_t>(size.lags), -1.0f);
        DirectAutocorrelation(kernel, x, size.n, size.lags, part.data(), first);
        EXPECT_EQ(part[0], all[0]) << KernelName(kernel) << " first " << first;
        for (int lag = 1; lag < first; ++lag) ASSERT_EQ(part[static_cast<size_t>(lag)], -1.0f);
        for (int lag = first; lag < size.lags; ++lag) {
          ASSERT_EQ(part[static_cast<size_t>(lag)], all[static_cast<size_t>(lag)])
              << KernelName(kernel) << " n " << size.n << " first " << first << " lag " << lag;
        }
      }
    }
  }
}

// Any range of lags, computed alone (DirectLags) or added to a frame's range afterwards
// (FrameAutocorrelator::More), gives the same numbers as all the lags at once, bit for bit,
// on every kernel: the tracker computes the lags around each peak only as it needs them.
TEST(AutocorrelationTest, AnyRangeOfLagsGivesTheSameNumbers) {
  std::mt19937 rng(9);
  std::normal_distribution<float> noise;
  std::uniform_int_distribution<int> pick(1, 285);
  constexpr int kN = 640, kLags = 286, kPad = kDirectPadding;
  std::vector<float> padded(static_cast<size_t>(kN + 2 * kPad), 0.0f);
  for (int i = 0; i < kN; ++i) padded[static_cast<size_t>(kPad + i)] = noise(rng);
  const float* x = padded.data() + kPad;
  for (Kernel kernel : SupportedKernels()) {
    std::vector<float> all(static_cast<size_t>(kLags));
    DirectAutocorrelation(kernel, x, kN, kLags, all.data());
    for (int trial = 0; trial < 300; ++trial) {
      int from = pick(rng), to = pick(rng) + 1;
      if (from > to) std::swap(from, to);
      std::vector<float> part(static_cast<size_t>(kLags), -1.0f);
      DirectLags(kernel, x, kN, from, to, part.data());
      for (int lag = 0; lag < kLags; ++lag) {
        const bool inside = lag >= from && lag < to;
        ASSERT_EQ(part[static_cast<size_t>(lag)], inside ? all[static_cast<size_t>(lag)] : -1.0f)
            << KernelName(kernel) << " lags [" << from << ", " << to << ") lag " << lag;
      }
    }
    // A frame's core range first, then the lags below and above it.
    FrameAutocorrelator ac(kN, kLags, Route::kDirect, kernel, 25);
    std::copy(x, x + kN, ac.frame());
    const float* r = ac.Compute(88, 224);
    ac.More(25, 88);
    ac.More(224, kLags);
    EXPECT_EQ(r[0], all[0]) << KernelName(kernel);
    for (int lag = 25; lag < kLags; ++lag) {
      ASSERT_EQ(r[lag], all[static_cast<size_t>(lag)]) << KernelName(kernel) << " lag " << lag;
    }
  }
}

}  // namespace
}  // namespace headmotion::pitch::internal
