#include "headmotion/synthesis/synthesize.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <unordered_map>

#include "headmotion/core/random.h"
#include "headmotion/core/text.h"
#include "headmotion/synthesis/join.h"
#include "synthesis/rotation.h"

namespace headmotion::synthesis {

namespace {

// Given once per input, whether it was synthesised whole or in parts.
constexpr const char* kNoSpeechWarning = "no voiced speech found: the motion is idle sway only";

// What one part of a recording passes to the next (SynthesizeFileInParts).
struct Continuation {
  int64_t part = 0;  // Parts synthesised so far.
  // The previous part's last frame and its change from the frame before.
  Eigen::Vector3d phi = Eigen::Vector3d::Zero(), position = Eigen::Vector3d::Zero();
  Eigen::Vector3d phi_step = Eigen::Vector3d::Zero(), position_step = Eigen::Vector3d::Zero();
  // Recorded segments used so far, with the time (s) they were last used.
  std::unordered_map<int64_t, double> used;
  bool last = true;  // No part follows the one being synthesised.
};

// Offsets the start of `curve` so that its frame 0 lies one frame's change on from the
// previous part's last frame, the offset fading over `fade` frames.
void ContinueFrom(const Continuation& carry, double fade, MotionCurve& curve) {
  const Eigen::Vector3d d_phi = carry.phi + carry.phi_step - curve.phi[0];
  const Eigen::Vector3d d_pos = carry.position + carry.position_step - curve.position[0];
  fade = std::max(1.0, fade);
  for (int64_t i = 0; i < curve.size() && static_cast<double>(i) < fade; ++i) {
    const double g = RaisedCosineDecay(static_cast<double>(i) / fade);
    curve.phi[static_cast<size_t>(i)] += g * d_phi;
    curve.position[static_cast<size_t>(i)] += g * d_pos;
  }
}

// The seed of part `part`: the caller's for the first, a different stream for each later one.
uint64_t PartSeed(uint64_t seed, int64_t part) {
  if (part == 0) return seed;
  SplitMix64 mix(seed ^ (static_cast<uint64_t>(part) * 0x9e3779b97f4a7c15ULL));
  return mix.Next();
}

// One input phrase's stage-2 candidates and what the path search adds to them.
struct PhraseLattice {
  std::vector<std::vector<Candidate>> candidates;  // Per input segment.
  std::vector<std::vector<SegmentEnds>> ends;      // Of each candidate.
  std::vector<std::vector<double>> extra;          // Repeat penalties and variant noise.
  std::vector<double> start_s;                     // Each input segment's start (s).
};

// The ends of every candidate and each input segment's start time; false when a segment has
// no candidate (no database segment with motion to match).
bool PrepareLattice(const database::Database& db, const prosody::Segmentation& seg,
                    const prosody::Phrase& ph, PhraseLattice& pl) {
  bool complete = !pl.candidates.empty();
  for (const auto& c : pl.candidates) complete = complete && !c.empty();
  if (!complete) return false;
  const size_t k_count = pl.candidates.size();
  pl.ends.resize(k_count);
  for (size_t k = 0; k < k_count; ++k) {
    for (const Candidate& c : pl.candidates[k]) pl.ends[k].push_back(EndsOf(db, c.segment));
    pl.start_s.push_back(
        seg.pitch().time_s(seg.segments()[static_cast<size_t>(ph.first_segment) + k].begin));
  }
  return true;
}

// Node costs beyond S: Gumbel noise for a variant (seed != 0) and the repeat penalty for a
// recorded segment used within the window before (earlier phrases and parts).
void AddExtraCosts(const std::unordered_map<int64_t, double>& used, const PathParams& params,
                   bool variant, SplitMix64& noise, PhraseLattice& pl) {
  pl.extra.assign(pl.candidates.size(), {});
  for (size_t k = 0; k < pl.candidates.size(); ++k) {
    for (size_t i = 0; i < pl.candidates[k].size(); ++i) {
      double e = variant ? -params.variation * noise.Gumbel() : 0.0;
      auto it = used.find(pl.ends[k][i].source);
      if (it != used.end() && pl.start_s[k] - it->second < params.repeat_window_s) {
        e += params.repeat_penalty;
      }
      pl.extra[k].push_back(e);
    }
  }
}

// Cues: a candidate that does not hold the gesture a cue asks for at its time pays for it.
void AddCueCosts(const PreparedCues& cues, const database::Database& db,
                 const prosody::Segmentation& seg, const prosody::Phrase& ph, PhraseLattice& pl) {
  for (size_t k = 0; k < pl.candidates.size(); ++k) {
    const prosody::Segment& in = seg.segments()[static_cast<size_t>(ph.first_segment) + k];
    const double end_s = seg.pitch().time_s(in.end - 1) + seg.step_s();
    for (size_t i = 0; i < pl.candidates[k].size(); ++i) {
      pl.extra[k][i] += CueNodeCost(cues, db, pl.candidates[k][i].segment, pl.start_s[k], end_s);
    }
  }
}

// Each segment's lowest-cost node alone (SearchMode::kGreedy).
std::vector<int> GreedyPath(const Lattice& lattice) {
  std::vector<int> path(lattice.node.size(), 0);
  for (size_t k = 0; k < lattice.node.size(); ++k) {
    for (size_t i = 1; i < lattice.node[k].size(); ++i) {
      if (lattice.node[k][i] < lattice.node[k][static_cast<size_t>(path[k])]) {
        path[k] = static_cast<int>(i);
      }
    }
  }
  return path;
}

// Penalises the later use of a recorded segment that `path` takes twice within the window
// (further apart than neighbours); false when there is none.
bool PenaliseReuse(const std::vector<int>& path, const PathParams& params, PhraseLattice& pl) {
  bool changed = false;
  for (size_t k = 2; k < pl.candidates.size(); ++k) {
    const SegmentEnds& e = pl.ends[k][static_cast<size_t>(path[k])];
    for (size_t j = 0; j + 1 < k; ++j) {
      if (pl.ends[j][static_cast<size_t>(path[j])].source == e.source &&
          pl.start_s[k] - pl.start_s[j] < params.repeat_window_s) {
        pl.extra[k][static_cast<size_t>(path[k])] += params.repeat_penalty;
        changed = true;
        break;
      }
    }
  }
  return changed;
}

// The chosen candidate per input segment: the Viterbi path, searched again while it reuses a
// recorded segment within the window (at most repeat_passes times); `passes` counts the runs.
std::vector<int> SearchPath(const database::Database& db, const PathParams& params,
                            SearchMode search, PhraseLattice& pl, int& passes) {
  for (int pass = 0;; ++pass) {
    passes = pass + 1;
    const Lattice lattice = BuildLattice(db, pl.candidates, params, pl.extra);
    if (search == SearchMode::kGreedy) return GreedyPath(lattice);
    std::vector<int> path = Backtrack(RunForward(lattice));
    if (pass >= params.repeat_passes || !PenaliseReuse(path, params, pl)) return path;
  }
}

// The explanation of each chosen segment (appended to `ex`), its placement on the input
// timeline, and the recorded segments' last use in `used`; returns the path cost.
double RecordChoices(const database::Database& db, const prosody::Segmentation& seg,
                     const prosody::Phrase& ph, size_t p, const PhraseLattice& pl,
                     const std::vector<int>& path, const PathParams& params,
                     std::unordered_map<int64_t, double>& used, Explanation& ex,
                     std::vector<Placement>& placements) {
  const double step = seg.step_s();
  double cost = 0.0;
  for (size_t k = 0; k < pl.candidates.size(); ++k) {
    const auto i = static_cast<size_t>(path[k]);
    const Candidate& c = pl.candidates[k][i];
    const int64_t s = ph.first_segment + static_cast<int64_t>(k);
    const prosody::Segment& in = seg.segments()[static_cast<size_t>(s)];
    SegmentChoice sc;
    sc.input_segment = s;
    sc.input_phrase = static_cast<int64_t>(p);
    sc.begin_s = seg.pitch().time_s(in.begin);
    sc.end_s = seg.pitch().time_s(in.end - 1) + step;
    sc.voiced_s = seg.seconds(in.voiced_length());
    sc.tail_s = seg.seconds(in.tail_length());
    sc.chosen = c;
    sc.candidate_rank = path[k];
    const database::SegmentRecord rec = db.segment(static_cast<size_t>(c.segment));
    sc.take = db.take(static_cast<size_t>(rec.take)).id;
    sc.take_begin_s = db.time_s(static_cast<size_t>(rec.take), rec.begin);
    sc.take_end_s = db.time_s(static_cast<size_t>(rec.take), rec.end);
    if (k > 0) {
      sc.transition =
          Transition(pl.ends[k - 1][static_cast<size_t>(path[k - 1])], pl.ends[k][i], params);
    }
    sc.extra_cost = pl.extra[k][i];
    cost += params.alpha * c.cost + params.beta * sc.transition.total() + sc.extra_cost;
    sc.path_cost = cost;
    ex.segments.push_back(sc);
    placements.push_back(SegmentPlacement(db, c.segment, in.begin, in.end));
    used[pl.ends[k][i].source] = sc.begin_s;
  }
  return cost;
}

// Lead-in and lead-out: the recorded motion around the phrase's first and last chosen
// segments, into at most `room_before` and `room_after` frames, played at `rate` times its
// recorded speed (the activity, as the idle sway); their lengths go to `pc`.
void AddLeads(const database::Database& db, const JoinParams& params, double step, double rate,
              int64_t room_before, int64_t room_after, std::vector<Placement>& placements,
              PhraseChoice& pc) {
  const Placement first = placements.front(), last = placements.back();
  // Frames of the output and of the recording: at most `room` and `lead_s` of output, as far
  // as the recording goes.
  auto lead = [&](const Placement& at, int direction, int64_t room, double lead_s) {
    const int64_t out = std::min<int64_t>(room, std::llround(lead_s / step));
    const int64_t source = RecordedRun(db, at.take, direction < 0 ? at.source_begin : at.source_end,
                                       direction, std::llround(static_cast<double>(out) * rate));
    if (source <= 0) return std::pair<int64_t, int64_t>{0, 0};
    return std::pair<int64_t, int64_t>{
        std::clamp<int64_t>(std::llround(static_cast<double>(source) / rate), 1, out), source};
  };
  const auto [in_frames, in_source] = lead(first, -1, room_before, params.lead_in_s);
  const auto [out_frames, out_source] = lead(last, +1, room_after, params.lead_out_s);
  if (in_frames > 0) {
    // Appended and rotated to the front (an insert at begin() trips GCC 12's
    // -Wnull-dereference inside the vector's reallocation).
    placements.push_back({.begin = first.begin - in_frames,
                          .end = first.begin,
                          .segment = -1,
                          .take = first.take,
                          .source_begin = first.source_begin - in_source,
                          .source_end = first.source_begin});
    std::rotate(placements.begin(), placements.end() - 1, placements.end());
  }
  if (out_frames > 0) {
    placements.push_back({.begin = last.end,
                          .end = last.end + out_frames,
                          .segment = -1,
                          .take = last.take,
                          .source_begin = last.source_end,
                          .source_end = last.source_end + out_source});
  }
  pc.lead_in_s = static_cast<double>(in_frames) * step;
  pc.lead_out_s = static_cast<double>(out_frames) * step;
}

// The part's last frame and its change from the one before, for the next part.
void PassOn(const MotionCurve& curve, Continuation& carry) {
  const int64_t frames = curve.size();
  const auto last = static_cast<size_t>(frames - 1);
  const size_t before = frames > 1 ? last - 1 : last;
  carry.phi = curve.phi[last];
  carry.position = curve.position[last];
  carry.phi_step = curve.phi[last] - curve.phi[before];
  carry.position_step = curve.position[last] - curve.position[before];
  ++carry.part;
}

// What every part of one synthesis shares: the direction and stage 1's index (the caller's,
// unless a style restricts the phrases).
struct Prepared {
  Direction direction;
  std::optional<PhraseIndex> own_index;
  const PhraseIndex* caller_index = nullptr;
  const PhraseIndex& index() const { return own_index ? *own_index : *caller_index; }
  // The direction at activity 1 (styles kept): the reference of the amplitude gain.
  Direction at_activity_one;
  bool gains_amplitude() const { return direction.activity != 1.0; }
  std::optional<PreparedCues> cues;  // SynthesisOptions::cues, checked and prepared.
  // With match.coupling_weight > 0: the caller's model or one fitted for this synthesis.
  std::optional<CouplingModel> own_coupling;
  const CouplingModel* caller_coupling = nullptr;
  const CouplingModel* coupling() const { return own_coupling ? &*own_coupling : caller_coupling; }
};

// `duration_s`: of the audio, what the cues must lie within.
Result<Prepared> Prepare(const database::Database& db, const SynthesisParams& params,
                         const SynthesisOptions& options, double duration_s) {
  Result<Direction> direction = PrepareDirection(db, params.direction);
  if (!direction) return direction.error();
  Prepared out;
  if (options.cues != nullptr && !options.cues->cues.empty()) {
    HM_RETURN_IF_ERROR(CheckCues(*options.cues, duration_s, options.cue_params));
    Result<PreparedCues> cues = PrepareCues(db, *options.cues, options.cue_params);
    if (!cues) return cues.error();
    out.cues = std::move(*cues);
  }
  out.direction = std::move(*direction);
  if (params.match.coupling_weight > 0.0) {
    if (options.coupling != nullptr) {
      out.caller_coupling = options.coupling;
    } else {
      out.own_coupling = CouplingModel::Fit(db);
    }
  }
  out.at_activity_one = out.direction;
  out.at_activity_one.activity_cost.clear();
  out.at_activity_one.activity = 1.0;
  if (options.index != nullptr && !out.direction.restricts()) {
    out.caller_index = options.index;
  } else {
    out.own_index = PhraseIndex::Build(db, &out.direction);
  }
  return out;
}

// An input as analysed with the database's parameters, and as segmented at the activity
// (DirectedSegmentation) when that is other than 1.
struct DirectedInput {
  const InputAnalysis& plain;
  std::optional<InputAnalysis> at_activity;
  const InputAnalysis& directed() const { return at_activity ? *at_activity : plain; }
};

Result<DirectedInput> DirectInput(const InputAnalysis& plain, const database::Database& db,
                                  const DirectionParams& direction) {
  DirectedInput out{plain, std::nullopt};
  if (direction.activity == 1.0) return out;
  Result<InputAnalysis> at = AnalyzeInputPitch(
      plain.pitch, db, DirectedSegmentation(db.build().params.segmentation, direction));
  if (!at) return at.error();
  at->duration_s = plain.duration_s;
  out.at_activity = std::move(*at);
  return out;
}

// The coupling model's prediction for every input segment (CouplingModel::Predict), empty
// without a fitted model. A busier or calmer head (direction.activity) is asked of the model
// too: the predicted speed, in the takes' standard deviations, shifts by activity_weight *
// ln(activity), as the activity's own cost does (direction.h). Where a gesture cue acts, the
// cue and not the model says how the head moves: no prediction there, so that every
// candidate pays the same.
std::vector<float> PredictedMotion(const CouplingModel* coupling, const InputAnalysis& input,
                                   const DirectionParams& direction, const PreparedCues* cues) {
  if (coupling == nullptr || !coupling->fitted()) return {};
  const prosody::Segmentation& seg = input.segmentation;
  std::vector<double> intensity(input.pitch.frames.size());
  for (size_t i = 0; i < intensity.size(); ++i) intensity[i] = input.pitch.frames[i].intensity_db;
  std::vector<float> predicted = coupling->Predict(seg, intensity);
  if (direction.activity != 1.0) {
    const auto shift = static_cast<float>(direction.activity_weight * std::log(direction.activity));
    for (size_t i = CouplingModel::kSpeedColumn; i < predicted.size();
         i += CouplingModel::kMotion) {
      predicted[i] += shift;
    }
  }
  for (size_t s = 0; cues != nullptr && s < seg.segments().size(); ++s) {
    const prosody::Segment& g = seg.segments()[s];
    if (HasGestureCue(*cues, seg.pitch().time_s(g.begin),
                      seg.pitch().time_s(g.end - 1) + seg.step_s())) {
      std::fill_n(predicted.begin() + static_cast<std::ptrdiff_t>(s) * CouplingModel::kDescriptor,
                  CouplingModel::kDescriptor, 0.0f);
    }
  }
  return predicted;
}

// The method on one input: the joined motion on the input's 120 Hz timeline, and `ex` filled
// with every choice. With `carry`, the motion continues from the previous part's last frame
// and `carry` is updated for the next part.
MotionCurve SynthesizeCurve(const DirectedInput& in, const database::Database& db,
                            const SynthesisParams& params, const Prepared& prepared,
                            const SynthesisOptions& options, Continuation* carry, Explanation& ex) {
  const InputAnalysis& input = in.directed();
  const prosody::Segmentation& seg = input.segmentation;
  const int64_t frames = seg.pitch().size();
  const double step = seg.step_s();
  const uint64_t seed =
      carry != nullptr ? PartSeed(params.output.seed, carry->part) : params.output.seed;
  MotionCurve curve = IdleMotion(db, frames, seg.pitch().grid().first_time_s, params.join, seed,
                                 prepared.direction.StyledTakes(), prepared.direction.activity);
  const bool continues = carry != nullptr && carry->part > 0 && frames > 0;
  // Continue from the previous part (cut in a pause): the idle sway too, so that a lead-in
  // starts from the continued motion.
  if (continues) ContinueFrom(*carry, params.join.idle_blend_s / step, curve);
  // The activity's reference (below) starts from the same state of the parts.
  std::optional<Continuation> reference_carry;
  if (prepared.gains_amplitude() && carry != nullptr) reference_carry = *carry;
  SplitMix64 noise(seed * 0x2545f4914f6cdd1dULL + 1);
  std::unordered_map<int64_t, double> own_used;
  std::unordered_map<int64_t, double>& used = carry != nullptr ? carry->used : own_used;
  std::vector<int64_t> seams;
  const auto& phrases = seg.phrases();
  const PhraseIndex& index = prepared.index();
  const PathParams path_params = DirectedPath(params.path, params.direction);
  const JoinParams join_params = DirectedJoin(params.join, params.direction);
  SynthesisParams matching = params;
  matching.match = DirectedMatch(params.match, params.direction);
  const CouplingModel* coupling = prepared.coupling();
  const std::vector<float> predicted =
      PredictedMotion(coupling, input, params.direction, prepared.cues ? &*prepared.cues : nullptr);
  for (size_t p = 0; p < phrases.size(); ++p) {
    const prosody::Phrase& ph = phrases[p];
    PhraseChoice pc;
    pc.input_phrase = static_cast<int64_t>(p);
    pc.begin_s = seg.pitch().time_s(ph.begin);
    pc.end_s = seg.pitch().time_s(ph.end - 1) + step;
    pc.nearest = NearestPhrases(index, input.phrase_features[p], params.match);
    PhraseLattice pl;
    pl.candidates =
        MatchSegments(db, input, p, pc.nearest, matching, &prepared.direction, coupling, predicted);
    if (!PrepareLattice(db, seg, ph, pl)) {
      ex.warnings.push_back("phrase at " + FormatDouble(pc.begin_s, 4) +
                            " s: no database segment with motion to match; idle motion there");
      ex.phrases.push_back(std::move(pc));
      continue;
    }
    AddExtraCosts(used, path_params, seed != 0, noise, pl);
    if (prepared.cues) AddCueCosts(*prepared.cues, db, seg, ph, pl);
    const std::vector<int> path = SearchPath(db, path_params, options.search, pl, pc.search_passes);
    std::vector<Placement> placements;
    pc.path_cost = RecordChoices(db, seg, ph, p, pl, path, path_params, used, ex, placements);
    const int64_t fade_limit = p + 1 < phrases.size() ? phrases[p + 1].begin : frames;
    // Lead-in and lead-out: each takes at most half of a pause between phrases, all of the
    // silence before the first phrase or after the last (of a part cut from a longer
    // recording, half of the pause at the cut).
    const bool part_before = carry != nullptr && carry->part > 0;
    const bool part_after = carry != nullptr && !carry->last;
    const int64_t room_before =
        p == 0 ? (part_before ? ph.begin / 2 : ph.begin) : (ph.begin - phrases[p - 1].end) / 2;
    const int64_t room_after = p + 1 < phrases.size()
                                   ? (fade_limit - ph.end) / 2
                                   : (part_after ? (frames - ph.end) / 2 : frames - ph.end);
    AddLeads(db, params.join, step, prepared.direction.activity, room_before, room_after,
             placements, pc);
    ex.phrases.push_back(std::move(pc));
    PlacePhrase(db, placements, join_params, fade_limit, curve, &seams);
  }
  SmoothSeams(seams, params.join, curve);
  // A busier or calmer choice moves further or less far too; the activity leaves the amplitude
  // to output.intensity: the motion is scaled to the amplitude of what activity 1 makes of
  // the same input (with the same seed, from the same part state, without cues).
  if (prepared.gains_amplitude()) {
    SynthesisParams reference_params = params;
    reference_params.direction.activity = 1.0;
    Prepared reference;
    reference.direction = prepared.at_activity_one;
    reference.caller_index = &index;
    reference.caller_coupling = prepared.coupling();
    Explanation unused;
    const MotionCurve at_one =
        SynthesizeCurve(DirectedInput{in.plain, std::nullopt}, db, reference_params, reference,
                        options, reference_carry ? &*reference_carry : nullptr, unused);
    const double gain = AmplitudeGain(at_one.phi, curve.phi);
    for (Eigen::Vector3d& v : curve.phi) v *= gain;
    for (Eigen::Vector3d& v : curve.position) v *= gain;
  }
  if (prepared.cues) {
    PreparedCues cues = *prepared.cues;  // What this part's motion already holds is its own.
    ApplyCues(cues, curve.first_time_s, curve.step_s, curve.phi, curve.position);
    const double end_s = curve.first_time_s + static_cast<double>(curve.size()) * curve.step_s;
    for (size_t c = 0; c < cues.list.cues.size(); ++c) {
      const Cue& cue = cues.list.cues[c];
      const bool last_part = carry == nullptr || carry->last;
      if (cue.time_s < curve.first_time_s || (cue.time_s >= end_s && !last_part)) continue;
      ex.cues.push_back({cue.time_s, cue.kind, cue.where, cues.recorded[c] != 0});
    }
  }
  // Whatever the part begins with, it starts one frame on from where the previous ended.
  if (continues) ContinueFrom(*carry, params.join.idle_blend_s / step, curve);
  if (carry != nullptr && frames > 0) PassOn(curve, *carry);
  return curve;
}

}  // namespace

Result<SynthesisResult> Synthesize(const InputAnalysis& input, const database::Database& db,
                                   const SynthesisParams& params, const SynthesisOptions& options) {
  HM_RETURN_IF_ERROR(params.Validate());
  SynthesisResult result;
  Explanation& ex = result.explanation;
  ex.database = db.path();
  ex.params = params;
  ex.duration_s = input.duration_s;
  if (input.segmentation.segments().empty()) ex.warnings.push_back(kNoSpeechWarning);
  Result<Prepared> prepared = Prepare(db, params, options, input.duration_s);
  if (!prepared) return prepared.error();
  Result<DirectedInput> directed = DirectInput(input, db, params.direction);
  if (!directed) return directed.error();
  const MotionCurve curve = SynthesizeCurve(*directed, db, params, *prepared, options, nullptr, ex);
  result.motion = ToOutput(curve, input.duration_s, params.output);
  ex.frames = result.motion.size();
  return result;
}

Result<SynthesisResult> SynthesizeSignal(const audio::Signal& signal, const database::Database& db,
                                         const SynthesisParams& params,
                                         const SynthesisOptions& options) {
  HM_RETURN_IF_ERROR(params.Validate());
  const double window = db.build().params.pitch.window_s();
  if (signal.duration_s() < window) {
    return MakeError(ErrorCode::kData, signal.source.path, "",
                     "the audio is " + FormatDouble(signal.duration_s(), 4) + " s long; at least " +
                         FormatDouble(window, 4) + " s (one pitch analysis window) are needed");
  }
  Result<InputAnalysis> input = AnalyzeInput(signal, db);
  if (!input) return input.error().InFile(signal.source.path);
  input->duration_s = signal.duration_s();
  return Synthesize(*input, db, params, options);
}

namespace {

// Where to end a part of `frames` (pitch frames from the part's start): the middle of the
// longest unvoiced run that overlaps [lo, hi), clipped to it; `nominal` when none does.
int64_t PartEnd(const std::vector<pitch::PitchFrame>& frames, int64_t lo, int64_t hi,
                int64_t nominal) {
  int64_t best = nominal, best_length = 0;
  const auto n = static_cast<int64_t>(frames.size());
  for (int64_t i = std::max<int64_t>(0, lo); i < std::min(hi, n);) {
    if (frames[static_cast<size_t>(i)].f0_hz > 0.0) {
      ++i;
      continue;
    }
    int64_t a = i, b = i;
    while (a > 0 && frames[static_cast<size_t>(a - 1)].f0_hz <= 0.0) --a;
    while (b < n && frames[static_cast<size_t>(b)].f0_hz <= 0.0) ++b;
    if (b - a > best_length) {
      best_length = b - a;
      best = std::clamp<int64_t>((a + b) / 2, lo, hi - 1);
    }
    i = b;
  }
  return std::max<int64_t>(1, best);
}

}  // namespace

Result<Explanation> SynthesizeFileInParts(const std::string& audio_path,
                                          const database::Database& db,
                                          const SynthesisParams& params, const PartParams& parts,
                                          TrackSink& sink, const SynthesisOptions& options) {
  HM_RETURN_IF_ERROR(params.Validate());
  if (!(parts.part_s >= 1.0) || !std::isfinite(parts.part_s) || !(parts.search_s >= 0.0) ||
      !(parts.search_s < 0.5 * parts.part_s)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "parts must be >= 1 s long, searched within less than half a part");
  }
  const pitch::PitchParams& pitch_params = db.build().params.pitch;
  Result<pitch::PitchFileStream> stream =
      pitch::PitchFileStream::Open(audio_path, pitch_params, options.file);
  if (!stream) return stream.error().InFile(audio_path);
  const pitch::FrameGrid& grid = stream->grid();
  const double step = grid.step_s;
  const double duration_s = stream->duration_s();
  const double fps = params.output.fps;
  const int64_t out_frames = std::max<int64_t>(1, std::llround(duration_s * fps));
  HM_RETURN_IF_ERROR(sink.Begin(out_frames, fps));
  Explanation all;
  all.database = db.path();
  all.params = params;
  all.duration_s = duration_s;
  all.frames = out_frames;
  Result<Prepared> prepared = Prepare(db, params, options, duration_s);
  if (!prepared) return prepared.error().InFile(audio_path);
  const int64_t nominal = std::max<int64_t>(1, std::llround(parts.part_s / step));
  const int64_t search = std::llround(parts.search_s / step);
  std::vector<pitch::PitchFrame> pending;  // pending[0] is grid frame `base`.
  int64_t base = 0, out_next = 0, segments_before = 0, phrases_before = 0;
  bool more = true, voiced = false;
  Continuation carry;
  while (out_next < out_frames) {
    while (more && static_cast<int64_t>(pending.size()) < nominal + search) {
      Result<bool> got = stream->Next(pending);
      if (!got) return got.error().InFile(audio_path);
      more = *got;
    }
    const auto have = static_cast<int64_t>(pending.size());
    const bool last = !more && have <= nominal + search;
    const int64_t length =
        last ? have : PartEnd(pending, nominal - search, nominal + search, nominal);
    pitch::PitchTrack track;
    track.params = pitch_params;
    track.sample_rate = stream->sample_rate();
    track.grid = {.count = length, .first_time_s = grid.time_s(base), .step_s = step};
    track.duration_s = static_cast<double>(length) * step;
    track.frames.assign(pending.begin(), pending.begin() + length);
    pending.erase(pending.begin(), pending.begin() + length);
    Result<InputAnalysis> plain = AnalyzeInputPitch(std::move(track), db);
    if (!plain) return plain.error().InFile(audio_path);
    Result<DirectedInput> directed = DirectInput(*plain, db, params.direction);
    if (!directed) return directed.error().InFile(audio_path);
    const InputAnalysis* input = &directed->directed();
    Explanation ex;
    carry.last = last;
    const MotionCurve curve =
        SynthesizeCurve(*directed, db, params, *prepared, options, &carry, ex);
    voiced = voiced || !input->segmentation.segments().empty();
    // This part's output frames: those before the boundary between its last pitch frame and
    // the next part's first.
    const double end_s = grid.time_s(base + length) - 0.5 * step;
    const int64_t out_end =
        last ? out_frames
             : std::clamp<int64_t>(static_cast<int64_t>(std::ceil(end_s * fps - 1e-9)), out_next,
                                   out_frames);
    motion::HeadTrack part = ToOutputFrames(curve, out_next, out_end - out_next, params.output);
    part.info.source_file = audio_path;
    if (part.size() > 0) HM_RETURN_IF_ERROR(sink.Append(part));
    out_next = out_end;
    base += length;
    if (!last) all.part_cuts_s.push_back(end_s);
    for (std::string& w : ex.warnings) all.warnings.push_back(std::move(w));
    if (parts.keep_explanation) {
      for (PhraseChoice& pc : ex.phrases) {
        pc.input_phrase += phrases_before;
        all.phrases.push_back(std::move(pc));
      }
      for (CueOutcome& c : ex.cues) all.cues.push_back(std::move(c));
      for (SegmentChoice& sc : ex.segments) {
        sc.input_segment += segments_before;
        sc.input_phrase += phrases_before;
        all.segments.push_back(std::move(sc));
      }
    }
    segments_before += static_cast<int64_t>(input->segmentation.segments().size());
    phrases_before += static_cast<int64_t>(input->segmentation.phrases().size());
    if (last) break;
  }
  if (!voiced) all.warnings.insert(all.warnings.begin(), kNoSpeechWarning);
  return all;
}

std::string ExplanationToJson(const Explanation& ex) {
  using nlohmann::json;
  json params = json::object();
  VisitSynthesisParams(ex.params, [&](const ParamInfo& info, const auto& value) {
    const size_t dot = info.name.find('.');
    params[std::string(info.name.substr(0, dot))][std::string(info.name.substr(dot + 1))] = value;
  });
  json phrases = json::array();
  for (const PhraseChoice& pc : ex.phrases) {
    json nearest = json::array();
    for (const PhraseMatch& m : pc.nearest) {
      nearest.push_back({{"phrase", m.phrase}, {"distance", m.distance}});
    }
    phrases.push_back({{"phrase", pc.input_phrase},
                       {"begin_s", pc.begin_s},
                       {"end_s", pc.end_s},
                       {"path_cost", pc.path_cost},
                       {"search_passes", pc.search_passes},
                       {"lead_in_s", pc.lead_in_s},
                       {"lead_out_s", pc.lead_out_s},
                       {"nearest_phrases", nearest}});
  }
  json segments = json::array();
  for (const SegmentChoice& s : ex.segments) {
    segments.push_back({
        {"segment", s.input_segment},
        {"phrase", s.input_phrase},
        {"begin_s", s.begin_s},
        {"end_s", s.end_s},
        {"voiced_s", s.voiced_s},
        {"tail_s", s.tail_s},
        {"database",
         {{"take", s.take},
          {"segment", s.chosen.segment},
          {"begin_s", s.take_begin_s},
          {"end_s", s.take_end_s},
          {"phrase_rank", s.chosen.phrase_rank},
          {"phrase_distance", s.chosen.phrase_distance}}},
        {"candidate_rank", s.candidate_rank},
        {"segment_cost",
         {{"pdist", s.chosen.pdist},
          {"ldist", s.chosen.ldist},
          {"dtotal", s.chosen.dtotal},
          {"tail_dist", s.chosen.tail_dist},
          {"style", s.chosen.style},
          {"activity", s.chosen.activity},
          {"coupling", s.chosen.coupling},
          {"S", s.chosen.cost}}},
        {"transition_cost",
         {{"position", s.transition.position},
          {"velocity", s.transition.velocity},
          {"consecutive", s.transition.consecutive},
          {"repeat", s.transition.repeat},
          {"G", s.transition.total()}}},
        {"extra_cost", s.extra_cost},
        {"path_cost", s.path_cost},
    });
  }
  json cues = json::array();
  for (const CueOutcome& c : ex.cues) {
    cues.push_back({{"time_s", c.time_s},
                    {"kind", std::string(CueKindName(c.kind))},
                    {"where", c.where},
                    {"recorded", c.recorded}});
  }
  json doc = {
      {"format", "headmotion-explanation"},
      {"version", 1},
      {"database", ex.database},
      {"styles", ex.params.direction.styles},
      {"duration_s", ex.duration_s},
      {"parameters", params},
      {"warnings", ex.warnings},
      {"part_cuts_s", ex.part_cuts_s},
      {"phrases", phrases},
      {"segments", segments},
      {"cues", cues},
  };
  return doc.dump(2) + "\n";
}

}  // namespace headmotion::synthesis
