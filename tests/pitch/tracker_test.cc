#include "headmotion/pitch/tracker.h"

#include <gtest/gtest.h>
#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

#include "headmotion/pitch/path_finder.h"
#include "support/test_audio.h"
#include "support/test_support.h"

namespace headmotion::pitch {
namespace {

audio::Signal MakeSignal(std::vector<float> samples, double fs) {
  audio::Signal s;
  s.sample_rate = fs;
  s.samples = std::move(samples);
  s.source.path = "synthetic";
  return s;
}

struct TrackAgreement {
  double voiced_share = 0;    // Share of truly voiced frames tracked as voiced.
  double unvoiced_share = 0;  // Share of truly silent frames tracked as unvoiced.
  double gross_share = 0;     // Share of voiced-in-both frames more than 20 % off.
  double median_error = 0;    // Median relative F0 error over voiced-in-both frames.
};

// Scores frames away from voicing edges (the window straddles them) against f0(t).
TrackAgreement Score(const PitchTrack& track, const std::function<double(double)>& f0,
                     double margin) {
  TrackAgreement a;
  int voiced = 0, hit = 0, silent = 0, quiet = 0, both = 0, gross = 0;
  std::vector<double> errors;
  for (const PitchFrame& f : track.frames) {
    double lo = f0(f.time_s - margin), mid = f0(f.time_s), hi = f0(f.time_s + margin);
    if (lo > 0 && mid > 0 && hi > 0) {
      ++voiced;
      if (f.f0_hz > 0) {
        ++hit;
        ++both;
        double e = std::abs(f.f0_hz / mid - 1.0);
        if (e > 0.2) ++gross;
        errors.push_back(e);
      }
    } else if (lo <= 0 && mid <= 0 && hi <= 0) {
      ++silent;
      if (f.f0_hz == 0) ++quiet;
    }
  }
  a.voiced_share = voiced ? double(hit) / voiced : 1.0;
  a.unvoiced_share = silent ? double(quiet) / silent : 1.0;
  a.gross_share = both ? double(gross) / both : 0.0;
  if (!errors.empty()) {
    std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
    a.median_error = errors[errors.size() / 2];
  }
  return a;
}

PitchTrack Track(const std::function<double(double)>& f0, double fs, double seconds, double snr_db,
                 PitchParams params = {}) {
  auto signal = MakeSignal(testing::SynthVoice(fs, seconds, f0, snr_db), fs);
  auto track = TrackPitch(signal, params);
  EXPECT_TRUE(track.ok()) << track.error().ToString();
  return std::move(*track);
}

TEST(TrackerTest, ConstantPitchMaleAndFemale) {
  for (double hz : {90.0, 140.0, 220.0, 320.0}) {
    auto f0 = [hz](double t) { return (t > 0.2 && t < 1.3) ? hz : 0.0; };
    PitchTrack track = Track(f0, 16000, 1.5, 1e9);
    TrackAgreement a = Score(track, f0, 0.03);
    EXPECT_GT(a.voiced_share, 0.98) << hz;
    EXPECT_GT(a.unvoiced_share, 0.98) << hz;
    EXPECT_EQ(a.gross_share, 0.0) << hz;
    EXPECT_LT(a.median_error, 0.002) << hz;
  }
}

TEST(TrackerTest, GlideIsFollowed) {
  auto f0 = [](double t) {
    return (t > 0.1 && t < 1.9) ? 110.0 * std::pow(2.0, (t - 0.1) / 1.8) : 0.0;
  };
  PitchTrack track = Track(f0, 22050, 2.0, 1e9);
  TrackAgreement a = Score(track, f0, 0.03);
  EXPECT_GT(a.voiced_share, 0.98);
  EXPECT_EQ(a.gross_share, 0.0);
  EXPECT_LT(a.median_error, 0.01);
}

TEST(TrackerTest, OctaveJumpIsTrackedAfterAShortTransition) {
  auto f0 = [](double t) { return (t > 0.1 && t < 1.9) ? (t < 1.0 ? 150.0 : 300.0) : 0.0; };
  PitchTrack track = Track(f0, 16000, 2.0, 1e9);
  // Away from the jump (the 40 ms window straddles it) every frame is on the right octave.
  int wrong = 0, counted = 0;
  for (const PitchFrame& f : track.frames) {
    if (f.time_s < 0.2 || f.time_s > 1.8 || std::abs(f.time_s - 1.0) < 0.06) continue;
    ++counted;
    double truth = f0(f.time_s);
    if (f.f0_hz == 0 || std::abs(f.f0_hz / truth - 1.0) > 0.05) ++wrong;
  }
  EXPECT_GT(counted, 150);
  EXPECT_EQ(wrong, 0);
}

TEST(TrackerTest, RobustToNoise) {
  auto f0 = [](double t) { return (t > 0.2 && t < 1.6) ? 130.0 + 30.0 * std::sin(4.0 * t) : 0.0; };
  PitchTrack track = Track(f0, 16000, 1.8, 15.0);
  TrackAgreement a = Score(track, f0, 0.03);
  EXPECT_GT(a.voiced_share, 0.95);
  EXPECT_LT(a.gross_share, 0.01);
  EXPECT_LT(a.median_error, 0.01);
}

TEST(TrackerTest, WhiteNoiseIsUnvoiced) {
  std::mt19937 rng(3);
  std::normal_distribution<float> n(0.0f, 0.2f);
  std::vector<float> x(16000);
  for (float& v : x) v = n(rng);
  auto track = TrackPitch(MakeSignal(x, 16000), {});
  ASSERT_TRUE(track.ok());
  EXPECT_LT(track->voiced_count(), static_cast<int64_t>(track->frames.size() / 20));
}

TEST(TrackerTest, SilenceGivesAllUnvoicedWithoutError) {
  auto track = TrackPitch(MakeSignal(std::vector<float>(8000, 0.0f), 16000), {});
  ASSERT_TRUE(track.ok());
  EXPECT_GT(track->frames.size(), 50u);
  EXPECT_EQ(track->voiced_count(), 0);
  for (const auto& f : track->frames) EXPECT_EQ(f.intensity_db, 0.0);
}

TEST(TrackerTest, FrameGridIsCentredAsPraats) {
  // 2.0 s, window 0.04 s, step 1/120: floor((2 - 0.04) * 120) + 1 frames, centred.
  FrameGrid g = MakeFrameGrid(2.0, 0.04, 1.0 / 120);
  EXPECT_EQ(g.count, 236);
  EXPECT_NEAR(g.first_time_s + g.time_s(g.count - 1), 2.0, 1e-12);
  EXPECT_EQ(MakeFrameGrid(0.03, 0.04, 0.01).count, 0);
  auto track = Track([](double) { return 0.0; }, 16000, 2.0, 1e9);
  EXPECT_EQ(static_cast<int64_t>(track.frames.size()), g.count);
  EXPECT_NEAR(track.frames[0].time_s, g.first_time_s, 1e-9);
}

TEST(TrackerTest, IntensityFollowsLevel) {
  auto f0 = [](double) { return 150.0; };
  auto loud = testing::SynthVoice(16000, 0.5, f0);
  auto soft = loud;
  for (float& v : soft) v *= 0.1f;
  auto a = TrackPitch(MakeSignal(loud, 16000), {});
  auto b = TrackPitch(MakeSignal(soft, 16000), {});
  ASSERT_TRUE(a.ok() && b.ok());
  size_t mid = a->frames.size() / 2;
  EXPECT_NEAR(a->frames[mid].intensity_db - b->frames[mid].intensity_db, 20.0, 0.1);
}

TEST(TrackerTest, SpeakerRangeNarrowsTheSearchToTheVoice) {
  // A voice gliding 100 -> 160 Hz, tracked with Praat's default range 75-600 Hz.
  auto f0 = [](double t) { return (t > 0.2 && t < 1.8) ? 100.0 + 60.0 * (t - 0.2) / 1.6 : 0.0; };
  PitchParams single;
  single.speaker_range = false;
  PitchTrack praat = Track(f0, 16000, 2.0, 30.0, single);
  PitchTrack track = Track(f0, 16000, 2.0, 30.0);
  EXPECT_EQ(praat.search_floor_hz, 75.0);
  EXPECT_EQ(praat.search_ceiling_hz, 600.0);
  // The speaker's range holds the voice with a margin and little else: 0.75 Q1 = 86 Hz,
  // 1.5 Q3 = 218 Hz.
  EXPECT_NEAR(track.search_floor_hz, 0.75 * 115.0, 2.0);
  EXPECT_NEAR(track.search_ceiling_hz, 1.5 * 145.0, 3.0);
  // Frames stay on the grid of the floor the caller gave, and the voice is tracked as well.
  ASSERT_EQ(track.frames.size(), praat.frames.size());
  EXPECT_EQ(track.grid.first_time_s, praat.grid.first_time_s);
  TrackAgreement a = Score(track, f0, 0.03);
  EXPECT_GT(a.voiced_share, 0.98);
  EXPECT_GT(a.unvoiced_share, 0.98);
  EXPECT_EQ(a.gross_share, 0.0);
  EXPECT_LT(a.median_error, 0.01);
}

TEST(TrackerTest, SpeakerRangeNeedsAQuarterSecondOfVoice) {
  PitchParams single;
  single.speaker_range = false;
  for (double voiced_s : {0.0, 0.15}) {
    auto f0 = [voiced_s](double t) { return (t > 0.5 && t < 0.5 + voiced_s) ? 180.0 : 0.0; };
    PitchTrack track = Track(f0, 16000, 1.5, 1e9);
    PitchTrack praat = Track(f0, 16000, 1.5, 1e9, single);
    EXPECT_EQ(track.search_floor_hz, 75.0) << voiced_s;
    EXPECT_EQ(track.search_ceiling_hz, 600.0) << voiced_s;
    ASSERT_EQ(track.frames.size(), praat.frames.size());
    for (size_t k = 0; k < track.frames.size(); ++k) {
      EXPECT_EQ(track.frames[k].f0_hz, praat.frames[k].f0_hz) << k;
    }
  }
}

TEST(TrackerTest, RejectsBadParametersAndShortOrLowRateAudio) {
  auto voice = MakeSignal(testing::SynthVoice(16000, 0.5, [](double) { return 120.0; }), 16000);
  PitchParams p;
  p.ceiling_hz = 50;
  EXPECT_FALSE(TrackPitch(voice, p).ok());
  p = {};
  p.time_step_s = 0;
  EXPECT_FALSE(TrackPitch(voice, p).ok());
  p = {};
  p.max_candidates = 1;
  EXPECT_FALSE(TrackPitch(voice, p).ok());
  auto low = MakeSignal(std::vector<float>(1000, 0.1f), 1000);
  auto r = TrackPitch(low, {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("too low for a pitch ceiling of 600 Hz"), std::string::npos)
      << r.error().message;
  auto shortest = MakeSignal(std::vector<float>(300, 0.1f), 16000);
  auto s = TrackPitch(shortest, {});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("shorter than one pitch analysis window"), std::string::npos);
}

// --- The path finder on hand-built lattices. ---

FrameAnalysis Frame(std::vector<Candidate> c) {
  FrameAnalysis f;
  f.candidates = std::move(c);
  return f;
}

TEST(PathFinderTest, PrefersContinuityOverALocallyStrongerOctave) {
  PitchParams p;
  p.time_step_s = 0.01;  // No time-step scaling.
  // Frame 1 has a slightly stronger candidate an octave up; the jump there and back costs more.
  std::vector<FrameAnalysis> frames = {
      Frame({{0, 0.45f}, {100, 0.9f}}),
      Frame({{0, 0.45f}, {100, 0.85f}, {200, 0.9f}}),
      Frame({{0, 0.45f}, {100, 0.9f}}),
  };
  PathLattice lattice = BuildLattice(frames, p);
  std::vector<int> path = Backtrack(RunForward(lattice));
  EXPECT_EQ(path, (std::vector<int>{1, 1, 1}));
  // Alone, frame 1 would take the upper octave.
  std::vector<int> single = Backtrack(RunForward(BuildLattice({frames[1]}, p)));
  EXPECT_EQ(single, std::vector<int>{2});
}

TEST(PathFinderTest, VoicingSwitchNeedsEnoughEvidence) {
  PitchParams p;
  p.time_step_s = 0.01;
  // A single weakly voiced frame between unvoiced ones stays unvoiced: two switches cost 0.28.
  std::vector<FrameAnalysis> frames = {Frame({{0, 0.9f}, {120, 0.3f}}),
                                       Frame({{0, 0.6f}, {120, 0.75f}}),
                                       Frame({{0, 0.9f}, {120, 0.3f}})};
  EXPECT_EQ(Backtrack(RunForward(BuildLattice(frames, p))), (std::vector<int>{0, 0, 0}));
  frames[1] = Frame({{0, 0.4f}, {120, 0.95f}});
  EXPECT_EQ(Backtrack(RunForward(BuildLattice(frames, p))), (std::vector<int>{0, 1, 0}));
}

TEST(PathFinderTest, CostsScaleWithTheTimeStep) {
  PitchParams p;
  p.time_step_s = 0.005;
  PathLattice l = BuildLattice({Frame({{0, 0.5f}})}, p);
  EXPECT_FLOAT_EQ(l.voiced_unvoiced_cost, 0.28f);
  EXPECT_FLOAT_EQ(l.octave_jump_cost, 0.70f);
  EXPECT_FLOAT_EQ(TransitionCost(l, 100, 200), 0.70f);
  EXPECT_FLOAT_EQ(TransitionCost(l, 0, 0), 0.0f);
  EXPECT_FLOAT_EQ(TransitionCost(l, 0, 150), 0.28f);
}

TEST(PathFinderTest, TiesBreakTowardTheLowestIndex) {
  PitchParams p;
  std::vector<FrameAnalysis> frames = {Frame({{0, 0.5f}, {100, 0.5f}, {100, 0.5f}})};
  p.octave_cost = 0;
  auto path = Backtrack(RunForward(BuildLattice(frames, p)));
  EXPECT_EQ(path, std::vector<int>{0});
  EXPECT_TRUE(Backtrack(RunForward(BuildLattice({}, p))).empty());
}

TEST(PathFinderTest, ForwardSearchFedFrameByFrameIsTheWholeLatticesPass) {
  if (!std::filesystem::exists(testing::kLibriVoxClip)) GTEST_SKIP() << "no LibriVox clip";
  Result<audio::Signal> signal = audio::DecodeMono(testing::kLibriVoxClip);
  ASSERT_TRUE(signal.ok()) << signal.error().ToString();
  PitchParams p;
  Result<std::vector<FrameAnalysis>> frames = AnalyzeFrames(*signal, p, nullptr, 1);
  ASSERT_TRUE(frames.ok());
  ASSERT_GT(frames->size(), 500u);
  const ForwardPass whole = RunForward(BuildLattice(*frames, p));
  ForwardSearch search(p, static_cast<int64_t>(frames->size()));
  for (const FrameAnalysis& f : *frames) search.Add(f);
  EXPECT_EQ(search.added(), static_cast<int64_t>(frames->size()));
  const ForwardPass fed = search.Finish();
  EXPECT_EQ(fed.frames, whole.frames);
  EXPECT_EQ(fed.width, whole.width);
  EXPECT_EQ(fed.back, whole.back);
  ASSERT_EQ(fed.last_score.size(), whole.last_score.size());
  for (size_t j = 0; j < whole.last_score.size(); ++j) {
    // Bit for bit, the unused nodes' -infinity included.
    EXPECT_EQ(std::memcmp(&fed.last_score[j], &whole.last_score[j], sizeof(double)), 0) << j;
  }
  // One frame, and none.
  ForwardSearch one(p, 1);
  one.Add((*frames)[400]);
  EXPECT_EQ(Backtrack(one.Finish()), Backtrack(RunForward(BuildLattice({(*frames)[400]}, p))));
  ForwardSearch none(p, 0);
  EXPECT_TRUE(Backtrack(none.Finish()).empty());
}

// --- Real utterances with laryngograph reference (FDA-UE): per-file accuracy floors. ---

struct FdaUeScore {
  double frames = 0, voicing_errors = 0, both = 0, gross = 0;
  double worst_vde = 0, worst_gpe = 0;  // Of one file.
  std::string worst_vde_file, worst_gpe_file;
  double vde() const { return voicing_errors / frames; }
  double gpe() const { return gross / both; }
};

// Scores the tracker (range 60-500 Hz as in the published peer figures) frame by frame against
// the laryngograph: reference frame k at k * 15 ms, the nearest tracker frame.
FdaUeScore ScoreFdaUe(PitchParams params) {
  params.floor_hz = 60;
  params.ceiling_hz = 500;
  FdaUeScore score;
  for (const char* speaker : {"rl", "sb"}) {
    for (int i = 1; i <= 25; ++i) {
      char name[16];
      std::snprintf(name, sizeof name, "%s%03d", speaker, i);
      std::string base = testing::SharedPath(std::string("pitch/fda_ue/") + name);
      auto signal = audio::DecodeMono(base + ".wav");
      EXPECT_TRUE(signal.ok()) << signal.error().ToString();
      if (!signal) return score;
      auto track = TrackPitch(*signal, params);
      EXPECT_TRUE(track.ok());
      if (!track) return score;
      std::ifstream in(base + ".f0ref");
      double file_frames = 0, file_errors = 0, file_both = 0, file_gross = 0;
      const double step = track->grid.step_s, first = track->grid.first_time_s;
      int k = 0;
      for (double ref; in >> ref; ++k) {
        double t = k * 0.015;
        double idx = std::round((t - first) / step);
        double est =
            (idx >= 0 && idx < track->frames.size()) ? track->frames[size_t(idx)].f0_hz : 0;
        ++file_frames;
        if ((ref > 0) != (est > 0)) ++file_errors;
        if (ref > 0 && est > 0) {
          ++file_both;
          if (std::abs(est / ref - 1) > 0.2) ++file_gross;
        }
      }
      if (file_errors / file_frames > score.worst_vde) {
        score.worst_vde = file_errors / file_frames;
        score.worst_vde_file = name;
      }
      if (file_gross / std::max(file_both, 1.0) > score.worst_gpe) {
        score.worst_gpe = file_gross / std::max(file_both, 1.0);
        score.worst_gpe_file = name;
      }
      score.frames += file_frames;
      score.voicing_errors += file_errors;
      score.both += file_both;
      score.gross += file_gross;
    }
  }
  return score;
}

// Over all 50 files Praat (ac) scores VDE 5.12 %, GPE 0.64 %.
TEST(TrackerRealDataTest, FdaUeAccuracyBeatsPraatWithTheSpeakerRange) {
  if (!testing::HaveShared()) GTEST_SKIP() << "shared data not present";
  const FdaUeScore s = ScoreFdaUe(PitchParams{});
  EXPECT_LT(s.vde(), 0.0475);
  EXPECT_LT(s.gpe(), 0.0060);
  // The worst files are creaky male endings, voiced below the speaker's range.
  EXPECT_LT(s.worst_vde, 0.25) << s.worst_vde_file;
  EXPECT_LT(s.worst_gpe, 0.08) << s.worst_gpe_file;
}

TEST(TrackerRealDataTest, FdaUeAccuracyOfTheSinglePassIsPraats) {
  if (!testing::HaveShared()) GTEST_SKIP() << "shared data not present";
  PitchParams single;
  single.speaker_range = false;
  const FdaUeScore s = ScoreFdaUe(single);
  EXPECT_LT(s.vde(), 0.0520);
  EXPECT_LT(s.gpe(), 0.0070);
  EXPECT_LT(s.worst_vde, 0.20) << s.worst_vde_file;
  EXPECT_LT(s.worst_gpe, 0.08) << s.worst_gpe_file;
}

}  // namespace

// A long file is tracked in pieces from a stream; the pieces must join without a trace.
TEST(TrackerRealDataTest, FileTrackedInPiecesAgreesWithTheWholeFile) {
  if (!testing::HaveShared()) GTEST_SKIP() << "shared data not present";
  for (const char* name :
       {"corpus/beat2/2_scott_0_1_1.wav", "corpus/zeggs/067_Speech_2_x_1_0.wav"}) {
    const std::string path = testing::SharedPath(name);
    if (!std::filesystem::exists(path)) continue;
    PitchParams params;
    Result<audio::Signal> signal = audio::DecodeMono(path);
    ASSERT_TRUE(signal.ok());
    Result<PitchTrack> whole = TrackPitch(*signal, params);
    ASSERT_TRUE(whole.ok());
    FileTrackOptions pieces;
    pieces.whole_below_s = 0.0;  // Always stream.
    pieces.piece_s = 5.0;        // Many joins in one minute of speech.
    pieces.overlap_s = 2.0;
    pieces.decode.block_frames = 3000;
    Result<PitchTrack> streamed = TrackPitchFile(path, params, pieces);
    ASSERT_TRUE(streamed.ok()) << streamed.error().ToString();
    EXPECT_EQ(streamed->grid.count, whole->grid.count);
    EXPECT_DOUBLE_EQ(streamed->grid.first_time_s, whole->grid.first_time_s);
    EXPECT_DOUBLE_EQ(streamed->duration_s, whole->duration_s);
    // Over a minute long: the speaker's range comes from pieces spread over the recording.
    EXPECT_GT(whole->search_floor_hz, params.floor_hz);
    EXPECT_EQ(streamed->search_floor_hz, whole->search_floor_hz);
    EXPECT_EQ(streamed->search_ceiling_hz, whole->search_ceiling_hz);
    ASSERT_EQ(streamed->frames.size(), whole->frames.size());
    int64_t differ = 0;
    for (size_t k = 0; k < whole->frames.size(); ++k) {
      const PitchFrame& a = whole->frames[k];
      const PitchFrame& b = streamed->frames[k];
      ASSERT_EQ(a.time_s, b.time_s);
      ASSERT_EQ(a.intensity_db, b.intensity_db) << k;  // Frame-local: identical.
      if (a.f0_hz != b.f0_hz) ++differ;
    }
    EXPECT_EQ(differ, 0) << name;
    // Without the context the joins do show: the overlap is what makes them agree.
    pieces.overlap_s = 0.0;
    pieces.piece_s = 0.05;
    Result<PitchTrack> bare = TrackPitchFile(path, params, pieces);
    ASSERT_TRUE(bare.ok());
    int64_t bare_differ = 0;
    for (size_t k = 0; k < whole->frames.size(); ++k) {
      if (whole->frames[k].f0_hz != bare->frames[k].f0_hz) ++bare_differ;
    }
    EXPECT_GT(bare_differ, 0) << name;
  }
}

// The frames and, with keep_candidates, every candidate, compared bit for bit.
void ExpectSameTrack(const PitchTrack& a, const PitchTrack& b, const std::string& what) {
  EXPECT_EQ(a.search_floor_hz, b.search_floor_hz) << what;
  EXPECT_EQ(a.search_ceiling_hz, b.search_ceiling_hz) << what;
  ASSERT_EQ(a.frames.size(), b.frames.size()) << what;
  for (size_t k = 0; k < a.frames.size(); ++k) {
    const PitchFrame& x = a.frames[k];
    const PitchFrame& y = b.frames[k];
    ASSERT_TRUE(x.time_s == y.time_s && x.f0_hz == y.f0_hz && x.strength == y.strength &&
                x.intensity_db == y.intensity_db)
        << what << ", frame " << k;
  }
  ASSERT_EQ(a.analysis.size(), b.analysis.size()) << what;
  for (size_t k = 0; k < a.analysis.size(); ++k) {
    const FrameAnalysis& x = a.analysis[k];
    const FrameAnalysis& y = b.analysis[k];
    ASSERT_EQ(x.candidates.size(), y.candidates.size()) << what << ", frame " << k;
    ASSERT_TRUE(x.local_peak == y.local_peak && x.periodicity == y.periodicity);
    for (size_t j = 0; j < x.candidates.size(); ++j) {
      ASSERT_TRUE(x.candidates[j].frequency_hz == y.candidates[j].frequency_hz &&
                  x.candidates[j].strength == y.candidates[j].strength)
          << what << ", frame " << k << ", candidate " << j;
    }
  }
}

// Threads analyse blocks of frames (and, for recordings over a minute, the first pass's
// pieces); the track must be the single thread's bit for bit, whatever their number. The
// corpus recordings are over a minute long: with 3 threads their first pass gives whole
// pieces to the threads, with 8 each piece's frames (fewer than four pieces per thread).
TEST(TrackerRealDataTest, TracksAlikeOnAnyNumberOfThreads) {
  if (!testing::HaveShared()) GTEST_SKIP() << "shared data not present";
  std::vector<std::string> paths = {testing::SharedPath("corpus/beat2/2_scott_0_1_1.wav"),
                                    testing::SharedPath("corpus/zeggs/067_Speech_2_x_1_0.wav")};
  paths.push_back(testing::kLibriVoxClip);
  int tracked = 0;
  for (const std::string& path : paths) {
    if (!std::filesystem::exists(path)) continue;
    Result<audio::Signal> signal = audio::DecodeMono(path);
    ASSERT_TRUE(signal.ok()) << signal.error().ToString();
    for (bool speaker_range : {true, false}) {
      PitchParams params;
      params.speaker_range = speaker_range;
      TrackOptions options;
      options.keep_candidates = true;
      options.jobs = 1;
      Result<PitchTrack> reference = TrackPitch(*signal, params, options);
      ASSERT_TRUE(reference.ok());
      for (int jobs : {3, 8}) {
        options.jobs = jobs;
        Result<PitchTrack> parallel = TrackPitch(*signal, params, options);
        ASSERT_TRUE(parallel.ok());
        ExpectSameTrack(*reference, *parallel,
                        path + (speaker_range ? "" : " single pass") + ", " + std::to_string(jobs) +
                            " threads");
      }
      ++tracked;
    }
    FrameGrid grid1, grid2;
    Result<std::vector<FrameAnalysis>> one = AnalyzeFrames(*signal, PitchParams{}, &grid1, 1);
    Result<std::vector<FrameAnalysis>> two = AnalyzeFrames(*signal, PitchParams{}, &grid2, 2);
    ASSERT_TRUE(one.ok() && two.ok());
    EXPECT_EQ(grid1.count, grid2.count);
    PitchTrack a, b;  // Compared through ExpectSameTrack's candidate loop.
    a.analysis = std::move(*one);
    b.analysis = std::move(*two);
    ExpectSameTrack(a, b, path + ", AnalyzeFrames");
  }
  EXPECT_GT(tracked, 0);
}

// A streamed file's pieces (and its first pass's) are analysed by the threads too.
// A file tracked whole measures its levels (the global peak) block by block as it is
// decoded: the track is that of the decoded signal, whatever the blocks (odd sizes, and the
// resampler's).
// A long one-channel 16-bit file is read in parts on the threads, each into its own pages,
// and kept as its integers: the track is its decoded signal's, bit for bit, on any number of
// threads; a file cut short fails naming the file (libsndfile's header check, or else the
// part that ends early).
TEST(TrackerTest, LongPcmFileReadInPartsTracksAsItsDecodedSignal) {
  const std::string dir = testing::TempDir().string();
  const std::string path = dir + "/long16.wav";
  // 150 s (2.4 million samples: parts of a million or more) of a voice gliding 90-220 Hz.
  std::vector<float> x = testing::SynthVoice(16000, 150.0, [](double t) {
    return std::fmod(t, 3.0) < 2.2 ? 155.0 + 65.0 * std::sin(0.7 * t) : 0.0;
  });
  ASSERT_TRUE(testing::WriteAudio(path, x, 16000, 1, SF_FORMAT_WAV | SF_FORMAT_PCM_16));
  Result<audio::Signal> signal = audio::DecodeMono(path);
  ASSERT_TRUE(signal.ok());
  Result<PitchTrack> reference = TrackPitch(*signal, PitchParams{});
  ASSERT_TRUE(reference.ok());
  for (int jobs : {1, 2, 3}) {
    FileTrackOptions options;
    options.jobs = jobs;
    Result<PitchTrack> file = TrackPitchFile(path, PitchParams{}, options);
    ASSERT_TRUE(file.ok()) << file.error().ToString();
    ExpectSameTrack(*reference, *file, "parts on " + std::to_string(jobs) + " threads");
  }
  // Cut inside the last part (the header still declares every sample).
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::string cut = dir + "/cut16.wav";
  {
    std::ofstream out(cut, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() - 200000));
  }
  FileTrackOptions options;
  options.jobs = 2;
  Result<PitchTrack> broken = TrackPitchFile(cut, PitchParams{}, options);
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.error().ToString().find("cut16.wav"), std::string::npos)
      << broken.error().ToString();
}

TEST(TrackerRealDataTest, FileTrackedWholeIsItsDecodedSignalsTrack) {
  if (!testing::HaveShared()) GTEST_SKIP() << "shared data not present";
  std::vector<std::string> paths = {testing::SharedPath("corpus/beat2/2_scott_0_1_1.wav")};
  if (std::filesystem::exists(testing::kLibriVoxClip)) paths.push_back(testing::kLibriVoxClip);
  std::vector<audio::DecodeOptions> decodes(3);
  decodes[1].block_frames = 1001;
  decodes[2].target_rate_hz = 22050.0;
  decodes[2].block_frames = 777;
  for (const std::string& path : paths) {
    for (size_t d = 0; d < decodes.size(); ++d) {
      Result<audio::Signal> signal = audio::DecodeMono(path, decodes[d]);
      ASSERT_TRUE(signal.ok()) << signal.error().ToString();
      Result<PitchTrack> reference = TrackPitch(*signal, PitchParams{});
      ASSERT_TRUE(reference.ok());
      FileTrackOptions options;
      options.decode = decodes[d];
      Result<PitchTrack> file = TrackPitchFile(path, PitchParams{}, options);
      ASSERT_TRUE(file.ok()) << file.error().ToString();
      ExpectSameTrack(*reference, *file, path + ", decoding " + std::to_string(d));
    }
  }
}

TEST(TrackerRealDataTest, StreamedFileTracksAlikeOnAnyNumberOfThreads) {
  if (!testing::HaveShared()) GTEST_SKIP() << "shared data not present";
  const std::string path = testing::SharedPath("corpus/beat2/2_scott_0_1_1.wav");
  FileTrackOptions options;
  options.whole_below_s = 0.0;
  options.piece_s = 5.0;
  options.jobs = 1;
  Result<PitchTrack> reference = TrackPitchFile(path, PitchParams{}, options);
  ASSERT_TRUE(reference.ok()) << reference.error().ToString();
  for (int jobs : {2, 5}) {
    options.jobs = jobs;
    Result<PitchTrack> parallel = TrackPitchFile(path, PitchParams{}, options);
    ASSERT_TRUE(parallel.ok());
    ExpectSameTrack(*reference, *parallel, "streamed, " + std::to_string(jobs) + " threads");
  }
  // And the whole file's reading with one thread is the streamed one's.
  FileTrackOptions whole;
  whole.jobs = 2;
  Result<PitchTrack> read_whole = TrackPitchFile(path, PitchParams{}, whole);
  ASSERT_TRUE(read_whole.ok());
  ExpectSameTrack(*reference, *read_whole, "read whole, 2 threads");
}

TEST(TrackerRealDataTest, FileTrackingNamesTheFileOnErrors) {
  const std::string dir = testing::TempDir().string();
  FileTrackOptions stream;
  stream.whole_below_s = 0.0;
  Result<PitchTrack> missing = TrackPitchFile(dir + "/none.wav", PitchParams{}, stream);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().ToString().find("none.wav"), std::string::npos);
  // Shorter than one analysis window.
  const std::string tiny = dir + "/tiny.wav";
  ASSERT_TRUE(testing::WriteAudio(tiny, std::vector<float>(100, 0.1f), 16000, 1,
                                  SF_FORMAT_WAV | SF_FORMAT_PCM_16));
  Result<PitchTrack> short_track = TrackPitchFile(tiny, PitchParams{}, stream);
  ASSERT_FALSE(short_track.ok());
  EXPECT_NE(short_track.error().ToString().find("tiny.wav"), std::string::npos);
  EXPECT_NE(short_track.error().ToString().find("shorter than one pitch analysis window"),
            std::string::npos);
}

}  // namespace headmotion::pitch
