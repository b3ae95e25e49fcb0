// headmotion render: the paper's Figure 2 for any recording, drawn with cairo.
// Top panel: the tracker's raw F0 (frames the cleaning removed as out of range or octave
// errors marked apart, the plausible range dashed). Bottom panel: the cleaned contour
// (interpolated stretches marked), each segment's pitch part and voiceless tail shaded,
// segment onsets as thin lines and phrase boundaries as thick ones. Time in seconds, F0 in Hz.
//
//   auto speech = prosody::AnalyzeSpeechFile("take.wav", db.build().params.speech());
//   render::PitchPlotOptions options;
//   options.title = "take.wav";
//   Status s = render::WritePitchFigure(speech->pitch, speech->segmentation, "figure.png",
//                                       options);  // or .svg
#pragma once

#include <string>

#include "headmotion/core/result.h"
#include "headmotion/pitch/tracker.h"
#include "headmotion/prosody/segmentation.h"
#include "headmotion/render/figure.h"

namespace headmotion::render {

struct PitchPlotOptions {
  std::string title;     // Shown above the panels (e.g. the recording's file name).
  int width_px = 0;      // 0 = by duration: 40 px per second plus margins, 900 - 3200 px.
  int height_px = 720;   // Whole figure (px; SVG points).
  double f0_min_hz = 0;  // F0 axis limits; 0 = from the data (rounded outward).
  double f0_max_hz = 0;
};

// The figure's bytes (PNG or SVG). Fails when `segmentation` does not belong to `track`
// (frame counts differ) or the options are out of range (width/height 0 or 200 - 20000 px).
Result<std::string> RenderPitchFigure(const pitch::PitchTrack& track,
                                      const prosody::Segmentation& segmentation,
                                      ImageFormat format, const PitchPlotOptions& options);

// Renders in the format of `path`'s extension and writes the file atomically.
Status WritePitchFigure(const pitch::PitchTrack& track, const prosody::Segmentation& segmentation,
                        const std::string& path, const PitchPlotOptions& options);

}  // namespace headmotion::render
