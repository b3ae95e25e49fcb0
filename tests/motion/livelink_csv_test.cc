// Live Link Face CSV output (face_csv.h, FormatLiveLinkCsv): the app's columns, its timecodes,
// and a round trip through the ARKit CSV reader.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "headmotion/core/text.h"
#include "headmotion/motion/export.h"
#include "headmotion/motion/formats/face_csv/face_csv.h"
#include "support/test_support.h"

namespace headmotion::motion {
namespace {

HeadTrack LiveLinkTrack(double fps, int frames) {
  HeadTrack t;
  t.fps = fps;
  for (int i = 0; i < frames; ++i) {
    const double s = i / fps;
    t.rotations.push_back(FromYawPitchRoll(
        {0.7 * std::sin(1.3 * s), 0.3 * std::sin(2.1 * s + 0.4), 0.2 * std::cos(0.9 * s)}));
  }
  return t;
}

std::vector<std::string> Fields(std::string_view line) {
  std::vector<std::string> out;
  for (std::string_view f : Split(line, ',')) out.emplace_back(f);
  return out;
}

TEST(LiveLinkCsv, HasTheAppsColumnsAndTimecodes) {
  Result<std::string> csv = FormatHeadTrack(LiveLinkTrack(60.0, 70), OutputFormat::kLiveLinkCsv);
  ASSERT_TRUE(csv.ok()) << csv.error().ToString();
  const std::vector<std::string_view> lines = SplitLines(*csv);
  ASSERT_EQ(lines.size(), 72u);  // Header, 70 rows, the empty piece after the last LF.
  const std::vector<std::string> header = Fields(lines[0]);
  ASSERT_EQ(header.size(), 63u);
  EXPECT_EQ(header[0], "Timecode");
  EXPECT_EQ(header[1], "BlendShapeCount");
  EXPECT_EQ(header[2], "EyeBlinkLeft");
  EXPECT_EQ(header[53], "TongueOut");
  EXPECT_EQ(header[54], "HeadYaw");
  EXPECT_EQ(header[62], "RightEyeRoll");
  // 60 fps data on the app's 30 fps timecode: half frames.
  EXPECT_EQ(Fields(lines[1])[0], "00:00:00:00.000");
  EXPECT_EQ(Fields(lines[2])[0], "00:00:00:00.500");
  EXPECT_EQ(Fields(lines[62])[0], "00:00:01:00.500");  // Frame 61 at 1.0167 s.
  const std::vector<std::string> row = Fields(lines[2]);
  ASSERT_EQ(row.size(), 63u);
  EXPECT_EQ(row[1], "61");
  for (int k = 2; k < 54; ++k) EXPECT_EQ(row[static_cast<size_t>(k)], "0") << header[k];
  for (int k = 57; k < 63; ++k) EXPECT_EQ(row[static_cast<size_t>(k)], "0") << header[k];
  EXPECT_EQ(LiveLinkTimecodeRate(25.0), 25);
  EXPECT_EQ(LiveLinkTimecodeRate(48.0), 24);
  EXPECT_EQ(LiveLinkTimecodeRate(120.0), 30);
}

TEST(LiveLinkCsv, ReadsBackThroughTheArkitReaderWithItsGaps) {
  for (double fps : {30.0, 60.0, 25.0}) {
    HeadTrack track = LiveLinkTrack(fps, 200);
    track.valid.assign(200, 1);
    for (int i = 90; i < 95; ++i) track.valid[static_cast<size_t>(i)] = 0;
    Result<std::string> csv = FormatLiveLinkCsv(track);
    ASSERT_TRUE(csv.ok()) << csv.error().ToString();
    Result<HeadTrack> back = ParseArkitCsv(*csv, "take.csv", ImportOptions{});
    ASSERT_TRUE(back.ok()) << back.error().ToString();
    EXPECT_DOUBLE_EQ(back->fps, fps);
    ASSERT_EQ(back->size(), track.size());
    for (int64_t i = 0; i < track.size(); ++i) {
      EXPECT_EQ(back->is_valid(i), track.is_valid(i)) << i;
      if (track.is_valid(i)) {
        EXPECT_LT(back->rotations[i].angularDistance(track.rotations[i]), 1e-8) << i;
      }
    }
  }
}

TEST(LiveLinkCsv, WrittenInPartsIsTheWholeFile) {
  const HeadTrack track = LiveLinkTrack(30.0, 100);
  const std::filesystem::path dir = headmotion::testing::TempDir();
  ASSERT_TRUE(WriteHeadTrack(track, (dir / "whole.csv").string(), OutputFormat::kLiveLinkCsv).ok());
  Result<std::unique_ptr<HeadTrackWriter>> writer = HeadTrackWriter::Open(
      (dir / "parts.csv").string(), OutputFormat::kLiveLinkCsv, {}, track.size(), track.fps, false);
  ASSERT_TRUE(writer.ok()) << writer.error().ToString();
  for (int64_t at = 0; at < track.size(); at += 30) {
    HeadTrack part = track;
    part.start_time_s = track.time_s(at);
    part.rotations.assign(track.rotations.begin() + at,
                          track.rotations.begin() + std::min<int64_t>(at + 30, track.size()));
    ASSERT_TRUE((*writer)->Append(part).ok());
  }
  ASSERT_TRUE((*writer)->Commit().ok());
  EXPECT_EQ(headmotion::testing::ReadFile(dir / "parts.csv"),
            headmotion::testing::ReadFile(dir / "whole.csv"));
}

TEST(LiveLinkCsv, NamedFormatsAndRefusals) {
  Result<OutputFormat> f = ParseOutputFormat("LiveLink-CSV");
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(*f, OutputFormat::kLiveLinkCsv);
  Result<OutputFormat> bad = ParseOutputFormat("fbx");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message,
            "unknown output format 'fbx' (formats: csv, bvh, json, gltf, glb, livelink-csv)");
  HeadTrack late = LiveLinkTrack(30.0, 3);
  late.start_time_s = 400000.0;
  EXPECT_FALSE(FormatLiveLinkCsv(late).ok());
}

}  // namespace
}  // namespace headmotion::motion
