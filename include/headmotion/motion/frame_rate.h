// headmotion motion: the frame rates a motion file may state or an option may give.
//
// Every reader that takes a rate from its file (BVH "Frame Time", C3D POINT:RATE, motion JSON
// "fps", SMPL-X mocap_frame_rate, glTF extras) or derives one from time stamps (CSV, glTF
// keyframes) checks it here, as ValidateImportOptions (import.h) checks the options:
//
//   if (std::string why = FrameRateProblem(fps); !why.empty()) return Fail("fps", why);
#pragma once

#include <string>

#include "headmotion/core/result.h"

namespace headmotion::motion {

// Frame rates a file may state or an option may give. Below 0.1 fps (one frame per 10 s) or
// above 10000 fps no head capture is plausible: such a rate means a damaged file or a typo,
// and would turn into absurd durations and resampling sizes downstream.
inline constexpr double kMinFrameRate = 0.1;      // frames per second
inline constexpr double kMaxFrameRate = 10000.0;  // frames per second

// Empty when `fps` is a finite rate within [kMinFrameRate, kMaxFrameRate]; else why not, as
// a message tail ("1e+300 fps is outside the plausible frame rates 0.1 to 10000 fps").
std::string FrameRateProblem(double fps);
// The same for the duration of one frame in seconds (BVH "Frame Time").
std::string FrameTimeProblem(double seconds);
// FrameRateProblem as an error with `code` at `file`, `location`; Ok for a plausible rate.
Status CheckFrameRate(double fps, ErrorCode code, const std::string& file,
                      const std::string& location);

}  // namespace headmotion::motion
