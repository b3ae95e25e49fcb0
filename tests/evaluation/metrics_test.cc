#include "headmotion/evaluation/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "headmotion/core/random.h"
#include "headmotion/evaluation/baselines.h"

namespace headmotion::evaluation {
namespace {

TEST(Hellinger, IdenticalHistogramsAreZero) {
  EXPECT_NEAR(HellingerDistance({1, 2, 3, 4}, {1, 2, 3, 4}), 0.0, 1e-12);
  // Normalised first: a scaled copy is the same distribution.
  EXPECT_NEAR(HellingerDistance({1, 2, 3, 4}, {10, 20, 30, 40}), 0.0, 1e-7);
}

TEST(Hellinger, DisjointHistogramsAreOne) {
  EXPECT_NEAR(HellingerDistance({1, 1, 0, 0}, {0, 0, 2, 5}), 1.0, 1e-12);
}

TEST(Hellinger, KnownValueBetween) {
  // p = (1/2, 1/2), q = (1, 0): BC = sqrt(1/2) -> H = sqrt(1 - 0.7071).
  EXPECT_NEAR(HellingerDistance({1, 1}, {1, 0}), std::sqrt(1.0 - std::sqrt(0.5)), 1e-12);
}

TEST(Hellinger, UndefinedInputsAreNaN) {
  EXPECT_TRUE(std::isnan(HellingerDistance({}, {})));
  EXPECT_TRUE(std::isnan(HellingerDistance({0, 0}, {1, 1})));
  EXPECT_TRUE(std::isnan(HellingerDistance({1}, {1, 1})));
}

TEST(Hellinger, SamplesFromOneDistributionAreClose) {
  std::mt19937 rng(1);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> a, b, c;
  for (int i = 0; i < 20000; ++i) {
    a.push_back(normal(rng));
    b.push_back(normal(rng));
    c.push_back(4.0 * normal(rng));
  }
  const double same = SampleHellinger(a, b, {});
  const double wider = SampleHellinger(a, c, {});
  EXPECT_LT(same, 0.05);
  EXPECT_GT(wider, 0.4);
  // Still against motion: all mass in the centre bin.
  EXPECT_GT(SampleHellinger(a, std::vector<double>(100, 0.0), {}), 0.8);
  EXPECT_EQ(SampleHellinger(std::vector<double>(5, 0.0), std::vector<double>(5, 0.0), {}), 0.0);
}

TEST(Percentile, Interpolates) {
  EXPECT_DOUBLE_EQ(Percentile({3, 1, 2, 4, 5}, 50.0), 3.0);
  EXPECT_DOUBLE_EQ(Percentile({0, 10}, 95.0), 9.5);
  EXPECT_TRUE(std::isnan(Percentile({}, 50.0)));
}

TEST(Cca, LinearlyRelatedSignalsCorrelateFully) {
  std::mt19937 rng(2);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int n = 2000;
  Eigen::MatrixXd x(n, 3), y(n, 2);
  for (int i = 0; i < n; ++i) {
    x(i, 0) = normal(rng);
    x(i, 1) = normal(rng);
    x(i, 2) = normal(rng);
    y(i, 0) = 2.0 * x(i, 0) - 0.5 * x(i, 2) + 3.0;
    y(i, 1) = normal(rng);
  }
  EXPECT_GT(FirstCanonicalCorrelation(x, y), 0.99);
}

TEST(Cca, IndependentNoiseIsSmall) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int n = 5000;
  Eigen::MatrixXd x(n, 3), y(n, 3);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < 3; ++j) {
      x(i, j) = normal(rng);
      y(i, j) = normal(rng);
    }
  }
  EXPECT_LT(FirstCanonicalCorrelation(x, y), 0.08);
}

TEST(Cca, ConstantColumnsAreDroppedAndEmptyGivesZero) {
  Eigen::MatrixXd x(10, 2), y(10, 1);
  for (int i = 0; i < 10; ++i) {
    x(i, 0) = i;
    x(i, 1) = 5.0;  // Constant: dropped, not a division by zero.
    y(i, 0) = -2.0 * i;
  }
  EXPECT_GT(FirstCanonicalCorrelation(x, y), 0.99);
  EXPECT_EQ(FirstCanonicalCorrelation(x, Eigen::MatrixXd::Zero(10, 2)), 0.0);
  EXPECT_EQ(FirstCanonicalCorrelation(x.topRows(2), y.topRows(2)), 0.0);
}

TEST(Beat, AlignedPeaksScoreHigherThanShifted) {
  std::vector<double> speech;
  for (int i = 0; i < 20; ++i) speech.push_back(1.0 + 1.5 * i);
  std::vector<double> aligned = speech;
  std::vector<double> shifted;
  for (double t : speech) shifted.push_back(t + 0.75);  // Half way between beats.
  EXPECT_NEAR(BeatConsistency(aligned, speech, 0.3), 1.0, 1e-12);
  const double expected = std::exp(-0.75 * 0.75 / (2 * 0.09));
  EXPECT_NEAR(BeatConsistency(shifted, speech, 0.3), expected, 1e-12);
  EXPECT_EQ(BeatConsistency({}, speech, 0.3), 0.0);
  EXPECT_EQ(BeatConsistency(aligned, {}, 0.3), 0.0);
}

TEST(Beat, SpeedPeaksFindsBumps) {
  const double fps = 30.0;
  std::vector<double> speed(300, 0.0);
  for (double centre : {2.0, 5.0, 8.0}) {
    for (size_t i = 0; i < speed.size(); ++i) {
      const double d = static_cast<double>(i) / fps - centre;
      speed[i] += std::exp(-d * d / (2 * 0.1 * 0.1));
    }
  }
  const std::vector<double> peaks = SpeedPeaks(speed, fps, {});
  ASSERT_EQ(peaks.size(), 3u);
  EXPECT_NEAR(peaks[0], 2.0, 0.04);
  EXPECT_NEAR(peaks[2], 8.0, 0.04);
  EXPECT_TRUE(SpeedPeaks(std::vector<double>(300, 0.0), fps, {}).empty());
}

TEST(CouplingGain, Arithmetic) {
  EXPECT_DOUBLE_EQ(CouplingGain(0.5, 0.4, 0.6), 0.5);
  EXPECT_DOUBLE_EQ(CouplingGain(0.4, 0.4, 0.6), 0.0);
  EXPECT_DOUBLE_EQ(CouplingGain(0.6, 0.4, 0.6), 1.0);
  EXPECT_DOUBLE_EQ(CouplingGain(0.3, 0.4, 0.6), -0.5);
  EXPECT_TRUE(std::isnan(CouplingGain(0.5, 0.4, 0.4)));
  EXPECT_TRUE(std::isnan(CouplingGain(NAN, 0.4, 0.6)));
}

TEST(Smoothing, BoxAndDerivative) {
  const std::vector<double> x = {0, 0, 3, 0, 0};
  const std::vector<double> s = BoxSmooth(x, 3);
  EXPECT_DOUBLE_EQ(s[1], 1.0);
  EXPECT_DOUBLE_EQ(s[2], 1.0);
  EXPECT_DOUBLE_EQ(s[0], 0.0);
  const std::vector<double> d = Derivative({0, 1, 4, 9}, 2.0);
  EXPECT_DOUBLE_EQ(d[1], 4.0);  // (4 - 0) / 2 * 2
  EXPECT_DOUBLE_EQ(d[0], 2.0);
  EXPECT_DOUBLE_EQ(d[3], 10.0);
}

AngleSeries Sine(double fps, int n, double hz, double amp) {
  AngleSeries s;
  s.fps = fps;
  for (int i = 0; i < n; ++i) {
    const double t = i / fps;
    s.ypr.emplace_back(amp * std::sin(2 * M_PI * hz * t), 0.5 * amp * std::cos(2 * M_PI * hz * t),
                       0.2 * amp * std::sin(2 * M_PI * 2 * hz * t));
    s.valid.push_back(1);
  }
  return s;
}

TEST(Baselines, NoiseMatchesStdAndSmoothness) {
  const AngleSeries db = Sine(30.0, 3000, 0.4, 0.1);
  Result<NoiseModel> model = FitNoiseModel({&db}, 8);
  ASSERT_TRUE(model.ok()) << model.error().ToString();
  const AngleSeries noise = NoiseMotion(*model, 2000, 0.0, 7);
  ASSERT_EQ(noise.size(), 2000);
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> a, b;
    for (const auto& v : noise.ypr) a.push_back(v(axis));
    for (const auto& v : db.ypr) b.push_back(v(axis));
    EXPECT_NEAR(StdDev(a), StdDev(b), 1e-6 + 0.01 * StdDev(b));
    // Lag-1 autocorrelation close to the sine's (cos(2 pi f / fps) ~ 0.99), unlike white noise.
    double num = 0.0, den = 0.0;
    for (size_t i = 1; i < a.size(); ++i) num += a[i] * a[i - 1];
    for (double v : a) den += v * v;
    EXPECT_GT(num / den, 0.9);
  }
  // Deterministic per seed, different across seeds.
  EXPECT_EQ(NoiseMotion(*model, 100, 0.0, 7).ypr, NoiseMotion(*model, 100, 0.0, 7).ypr);
  EXPECT_NE(NoiseMotion(*model, 100, 0.0, 7).ypr, NoiseMotion(*model, 100, 0.0, 8).ypr);
  EXPECT_FALSE(FitNoiseModel({}, 8).ok());
  EXPECT_FALSE(FitNoiseModel({&db}, 0).ok());
}

TEST(Baselines, MismatchedIsAStretchOfTheOtherTake) {
  AngleSeries other;  // A ramp: every frame distinct.
  for (int i = 0; i < 100; ++i) {
    other.ypr.emplace_back(0.01 * i, -0.005 * i, 0.001 * i);
    other.valid.push_back(1);
  }
  Result<AngleSeries> m = MismatchedMotion({&other}, 250, 1.0, 3);
  ASSERT_TRUE(m.ok());
  ASSERT_EQ(m->size(), 250);
  // Each frame equals some frame of the source, consecutive frames consecutive (mod wrap).
  size_t start = 0;
  while (start < 100 && (other.ypr[start] - m->ypr[0]).norm() > 1e-12) ++start;
  ASSERT_LT(start, 100u);
  for (size_t i = 0; i < 250; ++i) EXPECT_EQ(m->ypr[i], other.ypr[(start + i) % 100]);
  AngleSeries empty;
  EXPECT_FALSE(MismatchedMotion({&empty}, 10, 0.0, 1).ok());
}

TEST(HoldShift, HoldStatsCountSlowFramesAndTheirRuns) {
  // 10 slow, 5 fast, 20 slow (one of them unmarked), 5 fast at 10 fps.
  std::vector<double> speed;
  std::vector<uint8_t> ok;
  for (int i = 0; i < 40; ++i) {
    const bool slow = i < 10 || (i >= 15 && i < 35);
    speed.push_back(slow ? 1.0 : 20.0);
    ok.push_back(i == 25 ? 0 : 1);
  }
  const HoldStats h = HoldStatsOf(speed, ok, 5.0, 10.0);
  EXPECT_NEAR(h.share, 29.0 / 39.0, 1e-12);
  // Runs of 10, 10 and 9 frames (the unmarked frame splits the second).
  EXPECT_NEAR(h.mean_s, 29.0 / 3.0 / 10.0, 1e-12);
  const HoldStats none =
      HoldStatsOf(std::vector<double>(5, 9.0), std::vector<uint8_t>(5, 1), 5.0, 10.0);
  EXPECT_EQ(none.share, 0.0);
  EXPECT_TRUE(std::isnan(none.mean_s));
  EXPECT_TRUE(std::isnan(HoldStatsOf({}, {}, 5.0, 10.0).share));
}

TEST(HoldShift, LowFrequencyShareSeparatesSlowFromFastMotion) {
  const double fps = 30.0;
  const int n = 600;  // 20 s: 0.2 Hz and 2 Hz fall on whole bins.
  std::vector<double> slow(n), fast(n), mix(n);
  for (int i = 0; i < n; ++i) {
    const double t = i / fps;
    slow[static_cast<size_t>(i)] = 3.0 * std::sin(2.0 * M_PI * 0.2 * t) + 7.0;
    fast[static_cast<size_t>(i)] = std::sin(2.0 * M_PI * 2.0 * t);
    mix[static_cast<size_t>(i)] = slow[static_cast<size_t>(i)] + fast[static_cast<size_t>(i)];
  }
  EXPECT_NEAR(LowFrequencyShare({slow}, fps, 0.5), 1.0, 1e-9);
  EXPECT_NEAR(LowFrequencyShare({fast}, fps, 0.5), 0.0, 1e-9);
  // Energies 9/2 and 1/2: 0.9 of it below 0.5 Hz.
  EXPECT_NEAR(LowFrequencyShare({mix}, fps, 0.5), 0.9, 1e-9);
  EXPECT_NEAR(LowFrequencyShare({slow, fast}, fps, 0.5), 0.9, 1e-9);
  EXPECT_TRUE(std::isnan(LowFrequencyShare({std::vector<double>(50, 2.0)}, fps, 0.5)));
}

TEST(HoldShift, BootstrapIntervalHoldsTheMeanAndIsReproducible) {
  std::vector<double> x;
  SplitMix64 rng(5);
  for (int i = 0; i < 40; ++i) x.push_back(10.0 + rng.Gaussian());
  auto mean_of = [&](const std::vector<size_t>& pick) {
    double sum = 0.0;
    for (size_t i : pick) sum += x[i];
    return sum / static_cast<double>(pick.size());
  };
  const Interval a = BootstrapInterval(x.size(), mean_of, 2000, 7);
  const Interval b = BootstrapInterval(x.size(), mean_of, 2000, 7);
  EXPECT_EQ(a.low, b.low);
  EXPECT_EQ(a.high, b.high);
  EXPECT_LT(a.low, Mean(x));
  EXPECT_GT(a.high, Mean(x));
  // About 2 x 1.96 standard errors wide (sigma 1, n 40: 0.62).
  EXPECT_NEAR(a.high - a.low, 2.0 * 1.96 / std::sqrt(40.0), 0.15);
  EXPECT_TRUE(std::isnan(BootstrapInterval(1, mean_of, 100, 7).low));
}

TEST(Baselines, ProceduralNodsAtLoudnessPeaks) {
  const double fps = 30.0;
  std::vector<double> intensity(300, 30.0);
  for (size_t i = 0; i < intensity.size(); ++i) {
    const double d = static_cast<double>(i) / fps - 5.0;
    intensity[i] += 40.0 * std::exp(-d * d / (2 * 0.1 * 0.1));
  }
  ProceduralParams params;
  params.sway_amplitude = 0.0;
  const AngleSeries p = ProceduralMotion(intensity, fps, 0.0, {0.05, 0.05, 0.05}, params, 1);
  ASSERT_EQ(p.size(), 300);
  EXPECT_NEAR(p.ypr[150](1), 0.05, 1e-9);  // The nod's top at the peak, pitch axis only.
  EXPECT_EQ(p.ypr[150](0), 0.0);
  EXPECT_EQ(p.ypr[30](1), 0.0);
}

TEST(Baselines, AnglesRoundTrip) {
  const AngleSeries s = Sine(30.0, 50, 1.0, 0.3);
  const AngleSeries back = AnglesOf(TrackOf(s));
  ASSERT_EQ(back.size(), 50);
  // Relative to the mean orientation: the same curves up to the (small) mean offset.
  for (size_t i = 1; i < 50; ++i) {
    const Eigen::Vector3d d0 = s.ypr[i] - s.ypr[i - 1];
    const Eigen::Vector3d d1 = back.ypr[i] - back.ypr[i - 1];
    EXPECT_LT((d0 - d1).norm(), 0.02);
  }
}

}  // namespace
}  // namespace headmotion::evaluation
