// headmotion synthesis, cues as OSC messages (`headmotion live --cues osc://HOST:PORT`): the
// address space and its reader. One UDP datagram holds an OSC message or a bundle of them;
// each message is one cue, its kind in the address, its fields as positional arguments
// (docs/formats/cues.md, "OSC"):
//
//   /headmotion/cue/nod      [strength [duration_s]]       (also shake, tilt)
//   /headmotion/cue/still    duration_s [strength]
//   /headmotion/cue/look_at  yaw_deg pitch_deg [duration_s [strength]]
//
// Without a time the cue is for "now", the stream time at which the datagram was read; the
// same addresses with "/at" appended (/headmotion/cue/nod/at) take the time on the audio's
// timeline (s) as their first argument. Arguments are numbers: float32 (f), float64 (d) or
// int32 (i). The fields are checked as a JSON line's are (CueFromJson): the same ranges, the
// same messages.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "headmotion/core/result.h"
#include "headmotion/synthesis/cues.h"

namespace headmotion::synthesis {

// The prefix of every cue address.
inline constexpr std::string_view kOscCuePrefix = "/headmotion/cue/";

// The cues of one OSC packet (a message, or a bundle of messages and bundles; the bundles'
// time tags are not used), in the order they came. Cues without a time get `now_s`; each
// cue's `where` is its address. A packet that is not OSC, an unknown address, an argument of
// another type, too few or too many arguments, or a value out of range refuse the whole packet
// with one error naming `source` and the address. Never throws.
Result<std::vector<Cue>> ParseOscCues(std::string_view packet, double now_s,
                                      const std::string& source);

}  // namespace headmotion::synthesis
