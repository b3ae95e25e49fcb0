#include "headmotion/synthesis/matching.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <utility>

#include "headmotion/prosody/analysis.h"

namespace headmotion::synthesis {

namespace {

// The matching features of analysed speech, with the database's normaliser and contour length.
InputAnalysis WithFeatures(prosody::SpeechAnalysis speech, const database::Database& db) {
  InputAnalysis in{.pitch = std::move(speech.pitch),
                   .segmentation = std::move(speech.segmentation),
                   .phrase_features = {},
                   .segments = {},
                   .duration_s = 0.0};
  in.duration_s = in.pitch.duration_s;
  for (const prosody::PhraseFeatures& f : prosody::AllPhraseFeatures(in.segmentation)) {
    in.phrase_features.push_back(db.build().normalizer.Apply(f));
  }
  for (size_t s = 0; s < in.segmentation.segments().size(); ++s) {
    in.segments.push_back(prosody::SegmentFeaturesOf(in.segmentation, s, db.contour_length()));
  }
  return in;
}

// The mean intensity (dB) of the voiced frames [begin, voiced_end) of `segments`; 0 without.
template <typename Intensity>
double MeanVoicedIntensity(int64_t first, int64_t count, Intensity&& intensity,
                           const std::vector<std::pair<int64_t, int64_t>>& voiced) {
  double sum = 0.0, n = 0.0;
  for (int64_t k = first; k < first + count; ++k) {
    const auto [b, e] = voiced[static_cast<size_t>(k - first)];
    for (int64_t i = b; i < e; ++i) {
      sum += intensity(i);
      n += 1.0;
    }
  }
  return n > 0.0 ? sum / n : 0.0;
}

// The intensity of frames [begin, end) relative to `reference`, resampled to `length` points.
template <typename Intensity>
std::vector<double> IntensityContour(int64_t begin, int64_t end, double reference, int length,
                                     Intensity&& intensity) {
  std::vector<double> v;
  for (int64_t i = begin; i < end; ++i) v.push_back(intensity(i) - reference);
  if (v.empty()) v.push_back(0.0);
  return prosody::ResampleLinear(v, length);
}

}  // namespace

Result<InputAnalysis> AnalyzeInputPitch(pitch::PitchTrack track, const database::Database& db) {
  Result<prosody::SpeechAnalysis> speech =
      prosody::AnalyzeSpeechPitch(std::move(track), db.build().params.speech());
  if (!speech) return speech.error();
  return WithFeatures(std::move(*speech), db);
}

Result<InputAnalysis> AnalyzeInput(const audio::Signal& signal, const database::Database& db) {
  Result<prosody::SpeechAnalysis> speech =
      prosody::AnalyzeSpeech(signal, db.build().params.speech());
  if (!speech) return speech.error();
  return WithFeatures(std::move(*speech), db);
}

Result<InputAnalysis> AnalyzeInputFile(const std::string& audio_path, const database::Database& db,
                                       const pitch::FileTrackOptions& options) {
  Result<prosody::SpeechAnalysis> speech =
      prosody::AnalyzeSpeechFile(audio_path, db.build().params.speech(), options);
  if (!speech) return speech.error();
  return WithFeatures(std::move(*speech), db);
}

PhraseIndex PhraseIndex::Build(const database::Database& db, const Direction* direction) {
  PhraseIndex index;
  for (size_t p = 0; p < db.phrase_count(); ++p) {
    const database::PhraseRecord rec = db.phrase(p);
    if (direction != nullptr && !direction->allows(rec.take)) continue;
    bool usable = false;
    for (int64_t s = rec.first_segment; s < rec.first_segment + rec.segment_count && !usable; ++s) {
      usable = db.segment(static_cast<size_t>(s)).usable();
    }
    if (!usable) continue;
    index.phrases.push_back(static_cast<int64_t>(p));
    index.features.push_back(db.normalized_phrase_features(p));
  }
  return index;
}

std::vector<PhraseMatch> NearestPhrases(const PhraseIndex& index,
                                        const prosody::PhraseFeatures& normalized,
                                        const MatchParams& params) {
  std::vector<PhraseMatch> all(index.phrases.size());
  for (size_t i = 0; i < index.phrases.size(); ++i) {
    double d2 = 0.0;
    for (size_t k = 0; k < prosody::kPhraseFeatureCount; ++k) {
      const bool level = k == prosody::kF0Min || k == prosody::kF0Max || k == prosody::kF0Mean;
      const double d = index.features[i][k] - normalized[k];
      d2 += (level ? params.f0_level_weight : 1.0) * d * d;
    }
    all[i] = {index.phrases[i], d2};
  }
  const auto less = [](const PhraseMatch& a, const PhraseMatch& b) {
    return a.distance < b.distance || (a.distance == b.distance && a.phrase < b.phrase);
  };
  const size_t keep =
      params.phrases <= 0 ? all.size() : std::min(all.size(), static_cast<size_t>(params.phrases));
  std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(keep), all.end(), less);
  all.resize(keep);
  for (PhraseMatch& m : all) m.distance = std::sqrt(m.distance);
  return all;
}

std::vector<PhraseMatch> NearestPhrases(const database::Database& db,
                                        const prosody::PhraseFeatures& normalized,
                                        const MatchParams& params) {
  return NearestPhrases(PhraseIndex::Build(db), normalized, params);
}

std::vector<std::vector<Candidate>> MatchSegments(const database::Database& db,
                                                  const InputAnalysis& input, size_t phrase,
                                                  const std::vector<PhraseMatch>& near,
                                                  const SynthesisParams& params,
                                                  const Direction* direction) {
  const prosody::Phrase& ph = input.segmentation.phrases()[phrase];
  const double c = params.match.c;
  const auto n_keep = static_cast<size_t>(std::max(1, params.match.candidates));
  std::vector<std::vector<Candidate>> out;
  const auto less = [](const Candidate& a, const Candidate& b) {
    return a.cost < b.cost || (a.cost == b.cost && a.segment < b.segment);
  };
  // Energy: intensity contours relative to each phrase's mean voiced intensity.
  const bool energy = params.match.energy_weight > 0.0;
  const int length = db.contour_length();
  auto input_intensity = [&](int64_t i) {
    return static_cast<double>(input.pitch.frames[static_cast<size_t>(i)].intensity_db);
  };
  std::vector<std::pair<int64_t, int64_t>> voiced;
  double input_reference = 0.0;
  if (energy) {
    for (int64_t s = ph.first_segment; s < ph.first_segment + ph.segment_count; ++s) {
      const prosody::Segment& g = input.segmentation.segments()[static_cast<size_t>(s)];
      voiced.emplace_back(g.begin, g.voiced_end);
    }
    input_reference =
        MeanVoicedIntensity(ph.first_segment, ph.segment_count, input_intensity, voiced);
  }
  std::unordered_map<int64_t, double> db_reference;  // Per database phrase.
  for (int64_t s = ph.first_segment; s < ph.first_segment + ph.segment_count; ++s) {
    const prosody::SegmentFeatures& in = input.segments[static_cast<size_t>(s)];
    const prosody::Segment& seg = input.segmentation.segments()[static_cast<size_t>(s)];
    const double in_voiced = static_cast<double>(in.voiced_frames);
    const double in_length = static_cast<double>(seg.length());
    const std::vector<double> in_energy =
        energy
            ? IntensityContour(seg.begin, seg.voiced_end, input_reference, length, input_intensity)
            : std::vector<double>();
    std::vector<Candidate> list;
    for (size_t rank = 0; rank < near.size(); ++rank) {
      const database::PhraseRecord rec = db.phrase(static_cast<size_t>(near[rank].phrase));
      for (int64_t d = rec.first_segment; d < rec.first_segment + rec.segment_count; ++d) {
        const database::SegmentRecord ds = db.segment(static_cast<size_t>(d));
        if (!ds.usable() || (direction != nullptr && !direction->allows(ds.take))) continue;
        std::span<const float> contour = db.contour(static_cast<size_t>(d));
        double ss = 0.0;
        for (size_t j = 0; j < contour.size(); ++j) {
          const double diff = static_cast<double>(contour[j]) - in.contour[j];
          ss += diff * diff;
        }
        Candidate cand;
        cand.segment = d;
        cand.phrase_rank = static_cast<int64_t>(rank);
        cand.phrase_distance = near[rank].distance;
        cand.pdist = std::sqrt(ss / static_cast<double>(contour.size()));
        cand.ldist = std::abs(static_cast<double>(ds.voiced_length()) - in_voiced) / in_voiced;
        cand.dtotal = c * cand.pdist + (1.0 - c) * cand.ldist;
        cand.tail_dist =
            std::abs(static_cast<double>(ds.tail_length()) - static_cast<double>(in.tail_frames)) /
            in_length;
        cand.cost = cand.dtotal + params.path.tail_weight * cand.tail_dist;
        if (energy) {
          const auto t = static_cast<size_t>(ds.take);
          auto db_intensity = [&](int64_t i) { return db.intensity_db(t, i); };
          auto [it, added] = db_reference.try_emplace(ds.phrase, 0.0);
          if (added) {
            const database::PhraseRecord pr = db.phrase(static_cast<size_t>(ds.phrase));
            std::vector<std::pair<int64_t, int64_t>> v;
            for (int64_t k = pr.first_segment; k < pr.first_segment + pr.segment_count; ++k) {
              const database::SegmentRecord r = db.segment(static_cast<size_t>(k));
              v.emplace_back(r.begin, r.voiced_end);
            }
            it->second = MeanVoicedIntensity(pr.first_segment, pr.segment_count, db_intensity, v);
          }
          const std::vector<double> e =
              IntensityContour(ds.begin, ds.voiced_end, it->second, length, db_intensity);
          double se = 0.0;
          for (size_t j = 0; j < e.size(); ++j) se += (e[j] - in_energy[j]) * (e[j] - in_energy[j]);
          cand.edist = std::sqrt(se / static_cast<double>(e.size()));
          cand.cost += params.match.energy_weight * cand.edist;
        }
        if (direction != nullptr && direction->biases()) {
          cand.style = direction->StyleCostOf(ds.take);
          cand.activity = direction->ActivityCostOf(d);
          cand.cost += cand.style + cand.activity;
        }
        list.push_back(cand);
      }
    }
    const size_t keep = std::min(n_keep, list.size());
    std::partial_sort(list.begin(), list.begin() + static_cast<std::ptrdiff_t>(keep), list.end(),
                      less);
    list.resize(keep);
    out.push_back(std::move(list));
  }
  return out;
}

}  // namespace headmotion::synthesis
