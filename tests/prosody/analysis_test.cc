// Speech analysis: the one entry from audio to segments, as the database build, synthesis
// and the figures use it.
#include "headmotion/prosody/analysis.h"

#include <gtest/gtest.h>
#include <sndfile.h>

#include <cmath>
#include <filesystem>

#include "support/test_audio.h"
#include "support/test_support.h"

namespace headmotion::prosody {
namespace {

// Two phrases of speech-like voicing separated by a 0.6 s pause, written as a WAV file.
std::string SpeechFile() {
  static const std::string path = [] {
    const std::string p = (headmotion::testing::TempDir() / "speech.wav").string();
    auto f0 = [](double t) {
      const bool voiced = (t > 0.2 && t < 1.4 && std::fmod(t, 0.4) < 0.3) || (t > 2.0 && t < 3.0);
      return voiced ? 120.0 + 20.0 * std::sin(3.0 * t) : 0.0;
    };
    const std::vector<float> samples = headmotion::testing::SynthVoice(16000.0, 3.4, f0, 30.0);
    HM_ASSERT(headmotion::testing::WriteAudio(p, samples, 16000, 1, SF_FORMAT_WAV | SF_FORMAT_PCM_16));
    return p;
  }();
  return path;
}

void ExpectSameSegments(const Segmentation& a, const Segmentation& b) {
  EXPECT_EQ(a.segments(), b.segments());
  EXPECT_EQ(a.phrases(), b.phrases());
  EXPECT_EQ(a.pitch().f0(), b.pitch().f0());
}

TEST(SpeechAnalysis, FileAndSignalGiveThePitchAndSegmentsOfTheStagesInTurn) {
  const SpeechParams params;
  Result<SpeechAnalysis> file = AnalyzeSpeechFile(SpeechFile(), params);
  ASSERT_TRUE(file.ok()) << file.error().ToString();
  ASSERT_FALSE(file->segmentation.segments().empty());
  EXPECT_EQ(file->segmentation.phrases().size(), 2u);

  Result<pitch::PitchTrack> track = pitch::TrackPitchFile(SpeechFile(), params.pitch);
  ASSERT_TRUE(track.ok());
  Result<Segmentation> seg = SegmentPitch(*track, params.segmentation);
  ASSERT_TRUE(seg.ok());
  ASSERT_EQ(file->pitch.frames.size(), track->frames.size());
  for (size_t i = 0; i < track->frames.size(); ++i) {
    ASSERT_EQ(file->pitch.frames[i].f0_hz, track->frames[i].f0_hz) << i;
  }
  ExpectSameSegments(file->segmentation, *seg);

  Result<audio::Signal> signal = audio::DecodeMono(SpeechFile());
  ASSERT_TRUE(signal.ok());
  Result<SpeechAnalysis> decoded = AnalyzeSpeech(*signal, params);
  ASSERT_TRUE(decoded.ok()) << decoded.error().ToString();
  ExpectSameSegments(decoded->segmentation, file->segmentation);
}

TEST(SpeechAnalysis, TheSegmentationParametersGiven) {
  SpeechParams params;
  params.segmentation.min_pause_s = 1.0;  // Longer than the pause: one phrase.
  params.segmentation.max_tail_s = 1.0;
  Result<SpeechAnalysis> one = AnalyzeSpeechFile(SpeechFile(), params);
  ASSERT_TRUE(one.ok()) << one.error().ToString();
  EXPECT_EQ(one->segmentation.phrases().size(), 1u);
  params.segmentation.min_pause_s = -1.0;
  Result<SpeechAnalysis> bad = AnalyzeSpeechFile(SpeechFile(), params);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().file, SpeechFile());
  EXPECT_NE(bad.error().location.find("min_pause_s"), std::string::npos) << bad.error().ToString();
}

TEST(SpeechAnalysis, ErrorsNameTheFile) {
  const std::string missing = (headmotion::testing::TempDir() / "missing.wav").string();
  Result<SpeechAnalysis> r = AnalyzeSpeechFile(missing, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().file, missing);
  SpeechParams params;
  params.pitch.ceiling_hz = 9000.0;  // Above the 16 kHz file's Nyquist frequency.
  Result<SpeechAnalysis> high = AnalyzeSpeechFile(SpeechFile(), params);
  ASSERT_FALSE(high.ok());
  EXPECT_EQ(high.error().file, SpeechFile());
}

TEST(SpeechAnalysis, APitchTrackOfAnotherTimeStepIsRefused) {
  Result<pitch::PitchTrack> track = pitch::TrackPitchFile(SpeechFile(), {});
  ASSERT_TRUE(track.ok());
  SpeechParams params;
  params.pitch.time_step_s = 0.01;
  EXPECT_FALSE(AnalyzeSpeechPitch(*track, params).ok());
  EXPECT_TRUE(AnalyzeSpeechPitch(*track, {}).ok());
}

}  // namespace
}  // namespace headmotion::prosody
