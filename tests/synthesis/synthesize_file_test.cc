// The file entries of synthesis: SynthesizeFile in memory and SynthesizeToFile, which decide
// themselves between a whole synthesis and parts, and place the motion on the neck.
#include <gtest/gtest.h>

#include <filesystem>

#include "headmotion/motion/export.h"
#include "headmotion/synthesis/synthesize.h"
#include "support/test_support.h"
#include "synthesis/default_database.h"

namespace headmotion::synthesis {
namespace {

const database::Database* DefaultDb() { return DefaultDatabaseOrNull(); }

#define REQUIRE_DEFAULT_DB_AND_CLIP()                                       \
  if (DefaultDb() == nullptr) GTEST_SKIP() << "default database not built"; \
  if (!std::filesystem::exists(headmotion::testing::kLibriVoxClip)) {       \
    GTEST_SKIP() << "pocketsphinx-testdata not installed";                  \
  }

// SynthesisOptions that make the 7.1 s LibriVox clip a "long" file, cut in parts of ~3 s.
SynthesisOptions InParts() {
  SynthesisOptions options;
  options.file.whole_below_s = 3.0;
  options.parts.part_s = 3.0;
  options.parts.search_s = 1.0;
  return options;
}

// Keeps the parts, joined.
class Gather : public TrackSink {
 public:
  Status Begin(int64_t, double fps) override {
    track.fps = fps;
    return Status::Ok();
  }
  Status Append(const motion::HeadTrack& part) override {
    track.rotations.insert(track.rotations.end(), part.rotations.begin(), part.rotations.end());
    track.translations_m.insert(track.translations_m.end(), part.translations_m.begin(),
                                part.translations_m.end());
    return Status::Ok();
  }
  motion::HeadTrack track;
};

TEST(SynthesizeToFile, WritesTheInMemoryMotionPlacedOnTheNeck) {
  REQUIRE_DEFAULT_DB_AND_CLIP();
  const std::filesystem::path dir = headmotion::testing::TempDir();
  const SynthesisParams params;
  motion::ExportOptions options;
  options.neck_offset_m = 0.12;
  Result<SynthesisResult> r = SynthesizeFile(testing::kLibriVoxClip, *DefaultDb(), params);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_TRUE(r->explanation.part_cuts_s.empty());
  motion::HeadTrack placed = r->motion;
  AddNeckOffset(placed, options);
  ASSERT_TRUE(placed.has_translation());
  for (int64_t i = 0; i < placed.size(); ++i) {
    ASSERT_EQ(placed.translations_m[i].y(), r->motion.translations_m[i].y() + 0.12);
  }
  for (const char* ext : {".bvh", ".csv", ".glb"}) {
    const std::string expected = (dir / (std::string("expected") + ext)).string();
    const std::string written = (dir / (std::string("written") + ext)).string();
    ASSERT_TRUE(motion::WriteHeadTrack(placed, expected, options).ok());
    Result<Explanation> ex =
        SynthesizeToFile(testing::kLibriVoxClip, *DefaultDb(), params, written, options);
    ASSERT_TRUE(ex.ok()) << ex.error().ToString();
    EXPECT_EQ(headmotion::testing::ReadFile(written), headmotion::testing::ReadFile(expected))
        << ext;
    EXPECT_EQ(ExplanationToJson(*ex), ExplanationToJson(r->explanation));
  }
}

TEST(SynthesizeToFile, LongFilesGoInPartsThroughEitherEntry) {
  REQUIRE_DEFAULT_DB_AND_CLIP();
  const std::filesystem::path dir = headmotion::testing::TempDir();
  const SynthesisParams params;
  const SynthesisOptions options = InParts();
  Gather sink;
  Result<Explanation> parts = SynthesizeFileInParts(testing::kLibriVoxClip, *DefaultDb(), params,
                                                    options.parts, sink, options);
  ASSERT_TRUE(parts.ok()) << parts.error().ToString();
  ASSERT_FALSE(parts->part_cuts_s.empty());

  Result<SynthesisResult> memory =
      SynthesizeFile(testing::kLibriVoxClip, *DefaultDb(), params, options);
  ASSERT_TRUE(memory.ok()) << memory.error().ToString();
  EXPECT_EQ(memory->explanation.part_cuts_s, parts->part_cuts_s);
  ASSERT_EQ(memory->motion.size(), sink.track.size());
  for (int64_t i = 0; i < sink.track.size(); ++i) {
    ASSERT_EQ(memory->motion.rotations[i].coeffs(), sink.track.rotations[i].coeffs()) << i;
  }

  motion::HeadTrack placed = memory->motion;
  AddNeckOffset(placed, {});
  const std::string expected = (dir / "expected.bvh").string();
  const std::string written = (dir / "written.bvh").string();
  ASSERT_TRUE(motion::WriteHeadTrack(placed, expected).ok());
  Result<Explanation> ex =
      SynthesizeToFile(testing::kLibriVoxClip, *DefaultDb(), params, written, {}, options);
  ASSERT_TRUE(ex.ok()) << ex.error().ToString();
  EXPECT_EQ(headmotion::testing::ReadFile(written), headmotion::testing::ReadFile(expected));
  EXPECT_EQ(ex->part_cuts_s, parts->part_cuts_s);
  EXPECT_FALSE(ex->segments.empty());

  SynthesisOptions lean = options;
  lean.parts.keep_explanation = false;
  Result<Explanation> warnings_only =
      SynthesizeToFile(testing::kLibriVoxClip, *DefaultDb(), params, written, {}, lean);
  ASSERT_TRUE(warnings_only.ok());
  EXPECT_TRUE(warnings_only->segments.empty());
}

TEST(SynthesizeToFile, RefusesAnOutputWithoutAFormatAndNamesTheAudio) {
  REQUIRE_DEFAULT_DB_AND_CLIP();
  const std::filesystem::path dir = headmotion::testing::TempDir();
  const std::string odd = (dir / "motion.xyz").string();
  Result<Explanation> ex = SynthesizeToFile(testing::kLibriVoxClip, *DefaultDb(), {}, odd);
  ASSERT_FALSE(ex.ok());
  EXPECT_FALSE(std::filesystem::exists(odd));
  motion::ExportOptions same_names;
  same_names.parent_name = same_names.joint_name;
  EXPECT_FALSE(SynthesizeToFile(testing::kLibriVoxClip, *DefaultDb(), {}, (dir / "m.bvh").string(),
                                same_names)
                   .ok());
  const std::string missing = (dir / "missing.wav").string();
  Result<Explanation> none = SynthesizeToFile(missing, *DefaultDb(), {}, (dir / "m.bvh").string());
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().file, missing);
  EXPECT_FALSE(std::filesystem::exists(dir / "m.bvh"));
}

}  // namespace
}  // namespace headmotion::synthesis
