// Analysed takes made from numbers alone (no audio, no capture files), for database tests and
// the database fuzz target: a pitch track with voiced runs, short gaps and pauses, and a head
// track nodding and turning smoothly.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>

#include "headmotion/database/build.h"

namespace headmotion::testing {

// `seconds` of take on the 120 Hz timeline. `variant` shifts the rhythm, pitch and motion so
// that takes differ. With `gap_from`..`gap_to` (seconds) the motion has no samples there.
inline database::AnalyzedTake SyntheticTake(const std::string& id, double seconds, int variant,
                                            double gap_from = -1.0, double gap_to = -1.0) {
  const database::BuildParams params;
  const double step = params.pitch.time_step_s;
  pitch::PitchTrack track;
  track.params = params.pitch;
  track.sample_rate = 16000.0;
  track.duration_s = seconds;
  track.grid.step_s = step;
  track.grid.first_time_s = 0.02;
  track.grid.count = static_cast<int64_t>(std::floor((seconds - 0.04) / step)) + 1;
  const double base_hz = 110.0 + 20.0 * variant;
  for (int64_t i = 0; i < track.grid.count; ++i) {
    const double t = track.grid.time_s(i);
    // Syllables of 0.25-0.45 s with 0.1 s gaps; every fourth gap is a 0.5 s pause.
    const double syllable = 0.35 + 0.1 * std::sin(0.7 * variant + 3.0 * std::floor(t / 0.55));
    const double cycle = std::fmod(t, 2.2);
    const bool pause = cycle > 1.7;
    const bool voiced = !pause && std::fmod(cycle, 0.55) < syllable && t > 0.1;
    pitch::PitchFrame f;
    f.time_s = t;
    f.f0_hz = voiced ? base_hz * (1.0 + 0.15 * std::sin(2.0 * t + variant)) : 0.0;
    f.strength = voiced ? 0.9 : 0.2;
    f.intensity_db = voiced ? 70.0 : 40.0;
    track.frames.push_back(f);
  }
  Result<prosody::Segmentation> seg = prosody::SegmentPitch(track, params.segmentation);
  HM_ASSERT(seg.ok());

  motion::HeadTrack m;
  m.fps = 1.0 / step;
  m.start_time_s = track.grid.first_time_s;
  m.info.source_file = id + ".synthetic";
  for (int64_t i = 0; i < track.grid.count; ++i) {
    const double t = track.grid.time_s(i);
    const bool gap = t >= gap_from && t < gap_to;
    motion::YawPitchRoll a{0.3 * std::sin(0.9 * t + variant), 0.1 * std::sin(2.3 * t),
                           0.05 * std::cos(1.1 * t + 0.5 * variant)};
    m.rotations.push_back(motion::FromYawPitchRoll(a));
    m.translations_m.emplace_back(0.01 * std::sin(t), 0.25, 0.005 * std::cos(t));
    m.valid.push_back(gap ? 0 : 1);
  }
  database::TakeInfo info;
  info.id = id;
  info.source_id = id;
  info.speaker = "speaker-" + std::to_string(variant % 2);
  info.audio = id + ".wav";
  info.motion = id + ".synthetic";
  info.motion_format = "synthetic";
  info.license = "test";
  info.audio_duration_s = seconds;
  info.first_frame_time_s = track.grid.first_time_s;
  info.frame_step_s = step;
  info.has_translation = true;
  int64_t with_motion = 0;
  for (uint8_t v : m.valid) with_motion += v;
  info.motion_frames = with_motion;
  return database::AnalyzedTake{.info = info,
                                .pitch = std::move(track),
                                .segmentation = std::move(*seg),
                                .motion = std::move(m),
                                .notes = {}};
}

}  // namespace headmotion::testing
