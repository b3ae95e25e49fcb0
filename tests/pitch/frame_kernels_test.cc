#include "pitch/frame_kernels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace headmotion::pitch::internal {
namespace {

// Every kernel gives the portable loops' numbers, bit for bit, on frames of speech-like
// levels and on lengths with and without a partial group of four at the end: the tracker's
// output must not depend on the processor's vector width.
TEST(FrameKernelsTest, EveryKernelGivesTheBaselineNumbersBitForBit) {
  std::mt19937 rng(17);
  std::normal_distribution<float> noise(0.01f, 0.2f);
  std::uniform_real_distribution<float> window(0.0f, 1.0f);
  for (const int n : {1, 3, 4, 7, 214, 427, 640, 641, 1763}) {
    std::vector<float> x(static_cast<size_t>(n)), w(static_cast<size_t>(n));
    for (int trial = 0; trial < 20; ++trial) {
      for (float& v : x) v = noise(rng);
      for (float& v : w) v = window(rng);
      const double mean = ChainedSum(Kernel::kBaseline, x.data(), n) / n;
      const int lo = n / 3, hi = n - n / 4;
      std::vector<float> want(static_cast<size_t>(n)), got(static_cast<size_t>(n));
      WindowFrame(Kernel::kBaseline, x.data(), w.data(), n, mean, want.data());
      for (Kernel kernel : SupportedKernels()) {
        SCOPED_TRACE(std::string(KernelName(kernel)) + " n=" + std::to_string(n));
        EXPECT_EQ(ChainedSum(kernel, x.data(), n), ChainedSum(Kernel::kBaseline, x.data(), n));
        EXPECT_EQ(WindowedPower(kernel, x.data(), w.data(), n, mean),
                  WindowedPower(Kernel::kBaseline, x.data(), w.data(), n, mean));
        EXPECT_EQ(WindowedPeak(kernel, x.data(), w.data(), lo, hi, mean),
                  WindowedPeak(Kernel::kBaseline, x.data(), w.data(), lo, hi, mean));
        WindowFrame(kernel, x.data(), w.data(), n, mean, got.data());
        ASSERT_EQ(got, want);
      }
    }
  }
}

// The loops compute what their names say.
TEST(FrameKernelsTest, SumsPowersPeaksAndWindowsAreTheirDefinitions) {
  const std::vector<float> x{1.0f, -2.0f, 3.0f, 0.5f, 4.0f};
  const std::vector<float> w{0.5f, 1.0f, 1.0f, 0.0f, 0.25f};
  for (Kernel kernel : SupportedKernels()) {
    SCOPED_TRACE(KernelName(kernel));
    EXPECT_EQ(ChainedSum(kernel, x.data(), 5), 6.5);
    // (x - 1)^2 weighted: 0 + 9 + 4 + 0 + 0.25 * 9.
    EXPECT_EQ(WindowedPower(kernel, x.data(), w.data(), 5, 1.0), 15.25);
    // |(x - 1) w| over [1, 5): 3, 2, 0, 0.75.
    EXPECT_EQ(WindowedPeak(kernel, x.data(), w.data(), 1, 5, 1.0), 3.0);
    EXPECT_EQ(WindowedPeak(kernel, x.data(), w.data(), 2, 2, 1.0), 0.0);
    std::vector<float> out(5);
    WindowFrame(kernel, x.data(), w.data(), 5, 1.0, out.data());
    EXPECT_EQ(out, (std::vector<float>{0.0f, -3.0f, 2.0f, -0.0f, 0.75f}));
  }
}

}  // namespace
}  // namespace headmotion::pitch::internal
