// The whole synthesis pipeline (synthesis/synthesize.h) on a synthetic database and on the
// default database with real recordings.
#include "headmotion/synthesis/synthesize.h"

#include <gtest/gtest.h>
#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include "headmotion/synthesis/join.h"
#include "headmotion/synthesis/path.h"
#include "support/test_audio.h"
#include "support/test_support.h"
#include "synthesis/default_database.h"
#include "synthesis/real_motion.h"
#include "synthesis/rotation.h"
#include "synthesis/synthetic_input.h"

namespace headmotion::synthesis {
namespace {

// --- The whole pipeline (synthetic database) ---------------------------------------------

TEST(Synthesize, OutputCoversTheAudioWithUnitRotations) {
  const InputAnalysis in = SelfInput(20.0, 3);
  for (double fps : {30.0, 120.0, 24.0}) {
    SynthesisParams params;
    params.output.fps = fps;
    Result<SynthesisResult> r = Synthesize(in, SyntheticDb(), params);
    ASSERT_TRUE(r.ok()) << r.error().ToString();
    const motion::HeadTrack& m = r->motion;
    EXPECT_NEAR(m.duration_s(), 20.0, 1.0 / fps);
    EXPECT_TRUE(motion::Validate(m).ok());
    for (const auto& q : m.rotations) ASSERT_NEAR(q.norm(), 1.0, 1e-9);
    EXPECT_EQ(r->explanation.segments.size(), in.segmentation.segments().size());
  }
}

TEST(Synthesize, SeedsGiveVariantsAndTheSameSeedTheSameMotion) {
  const InputAnalysis in = SelfInput(20.0, 3);
  SynthesisParams params;
  auto run = [&](uint64_t seed) {
    params.output.seed = seed;
    Result<SynthesisResult> r = Synthesize(in, SyntheticDb(), params);
    HM_ASSERT(r.ok());
    return std::move(*r);
  };
  const SynthesisResult a = run(5), b = run(5), c = run(6), best = run(0);
  ASSERT_EQ(a.motion.size(), b.motion.size());
  for (int64_t i = 0; i < a.motion.size(); ++i) {
    ASSERT_EQ(a.motion.rotations[i].coeffs(), b.motion.rotations[i].coeffs());
  }
  int differing = 0;
  for (size_t k = 0; k < a.explanation.segments.size(); ++k) {
    differing +=
        a.explanation.segments[k].chosen.segment != c.explanation.segments[k].chosen.segment;
  }
  EXPECT_GT(differing, 0);
  // Seed 0 is the best path: no noise, only repeat penalties in the extra costs.
  for (const SegmentChoice& s : best.explanation.segments) {
    const double n = s.extra_cost / params.path.repeat_penalty;
    EXPECT_NEAR(n, std::round(n), 1e-12);
  }
}

TEST(Synthesize, ViterbiPathCostsNoMoreThanGreedy) {
  const InputAnalysis in = SelfInput(20.0, 2);
  SynthesisParams params;
  // No repeat penalties, so that both searches see the same lattice in every phrase (a
  // penalty depends on the segments earlier phrases chose, and the search again on the path).
  params.path.repeat_window_s = 0.0;
  params.path.repeat_passes = 0;
  Result<SynthesisResult> v = Synthesize(in, SyntheticDb(), params);
  Result<SynthesisResult> g =
      Synthesize(in, SyntheticDb(), params, {.search = SearchMode::kGreedy});
  ASSERT_TRUE(v.ok() && g.ok());
  ASSERT_EQ(v->explanation.phrases.size(), g->explanation.phrases.size());
  double total_v = 0.0, total_g = 0.0;
  for (size_t p = 0; p < v->explanation.phrases.size(); ++p) {
    EXPECT_LE(v->explanation.phrases[p].path_cost, g->explanation.phrases[p].path_cost + 1e-9);
    total_v += v->explanation.phrases[p].path_cost;
    total_g += g->explanation.phrases[p].path_cost;
  }
  EXPECT_LT(total_v, total_g);
}

TEST(Synthesize, IntensityScalesStillStopsAndTranslationCanBeLeftOut) {
  const InputAnalysis in = SelfInput(10.0, 1);
  SynthesisParams params;
  Result<SynthesisResult> one = Synthesize(in, SyntheticDb(), params);
  params.output.intensity = 2.0;
  Result<SynthesisResult> two = Synthesize(in, SyntheticDb(), params);
  params.output.intensity = 1.0;
  params.output.still = true;
  Result<SynthesisResult> still = Synthesize(in, SyntheticDb(), params);
  params.output.still = false;
  params.output.translation = false;
  Result<SynthesisResult> no_t = Synthesize(in, SyntheticDb(), params);
  ASSERT_TRUE(one.ok() && two.ok() && still.ok() && no_t.ok());
  double max_angle = 0.0;
  for (int64_t i = 0; i < one->motion.size(); ++i) {
    const Eigen::Vector3d a = LogRotation(one->motion.rotations[i]);
    const Eigen::Vector3d b = LogRotation(two->motion.rotations[i]);
    ASSERT_LT((b - 2.0 * a).norm(), 1e-9);
    EXPECT_LT((two->motion.translations_m[i] - 2.0 * one->motion.translations_m[i]).norm(), 1e-12);
    EXPECT_EQ(still->motion.rotations[i].coeffs(), Eigen::Quaterniond::Identity().coeffs());
    EXPECT_EQ(still->motion.translations_m[i], Eigen::Vector3d::Zero());
    max_angle = std::max(max_angle, a.norm());
  }
  EXPECT_GT(max_angle, 0.05);
  EXPECT_TRUE(one->motion.has_translation());
  EXPECT_FALSE(no_t->motion.has_translation());
}

TEST(Synthesize, LongSpeechDoesNotDrift) {
  // 5 minutes of speech: every orientation stays within the database's own range.
  const InputAnalysis in = SelfInput(300.0, 4);
  Result<SynthesisResult> r = Synthesize(in, SyntheticDb(), {});
  ASSERT_TRUE(r.ok());
  double db_max = 0.0;
  const database::Database& db = SyntheticDb();
  for (size_t t = 0; t < db.take_count(); ++t) {
    const Eigen::Quaterniond n = db.take(t).neutral.rotation.cast<double>();
    for (int64_t i = 0; i < db.take(t).frame_count; ++i) {
      db_max = std::max(db_max, RelativeTo(db.pose(t, i).rotation.cast<double>(), n).norm());
    }
  }
  double out_max = 0.0, last_minute_max = 0.0;
  for (int64_t i = 0; i < r->motion.size(); ++i) {
    const double a = AngleOf(r->motion.rotations[i]);
    out_max = std::max(out_max, a);
    if (r->motion.time_s(i) > 240.0) last_minute_max = std::max(last_minute_max, a);
  }
  EXPECT_LT(out_max, db_max * 1.15);
  EXPECT_LT(last_minute_max, db_max * 1.15);
  EXPECT_GT(last_minute_max, 0.05);
}

TEST(Synthesize, PausesPlayTheRecordedMotionAroundTheChosenSegments) {
  // Speech with two long pauses (the synthetic rhythm alone pauses no longer than a tail).
  database::AnalyzedTake speech = SyntheticTake("input", 20.0, 3);
  for (pitch::PitchFrame& f : speech.pitch.frames) {
    if ((f.time_s > 5.0 && f.time_s < 7.5) || (f.time_s > 12.0 && f.time_s < 14.0)) {
      f.f0_hz = 0.0;
      f.strength = 0.2;
      f.intensity_db = 40.0;
    }
  }
  Result<InputAnalysis> analysed = AnalyzeInputPitch(std::move(speech.pitch), SyntheticDb());
  ASSERT_TRUE(analysed.ok());
  InputAnalysis in = std::move(*analysed);
  in.duration_s = 20.0;
  const database::Database& db = SyntheticDb();
  SynthesisParams params;
  params.output.fps = 120.0;
  Result<SynthesisResult> r = Synthesize(in, db, params);
  ASSERT_TRUE(r.ok());
  const Explanation& ex = r->explanation;
  const double step = db.build().params.pitch.time_step_s;
  int checked = 0;
  for (const PhraseChoice& pc : ex.phrases) {
    EXPECT_LE(pc.lead_in_s, params.join.lead_in_s + 1e-9);
    EXPECT_LE(pc.lead_out_s, params.join.lead_out_s + 1e-9);
    // The phrase's last segment, and the recorded motion after it in its take.
    const SegmentChoice* last = nullptr;
    for (const SegmentChoice& s : ex.segments) {
      if (s.input_phrase == pc.input_phrase) last = &s;
    }
    ASSERT_NE(last, nullptr);
    const int64_t take = db.FindTake(last->take);
    const auto t = static_cast<size_t>(take);
    const Eigen::Quaterniond neutral = db.take(t).neutral.rotation.cast<double>();
    // Inside the lead-out, past what is left of the segment's own offset and before the
    // smoothing at the phrase end, the output is the recording.
    const double from = std::max(last->end_s, last->begin_s + params.join.drift_time_s) + 0.02;
    const double to = last->end_s + pc.lead_out_s - 3.0 * params.join.seam_smooth_s;
    for (double time = from; time < to; time += 0.05) {
      const double take_time = last->take_end_s + (time - last->end_s);
      const auto f = std::llround((take_time - db.time_s(t, 0)) / step);
      const Eigen::Quaterniond recorded =
          ExpRotation(RelativeTo(db.pose(t, f).rotation.cast<double>(), neutral));
      const auto k = static_cast<size_t>(std::llround(time * params.output.fps));
      EXPECT_LT(AngleOf(recorded.inverse() * r->motion.rotations[k]), 0.01) << time;
      ++checked;
    }
  }
  EXPECT_GT(checked, 5);  // The synthetic speech has pauses long enough to show it.
  // Without lead-ins and lead-outs the pauses hold idle sway only.
  params.join.lead_in_s = params.join.lead_out_s = 0.0;
  Result<SynthesisResult> idle = Synthesize(in, db, params);
  ASSERT_TRUE(idle.ok());
  for (const PhraseChoice& pc : idle->explanation.phrases) {
    EXPECT_EQ(pc.lead_in_s, 0.0);
    EXPECT_EQ(pc.lead_out_s, 0.0);
  }
}

TEST(Synthesize, SilenceGivesIdleMotionWithAWarning) {
  database::AnalyzedTake t = SyntheticTake("silent", 6.0, 0);
  for (pitch::PitchFrame& f : t.pitch.frames) f.f0_hz = 0.0;
  Result<InputAnalysis> in = AnalyzeInputPitch(std::move(t.pitch), SyntheticDb());
  ASSERT_TRUE(in.ok());
  in->duration_s = 6.0;
  Result<SynthesisResult> r = Synthesize(*in, SyntheticDb(), {});
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->motion.duration_s(), 6.0, 1.0 / 30.0);
  ASSERT_EQ(r->explanation.warnings.size(), 1u);
  EXPECT_NE(r->explanation.warnings[0].find("no voiced speech"), std::string::npos);
  double max_angle = 0.0;
  for (const auto& q : r->motion.rotations) max_angle = std::max(max_angle, AngleOf(q));
  EXPECT_GT(max_angle, 0.005);  // Not a frozen head.
}

TEST(Synthesize, InvalidParametersAndTooShortAudioAreRefused) {
  SynthesisParams bad;
  bad.output.fps = 0.0;
  EXPECT_FALSE(Synthesize(SelfInput(5.0), SyntheticDb(), bad).ok());
  bad = {};
  bad.match.c = 2.0;
  EXPECT_FALSE(bad.Validate().ok());
  bad = {};
  bad.output.intensity = -1.0;
  EXPECT_FALSE(bad.Validate().ok());
  audio::Signal tiny;
  tiny.sample_rate = 16000;
  tiny.samples.assign(100, 0.0F);
  tiny.source.path = "tiny.wav";
  Result<SynthesisResult> r = SynthesizeSignal(tiny, SyntheticDb(), {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().ToString().find("tiny.wav"), std::string::npos);
  EXPECT_NE(r.error().ToString().find("at least"), std::string::npos);
}

TEST(Synthesize, ExplanationNamesEveryTerm) {
  Result<SynthesisResult> r = Synthesize(SelfInput(8.0), SyntheticDb(), {});
  ASSERT_TRUE(r.ok());
  const std::string json = ExplanationToJson(r->explanation);
  for (const char* key :
       {"\"pdist\"", "\"ldist\"", "\"tail_dist\"", "\"position\"", "\"velocity\"",
        "\"consecutive\"", "\"repeat\"", "\"take\"", "\"nearest_phrases\"", "\"path_cost\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
}

// --- Real recordings on the default database ----------------------------------------------

class DefaultDatabase : public ::testing::Test {
 protected:
  void SetUp() override {
    db_ = DefaultDatabaseOrNull();
    if (db_ == nullptr) GTEST_SKIP() << "default database not built";
  }
  const database::Database* db_ = nullptr;
};

TEST_F(DefaultDatabase, LibriVoxMotionIsSmoothAndWithinTheRealRange) {
  const std::string wav = testing::kLibriVoxClip;
  if (!std::filesystem::exists(wav)) GTEST_SKIP() << "pocketsphinx-testdata not installed";
  SynthesisParams params;
  params.output.fps = 120.0;
  Result<SynthesisResult> r = SynthesizeFile(wav, *db_, params);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  const motion::HeadTrack& m = r->motion;
  ASSERT_TRUE(motion::Validate(m).ok());
  double real_accel = 0.0;
  const std::vector<double> real = RealSteps(*db_, &real_accel);
  const double p99 = real[real.size() * 99 / 100];
  const double real_max = real.back();
  std::vector<double> steps, accel;
  for (int64_t i = 1; i < m.size(); ++i) {
    steps.push_back(m.rotations[i].angularDistance(m.rotations[i - 1]));
    for (double v : m.rotations[i].coeffs()) ASSERT_TRUE(std::isfinite(v));
  }
  for (size_t i = 1; i < steps.size(); ++i) accel.push_back(std::abs(steps[i] - steps[i - 1]));
  EXPECT_LE(*std::max_element(steps.begin(), steps.end()), real_max);
  // Every seam: no jump larger than the real data's 99th-percentile frame-to-frame change.
  ASSERT_GT(r->explanation.segments.size(), 8u);
  for (const SegmentChoice& s : r->explanation.segments) {
    const auto f = static_cast<size_t>(std::llround(s.begin_s * 120.0));
    for (size_t k = f > 2 ? f - 2 : 0; k < std::min(steps.size(), f + 2); ++k) {
      EXPECT_LE(steps[k], p99) << "seam at " << s.begin_s << " s";
    }
  }
  // Acceleration within the real motion's.
  EXPECT_LE(*std::max_element(accel.begin(), accel.end()), real_accel);
  EXPECT_GT(*std::max_element(steps.begin(), steps.end()), 0.0005);  // It moves.
}

// A sink that keeps the parts.
class GatheringSink : public TrackSink {
 public:
  Status Begin(int64_t frames, double fps) override {
    ++begins;
    declared = frames;
    track.fps = fps;
    return Status::Ok();
  }
  Status Append(const motion::HeadTrack& part) override {
    EXPECT_EQ(begins, 1);
    // Parts follow each other without a gap or an overlap.
    EXPECT_NEAR(part.start_time_s, static_cast<double>(track.size()) / track.fps, 1e-9);
    track.rotations.insert(track.rotations.end(), part.rotations.begin(), part.rotations.end());
    track.translations_m.insert(track.translations_m.end(), part.translations_m.begin(),
                                part.translations_m.end());
    ++parts;
    return Status::Ok();
  }
  int begins = 0, parts = 0;
  int64_t declared = 0;
  motion::HeadTrack track;
};

TEST_F(DefaultDatabase, OnePartIsTheWholeFilesMotion) {
  const std::string wav = testing::kLibriVoxClip;
  if (!std::filesystem::exists(wav)) GTEST_SKIP() << "pocketsphinx-testdata not installed";
  SynthesisParams params;
  Result<SynthesisResult> whole = SynthesizeFile(wav, *db_, params);
  ASSERT_TRUE(whole.ok()) << whole.error().ToString();
  GatheringSink sink;
  Result<Explanation> ex = SynthesizeFileInParts(wav, *db_, params, {}, sink);
  ASSERT_TRUE(ex.ok()) << ex.error().ToString();
  EXPECT_EQ(sink.parts, 1);
  EXPECT_TRUE(ex->part_cuts_s.empty());
  ASSERT_EQ(sink.track.size(), whole->motion.size());
  EXPECT_EQ(sink.declared, whole->motion.size());
  for (int64_t i = 0; i < sink.track.size(); ++i) {
    ASSERT_EQ(sink.track.rotations[i].coeffs(), whole->motion.rotations[i].coeffs()) << i;
    ASSERT_EQ(sink.track.translations_m[i], whole->motion.translations_m[i]) << i;
  }
  EXPECT_EQ(ExplanationToJson(*ex), ExplanationToJson(whole->explanation));
}

TEST_F(DefaultDatabase, PartsJoinInPausesWithoutAJump) {
  if (!testing::HaveShared()) GTEST_SKIP() << "shared corpus not available";
  // 69 s of the ZEGGS take's speech cut into parts of about 8 s.
  const std::string wav = testing::SharedPath("corpus/zeggs/067_Speech_2_x_1_0.wav");
  SynthesisParams params;
  params.output.fps = 120.0;
  PartParams parts;
  parts.part_s = 8.0;
  parts.search_s = 2.0;
  GatheringSink sink;
  Result<Explanation> ex = SynthesizeFileInParts(wav, *db_, params, parts, sink);
  ASSERT_TRUE(ex.ok()) << ex.error().ToString();
  EXPECT_GE(ex->part_cuts_s.size(), 6u);
  EXPECT_EQ(sink.parts, static_cast<int>(ex->part_cuts_s.size()) + 1);
  ASSERT_EQ(sink.track.size(), sink.declared);
  EXPECT_NEAR(sink.track.duration_s(), ex->duration_s, 1.0 / 120.0);
  ASSERT_GT(ex->segments.size(), 60u);
  // Segment numbers run over the whole recording.
  for (size_t i = 0; i < ex->segments.size(); ++i) {
    EXPECT_EQ(ex->segments[i].input_segment, static_cast<int64_t>(i));
  }
  double real_accel = 0.0;
  const std::vector<double> real = RealSteps(*db_, &real_accel);
  const double p99 = real[real.size() * 99 / 100];
  const motion::HeadTrack& m = sink.track;
  for (const Eigen::Quaterniond& q : m.rotations) ASSERT_NEAR(q.norm(), 1.0, 1e-9);
  double previous = 0.0;
  for (double cut : ex->part_cuts_s) {
    EXPECT_GT(cut, previous + parts.part_s - parts.search_s - 0.01);
    EXPECT_LT(cut, previous + parts.part_s + parts.search_s + 0.01);
    previous = cut;
    const auto f = static_cast<int64_t>(std::ceil(cut * 120.0));
    for (int64_t k = std::max<int64_t>(1, f - 3); k < std::min(m.size(), f + 3); ++k) {
      EXPECT_LE(m.rotations[k].angularDistance(m.rotations[k - 1]), p99) << "cut at " << cut;
    }
  }
  // The same seed gives the same parts.
  GatheringSink again;
  ASSERT_TRUE(SynthesizeFileInParts(wav, *db_, params, parts, again).ok());
  ASSERT_EQ(again.track.size(), m.size());
  for (int64_t i = 0; i < m.size(); ++i) {
    ASSERT_EQ(again.track.rotations[i].coeffs(), m.rotations[i].coeffs());
  }
  // Bad part sizes are refused.
  parts.search_s = 5.0;
  GatheringSink unused;
  EXPECT_FALSE(SynthesizeFileInParts(wav, *db_, params, parts, unused).ok());
  EXPECT_EQ(unused.begins, 0);
}

TEST_F(DefaultDatabase, AnotherDatabaseVersionIsRefused) {
  archive::ArchiveWriter w(database::kMagic, database::kFormatVersion + 1);
  ASSERT_TRUE(w.AddText("build", "{}").ok());
  const std::string path = (headmotion::testing::TempDir() / "newer.hmdb").string();
  ASSERT_TRUE(w.Write(path).ok());
  Result<database::Database> db = database::Database::Open(path);
  ASSERT_FALSE(db.ok());
  EXPECT_NE(db.error().ToString().find("version"), std::string::npos) << db.error().ToString();
}

}  // namespace
}  // namespace headmotion::synthesis
