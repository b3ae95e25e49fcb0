#include "headmotion/prosody/analysis.h"

#include <cmath>
#include <utility>

namespace headmotion::prosody {

Result<SpeechAnalysis> AnalyzeSpeechPitch(pitch::PitchTrack track, const SpeechParams& params) {
  if (std::abs(track.grid.step_s - params.pitch.time_step_s) > 1e-12) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "pitch track time step differs from the analysis parameters'");
  }
  Result<Segmentation> seg = SegmentPitch(track, params.segmentation);
  if (!seg) return seg.error();
  return SpeechAnalysis{.pitch = std::move(track), .segmentation = std::move(*seg)};
}

Result<SpeechAnalysis> AnalyzeSpeechFile(const std::string& audio_path, const SpeechParams& params,
                                         const pitch::FileTrackOptions& options) {
  Result<pitch::PitchTrack> track = pitch::TrackPitchFile(audio_path, params.pitch, options);
  if (!track) return track.error().InFile(audio_path);
  Result<SpeechAnalysis> analysis = AnalyzeSpeechPitch(std::move(*track), params);
  if (!analysis) return analysis.error().InFile(audio_path);
  return analysis;
}

Result<SpeechAnalysis> AnalyzeSpeech(const audio::Signal& signal, const SpeechParams& params) {
  Result<pitch::PitchTrack> track = pitch::TrackPitch(signal, params.pitch);
  if (!track) return track.error().InFile(signal.source.path);
  Result<SpeechAnalysis> analysis = AnalyzeSpeechPitch(std::move(*track), params);
  if (!analysis) return analysis.error().InFile(signal.source.path);
  return analysis;
}

}  // namespace headmotion::prosody
