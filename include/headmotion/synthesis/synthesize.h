// headmotion synthesis: speech in, head motion out (Chuang & Bregler, section 3.2).
//
//   1. AnalyzeInput: pitch, cleaning, segments and phrases exactly as the database was built.
//   2. Per input phrase: stage 1 (NearestPhrases), stage 2 (MatchSegments), the Viterbi path
//      (BuildLattice, RunForward, Backtrack), searched again while it reuses a recorded
//      segment within PathParams::repeat_window_s.
//   3. Joining on the input's 120 Hz timeline: idle sway everywhere, each phrase's chosen
//      segments laid on it (PlacePhrase), seams smoothed; then the output rate, intensity,
//      still head and translation options (ToOutput).
// The result carries the motion and an Explanation of every choice and cost term.
// Recordings longer than the pitch tracker reads whole (pitch::FileTrackOptions::
// whole_below_s, 600 s) are synthesised in parts cut in pauses (SynthesizeFileInParts);
// SynthesizeToFile writes them as they come, so that hours of audio take the memory of minutes.
//
//   Result<database::Database> db = database::Database::Open(path);
//   SynthesisParams params;                 // defaults: docs/synthesis.md
//   params.output.fps = 30;
//   Result<Explanation> ex = SynthesizeToFile("speech.wav", *db, params, "speech.bvh");
//   // or in memory: Result<SynthesisResult> r = SynthesizeFile("speech.wav", *db, params);
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "headmotion/audio/decode.h"
#include "headmotion/database/database.h"
#include "headmotion/motion/export.h"
#include "headmotion/motion/head_track.h"
#include "headmotion/pitch/tracker.h"
#include "headmotion/synthesis/cues.h"
#include "headmotion/synthesis/matching.h"
#include "headmotion/synthesis/params.h"
#include "headmotion/synthesis/path.h"

namespace headmotion::synthesis {

// Why one input segment moved as it did.
struct SegmentChoice {
  int64_t input_segment = 0;
  int64_t input_phrase = 0;
  double begin_s = 0.0;  // Input segment on the audio (s).
  double end_s = 0.0;
  double voiced_s = 0.0;
  double tail_s = 0.0;
  Candidate chosen;           // Database segment and its stage-2 terms.
  int candidate_rank = 0;     // Its rank among the N candidates (0 = best S).
  std::string take;           // Database take id.
  double take_begin_s = 0.0;  // The segment on the take's audio (s).
  double take_end_s = 0.0;
  TransitionTerms transition;  // From the previous segment of the phrase (zero for the first).
  double extra_cost = 0.0;     // Repeat penalties from earlier phrases and variant noise.
  double path_cost = 0.0;      // Accumulated alpha S + beta G + extra up to here.
};

struct PhraseChoice {
  int64_t input_phrase = 0;
  double begin_s = 0.0;
  double end_s = 0.0;
  std::vector<PhraseMatch> nearest;  // Stage 1.
  double path_cost = 0.0;
  int search_passes = 1;  // Viterbi runs (more when reuse was penalised).
  // Recorded motion played before the first and after the last segment (JoinParams::lead_in_s,
  // lead_out_s), from the same takes as those segments.
  double lead_in_s = 0.0;
  double lead_out_s = 0.0;
};

// What became of one cue (SynthesisOptions::cues).
struct CueOutcome {
  double time_s = 0.0;
  CueKind kind = CueKind::kNod;
  std::string where;  // Where the cue was read ("line 3", "/cues/2").
  // A nod, shake or tilt that the chosen motion already held (nothing blended in).
  bool recorded = false;
};

struct Explanation {
  std::string database;
  SynthesisParams params;
  double duration_s = 0.0;
  int64_t frames = 0;  // Of the motion (at params.output.fps).
  std::vector<PhraseChoice> phrases;
  std::vector<SegmentChoice> segments;
  std::vector<std::string> warnings;
  // Where SynthesizeFileInParts cut the recording (s); empty for one part.
  std::vector<double> part_cuts_s;
  std::vector<CueOutcome> cues;  // In time order.
};

struct SynthesisResult {
  motion::HeadTrack motion;
  Explanation explanation;
};

// Ablations of the method, for the evaluation.
enum class SearchMode {
  kViterbi,  // The method: the best path through the lattice.
  kGreedy,   // Each segment's best candidate alone (no transition costs).
};

// How SynthesizeFileInParts cuts a recording.
struct PartParams {
  // Nominal length of a part (s). Each part is segmented, matched and joined on its own; its
  // motion continues from the previous part's last frame.
  double part_s = 300.0;
  // The cut lies in the longest unvoiced stretch within this distance (s) of the nominal
  // end, at its middle, so that a pause, not a phrase, is cut.
  double search_s = 30.0;
  bool keep_explanation = true;  // False: the explanation holds warnings only.
};

struct SynthesisOptions {
  SearchMode search = SearchMode::kViterbi;
  // Stage 1's index of the database, when the caller keeps one for many inputs; built per
  // call otherwise. Must come from the same database.
  const PhraseIndex* index = nullptr;
  // The database's coupling model (CouplingModel::Fit), likewise kept by a caller for many
  // inputs; fitted per call otherwise (when match.coupling_weight > 0).
  const CouplingModel* coupling = nullptr;
  // How SynthesizeFile and SynthesizeToFile read a file (Synthesize and SynthesizeSignal do
  // not use them). file.whole_below_s is the one threshold of both how pitch is tracked and
  // how the file is synthesised: a file up to that long whole, a longer one in `parts`.
  pitch::FileTrackOptions file = {};
  PartParams parts = {};
  // SynthesizeToFile's output format; empty: by the output path's extension.
  std::optional<motion::OutputFormat> output_format = std::nullopt;
  // Cues at times of the audio (synth --cues; cues.h), or none. Checked against the audio's
  // length (CheckCues) before any analysis of the motion: a cue outside it or two that
  // overlap fail the synthesis, naming the cue.
  const CueList* cues = nullptr;
  CueParams cue_params = {};
};

// Fails on invalid parameters; an input without voiced speech gives idle motion of the right
// length with a warning in the explanation.
Result<SynthesisResult> Synthesize(const InputAnalysis& input, const database::Database& db,
                                   const SynthesisParams& params,
                                   const SynthesisOptions& options = {});
Result<SynthesisResult> SynthesizeSignal(const audio::Signal& signal, const database::Database& db,
                                         const SynthesisParams& params,
                                         const SynthesisOptions& options = {});
// A file of any length, in memory: whole, or in parts (SynthesizeFileInParts, the parts
// joined) when longer than options.file.whole_below_s. The translation is the offset from
// the neutral position, as from Synthesize (AddNeckOffset places it on the neck). Errors
// name the file.
Result<SynthesisResult> SynthesizeFile(const std::string& audio_path, const database::Database& db,
                                       const SynthesisParams& params,
                                       const SynthesisOptions& options = {});

// What `headmotion synth` writes: the motion of SynthesizeFile, with the neck offset added
// (AddNeckOffset), in options.output_format or else the format of `output_path`'s extension
// (motion/export.h), written
// atomically. A file longer than options.file.whole_below_s is synthesised and written part
// by part (memory independent of its length); then the explanation holds warnings only unless
// options.parts.keep_explanation. Fails before any analysis on an output path without a
// supported extension or invalid export options. Errors name the file.
Result<Explanation> SynthesizeToFile(const std::string& audio_path, const database::Database& db,
                                     const SynthesisParams& params, const std::string& output_path,
                                     const motion::ExportOptions& export_options = {},
                                     const SynthesisOptions& options = {});

// Synthesised translation is an offset from the neutral head position; a written file holds
// the head's position relative to its parent joint, as a captured take's does, so the neck's
// rest offset (options.neck_offset_m, along +Y) is added to every frame's translation.
void AddNeckOffset(motion::HeadTrack& track, const motion::ExportOptions& options);

// Receives a head track in consecutive parts, in order (SynthesizeFileInParts).
class TrackSink {
 public:
  virtual ~TrackSink() = default;
  // Once, before any part: the whole track's frame count and rate.
  virtual Status Begin(int64_t frames, double fps) = 0;
  // The next frames; part.start_time_s is the time of its first frame.
  virtual Status Append(const motion::HeadTrack& part) = 0;
};

// Synthesises a recording of any length part by part (cut by `parts`; options.parts is not
// used) into `sink`: pitch is tracked as a stream (pitch::PitchFileStream, read with
// options.file), so that memory holds one part's samples, frames and motion, independent of
// the duration. A recording no longer than one part gives the motion of a whole synthesis. Returns
// the explanation of every part, segment and phrase numbers counted over the whole recording.
// Errors name the file.
Result<Explanation> SynthesizeFileInParts(const std::string& audio_path,
                                          const database::Database& db,
                                          const SynthesisParams& params, const PartParams& parts,
                                          TrackSink& sink, const SynthesisOptions& options = {});

// The explanation as JSON (docs/synthesis.md describes the fields).
std::string ExplanationToJson(const Explanation& explanation);

}  // namespace headmotion::synthesis
