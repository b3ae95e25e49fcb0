// Pitch tracking through the C API.
#include <limits>

#include "c_api.h"
#include "headmotion/pitch/pitch_io.h"

namespace headmotion::capi {
namespace {

hm_pitch_params DefaultPitchParams() {
  const pitch::PitchParams p;
  return hm_pitch_params{
      .struct_size = sizeof(hm_pitch_params),
      .floor_hz = p.floor_hz,
      .ceiling_hz = p.ceiling_hz,
      .time_step_s = p.time_step_s,
      .max_candidates = p.max_candidates,
      .silence_threshold = p.silence_threshold,
      .voicing_threshold = p.voicing_threshold,
      .octave_cost = p.octave_cost,
      .octave_jump_cost = p.octave_jump_cost,
      .voiced_unvoiced_cost = p.voiced_unvoiced_cost,
      .single_pass = p.speaker_range ? 0 : 1,
  };
}

hm_status ToPitchParams(const hm_pitch_params* user, pitch::PitchParams& out) {
  hm_pitch_params p;
  if (hm_status s =
          ReadParams(user, DefaultPitchParams(), sizeof(hm_pitch_params), "hm_pitch_params", p);
      s != HM_OK) {
    return s;
  }
  out = pitch::PitchParams{};
  out.floor_hz = p.floor_hz;
  out.ceiling_hz = p.ceiling_hz;
  out.time_step_s = p.time_step_s;
  out.max_candidates = p.max_candidates;
  out.silence_threshold = p.silence_threshold;
  out.voicing_threshold = p.voicing_threshold;
  out.octave_cost = p.octave_cost;
  out.octave_jump_cost = p.octave_jump_cost;
  out.voiced_unvoiced_cost = p.voiced_unvoiced_cost;
  out.speaker_range = p.single_pass == 0;
  return HM_OK;
}

hm_status Wrap(Result<pitch::PitchTrack> track, std::string source, hm_pitch** out) {
  if (!track) return SetError(track.error());
  auto handle = std::make_unique<hm_pitch>();
  const size_t n = track->frames.size();
  handle->times_s.reserve(n);
  handle->f0_hz.reserve(n);
  handle->strength.reserve(n);
  handle->intensity_db.reserve(n);
  for (const pitch::PitchFrame& f : track->frames) {
    handle->times_s.push_back(f.time_s);
    handle->f0_hz.push_back(f.f0_hz);
    handle->strength.push_back(f.strength);
    handle->intensity_db.push_back(f.intensity_db);
  }
  handle->track = std::move(*track);
  handle->source = std::move(source);
  *out = handle.release();
  return HM_OK;
}

}  // namespace
}  // namespace headmotion::capi

using namespace headmotion;
using namespace headmotion::capi;

extern "C" {

hm_status hm_pitch_params_init(hm_pitch_params* params, size_t struct_size) {
  return Guard([&] {
    return InitParams(params, struct_size, DefaultPitchParams(), sizeof(hm_pitch_params),
                      "hm_pitch_params");
  });
}

hm_status hm_pitch_track_file(const char* audio_path, const hm_pitch_params* params,
                              hm_pitch** out) {
  return Guard([&] {
    if (audio_path == nullptr) return Invalid("hm_pitch_track_file: audio_path is NULL");
    if (out == nullptr) return Invalid("hm_pitch_track_file: out is NULL");
    pitch::PitchParams p;
    if (hm_status s = ToPitchParams(params, p); s != HM_OK) return s;
    return Wrap(bindings::TrackPitchFile(audio_path, p), audio_path, out);
  });
}

hm_status hm_pitch_track_samples(const float* samples, size_t frames, int channels,
                                 double sample_rate, const hm_pitch_params* params,
                                 hm_pitch** out) {
  return Guard([&] {
    if (out == nullptr) return Invalid("hm_pitch_track_samples: out is NULL");
    if (channels < 1) return Invalid("hm_pitch_track_samples: channels must be at least 1");
    if (frames > std::numeric_limits<size_t>::max() / static_cast<size_t>(channels)) {
      return Invalid("hm_pitch_track_samples: frames * channels overflows");
    }
    if (samples == nullptr && frames > 0) return Invalid("hm_pitch_track_samples: samples is NULL");
    pitch::PitchParams p;
    if (hm_status s = ToPitchParams(params, p); s != HM_OK) return s;
    const std::span<const float> interleaved(samples, frames * static_cast<size_t>(channels));
    return Wrap(bindings::TrackPitchSamples(interleaved, channels, sample_rate, p), "", out);
  });
}

size_t hm_pitch_frame_count(const hm_pitch* pitch) {
  return pitch != nullptr ? pitch->times_s.size() : 0;
}
const double* hm_pitch_times(const hm_pitch* pitch) {
  return pitch != nullptr ? DataOrNull(pitch->times_s) : nullptr;
}
const double* hm_pitch_f0_hz(const hm_pitch* pitch) {
  return pitch != nullptr ? DataOrNull(pitch->f0_hz) : nullptr;
}
const double* hm_pitch_strength(const hm_pitch* pitch) {
  return pitch != nullptr ? DataOrNull(pitch->strength) : nullptr;
}
const double* hm_pitch_intensity_db(const hm_pitch* pitch) {
  return pitch != nullptr ? DataOrNull(pitch->intensity_db) : nullptr;
}
double hm_pitch_search_floor_hz(const hm_pitch* pitch) {
  return pitch != nullptr ? pitch->track.search_floor_hz : 0.0;
}
double hm_pitch_search_ceiling_hz(const hm_pitch* pitch) {
  return pitch != nullptr ? pitch->track.search_ceiling_hz : 0.0;
}

hm_status hm_pitch_write(const hm_pitch* pitch, const char* path, hm_pitch_format format) {
  return Guard([&] {
    if (pitch == nullptr) return Invalid("hm_pitch_write: pitch is NULL");
    if (path == nullptr) return Invalid("hm_pitch_write: path is NULL");
    const char* name = nullptr;
    switch (format) {
      case HM_PITCH_FORMAT_AUTO:
        name = "";
        break;
      case HM_PITCH_FORMAT_CSV:
        name = "csv";
        break;
      case HM_PITCH_FORMAT_JSON:
        name = "json";
        break;
      case HM_PITCH_FORMAT_PITCHTIER:
        name = "pitchtier";
        break;
    }
    if (name == nullptr) {
      return Invalid("format " + std::to_string(static_cast<int>(format)) +
                     " is not an hm_pitch_format");
    }
    if (std::string(path) == "-") return Invalid("hm_pitch_write: give a file, not '-'");
    Result<pitch::PitchFormat> f = bindings::PitchFormatFor(path, name);
    if (!f) return SetError(f.error());
    if (Status written = pitch::WritePitchFile(pitch->track, path, *f, pitch->source); !written) {
      return SetError(written.error());
    }
    return HM_OK;
  });
}

void hm_pitch_free(hm_pitch* pitch) { delete pitch; }

}  // extern "C"
