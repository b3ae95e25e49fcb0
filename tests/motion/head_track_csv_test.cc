#include "headmotion/motion/formats/head_track_csv/head_track_csv.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include "headmotion/core/text.h"
#include "support/test_support.h"

namespace headmotion::motion {
namespace {

using headmotion::testing::ReadFile;
using headmotion::testing::TempDir;
using headmotion::testing::WriteFile;

using headmotion::testing::kPi;

HeadTrack RandomTrack(int n, bool translation, bool residual, bool mask) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  HeadTrack t;
  t.fps = 120.0;
  t.start_time_s = 0.25;
  for (int i = 0; i < n; ++i) {
    t.rotations.push_back(FromYawPitchRoll({u(rng), 0.5 * u(rng), 0.7 * u(rng)}));
    if (translation) t.translations_m.emplace_back(0.01 * u(rng), 0.2 + 0.01 * u(rng), u(rng));
    if (residual) t.residual_mm.push_back(static_cast<float>(1.0 + u(rng)));
    if (mask) t.valid.push_back(i % 7 == 3 ? 0 : 1);
  }
  return t;
}

TEST(HeadTrackCsvTest, HeaderFollowsTheTrackContents) {
  auto header = [](const HeadTrack& t) {
    Result<std::string> text = FormatHeadTrackCsv(t);
    EXPECT_TRUE(text.ok());
    return text->substr(0, text->find('\n'));
  };
  EXPECT_EQ(header(RandomTrack(3, false, false, false)),
            "time_s,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg");
  EXPECT_EQ(header(RandomTrack(3, true, false, false)),
            "time_s,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg,tx_m,ty_m,tz_m");
  EXPECT_EQ(header(RandomTrack(3, true, true, true)),
            "time_s,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg,tx_m,ty_m,tz_m,residual_mm,valid");
  EXPECT_EQ(header(RandomTrack(3, false, false, true)),
            "time_s,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg,valid");
}

TEST(HeadTrackCsvTest, AnglesAreDegreesOfTheCanonicalFrame) {
  HeadTrack t;
  t.fps = 10;
  t.rotations.push_back(FromYawPitchRoll({0.5, -0.25, 0.125}));
  Result<std::string> text = FormatHeadTrackCsv(t);
  ASSERT_TRUE(text.ok());
  std::string row = text->substr(text->find('\n') + 1);
  std::vector<std::string_view> fields = Split(Trim(row), ',');
  ASSERT_EQ(fields.size(), 8u);
  EXPECT_NEAR(*ParseDouble(fields[5]), 0.5 * 180 / kPi, 1e-9);
  EXPECT_NEAR(*ParseDouble(fields[6]), -0.25 * 180 / kPi, 1e-9);
  EXPECT_NEAR(*ParseDouble(fields[7]), 0.125 * 180 / kPi, 1e-9);
}

TEST(HeadTrackCsvTest, RoundTripsExactly) {
  auto dir = TempDir();
  for (int variant = 0; variant < 4; ++variant) {
    HeadTrack t = RandomTrack(50, variant & 1, variant & 2, variant >= 2);
    std::string path = (dir / ("t" + std::to_string(variant) + ".csv")).string();
    ASSERT_TRUE(WriteHeadTrackCsv(t, path).ok());
    Result<HeadTrack> back = ReadHeadTrackCsv(path);
    ASSERT_TRUE(back.ok()) << back.error().ToString();
    EXPECT_NEAR(back->fps, t.fps, 1e-9);
    EXPECT_DOUBLE_EQ(back->start_time_s, t.start_time_s);
    ASSERT_EQ(back->size(), t.size());
    for (int64_t i = 0; i < t.size(); ++i) {
      EXPECT_EQ(back->rotations[i].coeffs(), t.rotations[i].coeffs()) << i;
    }
    EXPECT_EQ(back->translations_m, t.translations_m);
    EXPECT_EQ(back->residual_mm, t.residual_mm);
    EXPECT_EQ(back->valid, t.valid);
    EXPECT_EQ(back->info.source_file, path);
  }
}

TEST(HeadTrackCsvTest, ReadsColumnsByNameInAnyOrder) {
  std::string text =
      "note, valid ,qz,qy,qx,qw,time_s,tz_m,ty_m,tx_m\r\n"
      "a,1,0,0,0,1,10.0,3,2,1\r\n"
      "b,0,nan,nan,nan,nan,10.5,nan,nan,nan\r\n"
      "c,1,0,0.7071067811865476,0,0.7071067811865476,11.0,0,0,0\r\n";
  Result<HeadTrack> t = ParseHeadTrackCsv(text, "x.csv");
  ASSERT_TRUE(t.ok()) << t.error().ToString();
  EXPECT_DOUBLE_EQ(t->fps, 2.0);
  EXPECT_DOUBLE_EQ(t->start_time_s, 10.0);
  ASSERT_EQ(t->size(), 3);
  EXPECT_EQ(t->translations_m[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(t->valid, (std::vector<uint8_t>{1, 0, 1}));
  EXPECT_NEAR(ToYawPitchRoll(t->rotations[2]).yaw, kPi / 2, 1e-12);
  EXPECT_TRUE(Validate(*t).ok());
}

TEST(HeadTrackCsvTest, LfCrlfAndLoneCrLineEndsReadAlike) {
  const std::string lf = "time_s,yaw_deg,pitch_deg,roll_deg\n0,10,-5,2\n0.1,0,0,0\n0.2,1,1,1\n";
  std::string cr = lf, crlf;
  std::replace(cr.begin(), cr.end(), '\n', '\r');
  for (char c : lf) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  Result<HeadTrack> a = ParseHeadTrackCsv(lf, "lf.csv");
  ASSERT_TRUE(a.ok()) << a.error().ToString();
  for (const std::string& text : {cr, crlf}) {
    Result<HeadTrack> b = ParseHeadTrackCsv(text, "b.csv");
    ASSERT_TRUE(b.ok()) << b.error().ToString();
    EXPECT_EQ(b->size(), 3);
    EXPECT_EQ(b->rotations.size(), a->rotations.size());
    for (size_t i = 0; i < a->rotations.size(); ++i) {
      EXPECT_EQ(b->rotations[i].coeffs(), a->rotations[i].coeffs());
    }
  }
  // Line numbers in errors count lone CRs as line ends too.
  Result<HeadTrack> bad = ParseHeadTrackCsv("time_s,qw,qx,qy,qz\r0,1,0,0,0\rx,1,0,0,0\r", "c.csv");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().location.find("line 3"), std::string::npos) << bad.error().ToString();
}

TEST(HeadTrackCsvTest, FallsBackOnAnglesWithoutQuaternionColumns) {
  Result<HeadTrack> t =
      ParseHeadTrackCsv("time_s,yaw_deg,pitch_deg,roll_deg\n0,10,-5,2\n0.1,0,0,0\n", "a.csv");
  ASSERT_TRUE(t.ok()) << t.error().ToString();
  YawPitchRoll a = ToYawPitchRoll(t->rotations[0]);
  EXPECT_NEAR(a.yaw * 180 / kPi, 10, 1e-9);
  EXPECT_NEAR(a.pitch * 180 / kPi, -5, 1e-9);
  EXPECT_NEAR(a.roll * 180 / kPi, 2, 1e-9);
  EXPECT_NEAR(t->fps, 10.0, 1e-9);
}

TEST(HeadTrackCsvTest, SingleFrameNeedsTheRate) {
  std::string text = "time_s,qw,qx,qy,qz\n0,1,0,0,0\n";
  EXPECT_FALSE(ParseHeadTrackCsv(text, "one.csv").ok());
  HeadTrackCsvReadOptions options;
  options.fps = 60;
  Result<HeadTrack> t = ParseHeadTrackCsv(text, "one.csv", options);
  ASSERT_TRUE(t.ok());
  EXPECT_DOUBLE_EQ(t->fps, 60);
}

TEST(HeadTrackCsvTest, EveryInvalidInputGivesALocatedError) {
  struct Case {
    const char* text;
    const char* location;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"", "line 1", "no header row"},
      {"qw,qx,qy,qz\n1,0,0,0\n", "line 1", "no time_s"},
      {"time_s,qw,qx\n0,1,0\n", "line 1", "some of the quaternion columns"},
      {"time_s,tx_m\n0,1\n", "line 1", "needs the columns"},
      {"time_s,qw,qx,qy,qz,tx_m\n0,1,0,0,0,1\n", "line 1", "some of the translation"},
      {"time_s,qw,qx,qy,qz\n", "line 2", "no frame rows"},
      {"time_s,qw,qx,qy,qz\n0,1,0,0,0\n0.1,1,zero,0,0\n", "line 3, column qx", "not a number"},
      {"time_s,qw,qx,qy,qz\n0,1,0,0\n", "line 2", "row has 4 fields"},
      {"time_s,qw,qx,qy,qz\n0,1,0,0,0\n0.1,nan,0,0,0\n", "line 3, column qw", "nan in a frame"},
      {"time_s,qw,qx,qy,qz\n0,1,0,0,0\n0.1,2,0,0,0\n", "line 3, column qw", "unit length"},
      {"time_s,qw,qx,qy,qz,valid\n0,1,0,0,0,2\n", "line 2, column valid", "0 or 1"},
      {"time_s,qw,qx,qy,qz\n0,1,0,0,0\n0.1,1,0,0,0\n0.5,1,0,0,0\n0.6,1,0,0,0\n",
       "line 3, column time_s", "even spacing"},
      {"time_s,qw,qx,qy,qz\n1,1,0,0,0\n0,1,0,0,0\n", "line 3, column time_s", "do not increase"},
      {"time_s,qw,qx,qy,qz\nnan,1,0,0,0\n0,1,0,0,0\n", "line 2, column time_s", "not a number"},
  };
  for (const Case& c : cases) {
    Result<HeadTrack> t = ParseHeadTrackCsv(c.text, "bad.csv");
    ASSERT_FALSE(t.ok()) << c.text;
    EXPECT_EQ(t.error().file, "bad.csv") << c.text;
    EXPECT_EQ(t.error().location, c.location) << c.text << " -> " << t.error().ToString();
    EXPECT_NE(t.error().message.find(c.message), std::string::npos)
        << c.text << " -> " << t.error().ToString();
  }
}

TEST(HeadTrackCsvTest, TruncatedAndCorruptFilesNeverCrash) {
  Result<std::string> text = FormatHeadTrackCsv(RandomTrack(6, true, true, true));
  ASSERT_TRUE(text.ok());
  for (size_t n = 0; n <= text->size(); ++n) {
    Result<HeadTrack> t = ParseHeadTrackCsv(std::string_view(*text).substr(0, n), "p.csv");
    if (t.ok()) {
      EXPECT_TRUE(Validate(*t).ok());
    }
  }
  for (size_t i = 0; i < text->size(); ++i) {
    for (char r : {',', '\n', 'x', '\0', '9'}) {
      std::string corrupt = *text;
      corrupt[i] = r;
      Result<HeadTrack> t = ParseHeadTrackCsv(corrupt, "c.csv");
      if (t.ok()) {
        EXPECT_TRUE(Validate(*t).ok());
      }
    }
  }
}

TEST(HeadTrackCsvTest, WritesAtomically) {
  auto dir = TempDir();
  std::string path = (dir / "out.csv").string();
  WriteFile(path, "keep me\n");
  HeadTrack bad;  // No frames, no rate: fails Validate.
  Status status = WriteHeadTrackCsv(bad, path);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().file, path);
  EXPECT_EQ(ReadFile(path), "keep me\n");
  EXPECT_FALSE(WriteHeadTrackCsv(RandomTrack(3, false, false, false),
                                 (dir / "no" / "such" / "dir.csv").string())
                   .ok());
  EXPECT_FALSE(std::filesystem::exists(dir / "no"));
  Result<HeadTrack> missing = ReadHeadTrackCsv((dir / "absent.csv").string());
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
}

}  // namespace
}  // namespace headmotion::motion
