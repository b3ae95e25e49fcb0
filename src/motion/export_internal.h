// Checks shared by the writers of export.h.
#pragma once

#include <string>

#include "headmotion/core/result.h"
#include "headmotion/motion/head_track.h"

namespace headmotion::motion::internal {

// Validate(track), and for formats that cannot mark missing samples (BVH, glTF) a track
// without invalid frames; the error names the first gap and the ways out.
Status CheckExportable(const HeadTrack& track, const char* format_name, bool needs_every_frame);

}  // namespace headmotion::motion::internal
