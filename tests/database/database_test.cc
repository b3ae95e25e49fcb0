// The motion database: assembly, validation on load, round trip, corruption, the real corpus.
#include "headmotion/database/database.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>

#include "database/sections.h"
#include "headmotion/core/atomic_file.h"
#include "headmotion/database/build.h"
#include "headmotion/database/summary.h"
#include "support/synthetic_database.h"
#include "support/test_support.h"

namespace headmotion::database {
namespace {

using testing::SyntheticTake;

Database SyntheticDatabase(bool mirror = true) {
  static const AnalyzedTake a = SyntheticTake("alpha", 12.0, 0);
  static const AnalyzedTake b = SyntheticTake("beta", 9.0, 1, 3.0, 3.6);
  BuildParams params;
  params.mirror = mirror;
  Result<Database> db = AssembleDatabase({&a, &b}, params, {"synthetic.json", "synthetic"});
  EXPECT_TRUE(db.ok()) << (db.ok() ? "" : db.error().ToString());
  return std::move(*db);
}

std::string ImageOf(const Database& db) {
  std::span<const std::byte> image = db.archive().image();
  return {reinterpret_cast<const char*>(image.data()), image.size()};
}

// Re-encodes a database's archive with one section replaced (checksums recomputed), to reach
// the structural checks behind the archive's own.
std::string Rewrite(const Database& db, const std::string& name,
                    const std::function<void(std::string&)>& edit,
                    uint32_t version = kFormatVersion) {
  archive::ArchiveWriter writer(kMagic, version);
  for (const archive::SectionInfo& s : db.archive().sections()) {
    Result<std::span<const std::byte>> bytes = db.archive().Bytes(s.name);
    std::string data;
    if (bytes) {
      data.assign(reinterpret_cast<const char*>(bytes->data()), bytes->size());
    } else {
      // Typed sections: take the raw bytes from the image.
      std::span<const std::byte> image = db.archive().image();
      data.assign(reinterpret_cast<const char*>(image.data()) + s.offset, s.byte_size);
    }
    if (s.name == name) edit(data);
    Status added = Status::Ok();
    switch (s.type) {
      case archive::ElementType::kText:
        added = writer.AddText(s.name, data);
        break;
      case archive::ElementType::kU8:
        added = writer.Add(s.name, std::span<const uint8_t>(
                                       reinterpret_cast<const uint8_t*>(data.data()), data.size()));
        break;
      case archive::ElementType::kF32: {
        std::vector<float> v(data.size() / 4);
        std::memcpy(v.data(), data.data(), v.size() * 4);
        added = writer.Add(s.name, std::span<const float>(v));
        break;
      }
      case archive::ElementType::kF64: {
        std::vector<double> v(data.size() / 8);
        std::memcpy(v.data(), data.data(), v.size() * 8);
        added = writer.Add(s.name, std::span<const double>(v));
        break;
      }
      case archive::ElementType::kI64: {
        std::vector<int64_t> v(data.size() / 8);
        std::memcpy(v.data(), data.data(), v.size() * 8);
        added = writer.Add(s.name, std::span<const int64_t>(v));
        break;
      }
      default:
        ADD_FAILURE() << "unexpected section type in " << s.name;
    }
    EXPECT_TRUE(added.ok()) << s.name;
  }
  return writer.Encode();
}

Result<Database> Load(const std::string& image) {
  Result<archive::Archive> a = archive::Archive::FromBytes(image, ArchiveFormatOf(), "test.hmdb");
  if (!a) return a.error();
  return Database::FromArchive(std::move(*a));
}

template <typename T>
void SetValue(std::string& data, size_t index, T value) {
  ASSERT_LE((index + 1) * sizeof(T), data.size());
  std::memcpy(data.data() + index * sizeof(T), &value, sizeof(T));
}

TEST(Database, AssemblesTakesMirrorsAndRanges) {
  const Database db = SyntheticDatabase();
  ASSERT_EQ(db.take_count(), 4u);
  EXPECT_EQ(db.take(0).id, "alpha");
  EXPECT_EQ(db.take(1).id, "alpha~mirror");
  EXPECT_TRUE(db.take(1).mirrored);
  EXPECT_EQ(db.take(1).source_id, "alpha");
  EXPECT_EQ(db.take(2).id, "beta");
  EXPECT_EQ(db.FindTake("beta~mirror"), 3);
  EXPECT_EQ(db.FindTake("gamma"), -1);
  EXPECT_GT(db.segment_count(), 20u);
  EXPECT_GT(db.phrase_count(), 6u);
  EXPECT_EQ(db.frame_rate_hz(), 120.0);
  // A mirrored take has the same segments and contours, the motion reflected.
  const TakeInfo& a = db.take(0);
  const TakeInfo& m = db.take(1);
  ASSERT_EQ(a.segment_count, m.segment_count);
  for (int64_t s = 0; s < a.segment_count; ++s) {
    const SegmentRecord x = db.segment(static_cast<size_t>(a.first_segment + s));
    const SegmentRecord y = db.segment(static_cast<size_t>(m.first_segment + s));
    EXPECT_EQ(x.begin, y.begin);
    EXPECT_EQ(x.end, y.end);
    EXPECT_EQ(y.take, 1);
    std::span<const float> cx = db.contour(static_cast<size_t>(a.first_segment + s));
    std::span<const float> cy = db.contour(static_cast<size_t>(m.first_segment + s));
    EXPECT_TRUE(std::equal(cx.begin(), cx.end(), cy.begin()));
  }
  for (int64_t i = 0; i < a.frame_count; i += 37) {
    const motion::YawPitchRoll p = motion::ToYawPitchRoll(db.pose(0, i).rotation.cast<double>());
    const motion::YawPitchRoll q = motion::ToYawPitchRoll(db.pose(1, i).rotation.cast<double>());
    EXPECT_NEAR(q.yaw, -p.yaw, 1e-5);
    EXPECT_NEAR(q.pitch, p.pitch, 1e-5);
    EXPECT_NEAR(q.roll, -p.roll, 1e-5);
    EXPECT_NEAR(db.pose(1, i).translation.x(), -db.pose(0, i).translation.x(), 1e-7);
  }
  EXPECT_NEAR(db.take(1).neutral.rotation.y(), -db.take(0).neutral.rotation.y(), 1e-6);
}

TEST(Database, SegmentsOverAMotionGapAreUnusable) {
  const Database db = SyntheticDatabase(/*mirror=*/false);
  const TakeInfo& beta = db.take(1);
  EXPECT_LT(beta.motion_frames, beta.frame_count);
  int unusable = 0;
  for (int64_t s = beta.first_segment; s < beta.first_segment + beta.segment_count; ++s) {
    const SegmentRecord seg = db.segment(static_cast<size_t>(s));
    bool gap = false;
    for (int64_t i = seg.begin; i < seg.end; ++i) gap = gap || !db.has_motion(1, i);
    EXPECT_EQ(seg.usable(), !gap) << "segment " << s;
    unusable += seg.usable() ? 0 : 1;
  }
  EXPECT_GE(unusable, 1);
}

TEST(Database, BoundariesArePosesAndVelocitiesAtTheSegmentEnds) {
  const Database db = SyntheticDatabase(false);
  const double step = db.build().params.pitch.time_step_s;
  const int w = db.build().params.velocity_frames;
  for (size_t s = 0; s < db.segment_count(); s += 5) {
    const SegmentRecord seg = db.segment(s);
    if (!seg.usable() || seg.length() <= w) continue;
    const size_t t = static_cast<size_t>(seg.take);
    const Boundary start = db.start_boundary(s);
    const Boundary end = db.end_boundary(s);
    EXPECT_TRUE(start.pose.rotation.isApprox(db.pose(t, seg.begin).rotation, 1e-6f));
    EXPECT_TRUE(end.pose.rotation.isApprox(db.pose(t, seg.end - 1).rotation, 1e-6f));
    // The synthetic yaw is 0.3 sin(0.9 t + v): its rate about +Y is close to the derivative.
    const double t0 = db.time_s(t, seg.begin) + 0.5 * w * step;
    const double yaw_rate = 0.3 * 0.9 * std::cos(0.9 * t0 + static_cast<double>(t));
    EXPECT_NEAR(start.angular_velocity.y(), yaw_rate, 0.08) << "segment " << s;
    const Eigen::Vector3f dt =
        db.pose(t, seg.begin + w).translation - db.pose(t, seg.begin).translation;
    EXPECT_TRUE(start.linear_velocity.isApprox(dt / static_cast<float>(w * step), 1e-3f));
  }
}

TEST(Database, FeaturesAreNormalisedAcrossTheDatabase) {
  const Database db = SyntheticDatabase();
  for (size_t k = 0; k < prosody::kPhraseFeatureCount; ++k) {
    double sum = 0.0;
    for (size_t p = 0; p < db.phrase_count(); ++p) sum += db.normalized_phrase_features(p)[k];
    EXPECT_NEAR(sum / static_cast<double>(db.phrase_count()), 0.0, 1e-9) << "feature " << k;
  }
  EXPECT_GE(db.contour_length(), 20);
  EXPECT_LE(db.contour_length(), 60);
}

TEST(Database, SaveAndOpenGiveIdenticalContents) {
  const Database db = SyntheticDatabase();
  const std::string path = (headmotion::testing::TempDir() / "round.hmdb").string();
  ASSERT_TRUE(db.Save(path).ok());
  for (bool map : {true, false}) {
    Result<Database> back = Database::Open(path, {.memory_map = map});
    ASSERT_TRUE(back.ok()) << back.error().ToString();
    EXPECT_EQ(ImageOf(*back), ImageOf(db));
    EXPECT_EQ(back->takes(), db.takes());
    ASSERT_EQ(back->segment_count(), db.segment_count());
    for (size_t s = 0; s < db.segment_count(); ++s) {
      const SegmentRecord x = db.segment(s), y = back->segment(s);
      EXPECT_EQ(std::tie(x.take, x.phrase, x.begin, x.voiced_end, x.end, x.flags),
                std::tie(y.take, y.phrase, y.begin, y.voiced_end, y.end, y.flags));
      EXPECT_TRUE(std::ranges::equal(db.contour(s), back->contour(s)));
      EXPECT_EQ(db.start_boundary(s).angular_velocity, back->start_boundary(s).angular_velocity);
    }
    for (size_t p = 0; p < db.phrase_count(); ++p) {
      EXPECT_EQ(db.phrase_features(p).values, back->phrase_features(p).values);
    }
    EXPECT_EQ(back->build().normalizer.mean, db.build().normalizer.mean);
    EXPECT_EQ(back->build().params.segmentation.min_pause_s,
              db.build().params.segmentation.min_pause_s);
    EXPECT_EQ(back->build().manifest, "synthetic.json");
    for (size_t t = 0; t < db.take_count(); ++t) {
      for (int64_t i = 0; i < db.take(t).frame_count; i += 11) {
        EXPECT_EQ(db.pose(t, i).rotation.coeffs(), back->pose(t, i).rotation.coeffs());
        EXPECT_EQ(db.f0_hz(t, i), back->f0_hz(t, i));
      }
    }
  }
}

TEST(Database, AnyCorruptedByteIsDetected) {
  const std::string image = ImageOf(SyntheticDatabase(false));
  // Every byte of the header and section table, then a spread over the sections.
  std::vector<size_t> positions;
  for (size_t i = 0; i < std::min<size_t>(image.size(), 2048); ++i) positions.push_back(i);
  for (size_t i = 2048; i < image.size(); i += 97) positions.push_back(i);
  for (size_t i : positions) {
    std::string bad = image;
    bad[i] = static_cast<char>(bad[i] ^ 0x10);
    EXPECT_FALSE(Load(bad).ok()) << "flipped byte " << i;
  }
}

TEST(Database, TruncatedAndNewerFilesAreRefused) {
  const Database db = SyntheticDatabase(false);
  const std::string image = ImageOf(db);
  for (size_t n : {size_t{0}, size_t{7}, size_t{64}, image.size() / 2, image.size() - 1}) {
    Result<Database> r = Load(image.substr(0, n));
    EXPECT_FALSE(r.ok()) << n;
  }
  Result<Database> newer = Load(Rewrite(
      db, "", [](std::string&) {}, kFormatVersion + 1));
  ASSERT_FALSE(newer.ok());
  EXPECT_NE(newer.error().ToString().find("version"), std::string::npos)
      << newer.error().ToString();
  Result<Database> same = Load(Rewrite(db, "", [](std::string&) {}));
  EXPECT_TRUE(same.ok()) << same.error().ToString();
}

TEST(Database, VersionOneFilesAreReadAsBuiltWithoutTheSpeakerRange) {
  const Database db = SyntheticDatabase(false);
  ASSERT_TRUE(db.build().params.pitch.speaker_range);
  auto drop_field = [](std::string& text) {
    const std::string field = "\"speaker_range\": true,";
    const size_t at = text.find(field);
    ASSERT_NE(at, std::string::npos) << text;
    text.erase(at, field.size());
  };
  // Format 1 did not record the field: its databases were built with Praat's single pass.
  Result<Database> v1 = Load(Rewrite(db, kBuildSection, drop_field, 1));
  ASSERT_TRUE(v1.ok()) << v1.error().ToString();
  EXPECT_FALSE(v1->build().params.pitch.speaker_range);
  EXPECT_EQ(v1->build().params.pitch.floor_hz, db.build().params.pitch.floor_hz);
  // Format 2 must have it.
  Result<Database> v2 = Load(Rewrite(db, kBuildSection, drop_field));
  ASSERT_FALSE(v2.ok());
  EXPECT_NE(v2.error().ToString().find("build.pitch.speaker_range"), std::string::npos)
      << v2.error().ToString();
}

// Style tags: stored per take, shared by the mirrored copy, read back; a version-2 file has
// none (its takes keep their speaker as their one style), a version-3 file must have them.
TEST(Database, StoresStyleTagsAndReadsVersionTwoFilesWithoutThem) {
  AnalyzedTake calm = testing::SyntheticTake("calm-take", 8.0, 0);
  calm.info.styles = {"calm", "zeggs:Relaxed"};
  const AnalyzedTake plain = testing::SyntheticTake("plain-take", 6.0, 1);
  Result<Database> db = AssembleDatabase({&calm, &plain}, BuildParams{}, {"s.json", ""});
  ASSERT_TRUE(db.ok()) << db.error().ToString();
  Result<Database> back = Load(ImageOf(*db));
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  EXPECT_EQ(back->archive().format_version(), kFormatVersion);
  EXPECT_EQ(back->take(0).styles, (std::vector<std::string>{"calm", "zeggs:Relaxed"}));
  EXPECT_EQ(back->take(1).styles, back->take(0).styles);  // The mirrored copy.
  EXPECT_TRUE(back->take(2).styles.empty());
  EXPECT_EQ(StylesOf(back->take(0)),
            (std::vector<std::string>{"speaker-0", "calm", "zeggs:Relaxed"}));
  EXPECT_TRUE(HasStyle(back->take(1), "calm"));
  EXPECT_TRUE(HasStyle(back->take(2), "speaker-1"));
  EXPECT_FALSE(HasStyle(back->take(2), "calm"));
  EXPECT_EQ(DatabaseStyles(*back),
            (std::vector<std::string>{"calm", "speaker-0", "speaker-1", "zeggs:Relaxed"}));

  auto drop_styles = [](std::string& text) {
    size_t at = 0;
    while ((at = text.find("\"styles\"")) != std::string::npos) {
      const size_t end = text.find(']', at);
      const size_t comma = text.rfind(',', at);  // JSON objects are written sorted: it is last.
      ASSERT_NE(end, std::string::npos);
      ASSERT_NE(comma, std::string::npos);
      text.erase(comma, end + 1 - comma);
    }
  };
  Result<Database> v2 = Load(Rewrite(*db, kTakesSection, drop_styles, 2));
  ASSERT_TRUE(v2.ok()) << v2.error().ToString();
  EXPECT_TRUE(v2->take(0).styles.empty());
  EXPECT_EQ(DatabaseStyles(*v2), (std::vector<std::string>{"speaker-0", "speaker-1"}));
  Result<Database> v3 = Load(Rewrite(*db, kTakesSection, drop_styles));
  ASSERT_FALSE(v3.ok());
  EXPECT_NE(v3.error().ToString().find("takes[0].styles"), std::string::npos)
      << v3.error().ToString();
  auto bad_tag = [](std::string& text) {
    const size_t at = text.find("\"calm\"");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, 6, "7");
  };
  Result<Database> bad = Load(Rewrite(*db, kTakesSection, bad_tag));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().ToString().find("takes[0].styles"), std::string::npos)
      << bad.error().ToString();
}

// Gesture labels: stored from format 4 on; a version-3 file has none.
TEST(Database, ReadsVersionThreeFilesWithoutGestureLabels) {
  const Database db = SyntheticDatabase(false);
  EXPECT_TRUE(db.has_gestures());
  Result<Database> v3 = Load(Rewrite(
      db, "", [](std::string&) {}, 3));
  ASSERT_TRUE(v3.ok()) << v3.error().ToString();
  EXPECT_FALSE(v3->has_gestures());
  for (size_t s = 0; s < v3->segment_count(); ++s) {
    EXPECT_EQ(v3->gesture(s).kind, GestureKind::kNone);
  }
}

TEST(Database, StructuralDefectsAreReportedWithTheirLocation) {
  const Database db = SyntheticDatabase(false);
  struct Case {
    const char* section;
    std::function<void(std::string&)> edit;
    const char* expected;
  };
  const std::vector<Case> cases = {
      {kSegmentRange, [](std::string& d) { SetValue<int64_t>(d, 4, 1 << 30); }, "segment 0"},
      {kSegmentRange, [](std::string& d) { SetValue<int64_t>(d, 0, 1); }, "segment 0"},
      {kSegmentRange, [](std::string& d) { SetValue<int64_t>(d, 3, 0); }, "segment 0"},
      {kSegmentFlags, [](std::string& d) { d[0] = 9; }, "segment 0"},
      {kSegmentContour, [](std::string& d) { SetValue<float>(d, 3, NAN); }, "segment 0"},
      {kSegmentBoundary, [](std::string& d) { SetValue<float>(d, 0, 2.0F); }, "segment 0"},
      {kSegmentGesture, [](std::string& d) { d[0] = 4; }, "segment 0: gesture label"},
      {kSegmentGestureShape, [](std::string& d) { SetValue<float>(d, 0, -1.0F); },
       "segment 0: gesture label"},
      {kSegmentGestureShape, [](std::string& d) { SetValue<float>(d, 1, NAN); },
       "segment 0: gesture label"},
      {kSegmentGestureShape, [](std::string& d) { d.resize(d.size() - 4); }, "segment_gesture"},
      {kSegmentContour, [](std::string& d) { d.resize(d.size() - 4); }, "segment_range"},
      {kPhraseTake, [](std::string& d) { SetValue<int64_t>(d, 0, 1); }, "phrase 0"},
      {kPhraseRange, [](std::string& d) { SetValue<int64_t>(d, 3, 5); }, "phrase 0"},
      {kPhraseFeatures, [](std::string& d) { SetValue<double>(d, 2, INFINITY); }, "phrase 0"},
      {kFrameRotation, [](std::string& d) { SetValue<float>(d, 400, 3.0F); }, "take 0"},
      {kFrameValid, [](std::string& d) { d[5] = 7; }, "take 0"},
      {kFrameF0, [](std::string& d) { SetValue<float>(d, 10, -1.0F); }, "take 0"},
      {kFrameF0, [](std::string& d) { d.resize(d.size() - 4); }, "frame_rotation"},
      {kTakeRanges, [](std::string& d) { SetValue<int64_t>(d, 1, 5); }, "take 0"},
      {kTakeRanges, [](std::string& d) { SetValue<int64_t>(d, 6, 1); }, "take 0"},
      {kTakeNeutral, [](std::string& d) { SetValue<float>(d, 0, NAN); }, "take 0"},
      {kNormalizer, [](std::string& d) { SetValue<double>(d, 8, 0.0); }, "normalizer"},
      {kTakesSection, [](std::string& d) { d = "[{\"id\": 3}]"; }, "takes[0].id"},
      {kTakesSection, [](std::string& d) { d = "{"; }, "takes"},
      {kTakesSection,
       [](std::string& d) {
         const size_t at = d.find("\"beta\"");
         d.replace(at, 6, "\"alpha\"");
       },
       "duplicate take id"},
      {kBuildSection,
       [](std::string& d) {
         const size_t at = d.find("\"contour_length\"");
         d.replace(at, 16, "\"contour_lengthX\"");
       },
       "build.contour_length"},
      {kBuildSection,
       [](std::string& d) {
         const size_t at = d.find("\"min_pause_s\"");
         d.replace(at, 14, "\"min_pause_s\": -4, \"x\":");
       },
       "build"},
  };
  for (const Case& c : cases) {
    Result<Database> r = Load(Rewrite(db, c.section, c.edit));
    ASSERT_FALSE(r.ok()) << c.section << " / " << c.expected;
    EXPECT_NE(r.error().ToString().find(c.expected), std::string::npos)
        << c.section << ": " << r.error().ToString();
    EXPECT_NE(r.error().ToString().find("test.hmdb"), std::string::npos);
  }
}

TEST(Database, EveryStoredBuildParameterIsRangeCheckedOnLoad) {
  const Database db = SyntheticDatabase(false);
  struct Case {
    std::vector<std::string> field;  // Path in the build section's JSON.
    nlohmann::json value;            // Well-formed, with a valid checksum, but out of range.
  };
  const std::vector<Case> cases = {
      {{"pitch", "interpolation_depth"}, 0},
      {{"pitch", "time_step_s"}, 2.0},
      {{"pitch", "floor_hz"}, -75.0},
      {{"pitch", "ceiling_hz"}, 50.0},
      {{"pitch", "max_candidates"}, 1},
      {{"pitch", "voicing_threshold"}, 1.5},
      {{"pitch", "octave_jump_cost"}, -0.1},
      {{"pitch", "periods_per_window"}, 0.5},
      {{"segmentation", "min_range_frames"}, 0},
      {{"segmentation", "max_tail_s"}, 0.1},
      {{"segmentation", "range_median_octaves"}, 0.0},
      {{"segmentation", "outlier_window_s"}, 5.0},
      {{"velocity_frames"}, 0},
      {{"max_motion_gap_s"}, -1.0},
  };
  for (const Case& c : cases) {
    std::string name = "build";
    for (const std::string& part : c.field) name += "." + part;
    auto edit = [&](std::string& text) {
      nlohmann::json doc = nlohmann::json::parse(text);
      nlohmann::json* at = &doc;
      for (const std::string& part : c.field) {
        ASSERT_TRUE(at->contains(part)) << name;
        at = &(*at)[part];
      }
      *at = c.value;
      text = doc.dump(2);
    };
    Result<Database> r = Load(Rewrite(db, kBuildSection, edit));
    ASSERT_FALSE(r.ok()) << name;
    EXPECT_EQ(r.error().code, ErrorCode::kCorrupt) << name;
    EXPECT_EQ(r.error().file, "test.hmdb") << name;
    EXPECT_EQ(r.error().location, name) << r.error().ToString();
  }
}

TEST(Database, AssemblyRefusesDuplicatesAndEmptyInput) {
  const AnalyzedTake a = SyntheticTake("alpha", 5.0, 0);
  EXPECT_FALSE(AssembleDatabase({}, {}, {}).ok());
  EXPECT_FALSE(AssembleDatabase({&a, &a}, {}, {}).ok());
  BuildParams bad;
  bad.velocity_frames = 0;
  EXPECT_FALSE(AssembleDatabase({&a}, bad, {}).ok());
}

TEST(Database, SummaryCountsAndDistributions) {
  const Database db = SyntheticDatabase();
  const DatabaseSummary s = Summarize(db);
  EXPECT_EQ(s.takes, 4u);
  EXPECT_EQ(s.recordings, 2u);
  EXPECT_EQ(s.segments, db.segment_count());
  EXPECT_NEAR(s.audio_s, 21.0, 1e-9);
  EXPECT_NEAR(s.angle_deg[0].max, -s.angle_deg[0].min, 1e-3);  // Mirroring makes yaw symmetric.
  EXPECT_GT(s.angle_deg[0].max, 15.0);
  EXPECT_LT(s.angle_deg[0].max, 17.3);  // 0.3 rad = 17.2 deg.
  const Distribution d = Describe({4.0, 1.0, 3.0, 2.0, 5.0});
  EXPECT_EQ(d.median, 3.0);
  EXPECT_NEAR(d.p10, 1.4, 1e-12);
  EXPECT_NEAR(d.std, std::sqrt(2.0), 1e-12);
  const std::string text = FormatSummary(db, s);
  EXPECT_NE(text.find("alpha~mirror"), std::string::npos);
  EXPECT_NE(text.find("motion range"), std::string::npos);
}

TEST(Database, DefaultDatabaseFromTheEnvironment) {
  const std::string path = (headmotion::testing::TempDir() / "env.hmdb").string();
  ASSERT_TRUE(SyntheticDatabase(false).Save(path).ok());
  ::setenv("HEADMOTION_DB", path.c_str(), 1);
  Result<std::string> found = FindDefaultDatabase();
  ::setenv("HEADMOTION_DB", (path + ".missing").c_str(), 1);
  Result<std::string> missing = FindDefaultDatabase();
  ::unsetenv("HEADMOTION_DB");
  ASSERT_TRUE(found.ok());
  EXPECT_EQ(*found, path);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().ToString().find("HEADMOTION_DB"), std::string::npos);
}

TEST(Database, DefaultDatabaseBesideALibrary) {
  const std::filesystem::path root = headmotion::testing::TempDir();
  const std::filesystem::path lib = root / "lib" / "libheadmotion_c.so.1";
  const std::filesystem::path module = root / "site" / "headmotion" / "_headmotion.so";
  std::filesystem::create_directories(lib.parent_path());
  std::filesystem::create_directories(root / "share" / "headmotion");
  std::filesystem::create_directories(module.parent_path());
  ::unsetenv("HEADMOTION_DB");
  Result<std::string> none = FindDefaultDatabase({lib.string(), module.string()});
  ASSERT_FALSE(none.ok());
  // Every place is listed, the library's before the executable's.
  const std::string message = none.error().ToString();
  const size_t beside_lib = message.find((root / "lib" / "default.hmdb").string());
  const size_t share = message.find((root / "share" / "headmotion" / "default.hmdb").string());
  const size_t beside_module = message.find((module.parent_path() / "default.hmdb").string());
  EXPECT_NE(beside_lib, std::string::npos) << message;
  EXPECT_LT(beside_lib, share);
  EXPECT_LT(share, beside_module);

  ASSERT_TRUE(
      SyntheticDatabase(false).Save((root / "share/headmotion/default.hmdb").string()).ok());
  Result<std::string> shared = FindDefaultDatabase({lib.string(), module.string()});
  ASSERT_TRUE(shared.ok()) << shared.error().ToString();
  EXPECT_EQ(*shared, (root / "share" / "headmotion" / "default.hmdb").string());
  ASSERT_TRUE(SyntheticDatabase(false).Save((module.parent_path() / "default.hmdb").string()).ok());
  Result<std::string> beside = FindDefaultDatabase({module.string(), lib.string()});
  ASSERT_TRUE(beside.ok());
  EXPECT_EQ(*beside, (module.parent_path() / "default.hmdb").string());
}

// --- The shared corpus ------------------------------------------------------------------

class CorpusDatabase : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!headmotion::testing::HaveShared()) return;
    Result<corpus::Manifest> m =
        corpus::ReadManifest(headmotion::testing::SharedPath("corpus/manifest.json"));
    ASSERT_TRUE(m.ok()) << m.error().ToString();
    manifest_ = new corpus::Manifest(std::move(*m));
    // Two speakers, one with a duplicate twin, keep the test quick.
    BuildOptions options;
    for (const corpus::Take& t : manifest_->takes) {
      if (t.id != "styletalk-feifeili-clip1" && t.id != "beat2-scott-0-1-1" &&
          t.duplicate_of.empty()) {
        options.exclude.push_back(t.id);
      }
    }
    options.progress = [](const BuildProgress& p) { progress_calls_.push_back(p.done); };
    Result<BuildResult> built = BuildDatabase(*manifest_, {}, options);
    ASSERT_TRUE(built.ok()) << built.error().ToString();
    built_ = new BuildResult(std::move(*built));
  }
  static void TearDownTestSuite() {
    delete built_;
    delete manifest_;
  }
  void SetUp() override {
    if (!headmotion::testing::HaveShared()) GTEST_SKIP() << "shared corpus not available";
  }
  static inline corpus::Manifest* manifest_ = nullptr;
  static inline BuildResult* built_ = nullptr;
  static inline std::vector<size_t> progress_calls_;
};

TEST_F(CorpusDatabase, BuildsRealTakesWithMirrorsAndSkipsDuplicates) {
  const Database& db = built_->database;
  ASSERT_EQ(db.take_count(), 4u);
  EXPECT_EQ(db.take(0).id, "beat2-scott-0-1-1");
  EXPECT_EQ(db.take(3).id, "styletalk-feifeili-clip1~mirror");
  EXPECT_EQ(progress_calls_, (std::vector<size_t>{1, 2}));
  bool noted = false;
  for (const std::string& n : built_->notes) {
    noted = noted || n.find("beat-scott-0-1-1-bvh: skipped, a duplicate of beat2-scott-0-1-1") !=
                         std::string::npos;
  }
  EXPECT_TRUE(noted);
  // Segments of the measured corpus: about 0.4 - 0.9 s on average per take.
  for (size_t t = 0; t < db.take_count(); ++t) {
    const TakeInfo& take = db.take(t);
    EXPECT_GT(take.segment_count, 10) << take.id;
    double frames = 0;
    for (int64_t s = take.first_segment; s < take.first_segment + take.segment_count; ++s) {
      frames += static_cast<double>(db.segment(static_cast<size_t>(s)).length());
    }
    const double mean_s = frames / static_cast<double>(take.segment_count) / 120.0;
    EXPECT_GT(mean_s, 0.3) << take.id;
    EXPECT_LT(mean_s, 1.0) << take.id;
    EXPECT_GT(static_cast<double>(take.motion_frames) / static_cast<double>(take.frame_count),
              0.95);
  }
}

TEST_F(CorpusDatabase, MotionIsTheImportedTrackOnThePitchTimeline) {
  const Database& db = built_->database;
  const corpus::Take* take = manifest_->Find("styletalk-feifeili-clip1");
  Result<motion::HeadTrack> track = corpus::ImportTakeMotion(*manifest_, *take);
  ASSERT_TRUE(track.ok());
  const size_t t = static_cast<size_t>(db.FindTake(take->id));
  int checked = 0;
  for (int64_t i = 0; i < db.take(t).frame_count; i += 53) {
    if (!db.has_motion(t, i)) continue;
    const double src = (db.time_s(t, i) - track->start_time_s) * track->fps;
    const auto i0 = static_cast<size_t>(std::floor(src));
    if (i0 + 1 >= track->rotations.size()) continue;
    const Eigen::Quaterniond q =
        track->rotations[i0].slerp(src - std::floor(src), track->rotations[i0 + 1]);
    EXPECT_LT(q.angularDistance(db.pose(t, i).rotation.cast<double>()), 1e-5) << "frame " << i;
    ++checked;
  }
  EXPECT_GT(checked, 10);
}

TEST_F(CorpusDatabase, SavedFileRoundTripsAndIsDeterministic) {
  const std::string path = (headmotion::testing::TempDir() / "corpus.hmdb").string();
  ASSERT_TRUE(built_->database.Save(path).ok());
  Result<Database> back = Database::Open(path);
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  EXPECT_EQ(ImageOf(*back), ImageOf(built_->database));
  EXPECT_TRUE(back->archive().is_mapped());
  // One thread gives the same bytes as several.
  BuildOptions options;
  options.jobs = 1;
  for (const corpus::Take& t : manifest_->takes) {
    if (t.id != "styletalk-feifeili-clip1" && t.id != "beat2-scott-0-1-1" &&
        t.duplicate_of.empty()) {
      options.exclude.push_back(t.id);
    }
  }
  Result<BuildResult> again = BuildDatabase(*manifest_, {}, options);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(ImageOf(again->database), ImageOf(built_->database));
}

TEST_F(CorpusDatabase, LeavingOutATakeLeavesOutItsDuplicate) {
  BuildOptions options;
  options.exclude = {"beat2-scott-0-1-1"};
  for (const corpus::Take& t : manifest_->takes) {
    if (t.id != "styletalk-feifeili-clip1" && t.id != "beat2-scott-0-1-1" &&
        t.duplicate_of.empty()) {
      options.exclude.push_back(t.id);
    }
  }
  Result<BuildResult> built = BuildDatabase(*manifest_, {}, options);
  ASSERT_TRUE(built.ok()) << built.error().ToString();
  for (const TakeInfo& t : built->database.takes()) {
    EXPECT_EQ(t.source_id, "styletalk-feifeili-clip1");
  }
  options.exclude.push_back("no-such-take");
  EXPECT_FALSE(BuildDatabase(*manifest_, {}, options).ok());
}

}  // namespace
}  // namespace headmotion::database
