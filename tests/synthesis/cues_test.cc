// Cues (synthesis/cues.h): the reader (every field, both formats, one case per bad input),
// the checks against the audio, the path's cue costs, and what each kind does to the motion
// of the batch and the streaming synthesiser on real speech and the default database.
#include "headmotion/synthesis/cues.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "headmotion/audio/decode.h"
#include "headmotion/synthesis/stream.h"
#include "headmotion/synthesis/synthesize.h"
#include "support/test_support.h"
#include "synthesis/default_database.h"
#include "synthesis/rotation.h"

namespace headmotion::synthesis {
namespace {

using database::GestureKind;

CueList Parsed(const std::string& text) {
  Result<CueList> r = ParseCues(text, "cues.txt");
  EXPECT_TRUE(r.ok()) << r.error().ToString();
  return r.ok() ? *r : CueList{};
}

TEST(ParseCues, JsonArrayOrObjectWithDefaultsSortedByTime) {
  const CueList a = Parsed(R"([
    {"time_s": 2.5, "kind": "shake", "strength": 0.5, "duration_s": 1.2},
    {"time_s": 1.0, "kind": "nod"},
    {"time_s": 4, "kind": "look_at", "yaw_deg": -20, "pitch_deg": 5, "duration_s": 0.8},
    {"time_s": 6, "kind": "still", "duration_s": 2, "strength": 0.7},
    {"time_s": 9, "kind": "tilt"}])");
  ASSERT_EQ(a.cues.size(), 5u);
  EXPECT_EQ(a.source, "cues.txt");
  EXPECT_EQ(a.cues[0].kind, CueKind::kNod);
  EXPECT_EQ(a.cues[0].strength, 1.0);
  EXPECT_EQ(a.cues[0].duration_s, 0.0);
  EXPECT_EQ(a.cues[0].where, "/1");
  EXPECT_EQ(a.cues[1].kind, CueKind::kShake);
  EXPECT_EQ(a.cues[1].strength, 0.5);
  EXPECT_EQ(a.cues[1].duration_s, 1.2);
  EXPECT_EQ(a.cues[2].kind, CueKind::kLookAt);
  EXPECT_EQ(a.cues[2].yaw_deg, -20.0);
  EXPECT_EQ(a.cues[2].pitch_deg, 5.0);
  EXPECT_EQ(a.cues[3].kind, CueKind::kStill);
  EXPECT_EQ(a.cues[4].kind, CueKind::kTilt);
  const CueList b = Parsed(R"({"cues": [{"time_s": 3, "kind": "nod", "strength": 2}]})");
  ASSERT_EQ(b.cues.size(), 1u);
  EXPECT_EQ(b.cues[0].where, "/cues/0");
  EXPECT_EQ(b.cues[0].strength, 2.0);
  EXPECT_TRUE(Parsed("[]").cues.empty());
}

TEST(ParseCues, CsvWithTheSameColumnsEmptyCellsAndComments) {
  const CueList c = Parsed(
      "# cues for take 3\r\ntime_s, kind, strength, duration_s, yaw_deg, pitch_deg\r\n"
      "1.5,nod,,,,\r\n\r\n3,look_at,1,0.5,15,-5\r\n0.5,still,0.5,0.4,,\r\n");
  ASSERT_EQ(c.cues.size(), 3u);
  EXPECT_EQ(c.cues[0].kind, CueKind::kStill);
  EXPECT_EQ(c.cues[0].where, "line 6");
  EXPECT_EQ(c.cues[1].kind, CueKind::kNod);
  EXPECT_EQ(c.cues[1].strength, 1.0);
  EXPECT_EQ(c.cues[1].where, "line 3");
  EXPECT_EQ(c.cues[2].yaw_deg, 15.0);
  EXPECT_EQ(c.cues[2].pitch_deg, -5.0);
  // Only the required columns.
  EXPECT_EQ(Parsed("kind,time_s\nshake,2\n").cues.at(0).time_s, 2.0);
}

struct BadCase {
  const char* name;
  const char* text;
  const char* location;  // Expected in the message.
  const char* reason;
};

TEST(ParseCues, EveryBadInputIsOneLineNamingTheLineOrPointer) {
  const BadCase cases[] = {
      {"json missing time", R"([{"kind": "nod"}])", "cues.txt: /0: ", "missing field 'time_s'"},
      {"json missing kind", R"({"cues": [{"time_s": 1, "kind": "nod"}, {"time_s": 2}]})",
       "/cues/1: ", "missing field 'kind'"},
      {"json unknown kind", R"([{"time_s": 1, "kind": "wink"}])", "/0: ", "unknown kind 'wink'"},
      {"json unknown field", R"([{"time_s": 1, "kind": "nod", "speed": 2}])",
       "/0/speed: ", "unknown field"},
      {"json time not a number", R"([{"time_s": "1", "kind": "nod"}])",
       "/0/time_s: ", "finite number"},
      {"json kind not a string", R"([{"time_s": 1, "kind": 3}])", "/0/kind: ", "a string"},
      {"json cue not an object", R"([{"time_s": 1, "kind": "nod"}, 4])", "/1: ", "JSON object"},
      {"json strength out of range", R"([{"time_s": 1, "kind": "nod", "strength": 4}])",
       "/0: ", "strength 4 outside [0, 3]"},
      {"json still strength", R"([{"time_s": 1, "kind": "still", "strength": 2, "duration_s": 1}])",
       "/0: ", "outside [0, 1]"},
      {"json negative duration", R"([{"time_s": 1, "kind": "tilt", "duration_s": -1}])",
       "/0: ", "duration_s"},
      {"json still without duration", R"([{"time_s": 1, "kind": "still"}])",
       "/0: ", "needs a duration_s"},
      {"json look_at without yaw", R"([{"time_s": 1, "kind": "look_at", "pitch_deg": 3}])",
       "/0: ", "missing field 'yaw_deg'"},
      {"json look_at without pitch", R"([{"time_s": 1, "kind": "look_at", "yaw_deg": 3}])",
       "/0: ", "missing field 'pitch_deg'"},
      {"json yaw on a nod", R"([{"time_s": 1, "kind": "nod", "yaw_deg": 3}])",
       "/0: ", "belong to look_at"},
      {"json look_at too far",
       R"([{"time_s": 1, "kind": "look_at", "yaw_deg": 90, "pitch_deg": 0}])",
       "/0: ", "outside [-60, 60]"},
      {"json syntax", "[{\"time_s\": 1,\n \"kind\": }]", "line 2, column", "syntax error"},
      {"json repeated key", R"([{"time_s": 1, "time_s": 2, "kind": "nod"}])", "", "time_s"},
      {"json cues not an array", R"({"cues": 3})", "/cues: ", "not an array"},
      {"json other member", R"({"cues": [], "x": 1})", "/x: ", "unknown member"},
      {"json object without cues", R"({})", "cues.txt: ", "missing member \"cues\""},
      {"csv no kind column", "time_s,strength\n1,1\n", "line 1: ", "missing column 'kind'"},
      {"csv unknown column", "time_s,kind,speed\n", "line 1: ", "unknown column 'speed'"},
      {"csv repeated column", "time_s,kind,kind\n", "line 1: ", "given twice"},
      {"csv cell count", "time_s,kind\n1,nod\n2,nod,1\n", "line 3: ", "3 cells"},
      {"csv not a number", "time_s,kind\nsoon,nod\n", "line 2: ", "'soon' is not a finite number"},
      {"csv missing kind", "time_s,kind\n1,\n", "line 2: ", "missing field 'kind'"},
      {"csv missing time", "time_s,kind\n,nod\n", "line 2: ", "missing field 'time_s'"},
      {"csv unknown kind", "time_s,kind\n1,Nod\n", "line 2: ", "unknown kind 'Nod'"},
      {"empty", "", "line 1: ", "no header line"},
  };
  for (const BadCase& c : cases) {
    Result<CueList> r = ParseCues(c.text, "cues.txt");
    ASSERT_FALSE(r.ok()) << c.name;
    const std::string text = r.error().ToString();
    EXPECT_NE(text.find(c.location), std::string::npos) << c.name << ": " << text;
    EXPECT_NE(text.find(c.reason), std::string::npos) << c.name << ": " << text;
    EXPECT_EQ(text.find('\n'), std::string::npos) << c.name;
    EXPECT_EQ(text.rfind("cues.txt", 0), 0u) << c.name << ": " << text;
  }
}

TEST(ParseCues, EveryTruncationOfAGoodFileIsAnErrorOrFewerCues) {
  const std::string good = R"([{"time_s": 1, "kind": "nod"}, {"time_s": 3, "kind": "shake"}])";
  for (size_t n = 0; n < good.size(); ++n) {
    Result<CueList> r = ParseCues(good.substr(0, n), "cues.json");
    if (r.ok()) {
      EXPECT_LT(r->cues.size(), 2u) << n;
    }
  }
}

TEST(ParseCueLine, OneObjectPerLineNamedByItsLine) {
  Result<Cue> c = ParseCueLine(R"({"time_s": 2, "kind": "tilt", "strength": 1.5})", 4, "fifo");
  ASSERT_TRUE(c.ok()) << c.error().ToString();
  EXPECT_EQ(c->kind, CueKind::kTilt);
  EXPECT_EQ(c->where, "line 4");
  Result<Cue> bad = ParseCueLine(R"({"time_s": 2})", 7, "fifo");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().ToString(), "fifo: line 7: missing field 'kind'");
  Result<Cue> syntax = ParseCueLine("{\"time_s\": ", 9, "fifo");
  ASSERT_FALSE(syntax.ok());
  EXPECT_NE(syntax.error().ToString().find("fifo: line 9: "), std::string::npos);
}

TEST(CheckCues, TimesOutsideTheAudioAndOverlapsNameTheCues) {
  EXPECT_TRUE(
      CheckCues(Parsed(R"([{"time_s": 0, "kind": "nod"}, {"time_s": 10, "kind": "nod"}])"), 10.0)
          .ok());
  Status late = CheckCues(Parsed(R"([{"time_s": 12, "kind": "nod"}])"), 10.0);
  ASSERT_FALSE(late.ok());
  EXPECT_EQ(late.error().ToString(),
            "cues.txt: /0: time_s 12 s lies outside the audio (0 to 10 s)");
  EXPECT_FALSE(CheckCues(Parsed(R"([{"time_s": -0.5, "kind": "tilt"}])"), 10.0).ok());
  // A nod (0.6 s) at 2 and a shake (1 s) at 2.6 overlap; the error names both.
  Status overlap = CheckCues(Parsed("time_s,kind\n2,nod\n2.6,shake\n"), 10.0);
  ASSERT_FALSE(overlap.ok());
  const std::string text = overlap.error().ToString();
  EXPECT_NE(text.find("cues.txt: line 3: shake (2.1 to 3.1 s) overlaps the nod at line 2"),
            std::string::npos)
      << text;
  // A still spans from its time; a look_at turns under a gesture without conflict.
  EXPECT_FALSE(CheckCues(Parsed("time_s,kind,duration_s\n1,still,2\n2.5,nod,\n"), 10.0).ok());
  EXPECT_TRUE(CheckCues(Parsed("time_s,kind,duration_s,yaw_deg,pitch_deg\n1,nod,,,\n"
                               "1,look_at,1,10,0\n"),
                        10.0)
                  .ok());
  EXPECT_FALSE(CheckCues(Parsed("time_s,kind,duration_s,yaw_deg,pitch_deg\n1,look_at,1,10,0\n"
                                "1.5,look_at,1,0,0\n"),
                         10.0)
                   .ok());
  // A long nod that ends after a short one that follows it still bounds the next cue.
  EXPECT_FALSE(CheckCues(Parsed("time_s,kind,duration_s\n2,nod,4\n2.1,tilt,0.1\n"), 10.0).ok());
}

// Real speech on the default database, with and without cues.
class CueSynthesis : public ::testing::Test {
 protected:
  void SetUp() override {
    db_ = DefaultDatabaseOrNull();
    if (db_ == nullptr) GTEST_SKIP() << "default database not built";
    if (!testing::HaveShared()) GTEST_SKIP() << "../shared not found";
    Result<audio::Signal> s =
        audio::DecodeMono(testing::SharedPath("corpus/styletalk/Obama_clip2.wav"));
    ASSERT_TRUE(s.ok()) << s.error().ToString();
    speech_ = std::move(*s);
  }

  motion::HeadTrack Synth(const CueList* cues) const {
    SynthesisOptions options;
    options.cues = cues;
    Result<SynthesisResult> r = SynthesizeSignal(speech_, *db_, params_, options);
    EXPECT_TRUE(r.ok()) << r.error().ToString();
    return r.ok() ? r->motion : motion::HeadTrack{};
  }

  static std::vector<Eigen::Vector3d> Phi(const motion::HeadTrack& t) {
    std::vector<Eigen::Vector3d> out;
    for (const Eigen::Quaterniond& q : t.rotations) out.push_back(LogRotation(q));
    return out;
  }

  // The gesture of `kind` with its peak within +-0.15 s of `time_s` in the track.
  static database::Gesture Near(const motion::HeadTrack& t, GestureKind kind, double time_s) {
    const std::vector<Eigen::Vector3d> phi = Phi(t);
    const double fps = t.fps;
    const auto at = [&](double s) { return static_cast<int64_t>(std::llround(s * fps)); };
    return database::FindGesture(kind, phi, 1.0 / fps, at(time_s - 0.15), at(time_s + 0.15) + 1,
                                 Measure());
  }

  // The detector of scripts/measure-cues.sh: swings of at least 1 degree.
  static database::GestureParams Measure() {
    database::GestureParams p;
    p.nod_min_rad = p.shake_min_rad = p.tilt_min_rad = 1.0 * testing::kRadiansPerDegree;
    return p;
  }

  const database::Database* db_ = nullptr;
  audio::Signal speech_;
  SynthesisParams params_;
};

TEST_F(CueSynthesis, NodsShakesAndTiltsAppearAtTheirTimes) {
  const double duration = speech_.duration_s();
  ASSERT_GT(duration, 12.0);
  CueList cues;
  cues.source = "test";
  const CueKind kinds[] = {CueKind::kNod, CueKind::kShake, CueKind::kTilt};
  for (int i = 0; i < 9; ++i) {
    cues.cues.push_back(
        {.time_s = 3.0 + 1.3 * i, .kind = kinds[i % 3], .where = "/" + std::to_string(i)});
  }
  ASSERT_TRUE(CheckCues(cues, duration).ok());
  const motion::HeadTrack plain = Synth(nullptr);
  const motion::HeadTrack cued = Synth(&cues);
  ASSERT_EQ(plain.size(), cued.size());
  int found = 0, before = 0;
  for (const Cue& c : cues.cues) {
    const GestureKind g = GestureOf(c.kind);
    found += Near(cued, g, c.time_s).kind == g ? 1 : 0;
    before += Near(plain, g, c.time_s).kind == g ? 1 : 0;
  }
  EXPECT_EQ(found, 9) << "without cues: " << before;
  // Before the first cue's span (and its phrase) the motion is the same.
  const auto first = static_cast<size_t>(0.3 * cued.fps);
  EXPECT_LT(cued.rotations[first].angularDistance(plain.rotations[first]), 1e-9);
}

// A shake swings to both sides of its centre, so that what the cue blends in reads as one
// oscillation wherever the head is: on short utterances too, where the span reaches the
// pauses around the speech.
TEST_F(CueSynthesis, AShakeSwingsToBothSidesAndIsFoundOnShortUtterances) {
  Result<PreparedCues> shapes = PrepareCueShapes(*db_);
  ASSERT_TRUE(shapes.ok()) << shapes.error().ToString();
  const std::vector<double>& v = shapes->shapes[static_cast<size_t>(GestureKind::kShake)].values;
  ASSERT_FALSE(v.empty());
  EXPECT_GT(*std::max_element(v.begin(), v.end()), 0.5);
  EXPECT_LT(*std::min_element(v.begin(), v.end()), -0.5);
  for (const char* name : {"rl002", "rl022", "sb015"}) {
    Result<audio::Signal> s =
        audio::DecodeMono(testing::SharedPath(std::string("pitch/fda_ue/") + name + ".wav"));
    ASSERT_TRUE(s.ok()) << s.error().ToString();
    CueList cues;
    cues.source = name;
    cues.cues.push_back({.time_s = 1.0, .kind = CueKind::kShake, .where = "line 2"});
    SynthesisOptions options;
    options.cues = &cues;
    Result<SynthesisResult> r = SynthesizeSignal(*s, *db_, params_, options);
    ASSERT_TRUE(r.ok()) << r.error().ToString();
    EXPECT_EQ(Near(r->motion, GestureKind::kShake, 1.0).kind, GestureKind::kShake) << name;
  }
}

TEST_F(CueSynthesis, StillRestsAndLookAtTurnsTheMeanOrientation) {
  CueList cues = Parsed(
      "time_s,kind,strength,duration_s,yaw_deg,pitch_deg\n"
      "2,still,1,2,,\n"
      "6,look_at,1,0.5,25,-10\n");
  const motion::HeadTrack plain = Synth(nullptr);
  const motion::HeadTrack cued = Synth(&cues);
  const double fps = cued.fps;
  // At rest over the hold's middle (fades of 0.3 s at its ends).
  for (double t = 2.35; t < 3.65; t += 0.05) {
    const auto i = static_cast<size_t>(std::llround(t * fps));
    EXPECT_LT(cued.rotations[i].angularDistance(Eigen::Quaterniond::Identity()), 1e-6) << t;
    EXPECT_LT(cued.translations_m[i].norm(), 1e-9) << t;
  }
  // From 6.5 s on the mean yaw and pitch are the target's, the motion riding on top.
  double yaw = 0.0, pitch = 0.0, spread = 0.0;
  int n = 0;
  for (size_t i = static_cast<size_t>(6.6 * fps); i < cued.rotations.size(); ++i, ++n) {
    const motion::YawPitchRoll a = motion::ToYawPitchRoll(cued.rotations[i]);
    const motion::YawPitchRoll b = motion::ToYawPitchRoll(plain.rotations[i]);
    yaw += a.yaw - b.yaw;
    pitch += a.pitch - b.pitch;
    spread += std::abs(a.yaw - b.yaw - 25.0 * testing::kRadiansPerDegree);
  }
  ASSERT_GT(n, 100);
  EXPECT_NEAR(yaw / n * testing::kDegreesPerRadian, 25.0, 1.5);
  EXPECT_NEAR(pitch / n * testing::kDegreesPerRadian, -10.0, 1.5);
  EXPECT_LT(spread / n * testing::kDegreesPerRadian, 2.0);  // The motion is kept.
}

// On speech in no take: every input segment holding a nod cue pays the cue cost in the path
// unless its chosen recorded segment has the nod there, and the path chooses such segments at
// least as often as without cues.
TEST_F(CueSynthesis, ThePathPaysForCandidatesWithoutTheGesture) {
  if (!std::filesystem::exists(testing::kLibriVoxClip)) GTEST_SKIP() << "no LibriVox clip";
  Result<audio::Signal> clip = audio::DecodeMono(testing::kLibriVoxClip);
  ASSERT_TRUE(clip.ok());
  Result<SynthesisResult> plain = SynthesizeSignal(*clip, *db_, params_, {});
  ASSERT_TRUE(plain.ok());
  CueList cues;
  cues.source = "test";
  double last = -10.0;
  for (const SegmentChoice& s : plain->explanation.segments) {
    const double t = 0.5 * (s.begin_s + s.end_s);
    if (t - last < 0.7) continue;
    cues.cues.push_back({.time_s = t, .kind = CueKind::kNod, .where = "cue"});
    last = t;
  }
  ASSERT_GE(cues.cues.size(), 4u);
  SynthesisOptions options;
  options.cues = &cues;
  Result<SynthesisResult> cued = SynthesizeSignal(*clip, *db_, params_, options);
  ASSERT_TRUE(cued.ok());
  Result<PreparedCues> prepared = PrepareCues(*db_, cues);
  ASSERT_TRUE(prepared.ok());
  int fits_cued = 0, fits_plain = 0;
  for (size_t i = 0; i < cued->explanation.segments.size(); ++i) {
    const SegmentChoice& s = cued->explanation.segments[i];
    const double cost = CueNodeCost(*prepared, *db_, s.chosen.segment, s.begin_s, s.end_s);
    EXPECT_NEAR(s.extra_cost, cost, 1e-9) << s.begin_s;  // No repeats or noise here.
    fits_cued += cost == 0.0 ? 1 : 0;
    const SegmentChoice& p = plain->explanation.segments[i];
    fits_plain += CueNodeCost(*prepared, *db_, p.chosen.segment, p.begin_s, p.end_s) == 0.0 ? 1 : 0;
  }
  EXPECT_GE(fits_cued, fits_plain);
  ASSERT_EQ(cued->explanation.cues.size(), cues.cues.size());
  EXPECT_EQ(cued->explanation.cues[0].where, "cue");
}

TEST(CueNodeCost, ASegmentWithTheGestureWhereTheCueFallsPaysNothing) {
  const database::Database* db = DefaultDatabaseOrNull();
  if (db == nullptr) GTEST_SKIP() << "default database not built";
  int64_t nod = -1;
  for (size_t s = 0; s < db->segment_count() && nod < 0; ++s) {
    if (db->gesture(s).kind == GestureKind::kNod) nod = static_cast<int64_t>(s);
  }
  ASSERT_GE(nod, 0);
  const database::SegmentRecord rec = db->segment(static_cast<size_t>(nod));
  const double u = (static_cast<double>(db->gesture(static_cast<size_t>(nod)).peak) + 0.5) /
                   static_cast<double>(rec.length());
  // Laid on an input segment [10, 11) s, the peak lands at 10 + u.
  CueList cues;
  cues.cues.push_back({.time_s = 10.0 + u, .kind = CueKind::kNod, .strength = 2.0, .where = "/0"});
  Result<PreparedCues> p = PrepareCues(*db, cues);
  ASSERT_TRUE(p.ok()) << p.error().ToString();
  EXPECT_EQ(CueNodeCost(*p, *db, nod, 10.0, 11.0), 0.0);
  EXPECT_EQ(CueNodeCost(*p, *db, nod, 10.0 + 0.3, 11.3), 2.0 * p->params.weight);  // Too late.
  EXPECT_EQ(CueNodeCost(*p, *db, nod, 20.0, 21.0), 0.0);                           // No cue there.
  cues.cues[0].kind = CueKind::kShake;
  Result<PreparedCues> shake = PrepareCues(*db, cues);
  ASSERT_TRUE(shake.ok());
  EXPECT_EQ(CueNodeCost(*shake, *db, nod, 10.0, 11.0), 2.0 * p->params.weight);
  // The shapes come from the database's labelled segments.
  for (GestureKind k : {GestureKind::kNod, GestureKind::kShake, GestureKind::kTilt}) {
    const GestureShape& s = p->shapes[static_cast<size_t>(k)];
    EXPECT_GT(s.recorded, 0);
    EXPECT_GT(s.typical_rad, 0.0);
    EXPECT_FALSE(s.values.empty());
    EXPECT_EQ(db->gesture(static_cast<size_t>(s.source_segment)).kind, k);
  }
}

TEST_F(CueSynthesis, StreamedCuesTakeEffectWithinTheLookahead) {
  Result<StreamSynthesizer> live = StreamSynthesizer::Create(*db_, speech_.sample_rate, params_);
  ASSERT_TRUE(live.ok()) << live.error().ToString();
  std::vector<StreamPose> poses;
  const auto chunk = static_cast<size_t>(speech_.sample_rate * 0.05);
  std::vector<double> cue_times;
  double next_cue = 2.0;
  const std::vector<float>& x = speech_.samples;
  for (size_t i = 0; i < x.size(); i += chunk) {
    const size_t n = std::min(chunk, x.size() - i);
    ASSERT_TRUE(live->Push(std::span<const float>(x.data() + i, n)).ok());
    live->Pull(poses);
    const double heard = static_cast<double>(i + n) / speech_.sample_rate;
    if (heard >= next_cue && heard + 1.0 < speech_.duration_s()) {
      // A nod for the moment just heard.
      Cue nod{.time_s = heard, .kind = CueKind::kNod, .where = "line 1"};
      ASSERT_TRUE(live->PushCue(nod).ok());
      // One that overlaps it is refused; the stream goes on.
      Status twice =
          live->PushCue({.time_s = heard + 0.1, .kind = CueKind::kTilt, .where = "line 2"});
      EXPECT_FALSE(twice.ok());
      cue_times.push_back(heard);
      next_cue += 2.5;
    }
  }
  ASSERT_TRUE(live->Finish().ok());
  live->Pull(poses);
  ASSERT_GE(cue_times.size(), 3u);
  const motion::HeadTrack track = PosesToTrack(poses, params_.output.fps, true);
  const std::vector<Eigen::Vector3d> phi = Phi(track);
  const double fps = params_.output.fps;
  for (double t : cue_times) {
    // The nod's peak comes after its time by at most the lookahead, the pitch delay and half
    // a nod (a late cue is delayed, not lost).
    const double lag = live->latency_s() + 0.5 * CueParams{}.nod_s;
    const database::Gesture g =
        database::FindGesture(GestureKind::kNod, phi, 1.0 / fps, static_cast<int64_t>(t * fps),
                              static_cast<int64_t>((t + lag + 0.05) * fps), Measure());
    EXPECT_EQ(g.kind, GestureKind::kNod) << t;
  }
}

}  // namespace
}  // namespace headmotion::synthesis
