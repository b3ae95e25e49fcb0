// Styles (synthesis/direction.h): which takes the motion comes from, in the batch and the
// streaming synthesiser, on the synthetic database and on the default database's speakers.
#include "headmotion/synthesis/direction.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <set>

#include "headmotion/audio/decode.h"
#include "headmotion/synthesis/join.h"
#include "headmotion/synthesis/stream.h"
#include "support/test_support.h"
#include "synthesis/default_database.h"
#include "synthesis/synthetic_input.h"

namespace headmotion::synthesis {
namespace {

// The database takes' speakers behind every chosen segment.
std::set<std::string> SpeakersOf(const database::Database& db, const Explanation& ex) {
  std::set<std::string> out;
  for (const SegmentChoice& s : ex.segments) {
    out.insert(db.take(static_cast<size_t>(db.FindTake(s.take))).speaker);
  }
  return out;
}

TEST(PrepareDirection, MarksTheTakesWithAnyOfTheTags) {
  const database::Database& db = SyntheticDb();  // alpha: speaker-0, beta: speaker-1.
  Result<Direction> none = PrepareDirection(db, {});
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->active());
  EXPECT_TRUE(none->allows(3));
  EXPECT_EQ(none->StyleCostOf(3), 0.0);
  EXPECT_TRUE(none->StyledTakes().empty());
  Result<Direction> beta = PrepareDirection(db, {.styles = {"speaker-1"}, .style_weight = 0.0});
  ASSERT_TRUE(beta.ok()) << beta.error().ToString();
  EXPECT_TRUE(beta->restricts());
  EXPECT_EQ(beta->StyledTakes(), (std::vector<int64_t>{2, 3}));  // beta and its mirror.
  EXPECT_FALSE(beta->allows(0));
  Result<Direction> prefer = PrepareDirection(db, {.styles = {"speaker-1"}, .style_weight = 2.5});
  ASSERT_TRUE(prefer.ok());
  EXPECT_FALSE(prefer->restricts());
  EXPECT_TRUE(prefer->allows(0));
  EXPECT_EQ(prefer->StyleCostOf(0), 2.5);
  EXPECT_EQ(prefer->StyleCostOf(2), 0.0);
  Result<Direction> both = PrepareDirection(db, {.styles = {"speaker-1", "speaker-0"}});
  ASSERT_TRUE(both.ok());
  EXPECT_EQ(both->StyledTakes().size(), 4u);
}

TEST(PrepareDirection, AnUnknownTagListsTheDatabasesStyles) {
  Result<Direction> r = PrepareDirection(SyntheticDb(), {.styles = {"speaker-1", "angry"}});
  ASSERT_FALSE(r.ok());
  const std::string text = r.error().ToString();
  EXPECT_NE(text.find("'angry'"), std::string::npos) << text;
  EXPECT_NE(text.find("the database's styles: speaker-0, speaker-1"), std::string::npos) << text;
  EXPECT_NE(text.find("--style"), std::string::npos) << text;
  // Synthesis refuses it too, before any work.
  SynthesisParams params;
  params.direction.styles = {"angry"};
  EXPECT_FALSE(Synthesize(SelfInput(6.0, 3), SyntheticDb(), params).ok());
}

TEST(StyleSynthesis, ARestrictingStyleUsesOnlyItsTakes) {
  const database::Database& db = SyntheticDb();
  const InputAnalysis in = SelfInput(20.0, 3);
  for (const char* speaker : {"speaker-0", "speaker-1"}) {
    SynthesisParams params;
    params.direction.styles = {speaker};
    for (uint64_t seed : {0, 7}) {
      params.output.seed = seed;
      Result<SynthesisResult> r = Synthesize(in, db, params);
      ASSERT_TRUE(r.ok()) << r.error().ToString();
      ASSERT_FALSE(r->explanation.segments.empty());
      EXPECT_EQ(SpeakersOf(db, r->explanation), std::set<std::string>{speaker});
      for (const PhraseChoice& pc : r->explanation.phrases) {
        for (const PhraseMatch& m : pc.nearest) {
          EXPECT_EQ(
              db.take(static_cast<size_t>(db.phrase(static_cast<size_t>(m.phrase)).take)).speaker,
              speaker);
        }
      }
    }
  }
}

TEST(StyleSynthesis, AWeightPrefersTheStyleMoreAsItGrows) {
  const database::Database& db = SyntheticDb();
  const InputAnalysis in = SelfInput(20.0, 0);  // Its exact match is alpha (speaker-0).
  auto styled_share = [&](double weight) {
    SynthesisParams params;
    params.direction = {.styles = {"speaker-1"}, .style_weight = weight};
    Result<SynthesisResult> r = Synthesize(in, db, params);
    HM_ASSERT(r.ok());
    double styled = 0.0;
    for (const SegmentChoice& s : r->explanation.segments) {
      const bool is_styled =
          db.take(static_cast<size_t>(db.FindTake(s.take))).speaker == "speaker-1";
      styled += is_styled ? 1.0 : 0.0;
      EXPECT_EQ(s.chosen.style, is_styled ? 0.0 : weight);
    }
    return styled / static_cast<double>(r->explanation.segments.size());
  };
  const double low = styled_share(0.01), mid = styled_share(0.3), high = styled_share(100.0);
  EXPECT_LT(low, 0.5);  // Nearly free: the exact match (the other speaker) mostly wins.
  EXPECT_LE(low, mid);
  EXPECT_LE(mid, high);
  EXPECT_EQ(high, 1.0);
}

TEST(StyleSynthesis, WithoutStylesTheMotionIsUnchangedAndPrefersNothing) {
  const InputAnalysis in = SelfInput(12.0, 3);
  SynthesisParams params;
  Result<SynthesisResult> plain = Synthesize(in, SyntheticDb(), params);
  params.direction.style_weight = 4.0;  // A weight without tags prefers nothing.
  Result<SynthesisResult> weighted = Synthesize(in, SyntheticDb(), params);
  ASSERT_TRUE(plain.ok() && weighted.ok());
  ASSERT_EQ(plain->motion.size(), weighted->motion.size());
  for (int64_t i = 0; i < plain->motion.size(); ++i) {
    ASSERT_EQ(plain->motion.rotations[i].coeffs(), weighted->motion.rotations[i].coeffs());
  }
}

TEST(StyleSynthesis, IdleSwayComesFromTheGivenTakes) {
  const database::Database& db = SyntheticDb();
  JoinParams join;
  join.idle_amplitude = 1.0;
  const MotionCurve all = IdleMotion(db, 2000, 0.0, join, 3);
  const MotionCurve same = IdleMotion(db, 2000, 0.0, join, 3, {});
  const MotionCurve beta = IdleMotion(db, 2000, 0.0, join, 3, {2});
  ASSERT_EQ(all.size(), same.size());
  double differs = 0.0;
  for (int64_t i = 0; i < all.size(); ++i) {
    ASSERT_EQ(all.phi[static_cast<size_t>(i)], same.phi[static_cast<size_t>(i)]);
    differs = std::max(differs,
                       (all.phi[static_cast<size_t>(i)] - beta.phi[static_cast<size_t>(i)]).norm());
  }
  EXPECT_GT(differs, 1e-3);
}

// --- Activity ------------------------------------------------------------------------------

DirectionParams WithActivity(double x) {
  DirectionParams d;
  d.activity = x;
  return d;
}

// Mean of a per-segment value over the chosen segments.
double ChosenMean(const std::vector<double>& values, const Explanation& ex) {
  double sum = 0.0;
  for (const SegmentChoice& s : ex.segments) sum += values[static_cast<size_t>(s.chosen.segment)];
  return sum / static_cast<double>(ex.segments.size());
}

// Mean frame-to-frame rotation of a curve (rad).
double MeanStep(const MotionCurve& c) {
  double sum = 0.0;
  for (size_t i = 1; i < c.phi.size(); ++i) sum += (c.phi[i] - c.phi[i - 1]).norm();
  return sum / static_cast<double>(c.phi.size() - 1);
}

TEST(Activity, SegmentSpeedsAndExcursionsAreBoundedByTheTurnFromFirstToLastFrame) {
  const database::Database& db = SyntheticDb();
  const std::vector<double> speeds = SegmentSpeeds(db);
  const std::vector<double> excursions = SegmentExcursions(db);
  ASSERT_EQ(speeds.size(), db.segment_count());
  ASSERT_EQ(excursions.size(), db.segment_count());
  size_t moving = 0;
  for (size_t s = 0; s < db.segment_count(); ++s) {
    const database::SegmentRecord seg = db.segment(s);
    if (!seg.usable()) {
      EXPECT_EQ(speeds[s], 0.0);
      EXPECT_EQ(excursions[s], 0.0);
      continue;
    }
    const auto t = static_cast<size_t>(seg.take);
    const double chord =
        db.pose(t, seg.end - 1).rotation.angularDistance(db.pose(t, seg.begin).rotation);
    // The mean speed is at least the turn over the segment's span; the first or the last
    // frame lies at least half the turn from the mean (rotation vectors near the neutral pose
    // measure angles to within a few per cent).
    const double span = static_cast<double>(seg.length() - 1) / db.frame_rate_hz();
    EXPECT_GE(speeds[s] + 1e-6, chord / span) << s;
    EXPECT_GT(speeds[s], 0.0);
    EXPECT_GE(1.05 * excursions[s] * std::sqrt(static_cast<double>(seg.length())) + 1e-6,
              0.5 * chord)
        << s;
    moving += excursions[s] > 0.0 ? 1 : 0;
  }
  EXPECT_GT(moving, 0u);
}

// Per segment: mean angular speed over RMS excursion (at least 1 degree), what the activity
// ranks segments by.
std::vector<double> Quickness(const database::Database& db) {
  std::vector<double> q = SegmentSpeeds(db);
  const std::vector<double> excursions = SegmentExcursions(db);
  for (size_t s = 0; s < q.size(); ++s) q[s] /= std::max(excursions[s], M_PI / 180.0);
  return q;
}

TEST(Activity, CostsFavourQuickSegmentsAboveOneAndSlowOnesBelow) {
  const database::Database& db = SyntheticDb();
  const std::vector<double> quick = Quickness(db);
  Result<Direction> neutral = PrepareDirection(db, {});
  ASSERT_TRUE(neutral.ok());
  EXPECT_TRUE(neutral->activity_cost.empty());
  EXPECT_FALSE(neutral->biases());
  for (double x : {0.25, 4.0}) {
    Result<Direction> d = PrepareDirection(db, WithActivity(x));
    ASSERT_TRUE(d.ok());
    ASSERT_EQ(d->activity_cost.size(), db.segment_count());
    size_t pairs = 0;
    for (size_t a = 0; a < quick.size(); a += 5) {
      for (size_t b = a + 1; b < quick.size(); b += 11) {
        if (!db.segment(a).usable() || !db.segment(b).usable()) continue;
        if (std::abs(std::log(quick[a] / quick[b])) < 1e-9) continue;
        const bool a_quicker = quick[a] > quick[b];
        const bool a_cheaper =
            d->ActivityCostOf(static_cast<int64_t>(a)) < d->ActivityCostOf(static_cast<int64_t>(b));
        EXPECT_EQ(a_cheaper, x > 1.0 ? a_quicker : !a_quicker) << a << " " << b;
        ++pairs;
      }
    }
    EXPECT_GT(pairs, 20u);
  }
  PathParams path;
  EXPECT_EQ(DirectedPath(path, WithActivity(2.0)).consecutive_bonus, path.consecutive_bonus / 4);
  EXPECT_EQ(DirectedPath(path, WithActivity(0.5)).consecutive_bonus, path.consecutive_bonus * 4);
  EXPECT_EQ(DirectedPath(path, {}).consecutive_bonus, path.consecutive_bonus);
}

TEST(Activity, FillsLongerGapsWhenCalmAndShorterWhenBusy) {
  prosody::SegmentationParams seg;
  const prosody::SegmentationParams one = DirectedSegmentation(seg, {});
  EXPECT_EQ(one.max_gap_s, seg.max_gap_s);
  EXPECT_EQ(DirectedSegmentation(seg, WithActivity(2.0)).max_gap_s, seg.max_gap_s / 2.0);
  EXPECT_EQ(DirectedSegmentation(seg, WithActivity(0.5)).max_gap_s, seg.max_gap_s * 2.0);
  // Never so long that a pause would be filled: phrases stay as they are.
  const prosody::SegmentationParams calm = DirectedSegmentation(seg, WithActivity(0.1));
  EXPECT_EQ(calm.max_gap_s, kLongestDirectedGap * seg.min_pause_s);
  EXPECT_TRUE(calm.Validate().ok());
}

TEST(Activity, ACalmHeadReturnsToTheRecordedPoseMoreSlowly) {
  JoinParams join;
  EXPECT_EQ(DirectedJoin(join, {}).drift_time_s, join.drift_time_s);
  EXPECT_EQ(DirectedJoin(join, WithActivity(0.5)).drift_time_s, 2.0 * join.drift_time_s);
  EXPECT_EQ(DirectedJoin(join, WithActivity(2.0)).drift_time_s, 0.5 * join.drift_time_s);
  EXPECT_EQ(DirectedJoin(join, WithActivity(2.0)).seam_smooth_s, join.seam_smooth_s);
}

TEST(Activity, TheGainIsTheRatioOfTheSpreadsAroundTheMeans) {
  std::vector<Eigen::Vector3d> motion, twice;
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d v(std::sin(0.3 * i), 0.2 * std::cos(0.1 * i), 0.05);
    motion.push_back(v + Eigen::Vector3d(0.4, 0.0, 0.0));  // An offset does not count.
    twice.push_back(2.0 * v);
  }
  EXPECT_NEAR(AmplitudeGain(twice, motion), 2.0, 1e-12);
  EXPECT_NEAR(AmplitudeGain(motion, twice), 0.5, 1e-12);
  std::vector<Eigen::Vector3d> wide = motion;
  for (Eigen::Vector3d& v : wide) v *= 100.0;
  EXPECT_EQ(AmplitudeGain(wide, motion), 4.0);
  const std::vector<Eigen::Vector3d> still(50, Eigen::Vector3d(0.1, 0.0, 0.0));
  EXPECT_EQ(AmplitudeGain(motion, still), 1.0);
  EXPECT_EQ(AmplitudeGain({}, motion), 1.0);
}

TEST(Activity, ChosenSegmentsGetQuickerAsItGrows) {
  const database::Database& db = SyntheticDb();
  const std::vector<double> quick = Quickness(db);
  const InputAnalysis in = SelfInput(20.0, 3);
  std::vector<double> chosen;
  for (double x : {0.25, 1.0, 4.0}) {
    SynthesisParams params;
    params.direction.activity = x;
    Result<SynthesisResult> r = Synthesize(in, db, params);
    ASSERT_TRUE(r.ok()) << r.error().ToString();
    chosen.push_back(ChosenMean(quick, r->explanation));
    double activity_terms = 0.0;
    for (const SegmentChoice& s : r->explanation.segments) {
      activity_terms += std::abs(s.chosen.activity);
    }
    if (x == 1.0) {
      EXPECT_EQ(activity_terms, 0.0);
    } else {
      EXPECT_GT(activity_terms, 0.0);
    }
  }
  EXPECT_LT(chosen[0], chosen[1]);
  EXPECT_LT(chosen[1], chosen[2]);
}

TEST(Activity, IdleSwayPlaysAtTheRate) {
  const database::Database& db = SyntheticDb();
  JoinParams join;
  join.idle_amplitude = 1.0;
  const MotionCurve normal = IdleMotion(db, 3000, 0.0, join, 5);
  const MotionCurve one = IdleMotion(db, 3000, 0.0, join, 5, {}, 1.0);
  const MotionCurve slow = IdleMotion(db, 3000, 0.0, join, 5, {}, 0.5);
  const MotionCurve fast = IdleMotion(db, 3000, 0.0, join, 5, {}, 2.0);
  for (size_t i = 0; i < normal.phi.size(); ++i) ASSERT_EQ(normal.phi[i], one.phi[i]);
  EXPECT_LT(MeanStep(slow), 0.75 * MeanStep(normal));
  EXPECT_GT(MeanStep(fast), 1.4 * MeanStep(normal));
}

// --- The default database's speakers -------------------------------------------------------

class DefaultDatabaseStyles : public ::testing::Test {
 protected:
  void SetUp() override {
    db_ = DefaultDatabaseOrNull();
    if (db_ == nullptr) GTEST_SKIP() << "default database not built";
    if (!testing::HaveShared()) GTEST_SKIP() << "../shared not found";
  }
  const database::Database* db_ = nullptr;
};

TEST_F(DefaultDatabaseStyles, EverySpeakerIsAStyleAndDrawsOnlyOnItsTakes) {
  const std::vector<std::string> styles = database::DatabaseStyles(*db_);
  ASSERT_GE(styles.size(), 6u);
  const std::string wav = testing::SharedPath("corpus/styletalk/feifeili_clip1.wav");
  for (const std::string speaker : {"beat-scott", "zeggs-actress", "styletalk-obama"}) {
    ASSERT_NE(std::find(styles.begin(), styles.end(), speaker), styles.end());
    SynthesisParams params;
    params.direction.styles = {speaker};
    Result<SynthesisResult> r = SynthesizeFile(wav, *db_, params);
    ASSERT_TRUE(r.ok()) << r.error().ToString();
    ASSERT_GT(r->explanation.segments.size(), 5u);
    EXPECT_EQ(SpeakersOf(*db_, r->explanation), std::set<std::string>{speaker});
  }
}

TEST(StyleSynthesis, AStyleWeighsTheLengthsMoreInStageTwo) {
  MatchParams match;
  DirectionParams none;
  EXPECT_EQ(DirectedMatch(match, none).c, match.c);
  DirectionParams styled;
  styled.styles = {"anyone"};
  styled.style_contour_weight = 0.2;
  EXPECT_EQ(DirectedMatch(match, styled).c, 0.2);
  EXPECT_EQ(DirectedMatch(match, styled).candidates, match.candidates);
}

TEST_F(DefaultDatabaseStyles, AStyleKeepsMoreOfItsSpeakersTiming) {
  const std::string wav = testing::SharedPath("corpus/styletalk/feifeili_clip1.wav");
  std::vector<double> mean_ldist;
  for (double c : {0.25, 0.5}) {
    SynthesisParams params;
    params.direction.styles = {"zeggs-actress"};
    params.direction.style_contour_weight = c;
    Result<SynthesisResult> r = SynthesizeFile(wav, *db_, params);
    ASSERT_TRUE(r.ok()) << r.error().ToString();
    ASSERT_GT(r->explanation.segments.size(), 5u);
    double sum = 0.0;
    for (const SegmentChoice& sc : r->explanation.segments) sum += sc.chosen.ldist;
    mean_ldist.push_back(sum / static_cast<double>(r->explanation.segments.size()));
  }
  // The chosen segments' lengths are nearer the input's: less warping of the speaker's motion.
  EXPECT_LT(mean_ldist[0], mean_ldist[1]);
}

TEST_F(DefaultDatabaseStyles, TheStreamingSynthesiserKeepsToTheStyle) {
  Result<audio::Signal> speech =
      audio::DecodeMono(testing::SharedPath("corpus/styletalk/feifeili_clip1.wav"));
  ASSERT_TRUE(speech.ok()) << speech.error().ToString();
  SynthesisParams params;
  params.direction.styles = {"zeggs-actress"};
  Result<StreamSynthesizer> s =
      StreamSynthesizer::Create(*db_, speech->sample_rate, params, LiveParams{});
  ASSERT_TRUE(s.ok()) << s.error().ToString();
  std::vector<SegmentChoice> log;
  s->LogChoices(&log);
  std::vector<StreamPose> poses;
  ASSERT_TRUE(s->Push(speech->samples).ok());
  ASSERT_TRUE(s->Finish().ok());
  s->Pull(poses);
  ASSERT_GT(log.size(), 5u);
  for (const SegmentChoice& c : log) {
    const int64_t take = db_->segment(static_cast<size_t>(c.chosen.segment)).take;
    EXPECT_EQ(db_->take(static_cast<size_t>(take)).speaker, "zeggs-actress") << c.take;
  }
  params.direction.styles = {"nobody"};
  EXPECT_FALSE(StreamSynthesizer::Create(*db_, speech->sample_rate, params, LiveParams{}).ok());
}

// Angular speed (rad per output frame) of every frame step and the RMS rotation around the
// mean of an output track.
struct Kinematics {
  std::vector<double> speeds;
  double amplitude = 0.0;
};

Kinematics KinematicsOf(const motion::HeadTrack& track) {
  Kinematics k;
  std::vector<Eigen::Vector3d> phi;
  for (size_t i = 0; i < track.rotations.size(); ++i) {
    const Eigen::Quaterniond& q = track.rotations[i];
    const Eigen::AngleAxisd aa(q);
    phi.push_back(aa.angle() * aa.axis());
    if (i > 0) k.speeds.push_back(q.angularDistance(track.rotations[i - 1]));
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& v : phi) mean += v;
  mean /= static_cast<double>(phi.size());
  for (const Eigen::Vector3d& v : phi) k.amplitude += (v - mean).squaredNorm();
  k.amplitude = std::sqrt(k.amplitude / static_cast<double>(phi.size()));
  std::sort(k.speeds.begin(), k.speeds.end());
  return k;
}

double Quantile(const std::vector<double>& sorted, double p) {
  return sorted[static_cast<size_t>(p * static_cast<double>(sorted.size() - 1))];
}

class DefaultDatabaseActivity : public DefaultDatabaseStyles {};

TEST_F(DefaultDatabaseActivity, OnRealSpeechItChangesHowOftenAndHowQuicklyNotHowFar) {
  const std::string wav = testing::SharedPath("corpus/styletalk/feifeili_clip1.wav");
  std::vector<size_t> segments;
  std::vector<Kinematics> k;
  for (double x : {0.5, 1.0, 2.0}) {
    SynthesisParams params;
    params.direction.activity = x;
    params.output.fps = 60.0;
    Result<SynthesisResult> r = SynthesizeFile(wav, *db_, params);
    ASSERT_TRUE(r.ok()) << r.error().ToString();
    segments.push_back(r->explanation.segments.size());
    k.push_back(KinematicsOf(r->motion));
  }
  // More segments to move on as it grows, and the head quicker on them.
  EXPECT_LT(segments[0], segments[1]);
  EXPECT_LE(segments[1], segments[2]);
  EXPECT_LT(Quantile(k[0].speeds, 0.5), Quantile(k[1].speeds, 0.5));
  EXPECT_LT(Quantile(k[1].speeds, 0.5), Quantile(k[2].speeds, 0.5));
  EXPECT_LT(Quantile(k[0].speeds, 0.9), Quantile(k[2].speeds, 0.9));
  // The amplitude stays the intensity's.
  for (size_t i : {0u, 2u}) {
    EXPECT_NEAR(k[i].amplitude / k[1].amplitude, 1.0, 0.1) << i;
  }
}

}  // namespace
}  // namespace headmotion::synthesis
