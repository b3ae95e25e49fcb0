// Phrase and segment features against values computed by hand.
#include "headmotion/prosody/features.h"

#include <gtest/gtest.h>

#include <cmath>

#include "prosody/synthetic_track.h"

namespace headmotion::prosody {
namespace {

using testing::Add;
using testing::MakeTrack;

constexpr double kFrameStep = 1.0 / 120.0;

SegmentationParams Params() {
  SegmentationParams p;
  p.floor_hz = 50;
  p.ceiling_hz = 400;
  p.max_gap_s = 4 * kFrameStep;
  p.min_voiced_s = 6 * kFrameStep;
  p.min_pause_s = 36 * kFrameStep;
  p.max_tail_s = 60 * kFrameStep;
  p.outlier_window_s = 6 * kFrameStep;
  return p;
}

// Segment A: 12 frames at 100 Hz; 12 unvoiced; segment B: 24 frames at 200 Hz; long pause;
// a second phrase of one segment.
std::vector<double> TwoPhrases() {
  std::vector<double> f0;
  Add(f0, 12, 0);
  Add(f0, 12, 100);
  Add(f0, 12, 0);
  Add(f0, 24, 200);
  Add(f0, 100, 0);
  Add(f0, 10, 150);
  Add(f0, 20, 0);
  return f0;
}

TEST(FeaturesTest, SemitonesReHundredHertz) {
  EXPECT_DOUBLE_EQ(SemitonesOf(100), 0);
  EXPECT_DOUBLE_EQ(SemitonesOf(200), 12);
  EXPECT_NEAR(SemitonesOf(50), -12, 1e-12);
}

TEST(FeaturesTest, PhraseFeaturesByHand) {
  auto seg = SegmentPitch(MakeTrack(TwoPhrases()), Params());
  ASSERT_TRUE(seg) << seg.error().ToString();
  ASSERT_EQ(seg->phrases().size(), 2u);
  ASSERT_EQ(seg->segments().size(), 3u);
  // Phrase 0: [12, 120): A = {12, 24, 36}, B = {36, 60, 120} (tail capped at 60).
  EXPECT_EQ(seg->phrases()[0], (Phrase{0, 2, 12, 120}));
  PhraseFeatures f = PhraseFeaturesOf(*seg, 0);
  EXPECT_NEAR(f[kSpeakingRate], 2 / (108 * kFrameStep), 1e-12);
  EXPECT_NEAR(f[kMeanVoiced], (12 + 24) / 2.0 * kFrameStep, 1e-12);
  EXPECT_NEAR(f[kMeanUnvoiced], 12 * kFrameStep, 1e-12);  // Only the gap between A and B.
  EXPECT_NEAR(f[kF0Min], 0, 1e-12);
  EXPECT_NEAR(f[kF0Max], 12, 1e-12);
  EXPECT_NEAR(f[kF0Mean], 24.0 * 12 / 36, 1e-12);
  EXPECT_NEAR(f[kF0Std], std::sqrt(24.0 * 144 / 36 - 64), 1e-9);
  // Phrase 1: one segment {160, 170, 190}.
  PhraseFeatures g = PhraseFeaturesOf(*seg, 1);
  EXPECT_NEAR(g[kSpeakingRate], 1 / (30 * kFrameStep), 1e-12);
  EXPECT_EQ(g[kMeanUnvoiced], 0);
  EXPECT_NEAR(g[kF0Mean], SemitonesOf(150), 1e-12);
  EXPECT_NEAR(g[kF0Std], 0, 1e-6);
  auto all = AllPhraseFeatures(*seg);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].values, f.values);
  EXPECT_EQ(PhraseFeatureNames()[kF0Std], std::string("f0_std_st"));
}

TEST(FeaturesTest, InterpolatedFramesLeftOutOfF0Statistics) {
  std::vector<double> f0;
  Add(f0, 10, 0);
  Add(f0, 10, 100);
  Add(f0, 4, 0);  // Filled with values between 100 and 400 Hz.
  Add(f0, 10, 400);
  Add(f0, 40, 0);
  auto seg = SegmentPitch(MakeTrack(f0), Params());
  ASSERT_TRUE(seg);
  ASSERT_EQ(seg->segments().size(), 1u);
  EXPECT_EQ(seg->segments()[0].voiced_length(), 24);
  PhraseFeatures f = PhraseFeaturesOf(*seg, 0);
  EXPECT_NEAR(f[kF0Mean], 12, 1e-12);  // Mean of 0 and 24 semitones, ten frames each.
  EXPECT_NEAR(f[kF0Std], 12, 1e-9);
  EXPECT_NEAR(f[kMeanVoiced], 24 * kFrameStep, 1e-12);
}

TEST(FeaturesTest, NormalizerZScoresAndCentresConstants) {
  std::vector<PhraseFeatures> set(3);
  for (size_t i = 0; i < 3; ++i) {
    for (size_t f = 0; f < kPhraseFeatureCount; ++f) set[i].values[f] = 5.0;  // Constant.
    set[i].values[kSpeakingRate] = 1.0 + static_cast<double>(i);              // 1, 2, 3.
  }
  auto norm = FeatureNormalizer::Fit(set);
  ASSERT_TRUE(norm);
  EXPECT_TRUE(norm->Validate());
  EXPECT_DOUBLE_EQ(norm->mean[kSpeakingRate], 2.0);
  EXPECT_NEAR(norm->scale[kSpeakingRate], std::sqrt(2.0 / 3.0), 1e-12);
  EXPECT_EQ(norm->scale[kF0Mean], 1.0);
  PhraseFeatures z = norm->Apply(set[2]);
  EXPECT_NEAR(z[kSpeakingRate], 1.0 / std::sqrt(2.0 / 3.0), 1e-12);
  EXPECT_EQ(z[kF0Mean], 0.0);
  // Over the set, every non-constant z-scored feature has mean 0 and std 1.
  double sum = 0, sum2 = 0;
  for (const auto& p : set) {
    double x = norm->Apply(p)[kSpeakingRate];
    sum += x;
    sum2 += x * x;
  }
  EXPECT_NEAR(sum, 0, 1e-12);
  EXPECT_NEAR(sum2 / 3, 1, 1e-12);

  EXPECT_FALSE(FeatureNormalizer::Fit({}));
  set[1].values[kF0Max] = NAN;
  auto bad = FeatureNormalizer::Fit(set);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().location, "phrase 1");
  FeatureNormalizer broken = *norm;
  broken.scale[kF0Min] = 0;
  EXPECT_FALSE(broken.Validate());
  broken = *norm;
  broken.mean[kF0Min] = INFINITY;
  EXPECT_FALSE(broken.Validate());
}

TEST(FeaturesTest, ResampleLinearKeepsEndsAndInterpolates) {
  EXPECT_EQ(ResampleLinear({0, 10}, 3), (std::vector<double>{0, 5, 10}));
  auto up = ResampleLinear({1, 2, 3, 4}, 7);
  std::vector<double> expected = {1, 1.5, 2, 2.5, 3, 3.5, 4};
  ASSERT_EQ(up.size(), 7u);
  for (size_t i = 0; i < 7; ++i) EXPECT_NEAR(up[i], expected[i], 1e-12);
  auto down = ResampleLinear({0, 1, 2, 3, 4, 5, 6, 7, 8}, 3);
  EXPECT_EQ(down, (std::vector<double>{0, 4, 8}));
  EXPECT_EQ(ResampleLinear({3, 5}, 1), (std::vector<double>{4}));
  EXPECT_EQ(ResampleLinear({7}, 4), (std::vector<double>(4, 7)));
}

TEST(FeaturesTest, SegmentContourRelativeToPhraseMean) {
  // A rise of one semitone per frame over 13 frames: 0 .. 12 st, mean 6 st.
  std::vector<double> f0;
  Add(f0, 10, 0);
  for (int k = 0; k <= 12; ++k) f0.push_back(100 * std::exp2(k / 12.0));
  Add(f0, 30, 0);
  auto seg = SegmentPitch(MakeTrack(f0), Params());
  ASSERT_TRUE(seg);
  ASSERT_EQ(seg->segments().size(), 1u);
  SegmentFeatures s = SegmentFeaturesOf(*seg, 0, 5);
  ASSERT_EQ(s.contour.size(), 5u);
  for (size_t j = 0; j < 5; ++j) EXPECT_NEAR(s.contour[j], -6 + 3.0 * j, 1e-9) << j;
  EXPECT_EQ(s.voiced_frames, 13);
  EXPECT_EQ(s.tail_frames, 30);
  EXPECT_NEAR(s.voiced_s, 13 * kFrameStep, 1e-12);
  EXPECT_NEAR(s.tail_s, 0.25, 1e-12);

  auto two = SegmentPitch(MakeTrack(TwoPhrases()), Params());
  ASSERT_TRUE(two);
  // Segment B of phrase 0 sits 4 st above the phrase mean (8 st); segment 2 is phrase 1's.
  SegmentFeatures b = SegmentFeaturesOf(*two, 1, 40);
  for (double x : b.contour) EXPECT_NEAR(x, 4, 1e-9);
  SegmentFeatures c = SegmentFeaturesOf(*two, 2, 40);
  for (double x : c.contour) EXPECT_NEAR(x, 0, 1e-9);
  EXPECT_NEAR(MeanVoicedFrames({&*seg, &*two}), (13 + 12 + 24 + 10) / 4.0, 1e-12);
  EXPECT_EQ(MeanVoicedFrames({}), 0);
}

}  // namespace
}  // namespace headmotion::prosody
