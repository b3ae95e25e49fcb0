// headmotion prosody, speech analysis: the one way speech becomes segments, shared by the
// database build, synthesis and the figures, so that new speech is always cut as the
// database's takes were.
//
//   1. Pitch (pitch/tracker.h) with the given PitchParams: a file of any length is decoded
//      whole or read as a stream (pitch::TrackPitchFile), a signal is tracked as it is.
//   2. Cleaning, segments and phrases (segmentation.h) with the given SegmentationParams.
//
//   SpeechParams params;                   // or database::BuildParams' pitch and segmentation
//   Result<SpeechAnalysis> a = AnalyzeSpeechFile("speech.wav", params);
//   for (const Phrase& p : a->segmentation.phrases()) Use(p, a->pitch);
#pragma once

#include <string>

#include "headmotion/audio/decode.h"
#include "headmotion/core/result.h"
#include "headmotion/pitch/tracker.h"
#include "headmotion/prosody/segmentation.h"

namespace headmotion::prosody {

// Everything that decides how speech is analysed (stored in a database's build section).
struct SpeechParams {
  pitch::PitchParams pitch;
  SegmentationParams segmentation;
};

struct SpeechAnalysis {
  pitch::PitchTrack pitch;     // The tracker's raw contour.
  Segmentation segmentation;   // Its cleaned contour, segments and phrases.
};

// Steps 1 and 2 on a file; errors name the file.
Result<SpeechAnalysis> AnalyzeSpeechFile(const std::string& audio_path, const SpeechParams& params,
                                         const pitch::FileTrackOptions& options = {});
// Steps 1 and 2 on decoded audio; errors name signal.source.path.
Result<SpeechAnalysis> AnalyzeSpeech(const audio::Signal& signal, const SpeechParams& params);
// Step 2 on a pitch track made with params.pitch (e.g. a part of a streamed file).
Result<SpeechAnalysis> AnalyzeSpeechPitch(pitch::PitchTrack track, const SpeechParams& params);

}  // namespace headmotion::prosody
