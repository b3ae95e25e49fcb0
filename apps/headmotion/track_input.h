// Reading the head tracks that `render` and `plot-motion` draw.
#pragma once

#include <string>

#include "headmotion/core/result.h"
#include "headmotion/motion/head_track.h"

namespace headmotion::cli {

// Any motion file ImportHeadTrack reads, with its default options, or a head-track CSV
// written by `headmotion import`.
Result<motion::HeadTrack> ReadMotionFile(const std::string& path);

}  // namespace headmotion::cli
