// headmotion synthesis, matching: new speech analysed exactly as the database was, and the
// two matching stages of Chuang & Bregler's section 3.2.2.
//   AnalyzeInput: pitch with the database's pitch parameters, cleaning and segmentation with
//     its segmentation parameters, phrase features normalised with its normaliser, segment
//     contours at its contour length.
//   NearestPhrases (stage 1): the M database phrases nearest to an input phrase.
//   MatchSegments (stage 2): for each input segment of the phrase, the N best usable
//     segments of those phrases by Dtotal = c * Pdist + (1 - c) * Ldist, with the segment cost
//     S = Dtotal + tail term; with a coupling model, the best MatchParams::coupling_pool of
//     them also pay for moving unlike the motion it predicts (coupling.h).
//
//   Result<InputAnalysis> in = AnalyzeInput(signal, db);
//   for (size_t p = 0; p < in->segmentation.phrases().size(); ++p) {
//     std::vector<PhraseMatch> near = NearestPhrases(db, in->phrase_features[p], params.match);
//     std::vector<std::vector<Candidate>> lattice = MatchSegments(db, *in, p, near, params);
//   }
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "headmotion/audio/decode.h"
#include "headmotion/database/database.h"
#include "headmotion/pitch/tracker.h"
#include "headmotion/prosody/features.h"
#include "headmotion/prosody/segmentation.h"
#include "headmotion/synthesis/coupling.h"
#include "headmotion/synthesis/direction.h"
#include "headmotion/synthesis/params.h"

namespace headmotion::synthesis {

struct InputAnalysis {
  pitch::PitchTrack pitch;
  prosody::Segmentation segmentation;
  std::vector<prosody::PhraseFeatures> phrase_features;  // Normalised with the database's.
  std::vector<prosody::SegmentFeatures> segments;        // Contours at its contour length.
  double duration_s = 0.0;                               // Of the audio.
};

// Speech analysed by prosody::AnalyzeSpeech* with the database's pitch and segmentation
// parameters (BuildParams::speech), then its matching features.
// Fails when the signal is shorter than one pitch window or does not suit the database's
// pitch parameters (e.g. a sample rate whose Nyquist frequency lies below the ceiling).
Result<InputAnalysis> AnalyzeInput(const audio::Signal& signal, const database::Database& db);
// The same from a file of any length (pitch tracked from a stream); errors name the file.
Result<InputAnalysis> AnalyzeInputFile(const std::string& audio_path, const database::Database& db,
                                       const pitch::FileTrackOptions& options = {});
// The same from a pitch track made with the database's pitch parameters.
Result<InputAnalysis> AnalyzeInputPitch(pitch::PitchTrack track, const database::Database& db);
// The same with other cleaning and segmentation parameters (DirectedSegmentation).
Result<InputAnalysis> AnalyzeInputPitch(pitch::PitchTrack track, const database::Database& db,
                                        const prosody::SegmentationParams& segmentation);

struct PhraseMatch {
  int64_t phrase = 0;     // Database phrase.
  double distance = 0.0;  // Euclidean distance of the normalised features.
};

// The database's phrases with at least one usable segment and their normalised features,
// gathered once per database (stage 1 scans it for every input phrase).
struct PhraseIndex {
  std::vector<int64_t> phrases;                   // Database phrase indices.
  std::vector<prosody::PhraseFeatures> features;  // Normalised, one per entry.
  // With a restricting `direction` (a style without a weight), only the phrases of the styled
  // takes.
  static PhraseIndex Build(const database::Database& db, const Direction* direction = nullptr);
};

// Stage 1: the `params.phrases` nearest phrases (all when 0 or more than exist) that have at
// least one usable segment, nearest first; ties by phrase index.
std::vector<PhraseMatch> NearestPhrases(const PhraseIndex& index,
                                        const prosody::PhraseFeatures& normalized,
                                        const MatchParams& params);
// The same, building the index on the way (for one query).
std::vector<PhraseMatch> NearestPhrases(const database::Database& db,
                                        const prosody::PhraseFeatures& normalized,
                                        const MatchParams& params);

// One stage-2 candidate for an input segment, with every term of its segment cost.
struct Candidate {
  int64_t segment = 0;      // Database segment.
  int64_t phrase_rank = 0;  // Rank of its phrase in stage 1 (0 = nearest).
  double phrase_distance = 0.0;
  double pdist = 0.0;      // RMS contour difference (semitones).
  double ldist = 0.0;      // Relative pitch-segment length difference.
  double dtotal = 0.0;     // c * pdist + (1 - c) * ldist.
  double tail_dist = 0.0;  // |tail_db - tail_in| / input segment length.
  double style = 0.0;      // Direction::StyleCostOf its take (0 without --style-weight).
  double activity = 0.0;   // Direction::ActivityCostOf the segment (0 at activity 1).
  double coupling = 0.0;   // coupling_weight * (1 - agreement with the predicted motion).
  double cost = 0.0;       // S = dtotal + tail_weight * tail_dist + style + activity + coupling.
};

// Stage 2 for every segment of input phrase `phrase`: per segment the `params.match.candidates`
// lowest-cost candidates, lowest first, ties by segment index. `coupling` and `predicted`
// (CouplingModel::Predict of the input): the coupling term; none when either is missing. Every list
// is non-empty when `near` holds a phrase with a usable segment (of a take `direction` allows).
// `direction`: params.direction prepared (PrepareDirection); null for every take at no extra cost.
std::vector<std::vector<Candidate>> MatchSegments(const database::Database& db,
                                                  const InputAnalysis& input, size_t phrase,
                                                  const std::vector<PhraseMatch>& near,
                                                  const SynthesisParams& params,
                                                  const Direction* direction = nullptr,
                                                  const CouplingModel* coupling = nullptr,
                                                  std::span<const float> predicted = {});

}  // namespace headmotion::synthesis
