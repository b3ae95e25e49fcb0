#include "headmotion/pitch/stream.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "headmotion/audio/decode.h"
#include "headmotion/pitch/path_finder.h"
#include "pitch/frame_analyzer.h"
#include "support/test_audio.h"
#include "support/test_support.h"

// Counts heap allocations, so that a test can show that pushing samples allocates nothing in
// steady state. GCC does not see that the replaced operator new below is malloc and warns
// about every inlined delete of the file.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
namespace {
std::atomic<int64_t> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace headmotion::pitch {
namespace {

std::vector<PitchFrame> StreamInChunks(std::span<const float> x, double fs, const PitchParams& p,
                                       const StreamParams& sp, const std::vector<size_t>& sizes) {
  PitchStream stream(fs, p, sp);
  std::vector<PitchFrame> frames;
  size_t i = 0, c = 0;
  while (i < x.size()) {
    const size_t n = std::min(sizes[c++ % sizes.size()], x.size() - i);
    EXPECT_TRUE(stream.Push(x.subspan(i, n), frames).ok());
    i += n;
  }
  EXPECT_TRUE(stream.Finish(frames).ok());
  EXPECT_EQ(stream.frames_returned(), static_cast<int64_t>(frames.size()));
  return frames;
}

void ExpectSameFrames(const std::vector<PitchFrame>& a, const std::vector<PitchFrame>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].time_s, b[k].time_s) << "frame " << k;
    ASSERT_EQ(a[k].f0_hz, b[k].f0_hz) << "frame " << k;
    ASSERT_EQ(a[k].strength, b[k].strength) << "frame " << k;
    ASSERT_EQ(a[k].intensity_db, b[k].intensity_db) << "frame " << k;
  }
}

audio::Signal LibriVox() {
  Result<audio::Signal> s = audio::DecodeMono(testing::kLibriVoxClip);
  return s ? std::move(*s) : audio::Signal{};
}

// A voice gliding between 110 and 220 Hz, with pauses, for `seconds`.
std::vector<float> GlidingVoice(double fs, double seconds) {
  return testing::SynthVoice(
      fs, seconds,
      [](double t) {
        const double phase = std::fmod(t, 2.0);
        if (phase > 1.6) return 0.0;  // A pause every 2 s.
        return 165.0 + 55.0 * std::sin(2.0 * 3.14159265358979 * 0.3 * t);
      },
      30.0);
}

// --- FixedLagPath on hand-built lattices -------------------------------------------------------

PathLattice RandomLattice(std::mt19937& rng, int64_t frames, int width) {
  PathLattice lattice;
  lattice.frames = frames;
  lattice.width = width;
  lattice.octave_jump_cost = 0.42f;
  lattice.voiced_unvoiced_cost = 0.168f;
  std::uniform_real_distribution<float> strength(0.0f, 1.0f), hz(80.0f, 400.0f);
  std::uniform_int_distribution<int> used(1, width);
  for (int64_t k = 0; k < frames; ++k) {
    const int n = used(rng);
    for (int j = 0; j < width; ++j) {
      lattice.frequency_hz.push_back(j == 0 ? 0.0f : (j < n ? hz(rng) : -1.0f));
      lattice.local_score.push_back(j < n ? strength(rng)
                                          : -std::numeric_limits<float>::infinity());
    }
  }
  return lattice;
}

std::vector<int> FixedLagChoices(const PathLattice& lattice, int lag) {
  FixedLagPath path(lattice.width, lag, lattice.octave_jump_cost, lattice.voiced_unvoiced_cost);
  std::vector<int> chosen;
  const size_t w = static_cast<size_t>(lattice.width);
  for (int64_t k = 0; k < lattice.frames; ++k) {
    const int node =
        path.Push(lattice.frequency_hz.data() + k * w, lattice.local_score.data() + k * w);
    if (k >= lag) {
      EXPECT_GE(node, 0);
      chosen.push_back(node);
    } else {
      EXPECT_EQ(node, -1);
    }
  }
  path.Finish(chosen);
  return chosen;
}

TEST(FixedLagPathTest, LagAsLongAsTheLatticeGivesTheFullViterbiPath) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const PathLattice lattice = RandomLattice(rng, 1 + trial * 3, 6);
    const std::vector<int> full = Backtrack(RunForward(lattice));
    EXPECT_EQ(FixedLagChoices(lattice, static_cast<int>(lattice.frames)), full) << trial;
    EXPECT_EQ(FixedLagChoices(lattice, static_cast<int>(lattice.frames) + 5), full) << trial;
  }
}

TEST(FixedLagPathTest, DecisionsApproachTheFullPathAsTheLagGrows) {
  std::mt19937 rng(11);
  const PathLattice lattice = RandomLattice(rng, 2000, 5);
  const std::vector<int> full = Backtrack(RunForward(lattice));
  auto differing = [&](int lag) {
    const std::vector<int> c = FixedLagChoices(lattice, lag);
    EXPECT_EQ(c.size(), full.size());
    int n = 0;
    for (size_t k = 0; k < c.size(); ++k) n += c[k] != full[k];
    return n;
  };
  const int at0 = differing(0), at20 = differing(20);
  EXPECT_GT(at0, 0);  // Random scores: deciding at once differs somewhere.
  EXPECT_LE(at20, at0);
  EXPECT_LT(at20, 20);
}

TEST(FixedLagPathTest, TiesGoToTheLowestIndex) {
  PathLattice lattice;
  lattice.frames = 3;
  lattice.width = 3;
  lattice.octave_jump_cost = 0.35f;
  lattice.voiced_unvoiced_cost = 0.14f;
  lattice.frequency_hz = {0, 100, 100, 0, 100, 100, 0, 100, 100};
  lattice.local_score = {0.2f, 0.5f, 0.5f, 0.2f, 0.5f, 0.5f, 0.2f, 0.5f, 0.5f};
  EXPECT_EQ(FixedLagChoices(lattice, 1), (std::vector<int>{1, 1, 1}));
  EXPECT_EQ(FixedLagChoices(lattice, 0), (std::vector<int>{1, 1, 1}));
}

// --- PitchStream ----------------------------------------------------------------------------

TEST(PitchStreamTest, WithTheWholeSignalKnownItGivesTheWholeFileTrackBitForBit) {
  // Lag past the last frame, the recording's own peak and grid, the range given: nothing is
  // left to the stream's causal rules, so every frame must equal TrackPitch's single pass.
  const audio::Signal s = LibriVox();
  if (s.samples.empty()) GTEST_SKIP() << "pocketsphinx-testdata not installed";
  PitchParams p;
  p.speaker_range = false;
  Result<PitchTrack> whole = TrackPitch(s, p);
  ASSERT_TRUE(whole.ok());
  StreamParams sp;
  sp.lag_frames = static_cast<int>(whole->grid.count) + 1;
  sp.first_frame_s = whole->grid.first_time_s;
  sp.peak_hint =
      internal::WholeSignalPeak(s.samples.data(), static_cast<int64_t>(s.samples.size()));
  ExpectSameFrames(StreamInChunks(s.samples, s.sample_rate, p, sp, {4096}), whole->frames);
}

TEST(PitchStreamTest, ChunkingDoesNotChangeAFrame) {
  const audio::Signal s = LibriVox();
  if (s.samples.empty()) GTEST_SKIP() << "pocketsphinx-testdata not installed";
  for (bool speaker_range : {false, true}) {
    PitchParams p;
    p.speaker_range = speaker_range;
    const StreamParams sp;
    const std::vector<PitchFrame> reference =
        StreamInChunks(s.samples, s.sample_rate, p, sp, {s.samples.size()});
    ASSERT_GT(reference.size(), 800u);
    for (size_t chunk : {size_t{1}, size_t{37}, size_t{160}, size_t{4096}}) {
      SCOPED_TRACE(chunk);
      ExpectSameFrames(StreamInChunks(s.samples, s.sample_rate, p, sp, {chunk}), reference);
    }
    std::mt19937 rng(3);
    std::uniform_int_distribution<size_t> size(0, 3000);
    std::vector<size_t> sizes(100);
    for (size_t& n : sizes) n = size(rng);
    sizes[0] = 1;  // Empty chunks among them are fine, but the loop must advance.
    ExpectSameFrames(StreamInChunks(s.samples, s.sample_rate, p, sp, sizes), reference);
  }
}

TEST(PitchStreamTest, ChunkingDoesNotChangeAFrameWhileTheRangeNarrows) {
  // 44.1 kHz, a voice whose range is narrowed and moved by the online rule mid-stream.
  const double fs = 44100.0;
  const std::vector<float> x = GlidingVoice(fs, 6.0);
  const PitchParams p;
  const StreamParams sp;
  PitchStream probe(fs, p, sp);
  std::vector<PitchFrame> reference;
  ASSERT_TRUE(probe.Push(x, reference).ok());
  ASSERT_TRUE(probe.Finish(reference).ok());
  EXPECT_GT(probe.search_floor_hz(), p.floor_hz);
  EXPECT_LT(probe.search_ceiling_hz(), p.ceiling_hz);
  for (size_t chunk : {size_t{1}, size_t{37}, size_t{441}, size_t{4096}}) {
    SCOPED_TRACE(chunk);
    ExpectSameFrames(StreamInChunks(x, fs, p, sp, {chunk}), reference);
  }
}

TEST(PitchStreamTest, RunsAreDeterministic) {
  const std::vector<float> x = GlidingVoice(16000.0, 6.0);
  const PitchParams p;
  const StreamParams sp;
  ExpectSameFrames(StreamInChunks(x, 16000.0, p, sp, {333}),
                   StreamInChunks(x, 16000.0, p, sp, {333}));
}

// Share of frames agreeing on voicing, and of frames voiced in both whose F0 is within 1 %.
std::pair<double, double> Agreement(const std::vector<PitchFrame>& whole,
                                    const std::vector<PitchFrame>& streamed) {
  EXPECT_EQ(whole.size(), streamed.size());
  double agree = 0, both = 0, within = 0;
  const size_t n = std::min(whole.size(), streamed.size());
  for (size_t k = 0; k < n; ++k) {
    EXPECT_EQ(whole[k].time_s, streamed[k].time_s);
    const bool a = whole[k].f0_hz > 0, b = streamed[k].f0_hz > 0;
    agree += a == b;
    if (a && b) {
      ++both;
      within += std::abs(streamed[k].f0_hz / whole[k].f0_hz - 1.0) <= 0.01;
    }
  }
  return {agree / static_cast<double>(n), within / std::max(both, 1.0)};
}

TEST(PitchStreamTest, AgreesWithTheWholeFileTrackOnRealSpeechAtTheDefaultLag) {
  // bench/pitch_stream_agreement measures this over 64 recordings (docs/pitch.md, "Streaming").
  std::vector<std::string> files;
  if (!LibriVox().samples.empty()) files.push_back(testing::kLibriVoxClip);
  if (testing::HaveShared()) {
    for (const char* name :
         {"pitch/fda_ue/rl001.wav", "pitch/fda_ue/sb001.wav", "corpus/styletalk/Obama_clip1.wav"}) {
      files.push_back(testing::SharedPath(name));
    }
  }
  if (files.empty()) GTEST_SKIP() << "no real speech available";
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    Result<audio::Signal> s = audio::DecodeMono(file);
    ASSERT_TRUE(s.ok()) << s.error().ToString();
    PitchParams p;
    p.speaker_range = false;
    Result<PitchTrack> whole = TrackPitch(*s, p);
    ASSERT_TRUE(whole.ok());
    StreamParams sp;
    sp.first_frame_s = whole->grid.first_time_s;
    const auto [voicing, f0] =
        Agreement(whole->frames, StreamInChunks(s->samples, s->sample_rate, p, sp, {160}));
    EXPECT_GE(voicing, 0.98);
    EXPECT_GE(f0, 0.99);
    // The online speaker's range against the whole file's two passes: less close, since the
    // whole file's range comes from all of it (measured 97-98 % over the 64 recordings, less on
    // utterances of 2-3 s, whose range narrows late).
    p.speaker_range = true;
    Result<PitchTrack> two_pass = TrackPitch(*s, p);
    ASSERT_TRUE(two_pass.ok());
    const auto [voicing2, f02] =
        Agreement(two_pass->frames, StreamInChunks(s->samples, s->sample_rate, p, sp, {160}));
    EXPECT_GE(voicing2, 0.85);
    EXPECT_GE(f02, 0.85);
  }
}

TEST(PitchStreamTest, OnlineRangeNarrowsToTheVoice) {
  const std::vector<float> x = GlidingVoice(16000.0, 8.0);
  PitchStream stream(16000.0, PitchParams{}, StreamParams{});
  std::vector<PitchFrame> frames;
  ASSERT_TRUE(stream.Push(x, frames).ok());
  ASSERT_TRUE(stream.Finish(frames).ok());
  // The voice spans 110-220 Hz: the range narrows from 75-600 Hz around it.
  EXPECT_GT(stream.search_floor_hz(), 75.0);
  EXPECT_LT(stream.search_floor_hz(), 110.0);
  EXPECT_GT(stream.search_ceiling_hz(), 220.0);
  EXPECT_LT(stream.search_ceiling_hz(), 400.0);
  int64_t voiced = 0, near = 0;
  for (const PitchFrame& f : frames) {
    if (f.f0_hz <= 0) continue;
    ++voiced;
    const double truth = 165.0 + 55.0 * std::sin(2.0 * 3.14159265358979 * 0.3 * f.time_s);
    near += std::abs(f.f0_hz / truth - 1.0) < 0.05;
  }
  EXPECT_GT(voiced, static_cast<int64_t>(frames.size()) * 6 / 10);
  EXPECT_GT(near, voiced * 9 / 10);
}

TEST(PitchStreamTest, FramesComeWithTheLagAndOnTheGrid) {
  const std::vector<float> x = GlidingVoice(16000.0, 2.0);
  PitchParams p;
  p.speaker_range = false;
  StreamParams sp;
  sp.peak_warmup_s = 0.0;
  PitchStream stream(16000.0, p, sp);
  std::vector<PitchFrame> frames;
  // Frame k is returned once frame k + lag has its window: after about
  // (lag + k) * step + window samples.
  const size_t window = static_cast<size_t>(p.window_s() * 16000.0);
  const size_t step = static_cast<size_t>(16000.0 * p.time_step_s);
  ASSERT_TRUE(stream.Push(std::span(x).first(window + sp.lag_frames * step - step), frames).ok());
  EXPECT_TRUE(frames.empty());
  ASSERT_TRUE(
      stream.Push(std::span(x).subspan(window + sp.lag_frames * step - step, 2 * step), frames)
          .ok());
  EXPECT_EQ(frames.size(), 1u);
  EXPECT_NEAR(stream.latency_s(), sp.lag_frames * p.time_step_s + 0.5 * p.window_s(), 1e-12);
  ASSERT_TRUE(stream.Push(std::span(x).subspan(window + sp.lag_frames * step + step), frames).ok());
  ASSERT_TRUE(stream.Finish(frames).ok());
  // Default grid: frame 0 at half a window, then one frame per step, as many as fit.
  const FrameGrid grid = MakeFrameGrid(2.0, p.window_s(), p.time_step_s);
  ASSERT_EQ(static_cast<int64_t>(frames.size()), grid.count);
  for (size_t k = 0; k < frames.size(); ++k) {
    EXPECT_DOUBLE_EQ(frames[k].time_s, 0.5 * p.window_s() + static_cast<double>(k) * p.time_step_s);
  }
}

TEST(PitchStreamTest, FinishOnEmptyAndShortInput) {
  const PitchParams p;
  std::vector<PitchFrame> frames;
  {
    PitchStream stream(16000.0, p);
    EXPECT_TRUE(stream.Finish(frames).ok());
    EXPECT_TRUE(frames.empty());
    EXPECT_TRUE(stream.Finish(frames).ok());  // Finishing twice is harmless.
    const float one = 0.1f;
    EXPECT_FALSE(stream.Push(std::span(&one, 1), frames).ok());  // Pushing after the end.
  }
  const std::vector<float> x = GlidingVoice(16000.0, 1.0);
  const auto window = static_cast<size_t>(std::ceil(p.window_s() * 16000.0));
  for (size_t n : {size_t{1}, window - 1, window, window + 200}) {
    SCOPED_TRACE(n);
    frames.clear();
    PitchStream stream(16000.0, p);
    ASSERT_TRUE(stream.Push(std::span(x).first(n), frames).ok());
    ASSERT_TRUE(stream.Finish(frames).ok());
    const FrameGrid grid =
        MakeFrameGrid(static_cast<double>(n) / 16000.0, p.window_s(), p.time_step_s);
    EXPECT_EQ(static_cast<int64_t>(frames.size()), grid.count);
  }
}

TEST(PitchStreamTest, MemoryStaysFlatAndPushingAllocatesNothing) {
  // Four minutes of a voice with pauses, pushed in 10 ms chunks: the buffers reach their size
  // within the first seconds and stay there for the three minutes after the first (the
  // 3-hour figure is bench/live_latency's).
  constexpr int kMinutes = 4;
  const double fs = 16000.0;
  const std::vector<float> voice = GlidingVoice(fs, 10.0);
  for (bool speaker_range : {false, true}) {
    SCOPED_TRACE(speaker_range);
    PitchParams p;
    p.speaker_range = speaker_range;
    PitchStream stream(fs, p);
    const size_t baseline = stream.memory_bytes();
    EXPECT_GT(baseline, 0u);
    EXPECT_LT(baseline, size_t{1} << 20);
    std::vector<PitchFrame> frames;
    frames.reserve(16);
    int64_t returned = 0, allocations_late = 0;
    for (int minute = 0; minute < kMinutes; ++minute) {
      for (int piece = 0; piece < 6; ++piece) {
        const int64_t before = g_allocations.load();
        for (size_t i = 0; i < voice.size(); i += 160) {
          frames.clear();
          ASSERT_TRUE(stream.Push(std::span(voice).subspan(i, 160), frames).ok());
          returned += static_cast<int64_t>(frames.size());
        }
        if (minute > 0) allocations_late += g_allocations.load() - before;
      }
      EXPECT_EQ(stream.memory_bytes(), baseline) << "minute " << minute;
    }
    EXPECT_GT(returned, kMinutes * 60 * 119);
    // Without the online range nothing is allocated; with it, only when the range changes (a new
    // analysis window), which for a steady voice stops early.
    if (!speaker_range) {
      EXPECT_EQ(allocations_late, 0);
    } else {
      EXPECT_LT(allocations_late, 50);
    }
  }
}

TEST(PitchStreamTest, NonFiniteSampleStopsTheStreamNamingItsTime) {
  std::vector<float> x = GlidingVoice(16000.0, 1.0);
  x[8000] = std::numeric_limits<float>::quiet_NaN();
  PitchStream stream(16000.0, PitchParams{});
  std::vector<PitchFrame> frames;
  ASSERT_TRUE(stream.Push(std::span(x).first(5000), frames).ok());
  const Status bad = stream.Push(std::span(x).subspan(5000), frames);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, ErrorCode::kData);
  EXPECT_NE(bad.error().ToString().find("sample 8000"), std::string::npos)
      << bad.error().ToString();
  EXPECT_NE(bad.error().ToString().find("0.5 s"), std::string::npos) << bad.error().ToString();
  EXPECT_EQ(stream.samples_pushed(), 8000);
  EXPECT_FALSE(stream.Push(std::span(x).first(10), frames).ok());  // The stream stays stopped.
  EXPECT_FALSE(stream.Finish(frames).ok());
  x[8000] = std::numeric_limits<float>::infinity();
  PitchStream other(16000.0, PitchParams{});
  EXPECT_FALSE(other.Push(x, frames).ok());
}

TEST(PitchStreamTest, InvalidParametersAreReported) {
  std::vector<PitchFrame> frames;
  auto rejected = [&](double fs, PitchParams p, StreamParams sp) {
    PitchStream stream(fs, p, sp);
    const float x = 0.0f;
    return !stream.status().ok() && !stream.Push(std::span(&x, 1), frames).ok() &&
           !stream.Finish(frames).ok() && !stream.status().error().message.empty();
  };
  const PitchParams p;
  const StreamParams sp;
  EXPECT_FALSE(rejected(16000.0, p, sp));
  EXPECT_TRUE(rejected(1000.0, p, sp));  // Ceiling above the Nyquist frequency.
  EXPECT_TRUE(rejected(0.0, p, sp));
  EXPECT_TRUE(rejected(std::numeric_limits<double>::quiet_NaN(), p, sp));
  PitchParams bad = p;
  bad.floor_hz = 700.0;  // Above the ceiling.
  EXPECT_TRUE(rejected(16000.0, bad, sp));
  bad = p;
  bad.max_candidates = 1;
  EXPECT_TRUE(rejected(16000.0, bad, sp));
  StreamParams s = sp;
  s.lag_frames = -1;
  EXPECT_TRUE(rejected(16000.0, p, s));
  s = sp;
  s.range_update_s = 0.0;
  EXPECT_TRUE(rejected(16000.0, p, s));
  s = sp;
  s.peak_hint = -1.0;
  EXPECT_TRUE(rejected(16000.0, p, s));
  s = sp;
  s.first_frame_s = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(rejected(16000.0, p, s));
  s = sp;
  s.peak_warmup_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(rejected(16000.0, p, s));
}

}  // namespace
}  // namespace headmotion::pitch
