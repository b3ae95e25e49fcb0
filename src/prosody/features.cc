#include "headmotion/prosody/features.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace headmotion::prosody {
namespace {

int64_t PhraseIndex(const Segmentation& segmentation, size_t segment) {
  const auto& phrases = segmentation.phrases();
  auto s = static_cast<int64_t>(segment);
  auto it = std::upper_bound(phrases.begin(), phrases.end(), s,
                             [](int64_t x, const Phrase& p) { return x < p.first_segment; });
  return static_cast<int64_t>(it - phrases.begin()) - 1;
}

}  // namespace

double SemitonesOf(double hz) { return 12.0 * std::log2(hz / kReferenceHz); }

const std::array<const char*, kPhraseFeatureCount>& PhraseFeatureNames() {
  static const std::array<const char*, kPhraseFeatureCount> names = {
      "speaking_rate_hz", "mean_voiced_s", "mean_unvoiced_s", "f0_min_st",
      "f0_max_st",        "f0_mean_st",    "f0_std_st"};
  return names;
}

PhraseFeatures PhraseFeaturesOf(const Segmentation& segmentation, size_t phrase) {
  HM_ASSERT(phrase < segmentation.phrases().size());
  const Phrase& p = segmentation.phrases()[phrase];
  const CleanPitch& pitch = segmentation.pitch();
  PhraseFeatures out;
  double voiced = 0.0, unvoiced = 0.0;
  double lo = INFINITY, hi = -INFINITY, sum = 0.0, sum2 = 0.0;
  int64_t measured = 0;
  for (int64_t k = 0; k < p.segment_count; ++k) {
    const Segment& g = segmentation.segments()[static_cast<size_t>(p.first_segment + k)];
    voiced += segmentation.seconds(g.voiced_length());
    if (k + 1 < p.segment_count) unvoiced += segmentation.seconds(g.tail_length());
    for (int64_t i = g.begin; i < g.voiced_end; ++i) {
      if (pitch.flags(i) & kInterpolated) continue;
      double st = SemitonesOf(pitch.f0_hz(i));
      lo = std::min(lo, st);
      hi = std::max(hi, st);
      sum += st;
      sum2 += st * st;
      ++measured;
    }
  }
  auto count = static_cast<double>(p.segment_count);
  out.values[kSpeakingRate] = count / segmentation.seconds(p.length());
  out.values[kMeanVoiced] = voiced / count;
  out.values[kMeanUnvoiced] = p.segment_count > 1 ? unvoiced / (count - 1.0) : 0.0;
  // A pitch segment starts and ends on measured frames (gaps are filled only between them).
  HM_ASSERT(measured > 0);
  auto m = static_cast<double>(measured);
  double mean = sum / m;
  out.values[kF0Min] = lo;
  out.values[kF0Max] = hi;
  out.values[kF0Mean] = mean;
  out.values[kF0Std] = std::sqrt(std::max(0.0, sum2 / m - mean * mean));
  return out;
}

std::vector<PhraseFeatures> AllPhraseFeatures(const Segmentation& segmentation) {
  std::vector<PhraseFeatures> out;
  out.reserve(segmentation.phrases().size());
  for (size_t p = 0; p < segmentation.phrases().size(); ++p) {
    out.push_back(PhraseFeaturesOf(segmentation, p));
  }
  return out;
}

Result<FeatureNormalizer> FeatureNormalizer::Fit(const std::vector<PhraseFeatures>& phrases) {
  if (phrases.empty()) {
    return MakeError(ErrorCode::kData, "cannot normalise phrase features: no phrases");
  }
  FeatureNormalizer norm;
  auto n = static_cast<double>(phrases.size());
  for (size_t f = 0; f < kPhraseFeatureCount; ++f) {
    double sum = 0.0;
    for (size_t p = 0; p < phrases.size(); ++p) {
      double x = phrases[p][f];
      if (!std::isfinite(x)) {
        return MakeError(ErrorCode::kData, "", "phrase " + std::to_string(p),
                         std::string("feature ") + PhraseFeatureNames()[f] + " is not finite");
      }
      sum += x;
    }
    double mean = sum / n, sum2 = 0.0;
    for (const PhraseFeatures& p : phrases) sum2 += (p[f] - mean) * (p[f] - mean);
    double std = std::sqrt(sum2 / n);
    norm.mean[f] = mean;
    norm.scale[f] = std >= kMinStd ? std : 1.0;
  }
  return norm;
}

Status FeatureNormalizer::Validate() const {
  for (size_t f = 0; f < kPhraseFeatureCount; ++f) {
    if (!std::isfinite(mean[f]) || !std::isfinite(scale[f]) || !(scale[f] > 0.0)) {
      return MakeError(ErrorCode::kInvalidArgument, "",
                       std::string("feature ") + PhraseFeatureNames()[f],
                       "normaliser needs a finite mean and a positive scale");
    }
  }
  return Status::Ok();
}

PhraseFeatures FeatureNormalizer::Apply(const PhraseFeatures& features) const {
  PhraseFeatures out;
  for (size_t f = 0; f < kPhraseFeatureCount; ++f) {
    out.values[f] = (features[f] - mean[f]) / scale[f];
  }
  return out;
}

std::vector<double> ResampleLinear(const std::vector<double>& values, int length) {
  HM_ASSERT(!values.empty() && length >= 1);
  std::vector<double> out(static_cast<size_t>(length));
  const double last = static_cast<double>(values.size() - 1);
  for (int j = 0; j < length; ++j) {
    double x = length == 1 ? 0.5 * last : last * j / (length - 1);
    auto i = std::min(static_cast<size_t>(x), values.size() - 1);
    size_t i1 = std::min(i + 1, values.size() - 1);
    double w = x - static_cast<double>(i);
    out[static_cast<size_t>(j)] = values[i] * (1.0 - w) + values[i1] * w;
  }
  return out;
}

SegmentFeatures SegmentFeaturesOf(const Segmentation& segmentation, size_t segment,
                                  int contour_length) {
  HM_ASSERT(segment < segmentation.segments().size() && contour_length >= 1);
  const Segment& g = segmentation.segments()[segment];
  int64_t phrase = PhraseIndex(segmentation, segment);
  HM_ASSERT(phrase >= 0);
  double reference = PhraseFeaturesOf(segmentation, static_cast<size_t>(phrase))[kF0Mean];
  std::vector<double> semitones;
  semitones.reserve(static_cast<size_t>(g.voiced_length()));
  for (int64_t i = g.begin; i < g.voiced_end; ++i) {
    semitones.push_back(SemitonesOf(segmentation.pitch().f0_hz(i)) - reference);
  }
  SegmentFeatures out;
  out.contour = ResampleLinear(semitones, contour_length);
  out.voiced_frames = g.voiced_length();
  out.tail_frames = g.tail_length();
  out.voiced_s = segmentation.seconds(out.voiced_frames);
  out.tail_s = segmentation.seconds(out.tail_frames);
  return out;
}

double MeanVoicedFrames(const std::vector<const Segmentation*>& recordings) {
  double sum = 0.0;
  int64_t count = 0;
  for (const Segmentation* s : recordings) {
    for (const Segment& g : s->segments()) {
      sum += static_cast<double>(g.voiced_length());
      ++count;
    }
  }
  return count > 0 ? sum / static_cast<double>(count) : 0.0;
}

}  // namespace headmotion::prosody
