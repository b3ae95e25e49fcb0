// The coupling model (synthesis/coupling.h): its speech columns, what it learns from the
// default database, and that stage 2 with it chooses segments that move as it predicts.
#include "headmotion/synthesis/coupling.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <vector>

#include "headmotion/synthesis/synthesize.h"
#include "support/test_support.h"
#include "synthesis/default_database.h"

namespace headmotion::synthesis {
namespace {

constexpr int kS = CouplingModel::kSpeech;
constexpr int kM = CouplingModel::kMotion;

TEST(CouplingSpeechColumns, StandardisedWithLogF0LinearThroughUnvoicedFrames) {
  // 4 s at 120 Hz: F0 rising from 100 to 200 Hz with an unvoiced second in the middle,
  // intensity alternating between two levels.
  const size_t n = 480;
  std::vector<double> f0(n), intensity(n);
  for (size_t i = 0; i < n; ++i) {
    f0[i] = i >= 180 && i < 300 ? 0.0 : 100.0 * std::pow(2.0, static_cast<double>(i) / n);
    intensity[i] = (i / 60) % 2 == 0 ? 60.0 : 70.0;
  }
  const std::vector<double> x = CouplingSpeechColumns(f0, intensity, 1.0 / 120.0, 0.5);
  ASSERT_EQ(x.size(), n * kS);
  for (int c = 0; c < kS; ++c) {
    double sum = 0.0, sum2 = 0.0;
    for (size_t i = 0; i < n; ++i) {
      sum += x[i * kS + c];
      sum2 += x[i * kS + c] * x[i * kS + c];
    }
    EXPECT_NEAR(sum / n, 0.0, 1e-9) << c;
    EXPECT_NEAR(sum2 / n, 1.0, 1e-9) << c;
  }
  // log F0 goes on rising through the gap (linear there, box-smoothed).
  for (size_t i = 1; i < n; ++i) EXPECT_GE(x[i * kS], x[(i - 1) * kS] - 1e-12) << i;
  // The intensity's derivative is highest where the level steps up, lowest where it steps down.
  EXPECT_GT(x[60 * kS + 3], 0.5);
  EXPECT_LT(x[120 * kS + 3], -0.5);
  // Voicing is lowest in the gap.
  EXPECT_LT(x[240 * kS + 4], x[60 * kS + 4]);
  // A constant track has zero columns, not NaN.
  const std::vector<double> flat =
      CouplingSpeechColumns(std::vector<double>(n, 0.0), std::vector<double>(n, 50.0), 0.01, 0.5);
  for (double v : flat) EXPECT_EQ(v, 0.0);
}

class DefaultCoupling : public ::testing::Test {
 protected:
  void SetUp() override {
    db_ = DefaultDatabaseOrNull();
    if (db_ == nullptr) GTEST_SKIP() << "default database not built";
    model_ = CouplingModel::Fit(*db_);
    ASSERT_TRUE(model_.fitted());
  }
  // Speech in no take, analysed for the default database.
  std::optional<InputAnalysis> LibriVox() const {
    Result<audio::Signal> clip = audio::DecodeMono(testing::kLibriVoxClip);
    if (!clip) return std::nullopt;
    Result<InputAnalysis> in = AnalyzeInput(*clip, *db_);
    if (!in) return std::nullopt;
    return std::move(*in);
  }
  std::vector<float> Predicted(const InputAnalysis& in) const {
    std::vector<double> intensity;
    for (const pitch::PitchFrame& f : in.pitch.frames) intensity.push_back(f.intensity_db);
    return model_.Predict(in.segmentation, intensity);
  }

  const database::Database* db_ = nullptr;
  CouplingModel model_;
};

TEST_F(DefaultCoupling, LearnsTheNodAndTheSpeedButNotTheSideOfATurn) {
  // Column 0 of the rotation vector is the nod (pitch), 1 the turn (yaw), 2 the tilt (roll).
  // Every take is there mirrored as well, so the sides cancel.
  EXPECT_TRUE(model_.used(0));
  EXPECT_FALSE(model_.used(1));
  EXPECT_FALSE(model_.used(2));
  EXPECT_TRUE(model_.used(3));
  // Louder speech lowers the head (positive pitch velocity) and voicing speeds it up: one unit
  // of each column alone.
  std::vector<double> x(2 * kS, 0.0);
  x[0 * kS + 1] = 1.0;  // Intensity.
  x[1 * kS + 4] = 1.0;  // Voicing.
  const std::vector<double> y = model_.PredictFrames(x);
  EXPECT_GT(y[0 * kM + 0], 0.05);
  EXPECT_GT(y[1 * kM + 3], 0.05);
  // The cosine counts only the predicted columns.
  const std::vector<float> a = {0.5f, 0.0f, 0.0f, 1.0f};
  const std::vector<float> b = {0.5f, 3.0f, -2.0f, 1.0f};
  const std::vector<float> c = {-0.5f, 1.0f, 1.0f, -1.0f};
  EXPECT_NEAR(model_.Agreement(a, b), 1.0, 1e-6);
  EXPECT_NEAR(model_.Agreement(a, c), -1.0, 1e-6);
  EXPECT_EQ(model_.Agreement(a, std::vector<float>(4, 0.0f)), 0.0);
}

TEST_F(DefaultCoupling, ATakesOwnSpeechPredictsItsRecordedMotion) {
  // Over every original take's segments, the motion predicted from its own speech agrees with
  // the motion recorded there more often than not.
  double sum = 0.0;
  int count = 0;
  for (size_t t = 0; t < db_->take_count(); ++t) {
    const database::TakeInfo& info = db_->take(t);
    if (info.mirrored || info.motion_frames == 0) continue;
    const auto n = static_cast<size_t>(info.frame_count);
    std::vector<double> f0(n), intensity(n);
    for (size_t i = 0; i < n; ++i) {
      f0[i] = db_->f0_hz(t, static_cast<int64_t>(i));
      intensity[i] = db_->intensity_db(t, static_cast<int64_t>(i));
    }
    const std::vector<double> y = model_.PredictFrames(
        CouplingSpeechColumns(f0, intensity, info.frame_step_s, CouplingModel::kSmoothS));
    for (int64_t s = info.first_segment; s < info.first_segment + info.segment_count; ++s) {
      const database::SegmentRecord rec = db_->segment(static_cast<size_t>(s));
      if (!rec.usable()) continue;
      std::vector<float> predicted(CouplingModel::kDescriptor);
      CouplingModel::Describe(y, rec.begin, rec.end, predicted.data());
      sum += model_.Agreement(predicted, model_.Recorded(s));
      ++count;
    }
  }
  ASSERT_GT(count, 100);
  EXPECT_GT(sum / count, 0.1);
}

TEST_F(DefaultCoupling, StageTwoChoosesSegmentsThatMoveAsPredicted) {
  // Speech in no take: the chosen segments agree with the prediction better with the term
  // than without it.
  if (!std::filesystem::exists(testing::kLibriVoxClip)) GTEST_SKIP() << "no LibriVox clip";
  const std::optional<InputAnalysis> in = LibriVox();
  ASSERT_TRUE(in.has_value());
  const std::vector<float> predicted = Predicted(*in);
  auto mean_agreement = [&](double weight) {
    SynthesisParams params;
    params.match.coupling_weight = weight;
    Result<SynthesisResult> r = Synthesize(*in, *db_, params, {.coupling = &model_});
    EXPECT_TRUE(r.ok());
    double sum = 0.0;
    for (const SegmentChoice& s : r->explanation.segments) {
      const double cos =
          model_.Agreement(std::span<const float>(predicted).subspan(
                               static_cast<size_t>(s.input_segment) * CouplingModel::kDescriptor,
                               CouplingModel::kDescriptor),
                           model_.Recorded(s.chosen.segment));
      if (weight > 0.0) {
        EXPECT_NEAR(s.chosen.coupling, weight * (1.0 - cos), 1e-9);
      }
      sum += cos;
    }
    return sum / static_cast<double>(r->explanation.segments.size());
  };
  const double without = mean_agreement(0.0);
  const double with = mean_agreement(SynthesisParams{}.match.coupling_weight);
  EXPECT_GT(with, without + 0.3) << without << " " << with;
}

TEST_F(DefaultCoupling, ThePoolBoundsWhatTheTermCanBringIn) {
  // The term only reorders the coupling_pool best candidates by the rest of the cost: with a
  // pool as large as the candidates kept, the same segments are kept as without it.
  if (!std::filesystem::exists(testing::kLibriVoxClip)) GTEST_SKIP() << "no LibriVox clip";
  const std::optional<InputAnalysis> in = LibriVox();
  ASSERT_TRUE(in.has_value());
  const std::vector<float> predicted = Predicted(*in);
  SynthesisParams params;
  params.match.coupling_pool = params.match.candidates;
  SynthesisParams off = params;
  off.match.coupling_weight = 0.0;
  int reordered = 0;
  for (size_t p = 0; p < in->segmentation.phrases().size(); ++p) {
    const std::vector<PhraseMatch> near =
        NearestPhrases(*db_, in->phrase_features[p], params.match);
    const auto with = MatchSegments(*db_, *in, p, near, params, nullptr, &model_, predicted);
    const auto without = MatchSegments(*db_, *in, p, near, off, nullptr, &model_, predicted);
    ASSERT_EQ(with.size(), without.size());
    for (size_t k = 0; k < with.size(); ++k) {
      std::vector<int64_t> a, b;
      for (const Candidate& c : with[k]) a.push_back(c.segment);
      for (const Candidate& c : without[k]) b.push_back(c.segment);
      reordered += a != b ? 1 : 0;
      std::sort(a.begin(), a.end());
      std::sort(b.begin(), b.end());
      EXPECT_EQ(a, b) << p << " " << k;
      for (const Candidate& c : without[k]) EXPECT_EQ(c.coupling, 0.0);
    }
  }
  EXPECT_GT(reordered, 0);
}

}  // namespace
}  // namespace headmotion::synthesis
