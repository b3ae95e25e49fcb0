#include "headmotion/synthesis/matching.h"

#include <algorithm>
#include <cmath>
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

}  // namespace

Result<InputAnalysis> AnalyzeInputPitch(pitch::PitchTrack track, const database::Database& db) {
  return AnalyzeInputPitch(std::move(track), db, db.build().params.segmentation);
}

Result<InputAnalysis> AnalyzeInputPitch(pitch::PitchTrack track, const database::Database& db,
                                        const prosody::SegmentationParams& segmentation) {
  prosody::SpeechParams params = db.build().params.speech();
  params.segmentation = segmentation;
  Result<prosody::SpeechAnalysis> speech = prosody::AnalyzeSpeechPitch(std::move(track), params);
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

std::vector<std::vector<Candidate>> MatchSegments(
    const database::Database& db, const InputAnalysis& input, size_t phrase,
    const std::vector<PhraseMatch>& near, const SynthesisParams& params, const Direction* direction,
    const CouplingModel* coupling, std::span<const float> predicted) {
  const bool coupled = coupling != nullptr && coupling->fitted() &&
                       params.match.coupling_weight > 0.0 && !predicted.empty();
  const prosody::Phrase& ph = input.segmentation.phrases()[phrase];
  const double c = params.match.c;
  const auto n_keep = static_cast<size_t>(std::max(1, params.match.candidates));
  std::vector<std::vector<Candidate>> out;
  const auto less = [](const Candidate& a, const Candidate& b) {
    return a.cost < b.cost || (a.cost == b.cost && a.segment < b.segment);
  };
  for (int64_t s = ph.first_segment; s < ph.first_segment + ph.segment_count; ++s) {
    const prosody::SegmentFeatures& in = input.segments[static_cast<size_t>(s)];
    const prosody::Segment& seg = input.segmentation.segments()[static_cast<size_t>(s)];
    const double in_voiced = static_cast<double>(in.voiced_frames);
    const double in_length = static_cast<double>(seg.length());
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
        if (direction != nullptr && direction->biases()) {
          cand.style = direction->StyleCostOf(ds.take);
          cand.activity = direction->ActivityCostOf(d);
          cand.cost += cand.style + cand.activity;
        }
        list.push_back(cand);
      }
    }
    if (coupled) {
      // The coupling ranks the pool of the best candidates by the rest of the cost.
      const size_t pool = std::min(
          list.size(), static_cast<size_t>(std::max<int64_t>(params.match.coupling_pool, n_keep)));
      std::partial_sort(list.begin(), list.begin() + static_cast<std::ptrdiff_t>(pool), list.end(),
                        less);
      list.resize(pool);
      const std::span<const float> want = predicted.subspan(
          static_cast<size_t>(s) * CouplingModel::kDescriptor, CouplingModel::kDescriptor);
      for (Candidate& cand : list) {
        cand.coupling = params.match.coupling_weight *
                        (1.0 - coupling->Agreement(want, coupling->Recorded(cand.segment)));
        cand.cost += cand.coupling;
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
