// Styles (synthesis/direction.h): which takes the motion comes from, in the batch and the
// streaming synthesiser, on the synthetic database and on the default database's speakers.
#include "headmotion/synthesis/direction.h"

#include <gtest/gtest.h>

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

// Mean recorded speed of the chosen segments.
double ChosenSpeed(const std::vector<double>& speeds, const Explanation& ex) {
  double sum = 0.0;
  for (const SegmentChoice& s : ex.segments) sum += speeds[static_cast<size_t>(s.chosen.segment)];
  return sum / static_cast<double>(ex.segments.size());
}

// Mean frame-to-frame rotation of a curve (rad).
double MeanStep(const MotionCurve& c) {
  double sum = 0.0;
  for (size_t i = 1; i < c.phi.size(); ++i) sum += (c.phi[i] - c.phi[i - 1]).norm();
  return sum / static_cast<double>(c.phi.size() - 1);
}

TEST(Activity, SegmentSpeedsAreTheRecordedMeanAngularSpeed) {
  const database::Database& db = SyntheticDb();
  const std::vector<double> speeds = SegmentSpeeds(db);
  ASSERT_EQ(speeds.size(), db.segment_count());
  for (size_t s = 0; s < db.segment_count(); s += 7) {
    const database::SegmentRecord seg = db.segment(s);
    if (!seg.usable()) {
      EXPECT_EQ(speeds[s], 0.0);
      continue;
    }
    // The first and last frames bound the mean speed from below.
    const auto t = static_cast<size_t>(seg.take);
    const double chord =
        db.pose(t, seg.end - 1).rotation.angularDistance(db.pose(t, seg.begin).rotation);
    const double span = static_cast<double>(seg.length() - 1) / db.frame_rate_hz();
    EXPECT_GE(speeds[s] + 1e-6, chord / span) << s;
    EXPECT_GT(speeds[s], 0.0);
  }
}

TEST(Activity, CostsFavourBusySegmentsAboveOneAndCalmOnesBelow) {
  const database::Database& db = SyntheticDb();
  const std::vector<double> speeds = SegmentSpeeds(db);
  Result<Direction> neutral = PrepareDirection(db, {});
  ASSERT_TRUE(neutral.ok());
  EXPECT_TRUE(neutral->activity_cost.empty());
  EXPECT_FALSE(neutral->biases());
  for (double x : {0.25, 4.0}) {
    Result<Direction> d = PrepareDirection(db, WithActivity(x));
    ASSERT_TRUE(d.ok());
    ASSERT_EQ(d->activity_cost.size(), db.segment_count());
    for (size_t a = 0; a < speeds.size(); a += 5) {
      for (size_t b = a + 1; b < speeds.size(); b += 11) {
        if (!db.segment(a).usable() || !db.segment(b).usable() || speeds[a] == speeds[b]) continue;
        const bool a_busier = speeds[a] > speeds[b];
        const bool a_cheaper =
            d->ActivityCostOf(static_cast<int64_t>(a)) < d->ActivityCostOf(static_cast<int64_t>(b));
        EXPECT_EQ(a_cheaper, x > 1.0 ? a_busier : !a_busier) << a << " " << b;
      }
    }
  }
  PathParams path;
  EXPECT_EQ(DirectedPath(path, WithActivity(2.0)).consecutive_bonus, path.consecutive_bonus / 2);
  EXPECT_EQ(DirectedPath(path, {}).consecutive_bonus, path.consecutive_bonus);
}

TEST(Activity, ChosenSegmentsGetBusierAsItGrows) {
  const database::Database& db = SyntheticDb();
  const std::vector<double> speeds = SegmentSpeeds(db);
  const InputAnalysis in = SelfInput(20.0, 3);
  std::vector<double> chosen;
  for (double x : {0.25, 1.0, 4.0}) {
    SynthesisParams params;
    params.direction.activity = x;
    Result<SynthesisResult> r = Synthesize(in, db, params);
    ASSERT_TRUE(r.ok()) << r.error().ToString();
    chosen.push_back(ChosenSpeed(speeds, r->explanation));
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

}  // namespace
}  // namespace headmotion::synthesis
