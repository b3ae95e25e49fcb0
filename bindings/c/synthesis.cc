// Synthesis through the C API: from a file, from samples, and streamed.
#include <algorithm>
#include <cstddef>
#include <limits>

#include "c_api.h"

namespace headmotion::capi {
namespace {

const hm_stream_params kStreamDefaults = {
    .struct_size = sizeof(hm_stream_params),
    .lookahead_s = synthesis::LiveParams{}.lookahead_s,
    .keep = 0,
};

hm_status WrapMotion(Result<bindings::Motion> motion, hm_motion** out) {
  if (!motion) return SetError(motion.error());
  *out = new hm_motion{std::move(*motion), true};
  return HM_OK;
}

// Samples, frames and channels as the functions taking a buffer check them.
hm_status CheckSamples(const char* function, const float* samples, size_t frames, int channels) {
  if (channels < 1) {
    return Invalid(std::string(function) + ": channels is " + std::to_string(channels) +
                   ", at least 1 is needed");
  }
  if (frames > std::numeric_limits<size_t>::max() / static_cast<size_t>(channels)) {
    return Invalid(std::string(function) + ": frames * channels overflows");
  }
  if (samples == nullptr && frames > 0) return Invalid(std::string(function) + ": samples is NULL");
  return HM_OK;
}

// Takes the poses that became final into the handle's queue, dropping the pulled ones once
// they are the larger part (so that the queue holds what the caller has not pulled).
void Refill(hm_stream& s) {
  if (s.next > 0 && 2 * s.next >= s.pending.size()) {
    s.pending.erase(s.pending.begin(), s.pending.begin() + static_cast<std::ptrdiff_t>(s.next));
    s.next = 0;
  }
  s.stream->Pull(s.pending);
}

}  // namespace

hm_synthesis_params DefaultSynthesisParams() {
  const synthesis::OutputParams o;
  return hm_synthesis_params{
      .struct_size = sizeof(hm_synthesis_params),
      .fps = o.fps,
      .seed = o.seed,
      .intensity = o.intensity,
      .still = o.still ? 1 : 0,
      .translation = o.translation ? 1 : 0,
      .tunable_names = nullptr,
      .tunable_values = nullptr,
      .tunable_count = 0,
  };
}

hm_status ToSynthesisParams(const hm_synthesis_params* user, synthesis::SynthesisParams& out) {
  hm_synthesis_params p;
  if (hm_status s = ReadParams(user, DefaultSynthesisParams(), sizeof(hm_synthesis_params),
                               "hm_synthesis_params", p);
      s != HM_OK) {
    return s;
  }
  bindings::SynthesisSettings settings;
  settings.output.fps = p.fps;
  settings.output.seed = p.seed;
  settings.output.intensity = p.intensity;
  settings.output.still = p.still != 0;
  settings.output.translation = p.translation != 0;
  if (p.tunable_count > 0 && (p.tunable_names == nullptr || p.tunable_values == nullptr)) {
    return Invalid("hm_synthesis_params: tunable_names or tunable_values is NULL");
  }
  for (size_t i = 0; i < p.tunable_count; ++i) {
    if (p.tunable_names[i] == nullptr)
      return Invalid("hm_synthesis_params: a tunable name is NULL");
    settings.tunables.emplace_back(p.tunable_names[i], p.tunable_values[i]);
  }
  Result<synthesis::SynthesisParams> params = bindings::MakeSynthesisParams(settings);
  if (!params) return SetError(params.error());
  out = *params;
  return HM_OK;
}

}  // namespace headmotion::capi

using namespace headmotion;
using namespace headmotion::capi;

extern "C" {

hm_status hm_synthesis_params_init(hm_synthesis_params* params, size_t struct_size) {
  return Guard([&] {
    return InitParams(params, struct_size, DefaultSynthesisParams(), sizeof(hm_synthesis_params),
                      "hm_synthesis_params");
  });
}

hm_status hm_synthesize_file(const hm_database* db, const char* audio_path,
                             const hm_synthesis_params* params, hm_motion** out) {
  return Guard([&] {
    if (db == nullptr) return Invalid("hm_synthesize_file: db is NULL");
    if (audio_path == nullptr) return Invalid("hm_synthesize_file: audio_path is NULL");
    if (out == nullptr) return Invalid("hm_synthesize_file: out is NULL");
    synthesis::SynthesisParams p;
    if (hm_status s = ToSynthesisParams(params, p); s != HM_OK) return s;
    return WrapMotion(bindings::SynthesizeFile(*db->db, audio_path, p), out);
  });
}

hm_status hm_synthesize_samples(const hm_database* db, const float* samples, size_t frames,
                                int channels, double sample_rate, const hm_synthesis_params* params,
                                hm_motion** out) {
  return Guard([&] {
    if (db == nullptr) return Invalid("hm_synthesize_samples: db is NULL");
    if (out == nullptr) return Invalid("hm_synthesize_samples: out is NULL");
    if (hm_status s = CheckSamples("hm_synthesize_samples", samples, frames, channels); s != HM_OK)
      return s;
    synthesis::SynthesisParams p;
    if (hm_status s = ToSynthesisParams(params, p); s != HM_OK) return s;
    const std::span<const float> interleaved(samples, frames * static_cast<size_t>(channels));
    return WrapMotion(bindings::SynthesizeSamples(*db->db, interleaved, channels, sample_rate, p),
                      out);
  });
}

hm_status hm_stream_params_init(hm_stream_params* params, size_t struct_size) {
  return Guard([&] {
    return InitParams(params, struct_size, kStreamDefaults, sizeof(hm_stream_params),
                      "hm_stream_params");
  });
}

hm_status hm_stream_create(const hm_database* db, double sample_rate,
                           const hm_synthesis_params* params, const hm_stream_params* stream_params,
                           hm_stream** out) {
  return Guard([&] {
    if (db == nullptr) return Invalid("hm_stream_create: db is NULL");
    if (out == nullptr) return Invalid("hm_stream_create: out is NULL");
    synthesis::SynthesisParams p;
    if (hm_status s = ToSynthesisParams(params, p); s != HM_OK) return s;
    hm_stream_params sp;
    if (hm_status s = ReadParams(stream_params, kStreamDefaults, sizeof(hm_stream_params),
                                 "hm_stream_params", sp);
        s != HM_OK) {
      return s;
    }
    synthesis::LiveParams live;
    live.lookahead_s = sp.lookahead_s;
    Result<std::unique_ptr<bindings::Stream>> stream =
        bindings::Stream::Create(db->db, sample_rate, p, live, sp.keep != 0);
    if (!stream) return SetError(stream.error());
    auto* handle = new hm_stream;
    handle->stream = std::move(*stream);
    *out = handle;
    return HM_OK;
  });
}

hm_status hm_stream_push(hm_stream* stream, const float* samples, size_t frames, int channels) {
  return Guard([&] {
    if (stream == nullptr) return Invalid("hm_stream_push: stream is NULL");
    if (hm_status s = CheckSamples("hm_stream_push", samples, frames, channels); s != HM_OK)
      return s;
    const std::span<const float> interleaved(samples, frames * static_cast<size_t>(channels));
    if (Status pushed = stream->stream->Push(interleaved, channels); !pushed) {
      return SetError(pushed.error());
    }
    Refill(*stream);
    return HM_OK;
  });
}

hm_status hm_stream_cue(hm_stream* stream, const char* cue_json) {
  return Guard([&] {
    if (stream == nullptr) return Invalid("hm_stream_cue: stream is NULL");
    if (cue_json == nullptr) return Invalid("hm_stream_cue: cue_json is NULL");
    if (Status ok = stream->stream->PushCue(cue_json); !ok) return SetError(ok.error());
    return HM_OK;
  });
}

hm_status hm_stream_cue_osc(hm_stream* stream, const void* packet, size_t size, size_t* pushed) {
  return Guard([&] {
    if (pushed != nullptr) *pushed = 0;
    if (stream == nullptr) return Invalid("hm_stream_cue_osc: stream is NULL");
    if (packet == nullptr && size > 0) return Invalid("hm_stream_cue_osc: packet is NULL");
    Result<int> n = stream->stream->PushOscCues(
        std::string_view(packet != nullptr ? static_cast<const char*>(packet) : "", size));
    if (!n) return SetError(n.error());
    if (pushed != nullptr) *pushed = static_cast<size_t>(*n);
    return HM_OK;
  });
}

hm_status hm_stream_finish(hm_stream* stream) {
  return Guard([&] {
    if (stream == nullptr) return Invalid("hm_stream_finish: stream is NULL");
    if (Status finished = stream->stream->Finish(); !finished) return SetError(finished.error());
    Refill(*stream);
    return HM_OK;
  });
}

size_t hm_stream_available(const hm_stream* stream) {
  return stream != nullptr ? stream->pending.size() - stream->next : 0;
}

hm_status hm_stream_pull(hm_stream* stream, hm_pose* poses, size_t capacity, size_t* count) {
  return Guard([&] {
    if (stream == nullptr) return Invalid("hm_stream_pull: stream is NULL");
    if (count == nullptr) return Invalid("hm_stream_pull: count is NULL");
    if (poses == nullptr && capacity > 0) return Invalid("hm_stream_pull: poses is NULL");
    const size_t n = std::min(capacity, stream->pending.size() - stream->next);
    for (size_t i = 0; i < n; ++i) {
      const synthesis::StreamPose& p = stream->pending[stream->next + i];
      hm_pose& out = poses[i];
      out.frame = p.frame;
      out.time_s = p.time_s;
      out.quaternion_wxyz[0] = p.rotation.w();
      out.quaternion_wxyz[1] = p.rotation.x();
      out.quaternion_wxyz[2] = p.rotation.y();
      out.quaternion_wxyz[3] = p.rotation.z();
      bindings::YawPitchRollDegrees(p.rotation, out.euler_deg);
      for (int k = 0; k < 3; ++k) out.translation_m[k] = p.translation_m[k];
    }
    stream->next += n;
    *count = n;
    return HM_OK;
  });
}

double hm_stream_lookahead_s(const hm_stream* stream) {
  return stream != nullptr ? stream->stream->synthesizer().lookahead_s() : 0.0;
}

double hm_stream_latency_s(const hm_stream* stream) {
  return stream != nullptr ? stream->stream->synthesizer().latency_s() : 0.0;
}

hm_status hm_stream_motion(const hm_stream* stream, hm_motion** out) {
  return Guard([&] {
    if (stream == nullptr) return Invalid("hm_stream_motion: stream is NULL");
    if (out == nullptr) return Invalid("hm_stream_motion: out is NULL");
    Result<bindings::Motion> motion = stream->stream->Track();
    if (!motion) return SetError(motion.error());
    *out = new hm_motion{std::move(*motion), false};
    return HM_OK;
  });
}

void hm_stream_free(hm_stream* stream) { delete stream; }

}  // extern "C"
