// Writing a synthesised head track in the format of the output path's extension.
#pragma once

#include <string>

#include "headmotion/core/result.h"
#include "headmotion/motion/export.h"
#include "headmotion/motion/head_track.h"

namespace headmotion::cli {

// Fails when the extension names no supported format.
Status CheckMotionOutput(const std::string& path);
// Writes atomically in the format of the extension.
Status WriteMotion(const motion::HeadTrack& track, const std::string& path,
                   const motion::ExportOptions& options);

}  // namespace headmotion::cli
