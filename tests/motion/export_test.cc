// Writers of export.h: formats by extension, Euler orders, and write -> read round trips
// through ImportHeadTrack for every format.
#include "headmotion/motion/export.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>

#include "headmotion/core/text.h"
#include "headmotion/motion/formats/bvh/bvh.h"
#include "headmotion/motion/formats/gltf/gltf.h"
#include "headmotion/motion/formats/head_track_csv/head_track_csv.h"
#include "headmotion/motion/formats/motion_json/motion_json.h"
#include "headmotion/motion/import.h"
#include "support/test_support.h"

namespace headmotion::motion {
namespace {

using headmotion::testing::HaveShared;
using headmotion::testing::ReadFile;
using headmotion::testing::SharedPath;
using headmotion::testing::TempDir;

using headmotion::testing::kPi;

// Smooth head motion: yaw up to +-60 degrees, pitch +-30, roll +-20, a few centimetres of
// translation above the neck.
HeadTrack MakeTrack(int frames, double fps, double start_time_s, bool translation,
                    uint32_t seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * kPi);
  const double p[6] = {phase(rng), phase(rng), phase(rng), phase(rng), phase(rng), phase(rng)};
  HeadTrack t;
  t.fps = fps;
  t.start_time_s = start_time_s;
  for (int i = 0; i < frames; ++i) {
    const double s = static_cast<double>(i) / fps;
    YawPitchRoll a{1.05 * std::sin(1.3 * s + p[0]), 0.52 * std::sin(2.1 * s + p[1]),
                   0.35 * std::sin(0.7 * s + p[2])};
    t.rotations.push_back(FromYawPitchRoll(a));
    if (translation) {
      t.translations_m.emplace_back(0.02 * std::sin(s + p[3]), 0.11 + 0.01 * std::sin(s + p[4]),
                                    0.015 * std::sin(1.7 * s + p[5]));
    }
  }
  t.info.source_file = "synthetic";
  t.info.format = "synthetic";
  return t;
}

double AngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b);
}

void ExpectSameMotion(const HeadTrack& want, const HeadTrack& got, double rotation_tol_rad,
                      double translation_tol_m, bool keeps_start, const std::string& label) {
  ASSERT_EQ(got.size(), want.size()) << label;
  EXPECT_NEAR(got.fps, want.fps, 1e-9 * want.fps) << label;
  EXPECT_NEAR(got.duration_s(), static_cast<double>(want.size()) / want.fps, 1e-9) << label;
  EXPECT_NEAR(got.start_time_s, keeps_start ? want.start_time_s : 0.0, 1e-9) << label;
  double worst = 0.0;
  for (int64_t i = 0; i < want.size(); ++i) {
    worst = std::max(worst, AngleBetween(want.rotations[i], got.rotations[i]));
  }
  EXPECT_LE(worst, rotation_tol_rad) << label;
  ASSERT_EQ(got.has_translation(), want.has_translation()) << label;
  for (int64_t i = 0; i < want.size() && want.has_translation(); ++i) {
    EXPECT_LE((want.translations_m[i] - got.translations_m[i]).norm(), translation_tol_m)
        << label << " frame " << i;
  }
}

TEST(OutputFormatTest, FromTheExtensionCaseInsensitively) {
  struct Case {
    const char* path;
    OutputFormat format;
  };
  for (const Case& c : {Case{"a.csv", OutputFormat::kCsv}, Case{"dir.x/b.BVH", OutputFormat::kBvh},
                        Case{"c.Json", OutputFormat::kJson}, Case{"d.gltf", OutputFormat::kGltf},
                        Case{"/tmp/e.GLB", OutputFormat::kGlb}}) {
    Result<OutputFormat> f = OutputFormatFromPath(c.path);
    ASSERT_TRUE(f.ok()) << c.path;
    EXPECT_EQ(*f, c.format) << c.path;
  }
  for (const char* bad : {"take.fbx", "take", "-", "dir.bvh/take"}) {
    Result<OutputFormat> f = OutputFormatFromPath(bad);
    ASSERT_FALSE(f.ok()) << bad;
    EXPECT_EQ(f.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(f.error().message.find(".csv, .bvh, .json, .gltf, .glb"), std::string::npos)
        << f.error().ToString();
  }
  EXPECT_TRUE(IsTextFormat(OutputFormat::kGltf));
  EXPECT_FALSE(IsTextFormat(OutputFormat::kGlb));
}

TEST(RotationOrderTest, EulerAnglesRebuildTheRotationInEveryOrder) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  for (RotationOrder order : {RotationOrder::kXYZ, RotationOrder::kXZY, RotationOrder::kYXZ,
                              RotationOrder::kYZX, RotationOrder::kZXY, RotationOrder::kZYX}) {
    Result<RotationOrder> parsed = ParseRotationOrder(ToLower(RotationOrderName(order)));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, order);
    for (int k = 0; k < 200; ++k) {
      Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
      q.normalize();
      Eigen::Vector3d a = ToEulerAngles(q, order);
      EXPECT_LE(std::abs(a[1]), kPi / 2 + 1e-12);
      EXPECT_LE(AngleBetween(FromEulerAngles(a, order), q), 1e-9) << RotationOrderName(order);
    }
    // At the singularity the rotation is still rebuilt.
    Eigen::Vector3d lock(0.3, kPi / 2, -0.4);
    Eigen::Quaterniond q = FromEulerAngles(lock, order);
    EXPECT_LE(AngleBetween(FromEulerAngles(ToEulerAngles(q, order), order), q), 1e-6);
  }
  // YXZ is the canonical yaw, pitch, roll.
  YawPitchRoll ypr{0.4, -0.2, 0.1};
  Eigen::Vector3d a = ToEulerAngles(FromYawPitchRoll(ypr), RotationOrder::kYXZ);
  EXPECT_NEAR(a[0], ypr.yaw, 1e-12);
  EXPECT_NEAR(a[1], ypr.pitch, 1e-12);
  EXPECT_NEAR(a[2], ypr.roll, 1e-12);
  EXPECT_FALSE(ParseRotationOrder("XXY").ok());
}

TEST(ExportOptionsTest, InvalidOptionsAreRefusedOneByOne) {
  struct Case {
    const char* name;
    void (*edit)(ExportOptions&);
    const char* field;
  };
  const Case cases[] = {
      {"empty joint", [](ExportOptions& o) { o.joint_name = ""; }, "joint_name"},
      {"newline", [](ExportOptions& o) { o.joint_name = "he\nad"; }, "joint_name"},
      {"brace", [](ExportOptions& o) { o.parent_name = "ne{ck"; }, "parent_name"},
      {"blank", [](ExportOptions& o) { o.parent_name = " neck"; }, "parent_name"},
      {"bad utf-8", [](ExportOptions& o) { o.animation_name = "take\xC3"; }, "animation_name"},
      {"overlong utf-8", [](ExportOptions& o) { o.joint_name = "\xE0\x80\xAF"; }, "joint_name"},
      {"same names", [](ExportOptions& o) { o.parent_name = "HEAD"; }, "parent_name"},
      {"neck", [](ExportOptions& o) { o.neck_offset_m = 0.0; }, "neck_offset_m"},
      {"head", [](ExportOptions& o) { o.head_length_m = NAN; }, "head_length_m"},
      {"unit", [](ExportOptions& o) { o.bvh_metres_per_unit = -1.0; }, "bvh_metres_per_unit"},
      {"decimals", [](ExportOptions& o) { o.bvh_decimals = 0; }, "bvh_decimals"},
  };
  const HeadTrack track = MakeTrack(3, 30.0, 0.0, true);
  for (const Case& c : cases) {
    ExportOptions options;
    c.edit(options);
    Status status = ValidateExportOptions(options);
    ASSERT_FALSE(status.ok()) << c.name;
    EXPECT_EQ(status.error().location, std::string("option ") + c.field) << c.name;
    for (OutputFormat f : {OutputFormat::kBvh, OutputFormat::kJson, OutputFormat::kGlb}) {
      EXPECT_FALSE(FormatHeadTrack(track, f, options).ok()) << c.name;
    }
  }
  EXPECT_TRUE(ValidateExportOptions({}).ok());
  ExportOptions utf8;
  utf8.joint_name = "t\xC3\xAAte";  // "tete" with a circumflex: valid UTF-8 is fine.
  EXPECT_TRUE(ValidateExportOptions(utf8).ok());
}

struct RoundTrip {
  const char* extension;
  double rotation_tol;     // radians
  double translation_tol;  // metres
  bool keeps_start;        // BVH has no start time: it reads back as 0.
};

// Decimal formatting (BVH, 6 digits of degrees) and 32-bit floats (glTF) bound the error;
// CSV and JSON write shortest round-trip decimals.
const RoundTrip kRoundTrips[] = {
    {".csv", 1e-12, 1e-12, true}, {".bvh", 1e-6, 1e-7, false}, {".json", 1e-12, 1e-12, true},
    {".gltf", 1e-6, 1e-6, true},  {".glb", 1e-6, 1e-6, true},
};

TEST(ExportRoundTripTest, EveryFormatReadsBackThroughTheImporter) {
  const auto dir = TempDir();
  for (bool translation : {true, false}) {
    for (const RoundTrip& rt : kRoundTrips) {
      const HeadTrack track = MakeTrack(90, 30.0, 1.25, true);
      ExportOptions options;
      options.translation = translation;
      const std::string path =
          (dir / (std::string(translation ? "t" : "r") + "take" + rt.extension)).string();
      Status written = WriteHeadTrack(track, path, options);
      ASSERT_TRUE(written.ok()) << written.error().ToString();
      Result<HeadTrack> back = ImportHeadTrack(path, {});
      ASSERT_TRUE(back.ok()) << back.error().ToString();
      HeadTrack want = track;
      if (!translation) {
        want.translations_m.clear();
        // A BVH joint always has a position: rotation only reads back as the head resting
        // at the neck offset.
        if (std::string(rt.extension) == ".bvh") {
          want.translations_m.assign(track.translations_m.size(),
                                     Eigen::Vector3d(0.0, options.neck_offset_m, 0.0));
        }
      }
      ExpectSameMotion(want, *back, rt.rotation_tol, rt.translation_tol, rt.keeps_start, path);
      // The in-memory form is the file's content.
      Result<OutputFormat> format = OutputFormatFromPath(path);
      ASSERT_TRUE(format.ok());
      Result<std::string> bytes = FormatHeadTrack(track, *format, options);
      ASSERT_TRUE(bytes.ok());
      EXPECT_EQ(*bytes, ReadFile(path)) << path;
      // inspect reads it too.
      Result<InspectReport> report = InspectMotionFile(path, {});
      ASSERT_TRUE(report.ok()) << report.error().ToString();
      EXPECT_EQ(report->frames, 90) << path;
      EXPECT_NEAR(report->fps, 30.0, 1e-9) << path;
      EXPECT_TRUE(report->has_angles) << path;
    }
  }
}

TEST(ExportRoundTripTest, OddRatesSingleFramesAndNegativeStarts) {
  const auto dir = TempDir();
  struct Shape {
    int frames;
    double fps;
    double start;
  };
  for (const Shape& shape :
       {Shape{1, 25.0, 0.0}, Shape{2, 29.97, -0.5}, Shape{7, 120.0, 3600.0}, Shape{5, 7.5, 0.1}}) {
    const HeadTrack track = MakeTrack(shape.frames, shape.fps, shape.start, true, 11);
    for (const RoundTrip& rt : kRoundTrips) {
      const std::string path =
          (dir / ("odd" + std::to_string(shape.frames) + rt.extension)).string();
      Status written = WriteHeadTrack(track, path);
      ASSERT_TRUE(written.ok()) << written.error().ToString();
      ImportOptions options;
      // A head-track CSV derives its rate from the time column, which one row cannot give.
      if (shape.frames == 1 && std::string(rt.extension) == ".csv") options.fps = shape.fps;
      Result<HeadTrack> back = ImportHeadTrack(path, options);
      ASSERT_TRUE(back.ok()) << back.error().ToString();
      // 32-bit glTF times at an hour's offset keep the timeline only to ~0.1 ms; the stated
      // start and rate in the animation's extras restore it exactly.
      ExpectSameMotion(track, *back, rt.rotation_tol, rt.translation_tol, rt.keeps_start, path);
    }
  }
}

TEST(ExportBvhTest, SkeletonChannelsAndEveryRotationOrder) {
  const HeadTrack track = MakeTrack(20, 50.0, 0.0, true);
  for (RotationOrder order : {RotationOrder::kXYZ, RotationOrder::kXZY, RotationOrder::kYXZ,
                              RotationOrder::kYZX, RotationOrder::kZXY, RotationOrder::kZYX}) {
    ExportOptions options;
    options.rotation_order = order;
    Result<BvhFile> bvh = HeadTrackToBvh(track, options);
    ASSERT_TRUE(bvh.ok()) << bvh.error().ToString();
    ASSERT_EQ(bvh->joints.size(), 3u);
    EXPECT_EQ(bvh->joints[0].name, "neck");
    EXPECT_EQ(bvh->joints[1].name, "head");
    EXPECT_TRUE(bvh->joints[2].end_site);
    EXPECT_NEAR(bvh->joints[1].offset.y(), 10.0, 1e-12);  // 0.10 m in centimetres.
    ASSERT_EQ(bvh->joints[1].channels.size(), 6u);
    const char* name = RotationOrderName(order);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(BvhChannelAxis(bvh->joints[1].channels[3 + k]), name[k] - 'X');
    }
    Result<std::string> text = FormatBvh(*bvh);
    ASSERT_TRUE(text.ok());
    Result<BvhFile> parsed = ParseBvh(*text, "x.bvh");
    ASSERT_TRUE(parsed.ok());
    BvhHeadOptions head;
    head.head = "head";
    Result<HeadTrack> back = BvhToHeadTrack(*parsed, head);
    ASSERT_TRUE(back.ok()) << back.error().ToString();
    EXPECT_EQ(back->info.reference, "neck");
    ExpectSameMotion(track, *back, 1e-6, 1e-7, false, name);
  }
  // Metres as the BVH unit read back the same translation (the importer detects the unit
  // from the skeleton's 0.35 m extent).
  ExportOptions metres;
  metres.bvh_metres_per_unit = 1.0;
  Result<std::string> text = FormatHeadTrack(track, OutputFormat::kBvh, metres);
  ASSERT_TRUE(text.ok());
  Result<BvhFile> parsed = ParseBvh(*text);
  ASSERT_TRUE(parsed.ok());
  Result<HeadTrack> back = BvhToHeadTrack(*parsed, {});
  ASSERT_TRUE(back.ok());
  ExpectSameMotion(track, *back, 1e-6, 1e-6, false, "metres");
}

TEST(ExportBvhTest, EulerAnglesStayContinuousAcrossTheWrap) {
  HeadTrack track;
  track.fps = 10;
  for (int i = 0; i < 40; ++i) {  // A full turn of yaw: the angle must not jump by 360.
    track.rotations.push_back(FromYawPitchRoll({static_cast<double>(i) * 2 * kPi / 30, 0.1, 0}));
  }
  Result<BvhFile> bvh = HeadTrackToBvh(track, {});
  ASSERT_TRUE(bvh.ok());
  for (int64_t f = 1; f < bvh->frames(); ++f) {
    EXPECT_LT(std::abs(bvh->frame(f)[6] - bvh->frame(f - 1)[6]), 20.0) << f;
  }
  EXPECT_GT(bvh->frame(bvh->frames() - 1)[6], 360.0);
}

TEST(ExportTest, GapsAreKeptByCsvAndJsonAndRefusedByBvhAndGltf) {
  HeadTrack track = MakeTrack(10, 30.0, 0.0, true);
  track.valid.assign(10, 1);
  track.valid[4] = track.valid[5] = 0;
  track.rotations[4] = Eigen::Quaterniond(NAN, NAN, NAN, NAN);
  const auto dir = TempDir();
  for (const char* ext : {".csv", ".json"}) {
    const std::string path = (dir / (std::string("gaps") + ext)).string();
    ASSERT_TRUE(WriteHeadTrack(track, path).ok()) << ext;
    Result<HeadTrack> back = ImportHeadTrack(path, {});
    ASSERT_TRUE(back.ok()) << back.error().ToString();
    ASSERT_EQ(back->valid.size(), 10u);
    EXPECT_EQ(back->valid[4], 0);
    EXPECT_EQ(back->valid[5], 0);
    EXPECT_EQ(back->valid[6], 1);
    EXPECT_LE(AngleBetween(back->rotations[6], track.rotations[6]), 1e-12);
  }
  for (const char* ext : {".bvh", ".gltf", ".glb"}) {
    const std::string path = (dir / (std::string("gaps") + ext)).string();
    Status written = WriteHeadTrack(track, path);
    ASSERT_FALSE(written.ok()) << ext;
    EXPECT_EQ(written.error().code, ErrorCode::kData);
    EXPECT_EQ(written.error().file, path);
    EXPECT_EQ(written.error().location, "frame 4");
    EXPECT_NE(written.error().message.find("2 frames have no head sample"), std::string::npos)
        << written.error().ToString();
    EXPECT_FALSE(std::filesystem::exists(path));
  }
}

TEST(ExportTest, FailedWritesLeaveNoFile) {
  const auto dir = TempDir();
  const HeadTrack track = MakeTrack(5, 30.0, 0.0, true);
  const std::string missing_dir = (dir / "absent" / "take.glb").string();
  Status written = WriteHeadTrack(track, missing_dir);
  ASSERT_FALSE(written.ok());
  EXPECT_EQ(written.error().code, ErrorCode::kIo) << written.error().ToString();
  // An invalid track fails before anything is created.
  HeadTrack broken = track;
  broken.fps = 0.0;
  const std::string path = (dir / "broken.bvh").string();
  EXPECT_FALSE(WriteHeadTrack(broken, path).ok());
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  // Binary output is never sent to a terminal stream.
  Status to_stdout = WriteHeadTrack(track, "-", OutputFormat::kGlb);
  ASSERT_FALSE(to_stdout.ok());
  EXPECT_NE(to_stdout.error().message.find("standard output"), std::string::npos);
}

// Frames [from, to) of `track` as a part of it.
HeadTrack Slice(const HeadTrack& track, int64_t from, int64_t to) {
  HeadTrack part = track;
  part.start_time_s = track.time_s(from);
  part.rotations.assign(track.rotations.begin() + from, track.rotations.begin() + to);
  part.translations_m.assign(track.translations_m.begin() + from,
                             track.translations_m.begin() + to);
  return part;
}

TEST(HeadTrackWriterTest, PartsWriteWhatTheWholeTrackWrites) {
  const auto dir = TempDir();
  const HeadTrack track = MakeTrack(100, 30.0, 1.25, true);
  for (OutputFormat format : {OutputFormat::kCsv, OutputFormat::kBvh, OutputFormat::kJson,
                              OutputFormat::kGltf, OutputFormat::kGlb}) {
    const std::string name = OutputFormatName(format);
    for (bool translation : {true, false}) {
      ExportOptions options;
      options.translation = translation;
      const std::string stem = translation ? "-t." : ".";
      const std::string whole = (dir / ("whole" + stem + name)).string();
      const std::string parts = (dir / ("parts" + stem + name)).string();
      ASSERT_TRUE(WriteHeadTrack(track, whole, format, options).ok()) << name;
      Result<std::unique_ptr<HeadTrackWriter>> w =
          HeadTrackWriter::Open(parts, format, options, track.size(), track.fps, true);
      ASSERT_TRUE(w.ok()) << w.error().ToString();
      for (auto [from, to] : {std::pair<int64_t, int64_t>{0, 1}, {1, 40}, {40, 40}, {40, 100}}) {
        ASSERT_TRUE((*w)->Append(Slice(track, from, to)).ok()) << name;
      }
      EXPECT_FALSE(std::filesystem::exists(parts)) << name << ": visible before Commit";
      ASSERT_TRUE((*w)->Commit().ok()) << name;
      if (format != OutputFormat::kCsv) {
        EXPECT_EQ(ReadFile(parts), ReadFile(whole)) << name << " translation " << translation;
        continue;
      }
      // CSV: the same rows; each part's times are counted from its own start.
      Result<HeadTrack> a = ImportHeadTrack(parts, {}), b = ImportHeadTrack(whole, {});
      ASSERT_TRUE(a.ok()) << a.error().ToString();
      ASSERT_TRUE(b.ok()) << b.error().ToString();
      ASSERT_EQ(a->size(), b->size());
      EXPECT_EQ(a->has_translation(), translation);
      EXPECT_NEAR(a->start_time_s, b->start_time_s, 1e-12);
      for (int64_t i = 0; i < a->size(); ++i) {
        EXPECT_EQ(a->rotations[i].coeffs(), b->rotations[i].coeffs()) << i;
      }
      const std::string text = ReadFile(parts);
      EXPECT_EQ(text.find("time_s", 1), std::string::npos) << "one header";
    }
  }
}

TEST(HeadTrackWriterTest, WrongCountsPathsAndPartsAreRefused) {
  const auto dir = TempDir();
  const HeadTrack track = MakeTrack(10, 30.0, 0.0, true);
  const std::string path = (dir / "take.bvh").string();
  {
    // Fewer frames than declared: no file.
    auto w = HeadTrackWriter::Open(path, OutputFormat::kBvh, {}, 11, 30.0, true);
    ASSERT_TRUE(w.ok());
    ASSERT_TRUE((*w)->Append(track).ok());
    Status done = (*w)->Commit();
    ASSERT_FALSE(done.ok());
    EXPECT_NE(done.error().message.find("10 frames written, 11 declared"), std::string::npos);
  }
  {
    // More than declared, another rate, a missing translation; dropped without Commit.
    auto w = HeadTrackWriter::Open(path, OutputFormat::kCsv, {}, 5, 30.0, true);
    ASSERT_TRUE(w.ok());
    EXPECT_FALSE((*w)->Append(track).ok());
    HeadTrack other = Slice(track, 0, 2);
    other.fps = 25.0;
    EXPECT_FALSE((*w)->Append(other).ok());
    HeadTrack bare = Slice(track, 0, 2);
    bare.translations_m.clear();
    EXPECT_FALSE((*w)->Append(bare).ok());
    ASSERT_TRUE((*w)->Append(Slice(track, 0, 2)).ok());
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  EXPECT_FALSE(HeadTrackWriter::Open((dir / "absent" / "take.csv").string(), OutputFormat::kCsv, {},
                                     5, 30.0, true)
                   .ok());
  EXPECT_FALSE(HeadTrackWriter::Open(path, OutputFormat::kBvh, {}, 0, 30.0, true).ok());
  EXPECT_FALSE(HeadTrackWriter::Open("-", OutputFormat::kGlb, {}, 5, 30.0, true).ok());
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}

TEST(ExportTest, CsvRotationOnlyDropsTheTranslationColumns) {
  const HeadTrack track = MakeTrack(3, 30.0, 0.0, true);
  ExportOptions options;
  options.translation = false;
  Result<std::string> csv = FormatHeadTrack(track, OutputFormat::kCsv, options);
  ASSERT_TRUE(csv.ok());
  EXPECT_EQ(csv->substr(0, csv->find('\n')), "time_s,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg");
  options.translation = true;
  csv = FormatHeadTrack(track, OutputFormat::kCsv, options);
  ASSERT_TRUE(csv.ok());
  EXPECT_EQ(csv->substr(0, csv->find('\n')),
            "time_s,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg,tx_m,ty_m,tz_m");
}

TEST(ExportTest, RealCaptureSurvivesEveryFormat) {
  if (!HaveShared()) GTEST_SKIP() << "no shared data";
  ImportOptions zeggs;
  Result<HeadTrack> track =
      ImportHeadTrack(SharedPath("corpus/zeggs/067_Speech_2_x_1_0.bvh"), zeggs);
  ASSERT_TRUE(track.ok()) << track.error().ToString();
  ASSERT_EQ(track->size(), 2065);
  const auto dir = TempDir();
  for (const RoundTrip& rt : kRoundTrips) {
    const std::string path = (dir / (std::string("zeggs") + rt.extension)).string();
    ASSERT_TRUE(WriteHeadTrack(*track, path).ok()) << path;
    Result<HeadTrack> back = ImportHeadTrack(path, {});
    ASSERT_TRUE(back.ok()) << back.error().ToString();
    ExpectSameMotion(*track, *back, rt.rotation_tol, rt.translation_tol, rt.keeps_start, path);
    // The angle ranges inspect reports are the original's.
    Result<InspectReport> a = InspectMotionFile(path, {});
    ASSERT_TRUE(a.ok());
    EXPECT_NEAR(a->std_angles.yaw * 180 / kPi, 14.12, 0.01) << path;
  }
}

}  // namespace
}  // namespace headmotion::motion
