// The database summary behind `headmotion db info` (database/summary.h): the distribution
// statistics, the totals against the database they describe, the text report and its JSON twin.
#include "headmotion/database/summary.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "headmotion/database/build.h"
#include "support/synthetic_database.h"

namespace headmotion::database {
namespace {

// Two recordings by two speakers; "gappy" has no motion for 2 s. Without mirroring unless asked.
Database TwoTakes(bool mirror, bool translation) {
  AnalyzedTake steady = testing::SyntheticTake("steady", 8.0, 0);
  AnalyzedTake gappy = testing::SyntheticTake("gappy", 6.0, 1, 2.0, 4.0);
  steady.info.has_translation = translation;
  gappy.info.has_translation = translation;
  BuildParams params;
  params.mirror = mirror;
  Result<Database> db = AssembleDatabase({&steady, &gappy}, params, {"two.json", "two takes"});
  HM_ASSERT(db.ok());
  return std::move(*db);
}

TEST(Describe, EmptyInputIsAllZero) {
  const Distribution d = Describe({});
  EXPECT_EQ(d.count, 0u);
  EXPECT_EQ(d.mean, 0.0);
  EXPECT_EQ(d.std, 0.0);
  EXPECT_EQ(d.min, 0.0);
  EXPECT_EQ(d.median, 0.0);
  EXPECT_EQ(d.max, 0.0);
}

TEST(Describe, OneValueIsEveryStatistic) {
  const Distribution d = Describe({2.5});
  EXPECT_EQ(d.count, 1u);
  EXPECT_EQ(d.std, 0.0);
  for (double v : {d.mean, d.min, d.p10, d.median, d.p90, d.max}) EXPECT_EQ(v, 2.5);
}

TEST(Describe, QuantilesInterpolateBetweenOrderStatistics) {
  // Sorted: 0, 10, 20, 30. Positions 0.3, 1.5 and 2.7 of the order statistics.
  const Distribution d = Describe({30.0, 0.0, 20.0, 10.0});
  EXPECT_EQ(d.count, 4u);
  EXPECT_DOUBLE_EQ(d.mean, 15.0);
  EXPECT_DOUBLE_EQ(d.std, std::sqrt(125.0));  // Population, not sample, deviation.
  EXPECT_EQ(d.min, 0.0);
  EXPECT_NEAR(d.p10, 3.0, 1e-12);
  EXPECT_NEAR(d.median, 15.0, 1e-12);
  EXPECT_NEAR(d.p90, 27.0, 1e-12);
  EXPECT_EQ(d.max, 30.0);
}

TEST(Describe, OrderOfTheInputDoesNotMatter) {
  std::vector<double> up, down;
  for (int i = 0; i < 101; ++i) {
    up.push_back(0.01 * i * i);
    down.insert(down.begin(), 0.01 * i * i);
  }
  const Distribution a = Describe(up), b = Describe(down);
  EXPECT_EQ(a.median, b.median);
  EXPECT_EQ(a.p10, b.p10);
  EXPECT_EQ(a.p90, b.p90);
  EXPECT_NEAR(a.mean, b.mean, 1e-12);
  EXPECT_EQ(a.median, 25.0);  // The 51st of 101 values: 0.01 * 50^2.
  EXPECT_EQ(a.p10, 1.0);      // The 11th: 0.01 * 10^2.
}

TEST(Summarize, TotalsAgreeWithTheDatabase) {
  const Database db = TwoTakes(/*mirror=*/false, /*translation=*/true);
  const DatabaseSummary s = Summarize(db);
  EXPECT_EQ(s.takes, 2u);
  EXPECT_EQ(s.recordings, 2u);
  EXPECT_EQ(s.speakers, (std::vector<std::string>{"speaker-0", "speaker-1"}));
  EXPECT_EQ(s.phrases, db.phrase_count());
  EXPECT_EQ(s.segments, db.segment_count());
  EXPECT_NEAR(s.audio_s, 14.0, 1e-9);
  ASSERT_EQ(s.per_take.size(), 2u);
  size_t segments = 0, usable = 0, phrases = 0;
  double motion_s = 0.0;
  for (size_t t = 0; t < db.take_count(); ++t) {
    const TakeSummary& ts = s.per_take[t];
    const TakeInfo& take = db.take(t);
    EXPECT_EQ(ts.id, take.id);
    EXPECT_EQ(ts.segments, static_cast<size_t>(take.segment_count));
    EXPECT_EQ(ts.segment_length_s.count, ts.segments);
    EXPECT_LE(ts.usable_segments, ts.segments);
    segments += ts.segments;
    usable += ts.usable_segments;
    phrases += ts.phrases;
    motion_s += static_cast<double>(take.motion_frames) * db.build().params.pitch.time_step_s;
  }
  EXPECT_EQ(segments, s.segments);
  EXPECT_EQ(usable, s.usable_segments);
  EXPECT_EQ(phrases, s.phrases);
  EXPECT_NEAR(s.motion_s, motion_s, 1e-9);
  EXPECT_EQ(s.segment_length_s.count, s.segments);
  EXPECT_EQ(s.voiced_length_s.count, s.segments);
  // A whole segment is its pitch part and its tail.
  EXPECT_NEAR(s.segment_length_s.mean, s.voiced_length_s.mean + s.tail_length_s.mean, 1e-9);
}

TEST(Summarize, AMotionGapLowersCoverageAndUsableSegments) {
  const DatabaseSummary s = Summarize(TwoTakes(false, true));
  const TakeSummary& steady = s.per_take[0];
  const TakeSummary& gappy = s.per_take[1];
  EXPECT_EQ(steady.motion_coverage, 1.0);
  EXPECT_EQ(steady.usable_segments, steady.segments);
  EXPECT_NEAR(gappy.motion_coverage, 4.0 / 6.0, 0.02);  // 2 s of 6 s without motion.
  EXPECT_LT(gappy.usable_segments, gappy.segments);
}

TEST(Summarize, MirroredCopiesCountAsTakesNotAsRecordings) {
  const DatabaseSummary plain = Summarize(TwoTakes(false, true));
  const DatabaseSummary mirrored = Summarize(TwoTakes(true, true));
  EXPECT_EQ(mirrored.takes, 4u);
  EXPECT_EQ(mirrored.recordings, 2u);
  EXPECT_NEAR(mirrored.audio_s, plain.audio_s, 1e-9);          // Audio once.
  EXPECT_NEAR(mirrored.motion_s, 2.0 * plain.motion_s, 1e-9);  // Motion of every copy.
  // Segment statistics describe the recordings only.
  EXPECT_EQ(mirrored.segment_length_s.count, plain.segment_length_s.count);
  EXPECT_TRUE(mirrored.per_take[1].mirrored);
  // The mirror image turns and rolls the other way: yaw and roll ranges become symmetric.
  EXPECT_NEAR(mirrored.angle_deg[0].min, -mirrored.angle_deg[0].max, 1e-3);
  EXPECT_NEAR(mirrored.angle_deg[2].min, -mirrored.angle_deg[2].max, 1e-3);
}

TEST(Summarize, RangesCoverTheRecordedMotion) {
  const DatabaseSummary s = Summarize(TwoTakes(false, true));
  // The synthetic motion: yaw 0.3 sin, pitch 0.1 sin, roll 0.05 cos (rad); tx 0.01 sin,
  // ty 0.25, tz 0.005 cos (m).
  EXPECT_NEAR(s.angle_deg[0].max, 0.3 * 180.0 / M_PI, 0.3);
  EXPECT_NEAR(s.angle_deg[1].max, 0.1 * 180.0 / M_PI, 0.3);
  EXPECT_NEAR(s.angle_deg[2].max, 0.05 * 180.0 / M_PI, 0.3);
  ASSERT_TRUE(s.any_translation);
  EXPECT_NEAR(s.translation_m[0].min, -0.01, 1e-4);
  EXPECT_NEAR(s.translation_m[0].max, 0.01, 1e-4);
  EXPECT_NEAR(s.translation_m[1].min, 0.25, 1e-6);
  EXPECT_NEAR(s.translation_m[1].max, 0.25, 1e-6);
  EXPECT_NEAR(s.translation_m[2].max, 0.005, 1e-4);
}

TEST(Summarize, WithoutTranslationTheRangesAreZero) {
  const Database db = TwoTakes(false, false);
  const DatabaseSummary s = Summarize(db);
  EXPECT_FALSE(s.any_translation);
  for (const AxisRange& r : s.translation_m) {
    EXPECT_EQ(r.min, 0.0);
    EXPECT_EQ(r.max, 0.0);
  }
  EXPECT_EQ(FormatSummary(db, s).find("translation"), std::string::npos);
  EXPECT_FALSE(nlohmann::json::parse(SummaryToJson(db, s)).contains("translation_range_m"));
}

TEST(FormatSummary, NamesTheSourceTotalsAndEveryTake) {
  const Database db = TwoTakes(true, true);
  const DatabaseSummary s = Summarize(db);
  const std::string text = FormatSummary(db, s);
  EXPECT_NE(text.find("built from   two.json (two takes)"), std::string::npos) << text;
  EXPECT_NE(text.find("takes        4 (2 recordings, each also mirrored)"), std::string::npos);
  EXPECT_NE(text.find("speakers     2: speaker-0 speaker-1"), std::string::npos);
  EXPECT_NE(text.find("14.0 s of audio"), std::string::npos);
  EXPECT_NE(text.find("translation "), std::string::npos);
  for (const char* id : {"steady", "steady~mirror", "gappy", "gappy~mirror"}) {
    EXPECT_NE(text.find("\n" + std::string(id) + " "), std::string::npos) << id;
  }
  EXPECT_EQ(text.back(), '\n');
}

TEST(SummaryToJson, CarriesTheSameNumbersAsTheSummary) {
  const Database db = TwoTakes(true, true);
  const DatabaseSummary s = Summarize(db);
  const nlohmann::json j = nlohmann::json::parse(SummaryToJson(db, s));
  EXPECT_EQ(j["takes"], s.takes);
  EXPECT_EQ(j["recordings"], s.recordings);
  EXPECT_EQ(j["segments"], s.segments);
  EXPECT_EQ(j["usable_segments"], s.usable_segments);
  EXPECT_EQ(j["manifest"], "two.json");
  EXPECT_EQ(j["mirror"], true);
  EXPECT_EQ(j["speakers"], nlohmann::json({"speaker-0", "speaker-1"}));
  EXPECT_DOUBLE_EQ(j["audio_s"].get<double>(), s.audio_s);
  EXPECT_DOUBLE_EQ(j["segment_length_s"]["median"].get<double>(), s.segment_length_s.median);
  EXPECT_EQ(j["segment_length_s"]["count"], s.segment_length_s.count);
  EXPECT_DOUBLE_EQ(j["angle_range_deg"]["yaw"][1].get<double>(), s.angle_deg[0].max);
  EXPECT_DOUBLE_EQ(j["translation_range_m"]["y"][0].get<double>(), s.translation_m[1].min);
  ASSERT_EQ(j["per_take"].size(), s.per_take.size());
  for (size_t t = 0; t < s.per_take.size(); ++t) {
    EXPECT_EQ(j["per_take"][t]["id"], s.per_take[t].id);
    EXPECT_EQ(j["per_take"][t]["mirrored"], s.per_take[t].mirrored);
    EXPECT_DOUBLE_EQ(j["per_take"][t]["motion_coverage"].get<double>(),
                     s.per_take[t].motion_coverage);
  }
}

}  // namespace
}  // namespace headmotion::database

namespace headmotion::database {
namespace {

// db info's styles: every speaker and tag with the audio of the recordings carrying it.
TEST(Summarize, ListsEveryStyleWithItsDuration) {
  AnalyzedTake a = testing::SyntheticTake("a", 8.0, 0);
  AnalyzedTake b = testing::SyntheticTake("b", 6.0, 1);
  AnalyzedTake c = testing::SyntheticTake("c", 5.0, 2);  // speaker-0 again.
  a.info.styles = {"calm"};
  c.info.styles = {"calm", "busy"};
  Result<Database> db = AssembleDatabase({&a, &b, &c}, BuildParams{}, {"s.json", ""});
  ASSERT_TRUE(db.ok()) << db.error().ToString();
  const DatabaseSummary s = Summarize(*db);
  ASSERT_EQ(s.styles.size(), 4u);
  EXPECT_EQ(s.styles[0].tag, "busy");
  EXPECT_EQ(s.styles[1].tag, "calm");
  EXPECT_EQ(s.styles[1].recordings, 2u);
  EXPECT_NEAR(s.styles[1].audio_s, db->take(0).audio_duration_s + db->take(4).audio_duration_s,
              1e-9);
  EXPECT_EQ(s.styles[2].tag, "speaker-0");
  EXPECT_EQ(s.styles[2].recordings, 2u);
  EXPECT_EQ(s.styles[3].tag, "speaker-1");
  EXPECT_NEAR(s.styles[3].audio_s, db->take(2).audio_duration_s, 1e-9);
  // Mirrored copies add motion, not recordings.
  EXPECT_GT(s.styles[3].motion_s, 1.9 * db->take(2).audio_duration_s);
  const std::string text = FormatSummary(*db, s);
  EXPECT_NE(text.find("styles       4"), std::string::npos) << text;
  EXPECT_NE(text.find("calm"), std::string::npos) << text;
  const nlohmann::json doc = nlohmann::json::parse(SummaryToJson(*db, s));
  ASSERT_EQ(doc.at("styles").size(), 4u);
  EXPECT_EQ(doc.at("styles")[1].at("tag"), "calm");
  EXPECT_EQ(doc.at("styles")[1].at("recordings"), 2);
  EXPECT_EQ(doc.at("per_take")[0].at("styles"), nlohmann::json({"speaker-0", "calm"}));
}

}  // namespace
}  // namespace headmotion::database
