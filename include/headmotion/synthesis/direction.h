// headmotion synthesis, direction: what the user's controls (DirectionParams: synth --style,
// --style-weight, --activity) make of a database before a synthesis. Styles decide which
// takes the motion may come from and what a candidate from another take pays; the activity
// what a calm or busy segment pays, how much staying in one recording is worth and how fast
// the idle sway plays.
//
//   Result<Direction> d = PrepareDirection(db, params.direction);  // unknown styles fail
//   PhraseIndex index = PhraseIndex::Build(db, &*d);               // stage 1 on allowed takes
//   double extra = d->SegmentCost(segment, take);                  // stage 2, per candidate
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/database/database.h"
#include "headmotion/synthesis/params.h"

namespace headmotion::synthesis {

struct Direction {
  // Per database take: 1 when it has one of the requested styles. Empty: no style requested,
  // every take is as good as any other.
  std::vector<uint8_t> styled;
  double style_weight = 0.0;  // DirectionParams::style_weight.
  // Per database segment: -activity_weight * ln(activity) * z, z the segment's standardised
  // log mean angular speed (DirectionParams). Empty at activity 1.
  std::vector<double> activity_cost;
  double activity = 1.0;  // DirectionParams::activity.
  // At an activity other than 1: per segment the RMS rotation (rad) of its recorded motion
  // from its take's neutral pose. Busy segments also move further; the synthesis scales its
  // motion by the amplitude of the segments activity 1 would choose over that of the chosen
  // ones (AmplitudeGain), so that the activity leaves the amplitude to output.intensity.
  std::vector<double> segment_amplitude;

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

// The length-weighted mean segment_amplitude of `reference` (the segments the path chooses at
// activity 1, each with its length in frames) over that of `chosen`, within [0.25, 4]; 1 at
// activity 1 or when either is empty.
double AmplitudeGain(const Direction& direction,
                     const std::vector<std::pair<int64_t, int64_t>>& chosen,
                     const std::vector<std::pair<int64_t, int64_t>>& reference);

// `path` with the consecutive bonus scaled by 1 / activity: a calm head stays in one
// recording longer, a busy one switches more often.
PathParams DirectedPath(const PathParams& path, const DirectionParams& direction);

}  // namespace headmotion::synthesis
