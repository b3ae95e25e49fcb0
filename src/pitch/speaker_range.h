// PitchParams::speaker_range, after De Looze & Hirst (2008): the final pass searches from 0.75
// times the first quartile to 1.5 times the third quartile of the first pass's voiced F0,
// within the range given. One rule for the whole-file tracker (tracker.cc) and the stream
// (stream.cc), whose quartiles come from the voice heard so far.
#pragma once

#include <algorithm>

#include "headmotion/pitch/tracker.h"

namespace headmotion::pitch::internal {

inline constexpr double kFloorPerQ1 = 0.75;
inline constexpr double kCeilingPerQ3 = 1.5;

// Sets search's floor and ceiling from the quartiles (Hz) of voiced F0 found within given's
// range; the floor stays below the ceiling.
inline void NarrowToSpeaker(const PitchParams& given, double q1_hz, double q3_hz,
                            PitchParams& search) {
  search.floor_hz = std::max(given.floor_hz, kFloorPerQ1 * q1_hz);
  search.ceiling_hz = std::min(given.ceiling_hz, kCeilingPerQ3 * q3_hz);
}

}  // namespace headmotion::pitch::internal
