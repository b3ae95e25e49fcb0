#include "headmotion/motion/formats/face_csv/face_csv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "headmotion/core/text.h"
#include "headmotion/motion/formats/face_csv/csv_table.h"
#include "headmotion/motion/import.h"
#include "support/test_support.h"

namespace headmotion::motion {
namespace {

using headmotion::testing::TempDir;
using headmotion::testing::WriteFile;

// ---------------------------------------------------------------------------------------------
// CsvTable

TEST(CsvTableTest, ReadsQuotedFieldsCrlfBomAndBlankLines) {
  std::string text =
      "\xEF\xBB\xBF"
      "frame, name ,\"value\"\r\n"
      "1,\"a, b\",2.5\r\n"
      "\r\n"
      "2,\"say \"\"hi\"\"\",  -3 \r\n"
      "3,\"two\nlines\",4\n";
  Result<CsvTable> t = ParseCsv(text, "t.csv");
  ASSERT_TRUE(t) << t.error().ToString();
  EXPECT_EQ(t->header, (std::vector<std::string>{"frame", "name", "value"}));
  ASSERT_EQ(t->rows.size(), 3u);
  EXPECT_EQ(t->rows[0][1], "a, b");
  EXPECT_EQ(t->rows[1][1], "say \"hi\"");
  EXPECT_EQ(t->rows[2][1], "two\nlines");
  EXPECT_EQ(t->row_lines, (std::vector<int64_t>{2, 4, 5}));
  EXPECT_EQ(*t->Column("VALUE"), 2u);
  EXPECT_EQ(*t->Number(1, 2), -3.0);
  EXPECT_EQ(*t->Integer(2, 0), 3);
  EXPECT_FALSE(t->Column("missing"));
}

TEST(CsvTableTest, InvalidInputsFailWithLineAndColumn) {
  struct Case {
    std::string name;
    std::string text;
    std::string location;
    std::string message;
  };
  std::vector<Case> cases = {
      {"empty", "", "line 1", "empty file"},
      {"too few fields", "a,b,c\n1,2,3\n4,5\n", "line 3", "row has 2 fields, the header has 3"},
      {"too many fields", "a,b\n1,2,3\n", "line 2", "row has 3 fields"},
      {"open quote", "a,b\n1,\"2\n3,4\n", "line 2", "not closed"},
      {"text after quote", "a,b\n1,\"2\"x\n", "line 2", "after a closing quote in field 2"},
  };
  for (const Case& c : cases) {
    Result<CsvTable> t = ParseCsv(c.text, "bad.csv");
    ASSERT_FALSE(t) << c.name;
    EXPECT_EQ(t.error().file, "bad.csv");
    EXPECT_EQ(t.error().location, c.location) << c.name << ": " << t.error().ToString();
    EXPECT_NE(t.error().message.find(c.message), std::string::npos)
        << c.name << ": " << t.error().ToString();
  }
  Result<CsvTable> t = ParseCsv("a,b,a\n1,x,3\n", "dup.csv");
  ASSERT_TRUE(t);
  Result<size_t> dup = t->RequireColumn("a");
  ASSERT_FALSE(dup);
  EXPECT_EQ(dup.error().location, "line 1, column a");
  Result<size_t> missing = t->RequireColumn("HeadYaw");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("no column 'HeadYaw'"), std::string::npos);
  Result<double> nan = t->Number(0, 1);
  ASSERT_FALSE(nan);
  EXPECT_EQ(nan.error().location, "line 2, column b");
  EXPECT_NE(nan.error().message.find("'x' is not a finite number"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// ARKit / Live Link Face, fixtures built from the published header layout.

// The header names from the library, in the app's order.
const std::array<const char*, 52>& kBlendshapes = kArkitBlendshapes;

std::string ArkitHeader() {
  std::string h = "Timecode,BlendshapeCount";
  for (const char* b : kBlendshapes) h += std::string(",") + b;
  return h +
         ",HeadYaw,HeadPitch,HeadRoll,LeftEyeYaw,LeftEyePitch,LeftEyeRoll,RightEyeYaw,"
         "RightEyePitch,RightEyeRoll\n";
}

// Timecode of `frame` of a 60 fps take on a 30 fps timecode starting at 15:37:34:03.
std::string Timecode60(int frame) {
  int tc = 3 + frame / 2;  // timecode frames
  int seconds = 34 + tc / 30;
  char buf[32];
  std::snprintf(buf, sizeof buf, "15:37:%02d:%02d.%s", seconds, tc % 30, frame % 2 ? "500" : "000");
  return buf;
}

std::string ArkitRow(const std::string& timecode, double yaw, double pitch, double roll) {
  std::string row = timecode + ",61";
  for (size_t i = 0; i < std::size(kBlendshapes); ++i) row += ",0.1";
  row += "," + FormatDouble(yaw, 12) + "," + FormatDouble(pitch, 12) + "," + FormatDouble(roll, 12);
  return row + ",0.01,0.02,0,0.01,0.02,0\n";
}

std::string ArkitTake(int frames, const std::vector<int>& skip = {}) {
  std::string text = ArkitHeader();
  for (int f = 0; f < frames; ++f) {
    if (std::find(skip.begin(), skip.end(), f) != skip.end()) continue;
    text += ArkitRow(Timecode60(f), 0.01 * f, 0.02, -0.01);
  }
  return text;
}

TEST(ArkitCsvTest, ParsesTimecodes) {
  std::optional<ArkitTimecode> tc = ParseArkitTimecode("15:37:34:03.500");
  ASSERT_TRUE(tc);
  EXPECT_EQ(tc->hours, 15);
  EXPECT_EQ(tc->minutes, 37);
  EXPECT_EQ(tc->seconds, 34);
  EXPECT_DOUBLE_EQ(tc->frame, 3.5);
  EXPECT_DOUBLE_EQ(tc->Seconds(30), 15 * 3600 + 37 * 60 + 34 + 3.5 / 30);
  EXPECT_TRUE(ParseArkitTimecode("00:00:01;29"));
  for (const char* bad : {"", "15:37:34", "15:37:34:", "15-37-34-03", "15:37:61:00",
                          "1a:00:00:00.0", "15:37:34:03.5x", "15:37:34:-3"}) {
    EXPECT_FALSE(ParseArkitTimecode(bad)) << bad;
  }
}

// Live Link Face: HeadYaw > 0 turns toward the subject's right, HeadPitch > 0 nods down,
// HeadRoll > 0 tilts the top of the head toward the subject's left.
TEST(ArkitCsvTest, MapsHeadAnglesIntoTheCanonicalFrame) {
  Eigen::Vector3d face = ArkitHeadRotation(0.3, 0, 0) * Eigen::Vector3d::UnitZ();
  EXPECT_LT(face.x(), -0.2);  // toward the subject's right (-X)
  face = ArkitHeadRotation(0, 0.3, 0) * Eigen::Vector3d::UnitZ();
  EXPECT_LT(face.y(), -0.2);  // down
  Eigen::Vector3d top = ArkitHeadRotation(0, 0, 0.3) * Eigen::Vector3d::UnitY();
  EXPECT_GT(top.x(), 0.2);  // toward the subject's left (+X)
  YawPitchRoll a = ToYawPitchRoll(ArkitHeadRotation(0.2, -0.1, 0.05));
  EXPECT_NEAR(a.yaw, -0.2, 1e-12);
  EXPECT_NEAR(a.pitch, -0.1, 1e-12);
  EXPECT_NEAR(a.roll, -0.05, 1e-12);
}

TEST(ArkitCsvTest, ImportsA60FpsTake) {
  Result<HeadTrack> t = ParseArkitCsv(ArkitTake(150), "take.csv", ImportOptions{});
  ASSERT_TRUE(t) << t.error().ToString();
  EXPECT_EQ(t->size(), 150);
  EXPECT_EQ(t->fps, 60.0);
  EXPECT_TRUE(t->valid.empty());
  EXPECT_FALSE(t->has_translation());
  EXPECT_EQ(t->info.format, "arkit-csv");
  EXPECT_NE(t->info.notes.front().find("timecode rate 30"), std::string::npos);
  YawPitchRoll a = ToYawPitchRoll(t->rotations[100]);
  EXPECT_NEAR(a.yaw, -1.0, 1e-9);
  EXPECT_NEAR(a.pitch, 0.02, 1e-9);
  EXPECT_NEAR(a.roll, 0.01, 1e-9);
  EXPECT_TRUE(Validate(*t).ok());
}

TEST(ArkitCsvTest, SkippedAndRepeatedFramesAndOptions) {
  Result<HeadTrack> t = ParseArkitCsv(ArkitTake(40, {10, 11, 12}), "skip.csv", ImportOptions{});
  ASSERT_TRUE(t) << t.error().ToString();
  EXPECT_EQ(t->size(), 40);
  ASSERT_EQ(t->Gaps().size(), 1u);
  EXPECT_EQ(t->Gaps()[0].first_frame, 10);
  EXPECT_EQ(t->Gaps()[0].frame_count, 3);

  std::string repeated = ArkitHeader() + ArkitRow(Timecode60(0), 0, 0, 0) +
                         ArkitRow(Timecode60(1), 0.1, 0, 0) + ArkitRow(Timecode60(1), 0.2, 0, 0) +
                         ArkitRow(Timecode60(2), 0.3, 0, 0);
  t = ParseArkitCsv(repeated, "rep.csv", ImportOptions{});
  ASSERT_TRUE(t);
  EXPECT_EQ(t->size(), 3);
  EXPECT_NEAR(ToYawPitchRoll(t->rotations[1]).yaw, -0.1, 1e-9);  // first of the repeats kept
  EXPECT_NE(t->info.notes.back().find("1 rows repeat"), std::string::npos);

  ImportOptions at30;
  at30.fps = 30;  // Every other row then lands on the same frame.
  t = ParseArkitCsv(ArkitTake(20), "opt.csv", at30);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->fps, 30.0);
  EXPECT_EQ(t->size(), 10);

  // A 60 fps timecode (frames up to 59) and a take across midnight.
  std::string midnight = ArkitHeader() + ArkitRow("23:59:59:58", 0, 0, 0) +
                         ArkitRow("23:59:59:59", 0, 0, 0) + ArkitRow("00:00:00:00", 0, 0, 0) +
                         ArkitRow("00:00:00:01", 0, 0, 0);
  t = ParseArkitCsv(midnight, "mid.csv", ImportOptions{});
  ASSERT_TRUE(t) << t.error().ToString();
  EXPECT_EQ(t->fps, 60.0);
  EXPECT_EQ(t->size(), 4);

  // A 24 fps timecode shows its rate at the rollover from frame 23 to the next second.
  std::string film = ArkitHeader();
  for (int f = 20; f < 24; ++f) film += ArkitRow("01:00:00:" + std::to_string(f), 0, 0, 0);
  for (int f = 0; f < 4; ++f) film += ArkitRow("01:00:01:0" + std::to_string(f), 0, 0, 0);
  t = ParseArkitCsv(film, "film.csv", ImportOptions{});
  ASSERT_TRUE(t) << t.error().ToString();
  EXPECT_EQ(t->fps, 24.0);
  EXPECT_EQ(t->size(), 8);
  EXPECT_TRUE(t->valid.empty());

  // Columns are found by name in any order and case.
  std::string reordered =
      "headroll,HEADPITCH,timecode,HeadYaw\n-0.01,0.02,00:00:01:00,0.1\n-0.01,0.02,00:00:01:01,0."
      "2\n";
  t = ParseArkitCsv(reordered, "min.csv", ImportOptions{});
  ASSERT_TRUE(t) << t.error().ToString();
  EXPECT_EQ(t->fps, 30.0);
  EXPECT_NEAR(ToYawPitchRoll(t->rotations[1]).yaw, -0.2, 1e-9);
}

TEST(ArkitCsvTest, InvalidInputsFailWithLocatedMessages) {
  std::string header = ArkitHeader();
  std::string bad_value = ArkitRow(Timecode60(0), 0, 0, 0) + ArkitRow(Timecode60(1), 0, 0, 0);
  bad_value.replace(bad_value.rfind(",0,0,0.01"), 3, ",x,");
  struct Case {
    std::string name;
    std::string text;
    ImportOptions options;
    std::string location;
    std::string message;
  };
  ImportOptions zero_fps;
  zero_fps.fps = 0;
  std::vector<Case> cases = {
      {"no HeadYaw",
       "Timecode,HeadPitch,HeadRoll\n00:00:00:00,0,0\n",
       {},
       "line 1",
       "no column 'HeadYaw'"},
      {"no Timecode", "HeadYaw,HeadPitch,HeadRoll\n0,0,0\n", {}, "line 1", "no column 'Timecode'"},
      {"no rows", header, {}, "line 2", "no frames"},
      {"bad timecode",
       header + ArkitRow("15:37:34", 0, 0, 0),
       {},
       "line 2, column Timecode",
       "not a timecode"},
      {"bad value", header + bad_value, {}, "line 3, column HeadPitch", "'x' is not a finite"},
      {"backwards",
       header + ArkitRow(Timecode60(5), 0, 0, 0) + ArkitRow(Timecode60(2), 0, 0, 0),
       {},
       "line 3, column Timecode",
       "goes backwards"},
      {"single row", header + ArkitRow(Timecode60(0), 0, 0, 0), {}, "column Timecode", "give fps"},
      {"jump",
       header + ArkitRow(Timecode60(0), 0, 0, 0) + ArkitRow(Timecode60(1), 0, 0, 0) +
           ArkitRow("20:00:00:00", 0, 0, 0),
       {},
       "line 4, column Timecode",
       "jumps"},
      {"field count", header + "00:00:00:00,61,0\n", {}, "line 2", "row has 3 fields"},
      {"bad fps option", header + ArkitRow(Timecode60(0), 0, 0, 0), zero_fps, "option fps",
       "positive"},
  };
  for (const Case& c : cases) {
    Result<HeadTrack> t = ParseArkitCsv(c.text, "bad.csv", c.options);
    ASSERT_FALSE(t) << c.name;
    EXPECT_EQ(t.error().file, "bad.csv") << c.name;
    EXPECT_EQ(t.error().location, c.location) << c.name << ": " << t.error().ToString();
    EXPECT_NE(t.error().message.find(c.message), std::string::npos)
        << c.name << ": " << t.error().ToString();
  }
}

// ---------------------------------------------------------------------------------------------
// OpenFace 2.x FeatureExtraction, fixtures built from the documented column layout.

std::string OpenFaceHeader(bool with_face_id = true) {
  std::string h = "frame";
  if (with_face_id) h += ", face_id";
  h += ", timestamp, confidence, success, gaze_0_x, gaze_0_y, gaze_0_z, gaze_angle_x, "
       "gaze_angle_y, pose_Tx, pose_Ty, pose_Tz, pose_Rx, pose_Ry, pose_Rz, AU01_r, AU45_c\n";
  return h;
}

struct OfRow {
  int frame;
  int face = 0;
  double confidence = 0.98;
  int success = 1;
  double rx = 0.1, ry = 0.0, rz = 0.0;
  double tx = 10, ty = 20, tz = 600;
};

std::string OpenFaceRows(const std::vector<OfRow>& rows, double fps = 30.0,
                         bool with_face_id = true) {
  std::string text = OpenFaceHeader(with_face_id);
  for (const OfRow& r : rows) {
    text += std::to_string(r.frame);
    if (with_face_id) text += ", " + std::to_string(r.face);
    text += ", " + FormatDouble((r.frame - 1) / fps, 9) + ", " + FormatDouble(r.confidence) + ", " +
            std::to_string(r.success) + ", 0.1, 0.2, -0.9, 0.1, 0.2, " + FormatDouble(r.tx) + ", " +
            FormatDouble(r.ty) + ", " + FormatDouble(r.tz) + ", " + FormatDouble(r.rx, 12) + ", " +
            FormatDouble(r.ry, 12) + ", " + FormatDouble(r.rz, 12) + ", 0.5, 0\n";
  }
  return text;
}

std::vector<OfRow> Frames(int n) {
  std::vector<OfRow> rows;
  for (int f = 1; f <= n; ++f) rows.push_back({f, 0, 0.98, 1, 0.001 * f, 0.002 * f, 0.0});
  return rows;
}

// OpenFace: camera frame x right, y down, z away; pose_Rx > 0 nods down, pose_Ry > 0 turns
// toward the subject's right, pose_Rz > 0 tilts the top of the head toward the subject's left.
TEST(OpenFaceCsvTest, MapsPoseIntoTheCanonicalFrame) {
  Eigen::Vector3d face = OpenFaceHeadRotation(0.3, 0, 0) * Eigen::Vector3d::UnitZ();
  EXPECT_LT(face.y(), -0.2);
  face = OpenFaceHeadRotation(0, 0.3, 0) * Eigen::Vector3d::UnitZ();
  EXPECT_LT(face.x(), -0.2);
  Eigen::Vector3d top = OpenFaceHeadRotation(0, 0, 0.3) * Eigen::Vector3d::UnitY();
  EXPECT_GT(top.x(), 0.2);
  // Cross-check against OpenFace's own matrix: R = Rx Ry Rz in camera coordinates,
  // conjugated by the 180-degree turn about x that takes the camera frame to the canonical.
  const double rx = 0.2, ry = -0.3, rz = 0.15;
  Eigen::Matrix3d r_cam = (Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()) *
                           Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
                           Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()))
                              .toRotationMatrix();
  Eigen::Matrix3d f = Eigen::Vector3d(1, -1, -1).asDiagonal();
  EXPECT_TRUE(OpenFaceHeadRotation(rx, ry, rz).toRotationMatrix().isApprox(f * r_cam * f, 1e-12));
}

TEST(OpenFaceCsvTest, ImportsFramesGapsAndTranslation) {
  std::vector<OfRow> rows = Frames(60);
  rows[10].success = 0;
  rows[20].confidence = 0.3;
  rows[30].rx = 0.25;
  rows[30].tx = 12;
  rows[30].ty = -30;
  rows[30].tz = 550;
  rows.erase(rows.begin() + 40, rows.begin() + 43);  // frames 41..43 missing
  Result<HeadTrack> t = ParseOpenFaceCsv(OpenFaceRows(rows), "of.csv", ImportOptions{});
  ASSERT_TRUE(t) << t.error().ToString();
  EXPECT_EQ(t->fps, 30.0);
  EXPECT_EQ(t->size(), 60);
  EXPECT_EQ(t->info.format, "openface-csv");
  ASSERT_EQ(t->valid.size(), 60u);
  EXPECT_EQ(t->valid[10], 0);
  EXPECT_EQ(t->valid[20], 0);
  EXPECT_EQ(t->valid[41], 0);
  EXPECT_EQ(t->valid[30], 1);
  EXPECT_EQ(t->Gaps().size(), 3u);
  YawPitchRoll a = ToYawPitchRoll(t->rotations[30]);
  EXPECT_NEAR(a.pitch, 0.25, 1e-2);
  ASSERT_TRUE(t->has_translation());
  EXPECT_NEAR(t->translations_m[30].x(), 0.012, 1e-12);
  EXPECT_NEAR(t->translations_m[30].y(), 0.030, 1e-12);
  EXPECT_NEAR(t->translations_m[30].z(), -0.550, 1e-12);
  EXPECT_TRUE(Validate(*t).ok());

  ImportOptions lenient;
  lenient.min_confidence = 0.2;
  t = ParseOpenFaceCsv(OpenFaceRows(rows), "of.csv", lenient);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->valid[20], 1);
}

TEST(OpenFaceCsvTest, TakesTheFirstFaceAndHandlesLayouts) {
  std::vector<OfRow> rows;
  for (int f = 1; f <= 10; ++f) {
    rows.push_back({f, 1, 0.9, 1, 0.5, 0, 0});  // a second face, listed first
    rows.push_back({f, 0, 0.9, 1, 0.1, 0, 0});
  }
  Result<HeadTrack> t = ParseOpenFaceCsv(OpenFaceRows(rows), "multi.csv", ImportOptions{});
  ASSERT_TRUE(t) << t.error().ToString();
  EXPECT_EQ(t->size(), 10);
  EXPECT_NEAR(ToYawPitchRoll(t->rotations[3]).pitch, 0.1, 1e-9);
  EXPECT_NE(t->info.notes.front().find("10 rows of other faces"), std::string::npos);

  // OpenFace 2.0.x single-face output has no face_id column; 25 fps video.
  t = ParseOpenFaceCsv(OpenFaceRows(Frames(25), 25.0, false), "single.csv", ImportOptions{});
  ASSERT_TRUE(t) << t.error().ToString();
  EXPECT_EQ(t->fps, 25.0);
  EXPECT_EQ(t->start_time_s, 0.0);

  // No timestamps: the frame rate must be given.
  std::string no_time =
      "frame,confidence,success,pose_Rx,pose_Ry,pose_Rz\n1,1,1,0,0,0\n2,1,1,0,0,0\n";
  Result<HeadTrack> u = ParseOpenFaceCsv(no_time, "nt.csv", ImportOptions{});
  ASSERT_FALSE(u);
  EXPECT_NE(u.error().message.find("give fps"), std::string::npos);
  ImportOptions at50;
  at50.fps = 50;
  u = ParseOpenFaceCsv(no_time, "nt.csv", at50);
  ASSERT_TRUE(u) << u.error().ToString();
  EXPECT_EQ(u->fps, 50.0);
  EXPECT_FALSE(u->has_translation());
}

TEST(OpenFaceCsvTest, InvalidInputsFailWithLocatedMessages) {
  std::vector<OfRow> two = Frames(2);
  std::string bad_pose = OpenFaceRows(two);
  bad_pose.replace(bad_pose.rfind("0.002, 0.004"), 5, "nanXX");
  std::vector<OfRow> repeated = Frames(3);
  repeated[2].frame = 2;
  std::vector<OfRow> far = Frames(3);
  far[2].frame = 1000000;
  struct Case {
    std::string name;
    std::string text;
    std::string location;
    std::string message;
  };
  std::vector<Case> cases = {
      {"no pose", "frame, timestamp, confidence, success\n1, 0, 1, 1\n", "line 1",
       "no column 'pose_Rx'"},
      {"no success", "frame,confidence,pose_Rx,pose_Ry,pose_Rz\n", "line 1", "no column 'success'"},
      {"partial translation",
       "frame,confidence,success,pose_Tx,pose_Rx,pose_Ry,pose_Rz\n1,1,1,0,0,0,0\n", "line 1",
       "only some of pose_Tx"},
      {"no rows", OpenFaceHeader(), "line 2", "no frames"},
      {"bad pose", bad_pose, "line 3, column pose_Rx", "'nanXX' is not a finite"},
      {"repeated frame", OpenFaceRows(repeated), "line 4, column frame",
       "frame 2 does not follow frame 2"},
      {"frame jump", OpenFaceRows(far), "line 4, column frame", "far beyond"},
      {"bad face id", "frame,face_id,confidence,success,pose_Rx,pose_Ry,pose_Rz\n1,a,1,1,0,0,0\n",
       "line 2, column face_id", "not an integer"},
      // Beyond long long's range: refused before any conversion.
      {"huge frame",
       "frame,confidence,success,pose_Rx,pose_Ry,pose_Rz\n" + std::string(77, '4') + ",1,1,0,0,0\n",
       "line 2, column frame", "not an integer"},
      {"huge integral frame", "frame,confidence,success,pose_Rx,pose_Ry,pose_Rz\n1e300,1,1,0,0,0\n",
       "line 2, column frame", "not an integer"},
  };
  for (const Case& c : cases) {
    Result<HeadTrack> t = ParseOpenFaceCsv(c.text, "bad.csv", ImportOptions{});
    ASSERT_FALSE(t) << c.name;
    EXPECT_EQ(t.error().file, "bad.csv") << c.name;
    EXPECT_EQ(t.error().location, c.location) << c.name << ": " << t.error().ToString();
    EXPECT_NE(t.error().message.find(c.message), std::string::npos)
        << c.name << ": " << t.error().ToString();
  }
}

// Truncated or corrupted CSV text never crashes; what parses is a valid track.
TEST(FaceCsvTest, TruncationAndCorruptBytesNeverCrash) {
  std::vector<OfRow> rows = Frames(4);
  rows[1].success = 0;
  const std::string texts[] = {ArkitTake(4), OpenFaceRows(rows)};
  for (int kind = 0; kind < 2; ++kind) {
    const std::string& text = texts[kind];
    auto parse = [&](std::string_view s) {
      return kind == 0 ? ParseArkitCsv(s, "t.csv", ImportOptions{})
                       : ParseOpenFaceCsv(s, "t.csv", ImportOptions{});
    };
    ASSERT_TRUE(parse(text));
    for (size_t n = 0; n < text.size(); ++n) {
      Result<HeadTrack> t = parse(std::string_view(text).substr(0, n));
      if (t) {
        EXPECT_TRUE(Validate(*t).ok()) << n;
      } else {
        EXPECT_FALSE(t.error().location.empty()) << n << ": " << t.error().ToString();
      }
    }
    int refused = 0;
    for (size_t i = 0; i < text.size(); ++i) {
      for (char c : {'\0', '"', ',', '\n', 'x', '9', '-', '\xff'}) {
        std::string bad = text;
        bad[i] = c;
        Result<HeadTrack> t = parse(bad);
        if (t) {
          EXPECT_TRUE(Validate(*t).ok()) << i;
        } else {
          ++refused;
          EXPECT_FALSE(t.error().location.empty()) << i << ": " << t.error().ToString();
        }
      }
    }
    EXPECT_GT(refused, static_cast<int>(text.size())) << kind;
  }
}

TEST(FaceCsvTest, FileEntryPointsAndInspection) {
  auto dir = TempDir();
  WriteFile(dir / "arkit.csv", ArkitTake(30, {5}));
  Result<HeadTrack> a = ImportArkitCsv((dir / "arkit.csv").string(), ImportOptions{});
  ASSERT_TRUE(a) << a.error().ToString();
  EXPECT_EQ(a->info.source_file, (dir / "arkit.csv").string());
  Result<InspectReport> ra = InspectArkitCsv((dir / "arkit.csv").string(), ImportOptions{});
  ASSERT_TRUE(ra);
  EXPECT_EQ(ra->format, "arkit-csv");
  EXPECT_EQ(ra->fps, 60.0);
  EXPECT_EQ(ra->frames, 30);
  EXPECT_EQ(ra->gap_frames, 1);
  EXPECT_EQ(ra->items.size(), 63u);
  EXPECT_EQ(ra->head_items, (std::vector<std::string>{"HeadYaw", "HeadPitch", "HeadRoll"}));

  std::vector<OfRow> rows = Frames(10);
  rows[4].success = 0;
  WriteFile(dir / "of.csv", OpenFaceRows(rows));
  Result<InspectReport> ro = InspectOpenFaceCsv((dir / "of.csv").string(), ImportOptions{});
  ASSERT_TRUE(ro);
  EXPECT_EQ(ro->frames, 10);
  EXPECT_EQ(ro->gap_frames, 1);
  EXPECT_EQ(ro->head_items.size(), 6u);
  EXPECT_FALSE(ImportOpenFaceCsv((dir / "none.csv").string(), ImportOptions{}));
}

}  // namespace
}  // namespace headmotion::motion
