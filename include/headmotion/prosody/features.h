// headmotion prosody features: what the two matching stages of Chuang & Bregler (section
// 3.2.2) compare.
//   Stage 1, per phrase: speaking rate, mean voiced and unvoiced lengths, F0 minimum,
//   maximum, mean and standard deviation, as one fixed-size vector; z-scored across the
//   database by a FeatureNormalizer.
//   Stage 2, per segment: the pitch segment's contour resampled to a common length (the
//   database's mean pitch-segment length), relative to its phrase's mean F0, plus the voiced
//   and voiceless-tail lengths.
//
//   Result<prosody::Segmentation> seg = prosody::SegmentPitch(track, {});
//   std::vector<prosody::PhraseFeatures> phrases = prosody::AllPhraseFeatures(*seg);
//   Result<prosody::FeatureNormalizer> norm = prosody::FeatureNormalizer::Fit(phrases);
//   prosody::PhraseFeatures z = norm->Apply(phrases[0]);
//   prosody::SegmentFeatures s = prosody::SegmentFeaturesOf(*seg, 0, /*contour_length=*/40);
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/prosody/segmentation.h"

namespace headmotion::prosody {

// Pitch values in features are semitones relative to this reference.
inline constexpr double kReferenceHz = 100.0;
// Semitones of `hz` above kReferenceHz.
double SemitonesOf(double hz);

enum PhraseFeature : size_t {
  kSpeakingRate = 0,  // Voiced onsets per second: segments / phrase duration (1/s).
  kMeanVoiced,        // Mean pitch-segment (voiced) length (s).
  kMeanUnvoiced,      // Mean unvoiced gap between two voiced regions of the phrase (s); 0 with
                      // one segment (the last tail is a pause, not between voiced regions).
  kF0Min,             // Over the measured (not interpolated) voiced frames, semitones re
  kF0Max,             // kReferenceHz.
  kF0Mean,            //
  kF0Std,             // Population standard deviation (semitones).
  kPhraseFeatureCount,
};

// The stage-1 vector of one phrase.
struct PhraseFeatures {
  std::array<double, kPhraseFeatureCount> values{};
  double operator[](size_t i) const { return values[i]; }
};

// Names of the features, in order ("speaking_rate_hz", "mean_voiced_s", ...).
const std::array<const char*, kPhraseFeatureCount>& PhraseFeatureNames();

PhraseFeatures PhraseFeaturesOf(const Segmentation& segmentation, size_t phrase);
std::vector<PhraseFeatures> AllPhraseFeatures(const Segmentation& segmentation);

// Z-score per feature: (x - mean) / std with mean and population std over a set of phrases
// (the database). A feature with std below kMinStd (constant over the set) is only centred
// (its scale stays 1), so it neither dominates nor divides by zero. Plain numbers, to be
// stored with the database.
struct FeatureNormalizer {
  static constexpr double kMinStd = 1e-9;
  std::array<double, kPhraseFeatureCount> mean{};
  std::array<double, kPhraseFeatureCount> scale{};  // The std, or 1 for constant features.

  // Fails on an empty set or a non-finite value.
  static Result<FeatureNormalizer> Fit(const std::vector<PhraseFeatures>& phrases);
  // Checks that every mean is finite and every scale finite and > 0 (e.g. after loading).
  Status Validate() const;
  PhraseFeatures Apply(const PhraseFeatures& features) const;
};

// Stage-2 description of one segment.
struct SegmentFeatures {
  // The cleaned contour of the pitch segment (interpolated frames included), in semitones
  // relative to the phrase's kF0Mean, resampled linearly to `contour_length` points: point j
  // lies at frame begin + j * (voiced_length - 1) / (contour_length - 1) (the centre for 1).
  std::vector<double> contour;
  int64_t voiced_frames = 0;
  int64_t tail_frames = 0;
  double voiced_s = 0.0;
  double tail_s = 0.0;
};

// `contour_length` >= 1 (HM_ASSERT), e.g. the database's mean pitch-segment length in frames
// rounded (MeanVoicedFrames).
SegmentFeatures SegmentFeaturesOf(const Segmentation& segmentation, size_t segment,
                                  int contour_length);

// The mean pitch-segment length (frames) over several recordings; 0 without segments.
double MeanVoicedFrames(const std::vector<const Segmentation*>& recordings);

// Resamples `values` (at least one) linearly to `length` >= 1 points, first and last kept.
std::vector<double> ResampleLinear(const std::vector<double>& values, int length);

}  // namespace headmotion::prosody
