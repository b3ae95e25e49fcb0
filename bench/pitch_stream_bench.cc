// CPU cost of the streamed pitch tracker (pitch/stream.h) per second of audio, against the
// whole-file tracker on the same samples in the same run. The live synthesiser's whole budget
// is 20 ms of CPU per second of audio (2 % of one core); the counter cpu_s_per_audio_s gives
// this stage's share (multiply by 1000 for ms per second).
//
//   build/release/bench/pitch_stream_bench [--benchmark_filter=...]
//
// Audio: the LibriVox clip of pocketsphinx-testdata (16 kHz, 7.1 s), pushed in chunks of 160
// samples (10 ms, a typical audio callback); the benchmarks fail when it is missing.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <span>
#include <string>
#include <vector>

#include "headmotion/audio/decode.h"
#include "headmotion/pitch/stream.h"
#include "headmotion/pitch/tracker.h"

namespace {

using namespace headmotion;

const audio::Signal& Speech() {
  static const audio::Signal signal = [] {
    Result<audio::Signal> s = audio::DecodeMono(
        "/usr/share/pocketsphinx/test/data/librivox/sense_and_sensibility_01_austen_64kb-0870.wav");
    return s ? std::move(*s) : audio::Signal{};
  }();
  return signal;
}

void SetCounters(benchmark::State& state, const audio::Signal& s) {
  state.counters["cpu_s_per_audio_s"] = benchmark::Counter(
      s.duration_s(), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void Stream(benchmark::State& state, bool speaker_range, int lag) {
  const audio::Signal& s = Speech();
  if (s.samples.empty()) return state.SkipWithError("install pocketsphinx-testdata");
  pitch::PitchParams p;
  p.speaker_range = speaker_range;
  pitch::StreamParams sp;
  sp.lag_frames = lag;
  std::vector<pitch::PitchFrame> frames;
  frames.reserve(static_cast<size_t>(s.duration_s() * 130.0));
  const std::span<const float> x(s.samples);
  for (auto _ : state) {
    frames.clear();
    pitch::PitchStream stream(s.sample_rate, p, sp);
    for (size_t i = 0; i < x.size(); i += 160) {
      if (!stream.Push(x.subspan(i, std::min<size_t>(160, x.size() - i)), frames)) {
        state.SkipWithError("push failed");
        return;
      }
    }
    if (!stream.Finish(frames)) state.SkipWithError("finish failed");
    benchmark::DoNotOptimize(frames.data());
  }
  SetCounters(state, s);
}

void Whole(benchmark::State& state, bool speaker_range) {
  const audio::Signal& s = Speech();
  if (s.samples.empty()) return state.SkipWithError("install pocketsphinx-testdata");
  pitch::PitchParams p;
  p.speaker_range = speaker_range;
  for (auto _ : state) {
    Result<pitch::PitchTrack> track = pitch::TrackPitch(s, p);
    if (!track) state.SkipWithError("track failed");
    benchmark::DoNotOptimize(track->frames.data());
  }
  SetCounters(state, s);
}

const bool kRegistered = [] {
  const int default_lag = pitch::StreamParams{}.lag_frames;
  for (bool range : {false, true}) {
    const std::string mode = range ? "online_range" : "given_range";
    for (int lag : {default_lag, 60}) {
      benchmark::RegisterBenchmark(("stream/" + mode + "/lag:" + std::to_string(lag)).c_str(),
                                   Stream, range, lag)
          ->Unit(benchmark::kMillisecond);
    }
    benchmark::RegisterBenchmark(
        ("whole_file/" + std::string(range ? "two_pass" : "single_pass")).c_str(), Whole, range)
        ->Unit(benchmark::kMillisecond);
  }
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
