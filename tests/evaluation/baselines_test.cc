// The baseline systems of the evaluation (evaluation/baselines.h) beyond what the metric tests
// use them for: angle series and their gaps, the autoregressive fit on a process with known
// coefficients, and the edge cases of the noise, mismatched and procedural motion.
#include "headmotion/evaluation/baselines.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "headmotion/evaluation/metrics.h"

namespace headmotion::evaluation {
namespace {

AngleSeries Series(const std::vector<Eigen::Vector3d>& ypr, const std::vector<uint8_t>& valid) {
  AngleSeries s;
  s.ypr = ypr;
  s.valid = valid;
  return s;
}

std::vector<double> Axis(const AngleSeries& s, int axis) {
  std::vector<double> v;
  for (const Eigen::Vector3d& a : s.ypr) v.push_back(a(axis));
  return v;
}

TEST(HoldGaps, GapsTakeTheLastValidValueAndLeadingGapsTheFirst) {
  const Eigen::Vector3d a(1, 2, 3), b(4, 5, 6), z = Eigen::Vector3d::Zero();
  const AngleSeries held = HoldGaps(Series({z, a, z, z, b, z}, {0, 1, 0, 0, 1, 0}));
  EXPECT_EQ(held.ypr, (std::vector<Eigen::Vector3d>{a, a, a, a, b, b}));
  EXPECT_EQ(held.valid, (std::vector<uint8_t>(6, 1)));
}

TEST(HoldGaps, ASeriesWithoutSamplesStaysAsItIs) {
  const AngleSeries none = Series({Eigen::Vector3d(9, 9, 9), Eigen::Vector3d::Zero()}, {0, 0});
  const AngleSeries held = HoldGaps(none);
  EXPECT_EQ(held.ypr, none.ypr);
  EXPECT_EQ(held.valid, none.valid);
  EXPECT_EQ(HoldGaps(AngleSeries{}).size(), 0);
}

TEST(AnglesOf, AreRelativeToTheMeanAndZeroInGaps) {
  motion::HeadTrack track;
  track.fps = 25.0;
  track.start_time_s = 1.5;
  const motion::YawPitchRoll turned{0.4, -0.2, 0.1};
  for (int i = 0; i < 10; ++i) track.rotations.push_back(motion::FromYawPitchRoll(turned));
  track.valid.assign(10, 1);
  track.valid[3] = 0;
  track.rotations[3] = motion::FromYawPitchRoll({2.0, 1.0, 0.5});  // Ignored: not a sample.
  const AngleSeries s = AnglesOf(track);
  EXPECT_EQ(s.fps, 25.0);
  EXPECT_EQ(s.start_time_s, 1.5);
  ASSERT_EQ(s.size(), 10);
  EXPECT_EQ(s.valid, track.valid);
  // A constant orientation is its own mean: no motion left.
  for (const Eigen::Vector3d& a : s.ypr) EXPECT_LT(a.norm(), 1e-9);
}

TEST(TrackOf, KeepsTheTimelineAndTheMask) {
  const AngleSeries s = [] {
    AngleSeries a = Series({{0.1, 0.0, 0.0}, {0.0, 0.2, 0.0}, {0.0, 0.0, 0.3}}, {1, 0, 1});
    a.fps = 60.0;
    a.start_time_s = 0.25;
    return a;
  }();
  const motion::HeadTrack t = TrackOf(s);
  EXPECT_EQ(t.fps, 60.0);
  EXPECT_EQ(t.start_time_s, 0.25);
  EXPECT_EQ(t.valid, s.valid);
  ASSERT_EQ(t.rotations.size(), 3u);
  const motion::YawPitchRoll r = motion::ToYawPitchRoll(t.rotations[2]);
  EXPECT_NEAR(r.roll, 0.3, 1e-12);
  EXPECT_NEAR(r.yaw, 0.0, 1e-12);
}

// A per-axis AR(1) process x_t = phi x_{t-1} + e_t with phi 0.9, 0.5 and 0 (white).
AngleSeries Ar1(int frames, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> e(0.0, 0.01);
  const double phi[3] = {0.9, 0.5, 0.0};
  AngleSeries s;
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (int t = 0; t < frames; ++t) {
    for (int k = 0; k < 3; ++k) x(k) = phi[k] * x(k) + e(rng);
    s.ypr.push_back(x);
    s.valid.push_back(1);
  }
  return s;
}

TEST(FitNoiseModel, RecoversTheCoefficientsOfAKnownProcess) {
  const AngleSeries a = Ar1(20000, 1), b = Ar1(20000, 2);
  Result<NoiseModel> model = FitNoiseModel({&a, &b}, 1);
  ASSERT_TRUE(model.ok()) << model.error().ToString();
  EXPECT_NEAR(model->coefficients[0][0], 0.9, 0.02);
  EXPECT_NEAR(model->coefficients[1][0], 0.5, 0.03);
  EXPECT_NEAR(model->coefficients[2][0], 0.0, 0.03);
  // Stationary std of AR(1): sigma / sqrt(1 - phi^2).
  EXPECT_NEAR(model->std_rad[0], 0.01 / std::sqrt(1 - 0.81), 0.003);
  EXPECT_NEAR(model->std_rad[2], 0.01, 0.001);
  // A higher order finds the same process: the extra coefficients are near zero.
  Result<NoiseModel> order3 = FitNoiseModel({&a, &b}, 3);
  ASSERT_TRUE(order3.ok());
  EXPECT_NEAR(order3->coefficients[0][0], 0.9, 0.02);
  EXPECT_NEAR(order3->coefficients[0][1], 0.0, 0.03);
  EXPECT_NEAR(order3->coefficients[0][2], 0.0, 0.03);
}

TEST(FitNoiseModel, ShortSeriesAreSkippedAndNoneLeftIsAnError) {
  const AngleSeries longer = Ar1(400, 3);
  const AngleSeries short_one = Ar1(31, 4);  // Fewer than 4 * 8 frames.
  Result<NoiseModel> both = FitNoiseModel({&short_one, &longer}, 8);
  Result<NoiseModel> alone = FitNoiseModel({&longer}, 8);
  ASSERT_TRUE(both.ok());
  ASSERT_TRUE(alone.ok());
  EXPECT_EQ(both->std_rad, alone->std_rad);
  Result<NoiseModel> none = FitNoiseModel({&short_one}, 8);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(none.error().message.find("32 frames"), std::string::npos) << none.error().message;
}

TEST(FitNoiseModel, AStillAxisGivesNoNoiseOnIt) {
  AngleSeries s = Ar1(500, 5);
  for (Eigen::Vector3d& a : s.ypr) a(1) = 0.3;  // Pitch held still.
  Result<NoiseModel> model = FitNoiseModel({&s}, 4);
  ASSERT_TRUE(model.ok());
  EXPECT_LT(model->std_rad[1], 1e-12);  // Zero up to the rounding of the mean.
  EXPECT_EQ(model->coefficients[1], std::vector<double>(4, 0.0));
  const AngleSeries noise = NoiseMotion(*model, 300, 0.0, 9);
  for (double v : Axis(noise, 1)) EXPECT_LT(std::abs(v), 1e-12);
  EXPECT_GT(StdDev(Axis(noise, 0)), 0.0);
}

TEST(NoiseMotion, HasTheRequestedTimelineAndZeroMean) {
  const AngleSeries s = Ar1(2000, 6);
  Result<NoiseModel> model = FitNoiseModel({&s}, 2);
  ASSERT_TRUE(model.ok());
  model->fps = 120.0;
  const AngleSeries n = NoiseMotion(*model, 500, 2.5, 1);
  EXPECT_EQ(n.fps, 120.0);
  EXPECT_EQ(n.start_time_s, 2.5);
  ASSERT_EQ(n.size(), 500);
  EXPECT_EQ(n.valid, std::vector<uint8_t>(500, 1));
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(Mean(Axis(n, axis)), 0.0, 1e-12);
    EXPECT_NEAR(StdDev(Axis(n, axis)), model->std_rad[static_cast<size_t>(axis)], 1e-9);
  }
  EXPECT_EQ(NoiseMotion(*model, 0, 0.0, 1).size(), 0);
  EXPECT_EQ(NoiseMotion(*model, -5, 0.0, 1).size(), 0);
}

TEST(MismatchedMotion, DrawsFromEveryOtherTakeAndHoldsItsGaps) {
  // Two constant takes that differ; one has a gap.
  const AngleSeries a = Series(std::vector<Eigen::Vector3d>(50, {0.1, 0.0, 0.0}),
                               std::vector<uint8_t>(50, 1));
  AngleSeries b = Series(std::vector<Eigen::Vector3d>(40, {0.0, 0.2, 0.0}),
                         std::vector<uint8_t>(40, 1));
  for (int i = 10; i < 20; ++i) {
    b.valid[static_cast<size_t>(i)] = 0;
    b.ypr[static_cast<size_t>(i)] = {5.0, 5.0, 5.0};
  }
  const AngleSeries none = Series({Eigen::Vector3d::Zero()}, {0});  // Never chosen.
  int from_a = 0, from_b = 0;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    Result<AngleSeries> m = MismatchedMotion({&none, &a, &b}, 120, 3.0, seed);
    ASSERT_TRUE(m.ok());
    ASSERT_EQ(m->size(), 120);
    EXPECT_EQ(m->start_time_s, 3.0);
    EXPECT_EQ(m->valid, std::vector<uint8_t>(120, 1));
    const Eigen::Vector3d first = m->ypr[0];
    for (const Eigen::Vector3d& v : m->ypr) EXPECT_EQ(v, first) << seed;  // No gap value.
    (first(0) > 0.0 ? from_a : from_b) += 1;
    // The same seed, the same stretch.
    EXPECT_EQ(MismatchedMotion({&none, &a, &b}, 120, 3.0, seed)->ypr, m->ypr);
  }
  EXPECT_GT(from_a, 0);
  EXPECT_GT(from_b, 0);
  EXPECT_FALSE(MismatchedMotion({}, 10, 0.0, 1).ok());
  EXPECT_FALSE(MismatchedMotion({&none}, 10, 0.0, 1).ok());
}

TEST(ProceduralMotion, NodsAtEveryPeakAndSwaysWithTheGivenAmplitude) {
  const double fps = 30.0;
  std::vector<double> intensity(600, 30.0);
  for (size_t i = 0; i < intensity.size(); ++i) {
    const double t = static_cast<double>(i) / fps;
    for (double peak : {4.0, 12.0}) {
      intensity[i] += 40.0 * std::exp(-(t - peak) * (t - peak) / (2 * 0.1 * 0.1));
    }
  }
  const std::array<double, 3> axis_std = {0.04, 0.05, 0.02};
  ProceduralParams nods_only;
  nods_only.sway_amplitude = 0.0;
  const AngleSeries nods = ProceduralMotion(intensity, fps, 0.0, axis_std, nods_only, 1);
  ASSERT_EQ(nods.size(), 600);
  EXPECT_NEAR(nods.ypr[120](1), 0.05, 1e-9);  // 4 s.
  EXPECT_NEAR(nods.ypr[360](1), 0.05, 1e-9);  // 12 s.
  EXPECT_EQ(nods.ypr[240](1), 0.0);           // 8 s, between the nods.
  for (const Eigen::Vector3d& v : nods.ypr) {
    EXPECT_EQ(v(0), 0.0);
    EXPECT_EQ(v(2), 0.0);
    EXPECT_GE(v(1), 0.0);
  }
  ProceduralParams sway_only;
  sway_only.nod_amplitude = 0.0;
  const AngleSeries sway = ProceduralMotion(intensity, fps, 0.0, axis_std, sway_only, 2);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(StdDev(Axis(sway, axis)), 0.7 * axis_std[static_cast<size_t>(axis)], 1e-9);
  }
  EXPECT_EQ(ProceduralMotion(intensity, fps, 0.0, axis_std, sway_only, 2).ypr, sway.ypr);
  EXPECT_NE(ProceduralMotion(intensity, fps, 0.0, axis_std, sway_only, 3).ypr, sway.ypr);
  EXPECT_EQ(ProceduralMotion({}, fps, 0.0, axis_std, {}, 1).size(), 0);
}

}  // namespace
}  // namespace headmotion::evaluation
