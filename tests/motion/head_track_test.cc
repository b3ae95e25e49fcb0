#include "headmotion/motion/head_track.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/test_support.h"

namespace headmotion::motion {
namespace {

using headmotion::testing::kPi;

TEST(YawPitchRollTest, AxesFollowTheCanonicalFrame) {
  // Positive pitch nods the face (+Z) down (toward -Y).
  Eigen::Vector3d face = FromYawPitchRoll({0, 0.3, 0}) * Eigen::Vector3d::UnitZ();
  EXPECT_LT(face.y(), -0.2);
  // Positive yaw turns the face toward the subject's left (+X).
  face = FromYawPitchRoll({0.3, 0, 0}) * Eigen::Vector3d::UnitZ();
  EXPECT_GT(face.x(), 0.2);
  // Positive roll tilts the top of the head (+Y) toward the subject's right (-X).
  Eigen::Vector3d top = FromYawPitchRoll({0, 0, 0.3}) * Eigen::Vector3d::UnitY();
  EXPECT_LT(top.x(), -0.2);
}

TEST(YawPitchRollTest, RoundTripsSeededRandomAngles) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.4, 1.4);
  for (int i = 0; i < 1000; ++i) {
    YawPitchRoll a{u(rng) * 2.0, u(rng), u(rng) * 2.0};
    YawPitchRoll b = ToYawPitchRoll(FromYawPitchRoll(a));
    EXPECT_NEAR(a.yaw, b.yaw, 1e-9);
    EXPECT_NEAR(a.pitch, b.pitch, 1e-9);
    EXPECT_NEAR(a.roll, b.roll, 1e-9);
  }
}

HeadTrack Ramp(int n, double fps) {
  HeadTrack t;
  t.fps = fps;
  for (int i = 0; i < n; ++i) {
    t.rotations.push_back(FromYawPitchRoll({0.01 * i, 0.005 * i, -0.002 * i}));
    t.translations_m.emplace_back(0.001 * i, 0.0, 0.0);
  }
  return t;
}

TEST(MirrorTest, NegatesYawRollAndX) {
  HeadTrack t = Ramp(10, 30);
  HeadTrack m = Mirror(t);
  for (int i = 0; i < 10; ++i) {
    YawPitchRoll a = ToYawPitchRoll(t.rotations[i]), b = ToYawPitchRoll(m.rotations[i]);
    EXPECT_NEAR(b.yaw, -a.yaw, 1e-12);
    EXPECT_NEAR(b.pitch, a.pitch, 1e-12);
    EXPECT_NEAR(b.roll, -a.roll, 1e-12);
    EXPECT_DOUBLE_EQ(m.translations_m[i].x(), -t.translations_m[i].x());
  }
  HeadTrack mm = Mirror(m);
  EXPECT_TRUE(mm.rotations[5].isApprox(t.rotations[5]));
}

TEST(ResampleTest, KeepsDurationAndInterpolates) {
  HeadTrack t = Ramp(30, 30);  // 1 s
  auto r = Resample(t, 120);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->size(), 120);
  EXPECT_NEAR(r->duration_s(), t.duration_s(), 1e-9);
  // Frame 2 at 120 Hz lies halfway between frames 0 and 1 at 30 Hz... at u = 0.5.
  YawPitchRoll mid = ToYawPitchRoll(r->rotations[2]);
  EXPECT_NEAR(mid.yaw, 0.005, 1e-4);
  EXPECT_TRUE(Validate(*r).ok());
  EXPECT_FALSE(Resample(t, 0).ok());
}

TEST(FillGapsTest, BridgesShortGapsAndReportsLongOnes) {
  HeadTrack t = Ramp(100, 100);
  t.valid.assign(100, 1);
  for (int i = 10; i < 13; ++i) t.valid[i] = 0;  // 30 ms
  for (int i = 40; i < 90; ++i) t.valid[i] = 0;  // 500 ms
  for (int i = 10; i < 13; ++i) t.rotations[i] = Eigen::Quaterniond::Identity();
  GapReport report = FillGaps(t, 0.1);
  ASSERT_EQ(report.filled.size(), 1u);
  ASSERT_EQ(report.remaining.size(), 1u);
  EXPECT_EQ(report.remaining[0].first_frame, 40);
  EXPECT_EQ(report.remaining[0].frame_count, 50);
  EXPECT_TRUE(t.is_valid(11));
  EXPECT_FALSE(t.is_valid(50));
  EXPECT_NEAR(ToYawPitchRoll(t.rotations[11]).yaw, 0.11, 1e-4);  // slerp, not Euler lerp
}

TEST(ValidateTest, RejectsBrokenTracks) {
  HeadTrack t = Ramp(5, 30);
  EXPECT_TRUE(Validate(t).ok());
  t.rotations[2] = Eigen::Quaterniond(2, 0, 0, 0);
  EXPECT_FALSE(Validate(t).ok());
  t = Ramp(5, 30);
  t.translations_m.pop_back();
  EXPECT_FALSE(Validate(t).ok());
  t = Ramp(5, 0);
  EXPECT_FALSE(Validate(t).ok());
  (void)kPi;
}

TEST(SampleTimeline, ReproducesTheTrackAtItsOwnRateAndInterpolatesBetween) {
  HeadTrack t;
  t.fps = 30.0;
  t.start_time_s = 0.5;
  for (int i = 0; i < 31; ++i) {
    t.rotations.push_back(FromYawPitchRoll({0.01 * i, 0.0, 0.0}));
    t.translations_m.emplace_back(0.001 * i, 0.0, 0.0);
  }
  Result<HeadTrack> same = SampleTimeline(t, 0.5, 30.0, 31);
  ASSERT_TRUE(same.ok());
  for (int i = 0; i < 31; ++i) {
    EXPECT_TRUE(same->is_valid(i));
    EXPECT_EQ(same->rotations[i].coeffs(), t.rotations[i].coeffs());
  }
  // 120 Hz from 0.4 s: frames before 0.5 s and after 1.5 s have no sample.
  Result<HeadTrack> fine = SampleTimeline(t, 0.4, 120.0, 150);
  ASSERT_TRUE(fine.ok());
  EXPECT_EQ(fine->valid.size(), 150u);
  for (int k = 0; k < 150; ++k) {
    const double time = 0.4 + k / 120.0;
    const bool inside = time >= 0.5 - 1e-9 && time <= 1.5 + 1e-9;
    EXPECT_EQ(fine->is_valid(k), inside) << k;
    if (!inside) continue;
    EXPECT_NEAR(ToYawPitchRoll(fine->rotations[k]).yaw, 0.01 * (time - 0.5) * 30.0, 1e-9) << k;
    EXPECT_NEAR(fine->translations_m[k].x(), 0.001 * (time - 0.5) * 30.0, 1e-12) << k;
  }
  EXPECT_FALSE(SampleTimeline(t, 0.0, 0.0, 3).ok());
  EXPECT_FALSE(SampleTimeline(t, 0.0, 120.0, -1).ok());
}

TEST(SampleTimeline, FramesBlendingAGapHaveNoSample) {
  HeadTrack t;
  t.fps = 10.0;
  for (int i = 0; i < 10; ++i) t.rotations.push_back(Eigen::Quaterniond::Identity());
  t.valid.assign(10, 1);
  t.valid[4] = 0;
  Result<HeadTrack> s = SampleTimeline(t, 0.0, 40.0, 37);
  ASSERT_TRUE(s.ok());
  for (int k = 0; k < 37; ++k) {
    const double src = k / 4.0;  // Source frame position.
    const bool touches = src > 3.0 && src < 5.0;
    EXPECT_EQ(s->is_valid(k), !touches) << k;
  }
}

}  // namespace
}  // namespace headmotion::motion
