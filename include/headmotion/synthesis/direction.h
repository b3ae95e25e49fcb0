// headmotion synthesis, direction: what the user's controls (DirectionParams: synth --style,
// --style-weight, --activity) make of a database before a synthesis. Styles decide which
// takes the motion may come from and what a candidate from another take pays; the activity
// how finely the input is segmented, what a quick or slow segment pays, how much staying in
// one recording is worth, how fast pauses play and how the amplitude is kept.
//
//   Result<Direction> d = PrepareDirection(db, params.direction);  // unknown styles fail
//   PhraseIndex index = PhraseIndex::Build(db, &*d);               // stage 1 on allowed takes
//   double extra = d->SegmentCost(segment, take);                  // stage 2, per candidate
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/database/database.h"
#include "headmotion/prosody/segmentation.h"
#include "headmotion/synthesis/params.h"

namespace headmotion::synthesis {

struct Direction {
  // Per database take: 1 when it has one of the requested styles. Empty: no style requested,
  // every take is as good as any other.
  std::vector<uint8_t> styled;
  double style_weight = 0.0;  // DirectionParams::style_weight.
  // Per database segment: -activity_weight * ln(activity) * z, z the segment's standardised
  // log quickness, its mean angular speed over its RMS excursion (DirectionParams). Empty at
  // activity 1.
  std::vector<double> activity_cost;
  double activity = 1.0;  // DirectionParams::activity.

  bool active() const { return !styled.empty(); }
  // Only the styled takes may be used (a style without --style-weight).
  bool restricts() const { return active() && style_weight == 0.0; }
  bool allows(int64_t take) const { return !restricts() || styled[static_cast<size_t>(take)] != 0; }
  // The extra segment cost of a candidate from `take` (0 for a styled take, or no style).
  double StyleCostOf(int64_t take) const {
    return active() && styled[static_cast<size_t>(take)] == 0 ? style_weight : 0.0;
  }
  double ActivityCostOf(int64_t segment) const {
    return activity_cost.empty() ? 0.0 : activity_cost[static_cast<size_t>(segment)];
  }
  // Whether any candidate cost changes (styles or an activity other than 1).
  bool biases() const { return active() || !activity_cost.empty(); }
  // The styled takes' indices; empty when no style is requested.
  std::vector<int64_t> StyledTakes() const;
};

// The direction of `params` on `db`. Fails on a style no take has, listing the database's
// styles, and when the styled takes hold no segment with complete motion.
Result<Direction> PrepareDirection(const database::Database& db, const DirectionParams& params);

// Mean angular speed (rad/s) of every database segment's recorded motion; 0 for one that is
// not usable. What the activity prefers or avoids.
std::vector<double> SegmentSpeeds(const database::Database& db);

// The RMS rotation (rotation vectors, rad) of `reference` around its mean over that of
// `motion`, within [0.25, 4]; 1 when either is still or empty. Busy segments also move
// further: at an activity other than 1 the synthesis scales its motion by this gain against
// what activity 1 makes of the same input, so that the activity leaves the amplitude to
// output.intensity.
double AmplitudeGain(const std::vector<Eigen::Vector3d>& reference,
                     const std::vector<Eigen::Vector3d>& motion);

// RMS rotation (rad) of every usable database segment's recorded motion around its own mean
// (rotation vectors from the take's neutral pose); 0 for the others.
std::vector<double> SegmentExcursions(const database::Database& db);

// `match` with c = direction.style_contour_weight when styles are requested: the styled
// speaker's segments keep more of their own timing.
MatchParams DirectedMatch(const MatchParams& match, const DirectionParams& direction);

// `path` with the consecutive bonus scaled by 1 / activity^2: a calm head stays in one
// recording longer, a busy one switches more often.
PathParams DirectedPath(const PathParams& path, const DirectionParams& direction);

// `join` with drift_time_s divided by the activity: after a join a calm head returns to the
// recorded pose more slowly, a busy one more quickly.
JoinParams DirectedJoin(const JoinParams& join, const DirectionParams& direction);

// The input's segmentation at the activity: unvoiced gaps up to max_gap_s / activity inside
// speech are filled (at most kLongestDirectedGap of min_pause_s, so that phrases stay as they
// are). A calm head has fewer, longer segments to move on, a busy one more, shorter ones:
// the motion changes at their onsets.
inline constexpr double kLongestDirectedGap = 0.8;
prosody::SegmentationParams DirectedSegmentation(const prosody::SegmentationParams& segmentation,
                                                 const DirectionParams& direction);

}  // namespace headmotion::synthesis
