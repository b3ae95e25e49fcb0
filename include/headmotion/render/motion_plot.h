// headmotion render: a figure of a head track's rotation over time (cairo, PNG or SVG).
//
// Panels, top to bottom, sharing one time axis in seconds on the audio timeline:
//   - yaw, pitch and roll in degrees (canonical head frame, motion/head_track.h);
//   - when the track has one, the translation in centimetres, relative to its mean;
//   - when speech is given, its cleaned, segmented pitch contour (the lower panel of
//     prosody's Figure 2), so that head motion can be read against segment onsets.
// Gaps in the track break the curves.
//
//   auto speech = prosody::AnalyzeSpeechFile("take.wav", db.build().params.speech());
//   render::MotionPlotOptions options;
//   options.title = "take.bvh";
//   Status s = render::WriteMotionFigure(track, &speech->segmentation, "motion.png",
//                                        options);
#pragma once

#include <string>

#include "headmotion/core/result.h"
#include "headmotion/motion/head_track.h"
#include "headmotion/prosody/segmentation.h"
#include "headmotion/render/figure.h"

namespace headmotion::render {

struct MotionPlotOptions {
  std::string title;  // Above the panels (e.g. the motion file's name).
  int width_px = 0;   // 0 = by duration: 40 px per second plus margins, 900 - 3200 px.
  int height_px = 0;  // 0 = 300 px per panel plus margins.
  // Draw the translation panel when the track has a translation.
  bool show_translation = true;
};

// The figure's bytes. `segmentation` may be null (no pitch panel). Fails when the track does
// not Validate or the size is out of range (200 - 20000 px).
Result<std::string> RenderMotionFigure(const motion::HeadTrack& track,
                                       const prosody::Segmentation* segmentation,
                                       ImageFormat format,
                                       const MotionPlotOptions& options);

// The figure in the format of `path`'s extension (.png or .svg), written atomically.
Status WriteMotionFigure(const motion::HeadTrack& track, const prosody::Segmentation* segmentation,
                         const std::string& path, const MotionPlotOptions& options);

}  // namespace headmotion::render
