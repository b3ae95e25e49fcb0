// headmotion synthesis parameters: every weight and size of matching, path search and
// joining, in one documented struct (section 3.2 of Chuang & Bregler; docs/synthesis.md).
// The defaults are the member initialisers; VisitSynthesisParams lists every field once with
// its name, unit and valid range, for Validate, the explanation file and setting by name.
//
//   SynthesisParams params;
//   HM_RETURN_IF_ERROR(SetSynthesisParam(params, "path.repeat_penalty", 2.0));
//   VisitSynthesisParams(params, [](const ParamInfo& info, const auto& value) {
//     Print(info.name, value, info.unit);
//   });
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "headmotion/core/result.h"

namespace headmotion::synthesis {

// Stage 1 and stage 2 of the matching (section 3.2.2).
struct MatchParams {
  // Stage 1: the M database phrases nearest to an input phrase by Euclidean distance of the
  // normalised phrase features. 0 = every phrase (stage 1 off).
  int phrases = 48;
  // Weight of the F0 level features (minimum, maximum, mean) in the stage-1 distance; the
  // others (speaking rate, voiced and unvoiced lengths, F0 spread) always weigh 1. In a
  // database of several speakers the level mostly tells voices apart rather than phrases,
  // so lowering it lets stage 1 pick phrases of a similar delivery from any speaker.
  double f0_level_weight = 0.0;
  // Stage 2: the N best segments per input segment among those phrases' segments.
  int candidates = 12;
  // Dtotal = c * Pdist + (1 - c) * Ldist. Pdist: RMS difference of the length-normalised
  // contours (semitones re the phrase mean); Ldist: |len_db - len_in| / len_in of the pitch
  // segments. c weighs a semitone of contour difference against a 100 % length difference.
  double c = 0.5;
  // Stage 2: a candidate pays coupling_weight * (1 - cos) more, cos the agreement (cosine) of
  // its recorded motion with the motion that the database's coupling model predicts from the
  // input's speech over the input segment (synthesis/coupling.h; docs/synthesis.md,
  // "Coupling"; 1 - cos lies in [0, 2]). 0 = off, as in the paper. The streaming synthesiser does not use it: at an
  // onset it knows only the lookahead of the segment's speech (docs/streaming.md).
  double coupling_weight = 5.0;
  // The coupling term ranks only the coupling_pool best candidates by the rest of the cost
  // (at least `candidates`), so that it cannot bring in a segment that fits the input's
  // contour or length badly (its motion would be warped far to fit).
  int coupling_pool = 48;
};

// The path cost sum_k (alpha * S_k + beta * G_k,k+1) of section 3.2.2.
struct PathParams {
  double alpha = 1.0;  // Weight of the segment costs S_k.
  double beta = 1.0;   // Weight of the transition costs G.
  // S_k = Dtotal + tail_weight * |tail_db - tail_in| / (segment length of the input).
  double tail_weight = 0.5;
  // G = position_weight * |dphi| / position_scale + velocity_weight * |dw| / velocity_scale
  //     - consecutive_bonus (the next segment follows in the database)
  //     + repeat_penalty (the same recorded segment, or its mirror image, again).
  // dphi: the head orientations (rotation vectors relative to each take's neutral pose) at
  // the end of one segment and the start of the next; dw their angular velocities.
  double position_weight = 1.0;
  double position_scale_rad = 0.15;  // ~8.6 degrees.
  double velocity_weight = 1.0;
  double velocity_scale_rad_s = 0.6;
  double consecutive_bonus = 0.6;
  double repeat_penalty = 1.5;
  // A segment used again within this many seconds of the output (not only next to itself)
  // also pays repeat_penalty: the path is searched again with the reused nodes penalised,
  // up to repeat_passes times.
  double repeat_window_s = 8.0;
  int repeat_passes = 3;
  // Variants (a seed other than 0): every node cost gets Gumbel noise of this scale, so that
  // other good paths are chosen; 0 = always the best path.
  double variation = 0.35;
};

// Final joining of the chosen motion (section 3.2.2, "Final Joining").
struct JoinParams {
  // Each segment starts where the previous one ended; the offset this needs decays to zero
  // over drift_time_s (raised cosine), so the head returns to the recorded segment's own pose
  // relative to its take's neutral instead of drifting (the paper split long sequences by
  // hand to the same end). That pose carries much of how the speaker's head went with the
  // speech: a short return keeps it (docs/evaluation.md, "Tuning").
  double drift_time_s = 0.3;
  // Seams are smoothed over +-seam_smooth_s: a Gaussian-smoothed copy (sigma = half of it) is
  // blended in with a triangular weight, making the velocity continuous.
  double seam_smooth_s = 0.12;
  // Around each phrase: the recorded motion that preceded the first chosen segment in its
  // take is played into the pause before the phrase (up to lead_in_s), and the motion that
  // followed the last chosen segment into the pause after it (up to lead_out_s); each takes
  // at most half of a pause between two phrases. Speakers raise the head while pausing and
  // before speaking and lower it toward a phrase end; the idle sway alone does not.
  double lead_in_s = 0.5;
  double lead_out_s = 1.0;
  // Pauses and silence: low-amplitude sway made from the database's motion, low-passed with
  // this Gaussian sigma and scaled by idle_amplitude; speech motion fades into and out of it
  // over idle_blend_s.
  double idle_sigma_s = 0.35;
  double idle_amplitude = 0.6;
  double idle_blend_s = 0.4;
  // Idle motion is cut from database stretches of this length (s), each started where the
  // previous one ended (the offset fading out over half a piece).
  double idle_piece_s = 4.0;
};

// Output shaping (the CLI's options).
struct OutputParams {
  double fps = 30.0;        // Output frame rate; the timeline covers the whole audio.
  double intensity = 1.0;   // Scales the motion around the neutral pose (0 = still).
  bool still = false;       // A truly still head: identity rotation, zero translation.
  bool translation = true;  // Include head translation (offsets from the neutral position).
  uint64_t seed = 0;        // 0: the best path; other values: a variant (PathParams::variation).
};

// Directing the motion (synth --style, --style-weight, --activity). A take has a style when
// it is its speaker or one of its manifest style tags (database::StylesOf).
struct DirectionParams {
  // Empty: every take, as without styles. Otherwise the takes with any of these styles; each
  // must be a style of some take of the database (the synthesis fails, listing them).
  std::vector<std::string> styles;
  // 0: only those takes (stage 1, stage 2 and the idle sway). > 0: every take, but a stage-2
  // candidate from a take without the style pays this much more segment cost (a weight of 1
  // is about a semitone of RMS contour difference), and the idle sway comes from the styled
  // takes.
  double style_weight = 0.0;
  // With styles, stage 2's c (MatchParams::c) is this instead: the styled speaker's segments
  // are warped to the input's lengths less, keeping more of the speaker's own tempo, which is
  // part of its manner (docs/evaluation.md, "Styles": with the default c of 0.5 the outputs
  // moved like the requested speaker in 79 % of cases, with 0.25 in 82 %).
  double style_contour_weight = 0.25;
  // How often and how quickly the head moves, independently of output.intensity (which scales
  // the amplitude): below 1 calmer, above 1 busier. The input is segmented with gaps up to
  // max_gap_s / activity filled (synthesis::DirectedSegmentation: fewer, longer segments when
  // calm); a candidate segment pays -activity_weight * ln(activity) * z more, z its recorded
  // motion's standardised log quickness (mean angular speed over RMS excursion); the
  // consecutive bonus is divided by the activity squared (a calm head stays in one recording
  // longer) and the return after a join, join.drift_time_s, by the activity; the idle sway,
  // lead-ins and lead-outs play at activity times their recorded speed; the batch synthesis
  // scales the motion to activity 1's amplitude.
  double activity = 1.0;
  double activity_weight = 1.0;
};

struct SynthesisParams {
  MatchParams match;
  PathParams path;
  JoinParams join;
  OutputParams output;
  // The style tags are not numbers: VisitSynthesisParams visits the rest.
  DirectionParams direction;

  // Every field within its ParamInfo range; the error names the field.
  Status Validate() const;
};

// What VisitSynthesisParams tells about a field.
struct ParamInfo {
  static constexpr double kUnbounded = std::numeric_limits<double>::infinity();
  std::string_view name = {};  // "group.field", e.g. "match.phrases".
  std::string_view unit = {};  // "s", "rad", "rad/s", "Hz"; empty for counts, weights, flags.
  double min = 0.0;            // Valid range; a real value must also be finite.
  double max = kUnbounded;
  bool above_min = false;  // min itself is excluded (a scale > 0).
  // Set by name (SetSynthesisParam, `eval --synthesis-param`); the rest of the output
  // group is chosen per run (rate, seed, still head, translation).
  bool tunable = true;
};

// Calls visit(info, field) for every field of `params` (const or not), in declaration order;
// `field` is an int, double, bool or uint64_t reference.
template <typename Params, typename Visit>
void VisitSynthesisParams(Params& params, Visit&& visit) {
  constexpr double kInf = ParamInfo::kUnbounded;
  auto& m = params.match;
  visit(ParamInfo{.name = "match.phrases", .max = kInf}, m.phrases);
  visit(ParamInfo{.name = "match.f0_level_weight"}, m.f0_level_weight);
  visit(ParamInfo{.name = "match.candidates", .min = 1}, m.candidates);
  visit(ParamInfo{.name = "match.c", .max = 1}, m.c);
  visit(ParamInfo{.name = "match.coupling_weight"}, m.coupling_weight);
  visit(ParamInfo{.name = "match.coupling_pool", .min = 1, .max = kInf}, m.coupling_pool);
  auto& p = params.path;
  visit(ParamInfo{.name = "path.alpha"}, p.alpha);
  visit(ParamInfo{.name = "path.beta"}, p.beta);
  visit(ParamInfo{.name = "path.tail_weight"}, p.tail_weight);
  visit(ParamInfo{.name = "path.position_weight"}, p.position_weight);
  visit(ParamInfo{.name = "path.position_scale_rad", .unit = "rad", .above_min = true},
        p.position_scale_rad);
  visit(ParamInfo{.name = "path.velocity_weight"}, p.velocity_weight);
  visit(ParamInfo{.name = "path.velocity_scale_rad_s", .unit = "rad/s", .above_min = true},
        p.velocity_scale_rad_s);
  visit(ParamInfo{.name = "path.consecutive_bonus"}, p.consecutive_bonus);
  visit(ParamInfo{.name = "path.repeat_penalty"}, p.repeat_penalty);
  visit(ParamInfo{.name = "path.repeat_window_s", .unit = "s"}, p.repeat_window_s);
  visit(ParamInfo{.name = "path.repeat_passes", .max = 100}, p.repeat_passes);
  visit(ParamInfo{.name = "path.variation"}, p.variation);
  auto& j = params.join;
  visit(ParamInfo{.name = "join.drift_time_s", .unit = "s"}, j.drift_time_s);
  visit(ParamInfo{.name = "join.seam_smooth_s", .unit = "s"}, j.seam_smooth_s);
  visit(ParamInfo{.name = "join.lead_in_s", .unit = "s"}, j.lead_in_s);
  visit(ParamInfo{.name = "join.lead_out_s", .unit = "s"}, j.lead_out_s);
  visit(ParamInfo{.name = "join.idle_sigma_s", .unit = "s"}, j.idle_sigma_s);
  visit(ParamInfo{.name = "join.idle_amplitude"}, j.idle_amplitude);
  visit(ParamInfo{.name = "join.idle_blend_s", .unit = "s"}, j.idle_blend_s);
  visit(ParamInfo{.name = "join.idle_piece_s", .unit = "s", .min = 0.1}, j.idle_piece_s);
  auto& d = params.direction;
  visit(ParamInfo{.name = "direction.style_weight"}, d.style_weight);
  visit(ParamInfo{.name = "direction.style_contour_weight", .max = 1}, d.style_contour_weight);
  visit(ParamInfo{.name = "direction.activity", .min = 0.1, .max = 10}, d.activity);
  visit(ParamInfo{.name = "direction.activity_weight"}, d.activity_weight);
  auto& o = params.output;
  visit(ParamInfo{.name = "output.fps", .unit = "Hz", .min = 1, .max = 1000, .tunable = false},
        o.fps);
  visit(ParamInfo{.name = "output.intensity", .max = 10}, o.intensity);
  visit(ParamInfo{.name = "output.still", .max = 1, .tunable = false}, o.still);
  visit(ParamInfo{.name = "output.translation", .max = 1, .tunable = false}, o.translation);
  visit(ParamInfo{.name = "output.seed", .tunable = false}, o.seed);
}

// The names of the tunable fields, in VisitSynthesisParams order.
std::vector<std::string> TunableSynthesisParamNames();

// Sets the tunable field `name` to `value` and validates the result: fails, naming the field,
// on an unknown or untunable name, a fractional value for a count, or a value out of range
// (then `params` is left as it was).
Status SetSynthesisParam(SynthesisParams& params, std::string_view name, double value);

}  // namespace headmotion::synthesis
