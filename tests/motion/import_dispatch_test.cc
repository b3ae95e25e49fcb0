#include <gtest/gtest.h>

#include <string>

#include "headmotion/motion/import.h"
#include "support/test_support.h"

namespace headmotion::motion {
namespace {

using headmotion::testing::HaveShared;
using headmotion::testing::SharedPath;
using headmotion::testing::TempDir;
using headmotion::testing::WriteFile;

TEST(MotionFormatTest, NamesRoundTrip) {
  for (MotionFormat f :
       {MotionFormat::kAuto, MotionFormat::kBvh, MotionFormat::kC3d, MotionFormat::kSmplxNpz,
        MotionFormat::k3dmmMat, MotionFormat::kArkitCsv, MotionFormat::kOpenFaceCsv,
        MotionFormat::kHeadTrackCsv, MotionFormat::kMotionJson, MotionFormat::kGltf}) {
    Result<MotionFormat> parsed = ParseMotionFormat(MotionFormatName(f));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, f);
  }
  EXPECT_EQ(*ParseMotionFormat("BVH"), MotionFormat::kBvh);
  Result<MotionFormat> bad = ParseMotionFormat("fbx");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(bad.error().message.find("openface-csv"), std::string::npos);
}

TEST(MotionFormatTest, DetectsFromContentBeforeExtension) {
  auto dir = TempDir();
  struct Case {
    const char* name;
    std::string bytes;
    MotionFormat expected;
  };
  std::string c3d = std::string("\x02\x50", 2) + std::string(510, '\0');
  const std::vector<Case> cases = {
      {"take.txt", "\xEF\xBB\xBF\r\n  HIERARCHY\nROOT x\n", MotionFormat::kBvh},
      {"take.c3d", "HIERARCHY\n", MotionFormat::kBvh},  // Content wins over the extension.
      {"capture.dat", c3d, MotionFormat::kC3d},
      {"motion.bin", std::string("PK\x03\x04", 4) + "rest", MotionFormat::kSmplxNpz},
      {"coeffs.bin", "MATLAB 5.0 MAT-file, Platform: posix", MotionFormat::k3dmmMat},
      {"face.csv", "Timecode,BlendshapeCount,EyeBlinkLeft,HeadYaw,HeadPitch,HeadRoll\n",
       MotionFormat::kArkitCsv},
      {"of.csv", "frame, face_id, timestamp, confidence, success, pose_Tx, pose_Rx\n",
       MotionFormat::kOpenFaceCsv},
      {"x.bvh", "garbage", MotionFormat::kBvh},  // Extension fallback.
      {"x.C3D", "SPAM", MotionFormat::kC3d},     // Byte 2 'P' is C3D only with the extension.
      {"x.npz", "nothing", MotionFormat::kSmplxNpz},
      {"x.mat", "nothing", MotionFormat::k3dmmMat},
      {"take.csv", "time_s,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg\n", MotionFormat::kHeadTrackCsv},
      {"old.csv", "time_s,yaw_deg,pitch_deg,roll_deg\n", MotionFormat::kHeadTrackCsv},
      {"m.txt", "{\n  \"format\" :\t\"headmotion-motion\", \"asset\": 1}",
       MotionFormat::kMotionJson},
      {"m.json", "{\"asset\": {\"version\": \"2.0\"}}", MotionFormat::kGltf},
      {"n.json", "{\"frames\": 3}", MotionFormat::kMotionJson},  // Extension fallback.
      {"n.gltf", "{\"frames\": 3}", MotionFormat::kGltf},
      {"b.bin", std::string("glTF\x02\0\0\0", 8), MotionFormat::kGltf},
      {"x.glb", "nothing", MotionFormat::kGltf},
  };
  for (const Case& c : cases) {
    WriteFile(dir / c.name, c.bytes);
    Result<MotionFormat> f = DetectMotionFormat((dir / c.name).string());
    ASSERT_TRUE(f.ok()) << c.name << ": " << f.error().ToString();
    EXPECT_EQ(*f, c.expected) << c.name;
  }
}

TEST(MotionFormatTest, DetectionFailuresNameTheFileAndTheReason) {
  auto dir = TempDir();
  WriteFile(dir / "empty.bvh", "");
  WriteFile(dir / "notes.txt", "SPAM and eggs\n");  // Second byte 'P', but text.
  WriteFile(dir / "table.csv", "a,b\n1,2\n");
  WriteFile(dir / "track.csv", "time_s,qw,qx,qy,qz,yaw_deg\n");
  struct Case {
    std::string path;
    ErrorCode code;
    const char* message;
  };
  const std::vector<Case> cases = {
      {(dir / "absent.bvh").string(), ErrorCode::kNotFound, "no such file"},
      {dir.string(), ErrorCode::kInvalidArgument, "is a directory"},
      {(dir / "empty.bvh").string(), ErrorCode::kFormat, "empty"},
      {(dir / "notes.txt").string(), ErrorCode::kUnsupported, "cannot tell the motion format"},
      {(dir / "table.csv").string(), ErrorCode::kUnsupported, "neither HeadYaw"},
  };
  for (const Case& c : cases) {
    Result<MotionFormat> f = DetectMotionFormat(c.path);
    ASSERT_FALSE(f.ok()) << c.path;
    EXPECT_EQ(f.error().code, c.code) << f.error().ToString();
    EXPECT_EQ(f.error().file, c.path);
    EXPECT_NE(f.error().message.find(c.message), std::string::npos) << f.error().ToString();
    // The import and inspect entry points fail the same way.
    Result<HeadTrack> t = ImportHeadTrack(c.path, {});
    ASSERT_FALSE(t.ok());
    EXPECT_EQ(t.error().file, c.path);
    EXPECT_FALSE(InspectMotionFile(c.path, {}).ok());
  }
  // A head-track CSV is detected and read back; one without rows fails in its reader.
  Result<MotionFormat> csv = DetectMotionFormat((dir / "track.csv").string());
  ASSERT_TRUE(csv.ok());
  EXPECT_EQ(*csv, MotionFormat::kHeadTrackCsv);
  Result<HeadTrack> empty = ImportHeadTrack((dir / "track.csv").string(), {});
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().location, "line 2");
  EXPECT_NE(empty.error().message.find("no frame rows"), std::string::npos);
  // An explicit format still checks that the file exists.
  ImportOptions bvh;
  bvh.format = MotionFormat::kBvh;
  Result<HeadTrack> t = ImportHeadTrack((dir / "absent.bvh").string(), bvh);
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.error().code, ErrorCode::kNotFound);
}

TEST(ImportDispatchTest, BvhThroughTheDispatcherValidatesAndNamesTheSource) {
  auto dir = TempDir();
  const std::string path = (dir / "tiny.mocap").string();
  WriteFile(path,
            "HIERARCHY\nROOT Hips\n{\nOFFSET 0 90 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
            "JOINT Head\n{\nOFFSET 0 60 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
            "End Site\n{\nOFFSET 0 20 0\n}\n}\nJOINT LeftHip\n{\nOFFSET 10 0 0\nCHANNELS 0\n}\n"
            "JOINT RightHip\n{\nOFFSET -10 0 0\nCHANNELS 0\n}\n}\n"
            "MOTION\nFrames: 2\nFrame Time: 0.02\n0 0 0 0 10 0\n0 0 0 0 0 20\n");
  Result<HeadTrack> track = ImportHeadTrack(path, {});
  ASSERT_TRUE(track.ok()) << track.error().ToString();
  EXPECT_EQ(track->info.source_file, path);
  EXPECT_EQ(track->info.format, "bvh");
  EXPECT_EQ(track->info.reference, "Hips");  // No spine: the root.
  EXPECT_DOUBLE_EQ(track->fps, 50.0);
  // Head Xrotation 10 is a 10-degree nod (face down), Yrotation 20 a turn to the left.
  EXPECT_NEAR(ToYawPitchRoll(track->rotations[0]).pitch, 10 * 3.14159265358979323846 / 180, 1e-12);
  EXPECT_NEAR(ToYawPitchRoll(track->rotations[1]).yaw, 20 * 3.14159265358979323846 / 180, 1e-12);

  ImportOptions options;
  options.markers = {"LFHD"};
  Result<HeadTrack> with_markers = ImportHeadTrack(path, options);
  ASSERT_FALSE(with_markers.ok());
  EXPECT_EQ(with_markers.error().file, path);
  options.markers.clear();
  options.fps = 25;
  options.frame_time_s = 0.02;
  EXPECT_FALSE(ImportHeadTrack(path, options).ok());  // They disagree.
  options.frame_time_s.reset();
  track = ImportHeadTrack(path, options);
  ASSERT_TRUE(track.ok());
  EXPECT_DOUBLE_EQ(track->fps, 25.0);

  Result<InspectReport> report = InspectMotionFile(path, {});
  ASSERT_TRUE(report.ok());
  ASSERT_TRUE(report->has_angles);
  EXPECT_NEAR(report->max_angles.pitch, 10 * 3.14159265358979323846 / 180, 1e-12);
  EXPECT_NEAR(report->min_angles.pitch, 0, 1e-12);
  EXPECT_NEAR(report->std_angles.pitch, 5 * 3.14159265358979323846 / 180, 1e-12);
  EXPECT_NEAR(report->std_angles.yaw, 10 * 3.14159265358979323846 / 180, 1e-12);

  // Inspect still lists the joints when the chosen head does not exist.
  ImportOptions wrong_head;
  wrong_head.head = "Skull";
  report = InspectMotionFile(path, wrong_head);
  ASSERT_TRUE(report.ok());
  EXPECT_FALSE(report->has_angles);
  EXPECT_EQ(report->items.size(), 4u);
  bool explained = false;
  for (const std::string& note : report->notes) {
    explained = explained || note.find("Skull") != std::string::npos;
  }
  EXPECT_TRUE(explained);
}

TEST(ImportDispatchTest, ManifestOptionsImportTheRealBvhTakes) {
  if (!HaveShared()) {
    GTEST_SKIP() << "no shared data";
  }
  ImportOptions beat;
  beat.reference = "Spine3";
  beat.head = "Head";
  beat.frame_time_s = 0.06666666666666667;
  Result<HeadTrack> track = ImportHeadTrack(SharedPath("corpus/beat/2_scott_0_1_1.bvh"), beat);
  ASSERT_TRUE(track.ok()) << track.error().ToString();
  EXPECT_EQ(track->size(), 957);
  ImportOptions zeggs;
  zeggs.reference = "Spine3";
  zeggs.head = "Head";
  track = ImportHeadTrack(SharedPath("corpus/zeggs/067_Speech_2_x_1_0.bvh"), zeggs);
  ASSERT_TRUE(track.ok()) << track.error().ToString();
  EXPECT_EQ(track->size(), 2065);
}

}  // namespace
}  // namespace headmotion::motion
