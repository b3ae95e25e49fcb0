// The streaming synthesiser (synthesis/stream.h) on real speech from ../shared and the default
// database: chunking invariance, determinism, latency, the batch synthesis as a reference,
// long silence, bad samples.
#include "headmotion/synthesis/stream.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <random>

#include "headmotion/audio/decode.h"
#include "support/test_support.h"
#include "synthesis/default_database.h"
#include "synthesis/real_motion.h"

namespace headmotion::synthesis {
namespace {

class StreamSynthesis : public ::testing::Test {
 protected:
  void SetUp() override {
    db_ = DefaultDatabaseOrNull();
    if (db_ == nullptr) GTEST_SKIP() << "default database not built";
    if (!testing::HaveShared()) GTEST_SKIP() << "../shared not found";
    Result<audio::Signal> speech =
        audio::DecodeMono(testing::SharedPath("corpus/styletalk/feifeili_clip1.wav"));
    ASSERT_TRUE(speech.ok()) << speech.error().ToString();
    speech_ = std::move(*speech);
  }

  // The poses of `samples` pushed in chunks of the sizes `next_chunk` gives.
  template <typename NextChunk>
  std::vector<StreamPose> Run(const std::vector<float>& samples, const SynthesisParams& params,
                              const LiveParams& live, NextChunk next_chunk) {
    Result<StreamSynthesizer> s =
        StreamSynthesizer::Create(*db_, speech_.sample_rate, params, live);
    EXPECT_TRUE(s.ok()) << s.error().ToString();
    std::vector<StreamPose> poses;
    for (size_t at = 0; at < samples.size();) {
      const size_t n = std::min(next_chunk(), samples.size() - at);
      EXPECT_TRUE(s->Push(std::span<const float>(samples.data() + at, n)).ok());
      s->Pull(poses);
      at += n;
    }
    EXPECT_TRUE(s->Finish().ok());
    s->Pull(poses);
    return poses;
  }
  std::vector<StreamPose> Run(const SynthesisParams& params, size_t chunk) {
    return Run(speech_.samples, params, LiveParams{}, [chunk] { return chunk; });
  }

  static void ExpectSame(const std::vector<StreamPose>& a, const std::vector<StreamPose>& b) {
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(a[i].rotation.coeffs(), b[i].rotation.coeffs()) << "pose " << i;
      ASSERT_EQ(a[i].translation_m, b[i].translation_m) << "pose " << i;
    }
  }

  const database::Database* db_ = nullptr;
  audio::Signal speech_;
};

// Angle (degrees) of a rotation from the identity.
double AngleDeg(const Eigen::Quaterniond& q) {
  return q.angularDistance(Eigen::Quaterniond::Identity()) * 180.0 / M_PI;
}

TEST_F(StreamSynthesis, CoversTheAudioWithUnitRotationsInOrder) {
  const std::vector<StreamPose> poses = Run(SynthesisParams{}, 160);
  const auto expected = std::llround(speech_.duration_s() * 30.0);
  ASSERT_EQ(static_cast<int64_t>(poses.size()), expected);
  for (size_t i = 0; i < poses.size(); ++i) {
    ASSERT_EQ(poses[i].frame, static_cast<int64_t>(i));
    ASSERT_NEAR(poses[i].time_s, static_cast<double>(i) / 30.0, 1e-12);
    ASSERT_NEAR(poses[i].rotation.norm(), 1.0, 1e-9);
    ASSERT_TRUE(poses[i].translation_m.allFinite());
  }
  // It moves, within what heads do.
  double largest = 0.0;
  for (const StreamPose& p : poses) largest = std::max(largest, AngleDeg(p.rotation));
  EXPECT_GT(largest, 1.0);
  EXPECT_LT(largest, 45.0);
}

TEST_F(StreamSynthesis, ChunkingDoesNotChangeAPose) {
  SynthesisParams params;
  const std::vector<StreamPose> reference = Run(params, 4096);
  // One sample at a time over the first seconds only (the rest of the clip in large chunks
  // would test nothing new).
  for (size_t chunk : {size_t{37}, size_t{160}, size_t{1} << 20}) {
    SCOPED_TRACE(chunk);
    ExpectSame(Run(params, chunk), reference);
  }
  std::mt19937 random(7);
  std::uniform_int_distribution<size_t> size(1, 3000);
  ExpectSame(Run(speech_.samples, params, LiveParams{}, [&] { return size(random); }), reference);
  const std::vector<float> head(speech_.samples.begin(),
                                speech_.samples.begin() + 3 * static_cast<int64_t>(16000));
  ExpectSame(Run(head, params, LiveParams{}, [] { return size_t{1}; }),
             Run(head, params, LiveParams{}, [] { return size_t{4096}; }));
}

TEST_F(StreamSynthesis, SeedsGiveVariantsAndTheSameSeedTheSamePoses) {
  SynthesisParams params;
  params.output.seed = 3;
  const std::vector<StreamPose> a = Run(params, 160), b = Run(params, 160);
  ExpectSame(a, b);
  params.output.seed = 4;
  const std::vector<StreamPose> c = Run(params, 160);
  ASSERT_EQ(a.size(), c.size());
  double differ = 0.0;
  for (size_t i = 0; i < a.size(); ++i) differ += a[i].rotation.angularDistance(c[i].rotation);
  EXPECT_GT(differ / static_cast<double>(a.size()) * 180.0 / M_PI, 0.2);
}

// Speech voiced from the first frame: the first segment is chosen before any pose exists.
// The poses must not depend on what the heap held before (memory the synthesiser reads
// before writing it): once after freeing blocks full of NaN bytes, once after zeroed ones.
TEST_F(StreamSynthesis, SpeechFromTheFirstFrameDoesNotDependOnFormerHeapContents) {
  Result<audio::Signal> speech =
      audio::DecodeMono(testing::SharedPath("corpus/styletalk/KristiNoem.wav"));
  ASSERT_TRUE(speech.ok()) << speech.error().ToString();
  ASSERT_EQ(speech->sample_rate, speech_.sample_rate);
  const std::vector<float> head(speech->samples.begin(),
                                speech->samples.begin() + 4 * static_cast<int64_t>(16000));
  auto after_heap_of = [&](unsigned char byte) {
    {
      std::vector<std::unique_ptr<unsigned char[]>> blocks;
      for (size_t size = 64; size <= (size_t{1} << 20); size += size / 4) {
        blocks.emplace_back(new unsigned char[size]);
        std::fill_n(blocks.back().get(), size, byte);
      }
    }
    return Run(head, SynthesisParams{}, LiveParams{}, [] { return size_t{160}; });
  };
  ExpectSame(after_heap_of(0xff), after_heap_of(0x00));
}

TEST_F(StreamSynthesis, PosesBecomeFinalWithinTheLatency) {
  for (double lookahead : {0.05, 0.1, 0.2}) {
    SCOPED_TRACE(lookahead);
    LiveParams live;
    live.lookahead_s = lookahead;
    Result<StreamSynthesizer> s =
        StreamSynthesizer::Create(*db_, speech_.sample_rate, SynthesisParams{}, live);
    ASSERT_TRUE(s.ok());
    EXPECT_NEAR(s->lookahead_s(), lookahead, 0.5 / 120.0);
    EXPECT_GT(s->latency_s(), s->lookahead_s());
    EXPECT_LT(s->latency_s(), s->lookahead_s() + 0.1);
    std::vector<StreamPose> poses;
    int64_t checked = 0;
    for (size_t at = 0; at + 160 <= speech_.samples.size(); at += 160) {
      ASSERT_TRUE(s->Push(std::span<const float>(speech_.samples.data() + at, 160)).ok());
      s->Pull(poses);
      const double heard_s = static_cast<double>(at + 160) / speech_.sample_rate;
      // Past the pitch stream's warm-up, every pose older than the latency (plus one output
      // frame and one pitch frame of interpolation) is out, and none later than the audio.
      if (heard_s > 1.0) {
        ASSERT_FALSE(poses.empty());
        EXPECT_GE(poses.back().time_s, heard_s - s->latency_s() - 1.0 / 30.0 - 1.0 / 120.0);
        ++checked;
      }
      if (!poses.empty()) {
        EXPECT_LE(poses.back().time_s, heard_s - s->lookahead_s());
      }
    }
    EXPECT_GT(checked, 100);
  }
}

TEST_F(StreamSynthesis, FollowsTheBatchSynthesisInAmountAndSegments) {
  // The whole file and the stream, on the same database: as many segments and as much motion.
  // Speech that is not in the database (the corpus takes are: the batch synthesis would
  // replay a take's own recording).
  if (!std::filesystem::exists(testing::kLibriVoxClip)) GTEST_SKIP() << "no LibriVox clip";
  Result<audio::Signal> speech = audio::DecodeMono(testing::kLibriVoxClip);
  ASSERT_TRUE(speech.ok());
  Result<SynthesisResult> batch = SynthesizeSignal(*speech, *db_, SynthesisParams{});
  ASSERT_TRUE(batch.ok()) << batch.error().ToString();
  Result<StreamSynthesizer> s =
      StreamSynthesizer::Create(*db_, speech->sample_rate, SynthesisParams{}, LiveParams{});
  ASSERT_TRUE(s.ok());
  std::vector<SegmentChoice> log;
  s->LogChoices(&log);
  ASSERT_TRUE(s->Push(speech->samples).ok());
  ASSERT_TRUE(s->Finish().ok());
  std::vector<StreamPose> poses;
  s->Pull(poses);
  const auto batch_segments = static_cast<double>(batch->explanation.segments.size());
  ASSERT_GT(batch_segments, 10);
  EXPECT_NEAR(static_cast<double>(s->stats().segments), batch_segments, 0.15 * batch_segments);
  EXPECT_EQ(static_cast<int64_t>(log.size()), s->stats().segments);
  for (const SegmentChoice& c : log) EXPECT_GE(c.end_s, c.begin_s);
  auto spread = [](const std::vector<double>& angles) {
    double mean = 0.0, sq = 0.0;
    for (double a : angles) mean += a;
    mean /= static_cast<double>(angles.size());
    for (double a : angles) sq += (a - mean) * (a - mean);
    return std::sqrt(sq / static_cast<double>(angles.size()));
  };
  std::vector<double> live_angles, batch_angles;
  for (const StreamPose& p : poses) live_angles.push_back(AngleDeg(p.rotation));
  for (const Eigen::Quaterniond& q : batch->motion.rotations) batch_angles.push_back(AngleDeg(q));
  const double ratio = spread(live_angles) / spread(batch_angles);
  EXPECT_GT(ratio, 0.5);
  EXPECT_LT(ratio, 2.0);
  // No jump: at 120 Hz no pose-to-pose change is larger than the recorded motion's largest,
  // and none at a join larger than its 99th percentile.
  SynthesisParams at120;
  at120.output.fps = 120.0;
  Result<StreamSynthesizer> fine =
      StreamSynthesizer::Create(*db_, speech->sample_rate, at120, LiveParams{});
  ASSERT_TRUE(fine.ok());
  ASSERT_TRUE(fine->Push(speech->samples).ok());
  ASSERT_TRUE(fine->Finish().ok());
  poses.clear();
  fine->Pull(poses);
  double real_accel = 0.0;
  const std::vector<double> real = RealSteps(*db_, &real_accel);
  const double p99 = real[real.size() * 99 / 100];
  for (size_t i = 1; i < poses.size(); ++i) {
    ASSERT_LE(poses[i].rotation.angularDistance(poses[i - 1].rotation), real.back()) << i;
  }
  for (const SegmentChoice& c : log) {
    const auto i = static_cast<size_t>(std::llround(c.begin_s * 120.0));
    for (size_t k = std::max<size_t>(i, 2) - 1; k <= i + 1 && k < poses.size(); ++k) {
      EXPECT_LE(poses[k].rotation.angularDistance(poses[k - 1].rotation), p99) << c.begin_s;
    }
  }
}

TEST_F(StreamSynthesis, LongSilenceSwaysThenSpeechMovesWithFlatMemory) {
  Result<StreamSynthesizer> s =
      StreamSynthesizer::Create(*db_, speech_.sample_rate, SynthesisParams{}, LiveParams{});
  ASSERT_TRUE(s.ok());
  const std::vector<float> silence(16000, 0.0f);
  std::vector<StreamPose> poses;
  size_t memory_at_60 = 0;
  for (int second = 0; second < 180; ++second) {
    ASSERT_TRUE(s->Push(silence).ok());
    s->Pull(poses);
    if (second == 59) memory_at_60 = s->memory_bytes();
  }
  EXPECT_LE(s->memory_bytes(), memory_at_60 + 4096);
  EXPECT_EQ(s->stats().segments, 0);
  // The head sways in silence, gently.
  double idle_largest = 0.0, idle_moved = 0.0;
  for (size_t i = 1; i < poses.size(); ++i) {
    idle_largest = std::max(idle_largest, AngleDeg(poses[i].rotation));
    idle_moved += poses[i].rotation.angularDistance(poses[i - 1].rotation);
  }
  EXPECT_GT(idle_moved * 180.0 / M_PI, 10.0);
  EXPECT_LT(idle_largest, 25.0);
  const size_t silent = poses.size();
  ASSERT_TRUE(s->Push(speech_.samples).ok());
  ASSERT_TRUE(s->Finish().ok());
  s->Pull(poses);
  EXPECT_GT(s->stats().segments, 10);
  EXPECT_EQ(static_cast<int64_t>(poses.size()),
            std::llround((180.0 + speech_.duration_s()) * 30.0));
  double speech_moved = 0.0;
  for (size_t i = silent + 1; i < poses.size(); ++i) {
    speech_moved += poses[i].rotation.angularDistance(poses[i - 1].rotation);
  }
  // Speech moves the head more per second than the idle sway.
  EXPECT_GT(speech_moved / speech_.duration_s(), 2.0 * idle_moved / 180.0);
}

TEST_F(StreamSynthesis, ANonFiniteSampleStopsTheStreamNamingItsTime) {
  Result<StreamSynthesizer> s =
      StreamSynthesizer::Create(*db_, 16000.0, SynthesisParams{}, LiveParams{});
  ASSERT_TRUE(s.ok());
  std::vector<float> samples(32000, 0.0f);
  samples[24000] = std::nanf("");
  Status pushed = s->Push(samples);
  ASSERT_FALSE(pushed.ok());
  EXPECT_NE(pushed.error().ToString().find("1.5"), std::string::npos) << pushed.error().ToString();
  EXPECT_FALSE(s->Push(samples).ok());
  EXPECT_FALSE(s->Finish().ok());
}

TEST_F(StreamSynthesis, BadParametersAndRatesAreRefused) {
  LiveParams live;
  live.lookahead_s = -1.0;
  EXPECT_FALSE(StreamSynthesizer::Create(*db_, 16000.0, SynthesisParams{}, live).ok());
  live.lookahead_s = 0.1;
  // A Nyquist frequency below the pitch ceiling.
  EXPECT_FALSE(StreamSynthesizer::Create(*db_, 800.0, SynthesisParams{}, live).ok());
  SynthesisParams params;
  params.output.fps = 0.0;
  EXPECT_FALSE(StreamSynthesizer::Create(*db_, 16000.0, params, live).ok());
  // Audio shorter than a pitch window still gives one pose.
  Result<StreamSynthesizer> s =
      StreamSynthesizer::Create(*db_, 16000.0, SynthesisParams{}, LiveParams{});
  ASSERT_TRUE(s.ok());
  const std::vector<float> few(100, 0.0f);
  ASSERT_TRUE(s->Push(few).ok());
  ASSERT_TRUE(s->Finish().ok());
  std::vector<StreamPose> poses;
  s->Pull(poses);
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_NEAR(poses[0].rotation.norm(), 1.0, 1e-12);
  EXPECT_FALSE(s->Push(few).ok());  // Finished.
}

}  // namespace
}  // namespace headmotion::synthesis
